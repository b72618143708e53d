// The control step (mbgen_firmware.h): one control::Control over the registry's model type
// (mbgen_registry::Model, any generated model of mbgen_registry.hpp, chosen by a switch) at the
// folder's capacity MBGEN_FW_MAX_DOF in static storage, the desired trajectory from the
// table of mbgen_config.hpp, and the message flow between the modules and the base through the
// HAL. C++11, no heap, no exceptions, no RTTI, no
// recursion, no stdio.
#include "mbgen_firmware.h"

#include "mbgen_config.hpp"
#include "mbgen_hal.h"
#include "mbgen_registry.hpp"
#include "mbgen/control/trajectory_table.hpp"

#include <math.h>

#if defined(MBGEN_FW_DENSE_EKF)
#include "mbgen/control/ekf_dense.hpp"
#endif

namespace {

namespace config = mbgen_config;
using config::kDof;
using config::kModules;
typedef config::Scalar Scalar;
const int kMaxDof = MBGEN_FW_MAX_DOF;
#if MBGEN_FW_MAX_DOF < MBGEN_FW_DOF
#error "MBGEN_FW_MAX_DOF is below the joints of the folder's own topology (MBGEN_FW_DOF)"
#endif
#if defined(MBGEN_FW_DENSE_EKF)
// The dense filter of the first version, for `mbgen profile`'s comparison (docs/profile.md).
typedef mbgen::control::DenseEkf<Scalar, kMaxDof> Filter;
#else
typedef mbgen::control::Ekf<Scalar, kMaxDof> Filter;
#endif
typedef mbgen::control::Control<mbgen_registry::Model, kMaxDof, Scalar, Filter> ControlType;

// The model the controller runs (it holds it by pointer): at start-up the registry's entry 0,
// the folder's own topology.
mbgen_registry::Model g_active;
ControlType g_control;
bool g_ready = false;
long g_sample = 0;                    // the organism step's k
Scalar g_q_d[kMaxDof], g_qd_d[kMaxDof], g_qdd_d[kMaxDof];
Scalar g_y[kMaxDof];                  // the base's latest hinge angles
Scalar g_tau[kMaxDof];
// Per module: the setpoint that arrived since the module last applied one, and the command.
mbgen_message g_setpoint[kModules];
bool g_setpoint_fresh[kModules];
int g_missed[kModules];               // samples in a row without a setpoint
Scalar g_command[kModules];           // the torque last commanded

bool valid_module(int module) { return module >= 0 && module < kModules; }
bool valid_entry(int entry) { return entry >= 0 && entry < mbgen_registry::kCount; }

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

// q_d, qd_d, qdd_d at t = k h from the table of mbgen_config.hpp
// (mbgen/control/trajectory_table.hpp).
void desired_state(long k) {
  const double t = static_cast<double>(k) * config::kSampleTime;
  for (int i = 0; i < kDof; ++i) {
    mbgen::control::evaluate_trajectory_joint(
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
    const int joint = config::kModuleTable[m.module].joint;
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
  g_sample = 0;
  for (int i = 0; i < kDof; ++i) g_q_d[i] = g_qd_d[i] = g_qdd_d[i] = g_y[i] = g_tau[i] = 0;
  for (int m = 0; m < kModules; ++m) {
    g_setpoint_fresh[m] = false;
    g_missed[m] = 0;
    g_command[m] = 0;
  }
}

void ensure_ready() {
  if (!g_ready) mbgen_fw_init();
}

}  // namespace

extern "C" {

int mbgen_fw_init(void) {
  g_active = mbgen_registry::Model(0);
  if (!g_control.init(g_active, config::kStrategy, config::kEstimator,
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
  mbgen::control::Gains<Scalar, kMaxDof>& g = g_control.strategy().gains();
  g.Kp.assign(config::kKp);
  g.Kd.assign(config::kKd);
  g.Ki.assign(config::kKi);
  g.K.assign(config::kK);
  g.u_s.assign(config::kUs);
  g_control.set_initial_state(config::kInitialQ, config::kInitialQd);
  if (config::kEstimator == mbgen::control::kEkfEstimator && !configure_filter(g_control.ekf()))
    return -1;
  g_ready = true;
  reset_state();
  return 0;
}

void mbgen_fw_reset(void) {
  if (!g_ready) {
    mbgen_fw_init();   // init resets
    return;
  }
  reset_state();
}

void mbgen_fw_control_step(long k, const mbgen_scalar* y, mbgen_scalar* tau) {
  ensure_ready();
  desired_state(k);
  g_control.step(g_q_d, g_qd_d, g_qdd_d, y, tau);
}

void mbgen_fw_module_report(int module) {
  ensure_ready();
  if (!valid_module(module) || config::kModuleTable[module].joint < 0) return;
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
  for (int module = 0; module < kModules; ++module) {
    const int joint = config::kModuleTable[module].joint;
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
  const int joint = config::kModuleTable[module].joint;
  if (joint < 0) return;
  mbgen_message in;
  while (mbgen_hal_link_receive(module, &in)) dispatch(in);
  Scalar command;
  if (g_setpoint_fresh[module]) {
    // Clamped again on the module: it knows its own actuator.
    const Scalar effort = Scalar(config::kEffort[joint]);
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
  for (int module = 0; module < kModules; ++module) mbgen_fw_module_report(module);
  mbgen_fw_base_step();
  for (int module = 0; module < kModules; ++module) mbgen_fw_module_apply(module);
}

void mbgen_fw_run(long steps) {
  for (long s = 0; s < steps; ++s) {
    mbgen_hal_wait_for_tick();
    mbgen_fw_organism_step();
  }
}

void mbgen_fw_ekf_predict(void) {
  ensure_ready();
  g_control.ekf().predict(g_active, g_control.tau(), g_control.terms(),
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
  return valid_module(module) ? config::kModuleTable[module].joint : -1;
}
int mbgen_fw_module_parent(int module) {
  return valid_module(module) ? config::kModuleTable[module].parent : -1;
}
int mbgen_fw_module_parent_dock(int module) {
  return valid_module(module) ? config::kModuleTable[module].parent_dock : -1;
}
int mbgen_fw_module_dock(int module) {
  return valid_module(module) ? config::kModuleTable[module].dock : -1;
}
double mbgen_fw_module_effort(int module) {
  const int joint = mbgen_fw_module_joint(module);
  return joint >= 0 ? config::kEffort[joint] : HUGE_VAL;
}
int mbgen_fw_joint_module(int joint) {
  return joint >= 0 && joint < kDof ? config::kJointModule[joint] : -1;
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
