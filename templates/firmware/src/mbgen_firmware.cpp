// The control step (mbgen_firmware.h): one control::Control over the registry's model type
// (mbgen_registry::Model: any generated model of mbgen_registry.hpp chosen by a switch, or the
// numeric fallback built from a descriptor) at the folder's capacity MBGEN_FW_MAX_DOF in static
// storage, the desired trajectory from the table of mbgen_config.hpp, the message flow between
// the modules and the base through the HAL, and the switch to another shape of the organism at
// a reconfiguration (mbgen_fw_reconfigure, docs/reconfiguration.md). C++11, no heap, no
// exceptions, no RTTI, no recursion, no stdio.
#include "mbgen_firmware.h"

#include "mbgen_config.hpp"
#include "mbgen_hal.h"
#include "mbgen_module_library.hpp"
#include "mbgen_registry.hpp"
#include "mbgen/control/reshape.hpp"
#include "mbgen/control/shape_design.hpp"
#include "mbgen/control/trajectory_table.hpp"
#include "mbgen/topology/descriptor_hash.hpp"
#include "mbgen/topology/descriptor_resolve.hpp"

#include <math.h>
#include <string.h>

#if defined(MBGEN_FW_DENSE_EKF)
#include "mbgen/control/ekf_dense.hpp"
#endif

namespace {

namespace config = mbgen_config;
namespace ctl = mbgen::control;
namespace desc = mbgen::descriptor;
using config::kDof;
using config::kModules;
typedef config::Scalar Scalar;
const int kMaxDof = MBGEN_FW_MAX_DOF;
const int kMaxModules = MBGEN_FW_MAX_MODULES;
const int kIdBytes = desc::kMaxIdBytes + 1;
#if MBGEN_FW_MAX_DOF < MBGEN_FW_DOF
#error "MBGEN_FW_MAX_DOF is below the joints of the folder's own topology (MBGEN_FW_DOF)"
#endif
#if MBGEN_FW_MAX_MODULES < MBGEN_FW_MODULES
#error "MBGEN_FW_MAX_MODULES is below the modules of the folder's own topology"
#endif
#if MBGEN_NUMERIC_CAPACITY > MBGEN_FW_MAX_DOF
#error "MBGEN_NUMERIC_CAPACITY exceeds MBGEN_FW_MAX_DOF: the controller could not run its models"
#endif
#if defined(MBGEN_FW_DENSE_EKF)
// The dense filter of the first version, for `mbgen profile`'s comparison (docs/profile.md).
typedef ctl::DenseEkf<Scalar, kMaxDof> Filter;
#else
typedef ctl::Ekf<Scalar, kMaxDof> Filter;
#endif
typedef ctl::Control<mbgen_registry::Model, kMaxDof, Scalar, Filter> ControlType;

// One shape of the organism as the base routes messages and controls it: module index 0 is
// the base; a module's joint (-1: locked), parent (-1: the base) and docks (MBGEN_DOCK_*).
struct Route {
  int joint, parent, parent_dock, dock;
};
struct Shape {
  int modules;
  Route route[kMaxModules];
  char module_id[kMaxModules][kIdBytes];
  int n;                             // joints
  int joint_module[kMaxDof];
  double effort[kMaxDof];            // the actuators' limits (HUGE_VAL: none), for the modules
  desc::Descriptor<kMaxModules> descriptor;   // decoded; module_count 0 without one
};

// Two of each: the shape the controller runs (index g_now) and the one a reconfiguration
// brings, which the next control step switches to (g_pending). The controller holds its model
// by pointer: a model object stays where it is while it runs.
Shape g_shape[2];
mbgen_registry::Model g_model[2];
ctl::TrajectoryRows<kMaxDof> g_rows[2];     // the trajectory's rows of a shape
int g_now = 0;
bool g_pending = false;
bool g_reshaped = false;   // false: the folder's own shape, its table of mbgen_config.hpp

ControlType g_control;
bool g_ready = false;
bool g_stepped = false;               // a step ran since init or reset
long g_sample = 0;                    // the organism step's k
Scalar g_q_d[kMaxDof], g_qd_d[kMaxDof], g_qdd_d[kMaxDof];
Scalar g_y[kMaxDof];                  // the base's latest hinge angles
Scalar g_tau[kMaxDof];
// Per module: the setpoint that arrived since the module last applied one, and the command.
mbgen_message g_setpoint[kMaxModules];
bool g_setpoint_fresh[kMaxModules];
int g_missed[kMaxModules];            // samples in a row without a setpoint
Scalar g_command[kMaxModules];        // the torque last commanded

// The shape messages are routed by: from an accepted reconfiguration on, the new one.
const Shape& routing() { return g_shape[g_pending ? 1 - g_now : g_now]; }
bool valid_module(int module) { return module >= 0 && module < routing().modules; }
void ensure_ready();
bool valid_entry(int entry) { return entry >= 0 && entry < mbgen_registry::kCount; }

void copy_id(const char* id, char* to) {
  int k = 0;
  for (; id[k] != '\0' && k < desc::kMaxIdBytes; ++k) to[k] = id[k];
  to[k] = '\0';
}

// The folder's own shape, from mbgen_config.hpp (and its descriptor, for the checks of a
// reconfiguration).
void set_own_shape(Shape& s) {
  s.modules = kModules;
  for (int m = 0; m < kModules; ++m) {
    const config::ModuleEntry& e = config::kModuleTable[m];
    const Route r = {e.joint, e.parent, e.parent_dock, e.dock};
    s.route[m] = r;
    copy_id(e.name, s.module_id[m]);
  }
  s.n = kDof;
  for (int j = 0; j < kDof; ++j) {
    s.joint_module[j] = config::kJointModule[j];
    s.effort[j] = config::kEffort[j];
  }
  s.descriptor.module_count = 0;
  if (config::kDescriptorSize > 0)
    desc::decode_descriptor(config::kDescriptor, config::kDescriptorSize,
                            mbgen_module_library::kLibrary, s.descriptor);
}

// The folder's own trajectory table as rows (used once the trajectory is reshaped).
void set_own_rows(ctl::TrajectoryRows<kMaxDof>& rows) {
  rows.n = kDof;
  for (int i = 0; i < kDof; ++i) {
    rows.step[i] = config::kTrajectoryStep[i];
    rows.amplitude[i] = config::kTrajectoryAmplitude[i];
    rows.omega[i] = config::kTrajectoryOmega[i];
    rows.phase[i] = config::kTrajectoryPhase[i];
    rows.ramp_start[i] = -HUGE_VAL;
  }
}

// The covariances of mbgen_config.hpp on the filter. The host checked them
// (sim::controller_setup): the filter refuses none of them.
#if !defined(MBGEN_FW_DENSE_EKF)
bool configure_filter(Filter& ekf) {
  return ekf.set_coupling(config::kEkfComponent) && ekf.set_process_noise(config::kEkfQ) &&
         ekf.set_initial_covariance(config::kEkfP0) && ekf.set_measurement_noise(config::kEkfR);
}
#else
bool configure_filter(Filter& ekf) {   // the dense filter has no coupling blocks
  ekf.set_process_noise(config::kEkfQ);
  ekf.set_initial_covariance(config::kEkfP0);
  ekf.set_measurement_noise(config::kEkfR);
  return true;
}
#endif

// q_d, qd_d, qdd_d at t = k h: from the table of mbgen_config.hpp (over the constant kDof, so
// that the compiler folds it in) until a reconfiguration, then from the shape's rows with the
// ramp-in of the joints that arrived (mbgen/control/reshape.hpp).
void desired_state(long k) {
  const double t = static_cast<double>(k) * config::kSampleTime;
  if (g_reshaped) {
    const ctl::TrajectoryRows<kMaxDof>& rows = g_rows[g_now];
    for (int i = 0; i < rows.n; ++i)
      ctl::evaluate_trajectory_row(rows, i, config::kTrajectoryStepTime, t, g_q_d[i], g_qd_d[i],
                                   g_qdd_d[i]);
    return;
  }
  for (int i = 0; i < kDof; ++i) {
    ctl::evaluate_trajectory_joint(
        config::kTrajectoryStep[i], config::kTrajectoryAmplitude[i], config::kTrajectoryOmega[i],
        config::kTrajectoryPhase[i], config::kTrajectoryStepTime, t, g_q_d[i], g_qd_d[i],
        g_qdd_d[i]);
  }
}

// Files a received message: a report goes into the base's measurements, a setpoint to its
// module. Reports of an older sample are dropped.
void dispatch(const mbgen_message& m) {
  if (!valid_module(m.module)) return;
  if (m.kind == MBGEN_MESSAGE_HINGE_ANGLE) {
    const int joint = routing().route[m.module].joint;
    if (joint >= 0 && m.sample == g_sample) g_y[joint] = m.angle;
  } else if (m.kind == MBGEN_MESSAGE_SETPOINT) {
    g_setpoint[m.module] = m;
    g_setpoint_fresh[m.module] = true;
  }
}

// What mbgen_fw_reset forgets; mbgen_fw_init ends with it too (not with mbgen_fw_reset, which
// calls init when not ready: the call graph must have no cycle, even a guarded one).
void reset_state() {
  g_control.reset();
  g_stepped = false;
  g_sample = 0;
  for (int i = 0; i < kMaxDof; ++i) g_q_d[i] = g_qd_d[i] = g_qdd_d[i] = g_y[i] = g_tau[i] = 0;
  for (int m = 0; m < kMaxModules; ++m) {
    g_setpoint_fresh[m] = false;
    g_missed[m] = 0;
    g_command[m] = 0;
  }
}

// The accessors and steps set the controller up if nobody did.
void ensure_ready() {
  if (!g_ready) mbgen_fw_init();
}

// ---- A reconfiguration (docs/reconfiguration.md) -------------------------------------------

#if !defined(MBGEN_FW_DENSE_EKF)   // the dense filter has no Ekf::reconfigure

mbgen_numeric::Tree g_tree[2];                // the numeric fallback's model of a shape
ctl::ShapeDesign<Scalar, kMaxDof> g_design;   // the pending shape's
desc::ResolveWorkspace<kMaxModules> g_workspace;
desc::JointTable<kMaxDof> g_table;            // the pending shape's joints

const char* joint_id(const Shape& s, int joint) { return s.module_id[s.joint_module[joint]]; }

// The docking side (MBGEN_DOCK_*) of a module library dock: the library lists front, rear,
// left, right first (descriptor_library.hpp); others have no number.
int dock_number(int library_dock) {
  static const int kNumber[4] = {MBGEN_DOCK_FRONT, MBGEN_DOCK_REAR, MBGEN_DOCK_LEFT,
                                 MBGEN_DOCK_RIGHT};
  return library_dock >= 0 && library_dock < 4 ? kNumber[library_dock] : -1;
}

// Decodes and resolves a descriptor into shape `s` (its joints into g_table): 0, or the
// descriptor's error code (docs/descriptor.md).
int read_shape(const unsigned char* bytes, unsigned size, Shape& s) {
  const desc::ModuleLibrary& library = mbgen_module_library::kLibrary;
  desc::Descriptor<kMaxModules>& d = s.descriptor;
  desc::Status status = desc::decode_descriptor(bytes, size, library, d);
  if (status.error == desc::kOk) status = desc::resolve_descriptor(d, library, g_workspace, g_table);
  if (status.error != desc::kOk) return static_cast<int>(status.error);
  s.modules = d.module_count;
  for (int m = 0; m < d.module_count; ++m) {
    const desc::Module& module = d.modules[m];
    const Route r = {-1, module.parent, dock_number(module.parent_dock), dock_number(module.dock)};
    s.route[m] = r;
    copy_id(module.id, s.module_id[m]);
  }
  s.n = g_table.nv;
  for (int j = 0; j < s.n; ++j) {
    s.joint_module[j] = g_table.module_of_joint[j];
    s.route[s.joint_module[j]].joint = j;
    double lower, upper;
    ctl::joint_limits(g_table.joints[j], config::kDesign, lower, upper, s.effort[j]);
  }
  return 0;
}

// A descriptor as the organism rule reads it (control::organism_change).
struct DescriptorShape {
  const desc::Descriptor<kMaxModules>& d;
  int modules() const { return d.module_count; }
  const double* gravity() const { return d.gravity; }
  ctl::Docking module(int m) const {
    const desc::Module& x = d.modules[m];
    const ctl::Docking docking = {x.id, x.parent >= 0 ? d.modules[x.parent].id : "", x.type,
                                  x.parent_dock, x.dock, static_cast<double>(x.rotation),
                                  x.locked};
    return docking;
  }
};

// Whether `after` is `before` with modules docked or undocked (docs/reconfiguration.md).
bool same_organism(const desc::Descriptor<kMaxModules>& before,
                   const desc::Descriptor<kMaxModules>& after) {
  const DescriptorShape a = {before}, b = {after};
  return ctl::organism_change(a, b).change == ctl::kSameOrganism;
}

// The registry's entry for shape `s` (its hash, and the same joint order: the generated q), or
// -1 (docs/firmware.md, "The model registry").
int registered_entry(const Shape& s) {
  const int entry = mbgen_registry::find(desc::topology_hash(s.descriptor));
  if (entry < 0 || mbgen_registry::kEntries[entry].dof != s.n) return -1;
  for (int j = 0; j < s.n; ++j)
    if (strcmp(mbgen_registry::kEntries[entry].joint_modules[j], joint_id(s, j)) != 0) return -1;
  return entry;
}

// Slot `next`'s model: the generated one if registered, else the numeric fallback built from
// the joints in g_table. 0 or a descriptor error code.
int choose_model(int next) {
  const int entry = registered_entry(g_shape[next]);
  if (entry >= 0) {
    g_model[next] = mbgen_registry::Model(entry);
    return 0;
  }
  const mbgen::tree::BuildStatus built = g_tree[next].build(g_table.joints, g_table.nv,
                                                           g_table.gravity);
  if (built.error == mbgen::tree::kTooManyJoints) return desc::kTooManyJoints;
  if (built.error != mbgen::tree::kOk) return desc::kBadJoint;
  g_model[next] = mbgen_registry::Model(&g_tree[next]);
  return 0;
}

// The per-module and per-joint state of the base for the new shape: a persisting module keeps
// its setpoint and command, a persisting joint its latest angle (by module id); the others
// start empty.
void carry_base_state(const Shape& before, const Shape& after) {
  Scalar y[kMaxDof];
  for (int i = 0; i < after.n; ++i)
    y[i] = g_design.previous[i] >= 0 ? g_y[g_design.previous[i]] : Scalar(0);
  for (int i = 0; i < after.n; ++i) g_y[i] = y[i];
  mbgen_message setpoint[kMaxModules];
  bool fresh[kMaxModules];
  int missed[kMaxModules];
  Scalar command[kMaxModules];
  for (int m = 0; m < after.modules; ++m) {
    fresh[m] = false;
    missed[m] = 0;
    command[m] = Scalar(0);
    for (int k = 0; k < before.modules; ++k) {
      if (strcmp(before.module_id[k], after.module_id[m]) != 0) continue;
      setpoint[m] = g_setpoint[k];
      setpoint[m].module = m;
      fresh[m] = g_setpoint_fresh[k];
      missed[m] = g_missed[k];
      command[m] = g_command[k];
    }
  }
  for (int m = 0; m < after.modules; ++m) {
    g_setpoint[m] = setpoint[m];
    g_setpoint_fresh[m] = fresh[m];
    g_missed[m] = missed[m];
    g_command[m] = command[m];
  }
}

// The controller's part of the change for slot `next`: the trajectory's rows for the new shape
// and the design at their operating point; then the filter's check of what it will take.
int design_next(int next) {
  const ctl::TrajectoryRows<kMaxDof>& before = g_rows[g_now];
  ctl::TrajectoryRows<kMaxDof>& after = g_rows[next];
  const double t_event = static_cast<double>(g_sample) * config::kSampleTime;   // reset at the switch
  if (!ctl::reshape_trajectory_rows(config::kTrajectoryPattern, before, g_table.joints,
                                    g_table.nv, g_table.gravity, g_design.previous, t_event,
                                    after) ||
      !ctl::design_shape(g_model[next], g_table.joints, config::kDesign, after.step, g_design))
    return MBGEN_FW_ERROR_NOT_RECONFIGURABLE;
  if (config::kEstimator == ctl::kEkfEstimator &&
      !g_control.ekf().accepts(g_design.n, g_design.previous, g_design.component, g_design.Q,
                               g_design.P0, g_design.R))
    return MBGEN_FW_ERROR_REFUSED;
  return 0;
}

// Everything of a reconfiguration that can fail, into slot 1 - g_now; the controller and the
// routes stay the old shape's until it returns 0.
int prepare_reconfiguration(const unsigned char* bytes, unsigned size) {
  if (!config::kReconfigurable) return MBGEN_FW_ERROR_NOT_RECONFIGURABLE;
  if (g_pending) return MBGEN_FW_ERROR_PENDING;
  if (!g_stepped) return MBGEN_FW_ERROR_NOT_STARTED;
  const int next = 1 - g_now;
  Shape& after = g_shape[next];
  int error = read_shape(bytes, size, after);
  if (error != 0) return error;
  const Shape& before = g_shape[g_now];
  if (!same_organism(before.descriptor, after.descriptor)) return MBGEN_FW_ERROR_NOT_THIS_ORGANISM;
  const char* ids_before[kMaxDof];
  const char* ids_after[kMaxDof];
  for (int j = 0; j < before.n; ++j) ids_before[j] = joint_id(before, j);
  for (int j = 0; j < after.n; ++j) ids_after[j] = joint_id(after, j);
  ctl::previous_joint_indices(ids_before, before.n, ids_after, after.n, g_design.previous);
  error = choose_model(next);
  if (error == 0) error = design_next(next);
  if (error != 0) return error;
  carry_base_state(before, after);
  g_pending = true;
  return 0;
}

// The switch itself, at the first control step of the new shape with its angles y: the
// controller takes the model and the design (Control::reconfigure), the joints that arrived
// start their ramp-in now.
void switch_shape(long k, const Scalar* y) {
  const int next = 1 - g_now;
  g_pending = false;
  ctl::TrajectoryRows<kMaxDof>& rows = g_rows[next];
  for (int i = 0; i < rows.n; ++i)
    if (g_design.previous[i] < 0) rows.ramp_start[i] = static_cast<double>(k) * config::kSampleTime;
  if (!g_control.reconfigure(g_model[next], ctl::reconfiguration_of(g_design), y)) {
    // Not reached: prepare_reconfiguration checked what reconfigure checks.
    mbgen_hal_report_error(MBGEN_FW_ERROR_REFUSED);
    return;
  }
  g_now = next;
  g_reshaped = true;
}

#else

int prepare_reconfiguration(const unsigned char*, unsigned) {
  return MBGEN_FW_ERROR_NOT_RECONFIGURABLE;
}
void switch_shape(long, const Scalar*) {}

#endif

}  // namespace

extern "C" {

int mbgen_fw_init(void) {
  g_now = 0;
  g_pending = g_reshaped = false;
  set_own_shape(g_shape[0]);
  set_own_rows(g_rows[0]);
  g_model[0] = mbgen_registry::Model(0);
  if (!g_control.init(g_model[0], config::kStrategy, config::kEstimator,
                      Scalar(config::kSampleTime)))
    return -1;
  Scalar lower[kDof], upper[kDof], effort[kDof];
  for (int i = 0; i < kDof; ++i) {
    lower[i] = Scalar(config::kLower[i]);
    upper[i] = Scalar(config::kUpper[i]);
    effort[i] = Scalar(config::kEffort[i]);
  }
  g_control.set_limits(lower, upper, effort);
  g_control.strategy().set_anti_windup(config::kAntiWindup);
  ctl::Gains<Scalar, kMaxDof>& g = g_control.strategy().gains();
  g.Kp.assign(config::kKp);
  g.Kd.assign(config::kKd);
  g.Ki.assign(config::kKi);
  g.K.assign(config::kK);
  g.u_s.assign(config::kUs);
  g_control.set_initial_state(config::kInitialQ, config::kInitialQd);
  if (config::kEstimator == ctl::kEkfEstimator && !configure_filter(g_control.ekf()))
    return -1;
  g_ready = true;
  reset_state();
  return 0;
}

void mbgen_fw_reset(void) {
  // After a reconfiguration the start state is the folder's own shape again: init's.
  if (!g_ready || g_reshaped || g_pending) {
    mbgen_fw_init();   // init resets
    return;
  }
  reset_state();
}

void mbgen_fw_control_step(long k, const mbgen_scalar* y, mbgen_scalar* tau) {
  ensure_ready();
  if (g_pending) switch_shape(k, y);
  desired_state(k);
  g_control.step(g_q_d, g_qd_d, g_qdd_d, y, tau);
  g_stepped = true;
}

int mbgen_fw_reconfigure(const unsigned char* descriptor, unsigned size) {
  ensure_ready();
  const int error = prepare_reconfiguration(descriptor, size);
  if (error != 0) mbgen_hal_report_error(error);
  return error;
}

int mbgen_fw_model_entry(void) {
  ensure_ready();
  return g_model[g_pending ? 1 - g_now : g_now].entry();
}

int mbgen_fw_dof(void) {
  ensure_ready();
  return routing().n;
}

int mbgen_fw_modules(void) {
  ensure_ready();
  return routing().modules;
}

void mbgen_fw_module_report(int module) {
  ensure_ready();
  if (!valid_module(module) || routing().route[module].joint < 0) return;
  mbgen_message m = {};
  m.kind = MBGEN_MESSAGE_HINGE_ANGLE;
  m.module = module;
  m.sample = g_sample;
  m.angle = mbgen_hal_read_hinge_angle(module);
  mbgen_hal_link_send(module, 0, &m);
}

void mbgen_fw_base_step(void) {
  ensure_ready();
  // Gather: a module whose report did not arrive keeps its previous angle.
  mbgen_message in;
  while (mbgen_hal_link_receive(0, &in)) dispatch(in);
  mbgen_fw_control_step(g_sample, g_y, g_tau);
  const Shape& shape = routing();
  for (int module = 0; module < shape.modules; ++module) {
    const int joint = shape.route[module].joint;
    if (joint < 0) continue;
    mbgen_message out = {};
    out.kind = MBGEN_MESSAGE_SETPOINT;
    out.module = module;
    out.sample = g_sample;
    out.q_d = g_q_d[joint];
    out.qd_d = g_qd_d[joint];
    out.tau = g_tau[joint];
    mbgen_hal_link_send(0, module, &out);
  }
  ++g_sample;
}

void mbgen_fw_module_apply(int module) {
  ensure_ready();
  if (!valid_module(module)) return;
  const int joint = routing().route[module].joint;
  if (joint < 0) return;
  mbgen_message in;
  while (mbgen_hal_link_receive(module, &in)) dispatch(in);
  Scalar command;
  if (g_setpoint_fresh[module]) {
    // Clamped again on the module: it knows its own actuator.
    const Scalar effort = Scalar(routing().effort[joint]);
    command = g_setpoint[module].tau;
    if (command > effort) command = effort;
    if (command < -effort) command = -effort;
    g_setpoint_fresh[module] = false;
    g_missed[module] = 0;
  } else {
    // A missing setpoint: hold the last command for one sample, then no torque.
    ++g_missed[module];
    command = g_missed[module] == 1 ? g_command[module] : Scalar(0);
  }
  g_command[module] = command;
  mbgen_hal_set_joint_torque(module, command);
}

void mbgen_fw_organism_step(void) {
  ensure_ready();
  for (int module = 0; module < routing().modules; ++module) mbgen_fw_module_report(module);
  mbgen_fw_base_step();
  for (int module = 0; module < routing().modules; ++module) mbgen_fw_module_apply(module);
}

void mbgen_fw_run(long steps) {
  for (long s = 0; s < steps; ++s) {
    mbgen_hal_wait_for_tick();
    mbgen_fw_organism_step();
  }
}

void mbgen_fw_ekf_predict(void) {
  ensure_ready();
  g_control.ekf().predict(g_model[g_now], g_control.tau(), g_control.terms(),
                          Scalar(config::kSampleTime));
}

void mbgen_fw_ekf_correct(const mbgen_scalar* y) {
  ensure_ready();
  g_control.ekf().correct(y);
}

const mbgen_scalar* mbgen_fw_desired_q(void) { return g_q_d; }
const mbgen_scalar* mbgen_fw_desired_qd(void) { return g_qd_d; }
const mbgen_scalar* mbgen_fw_estimated_q(void) { return g_control.q(); }
const mbgen_scalar* mbgen_fw_estimated_qd(void) { return g_control.qd(); }
double mbgen_fw_sample_time(void) { return config::kSampleTime; }
long mbgen_fw_sample(void) { return g_sample; }

int mbgen_fw_module_joint(int module) {
  ensure_ready();
  return valid_module(module) ? routing().route[module].joint : -1;
}
int mbgen_fw_module_parent(int module) {
  ensure_ready();
  return valid_module(module) ? routing().route[module].parent : -1;
}
int mbgen_fw_module_parent_dock(int module) {
  ensure_ready();
  return valid_module(module) ? routing().route[module].parent_dock : -1;
}
int mbgen_fw_module_dock(int module) {
  ensure_ready();
  return valid_module(module) ? routing().route[module].dock : -1;
}
double mbgen_fw_module_effort(int module) {
  const int joint = mbgen_fw_module_joint(module);
  return joint >= 0 ? routing().effort[joint] : HUGE_VAL;
}
int mbgen_fw_joint_module(int joint) {
  ensure_ready();
  return joint >= 0 && joint < routing().n ? routing().joint_module[joint] : -1;
}
const char* mbgen_fw_joint_name(int joint) {
  const int module = mbgen_fw_joint_module(joint);
  return module >= 0 ? routing().module_id[module] : "";
}

int mbgen_fw_registry_find(unsigned long long hash) { return mbgen_registry::find(hash); }

unsigned long long mbgen_fw_registry_hash(int entry) {
  return valid_entry(entry) ? mbgen_registry::kEntries[entry].hash : 0ull;
}
const char* mbgen_fw_registry_name(int entry) {
  return valid_entry(entry) ? mbgen_registry::kEntries[entry].name : "";
}
int mbgen_fw_registry_dof(int entry) {
  return valid_entry(entry) ? mbgen_registry::kEntries[entry].dof : 0;
}

}  // extern "C"
