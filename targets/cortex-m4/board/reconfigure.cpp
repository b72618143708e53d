// A reconfiguration on the Cortex-M4F (docs/profile.md, "Reconfiguration"): the controller
// runs the organism's generated model, a topology descriptor of another shape arrives, and the
// controller takes the numeric runtime built from it. One source, two images:
//
// - reconfigure.elf: instruction counts (measure.h) of each stage from the event to the first
//   control step with the new model: decode the descriptor, resolve it to joint specs, match
//   the joints by module id, build the numeric tree model, design the gains and the EKF's
//   covariances (default_gains at the new operating point, the sensor preset), swap the model
//   (Control::reconfigure) and the first step on it; then the whole event in one bracket (on a
//   copy of the controller as it was before), and the control step on each model (generated and
//   numeric of the organism, numeric of the new shape).
// - reconfigure_robustness.elf (MBGEN_RECONF_ROBUSTNESS): truncated, bit-flipped, corrupted
//   (resealed with a good checksum) and over-capacity descriptors; each must be refused with an
//   error code while the old controller keeps stepping with exactly the torque it would have
//   had without the event. One line per case, "case <kind> <index> error <code> same <0|1>".
//
// reconfigure_input.h (written by `mbgen profile --reconfigure-to`: write_reconfigure_input of
// mbgen's cortex_m4.hpp) holds the descriptors, the generated model's type, the capacities and
// the design's numbers. The controller is Control<ModelRef<float>>, so one object runs either
// model. The stages are the firmware's own rules (mbgen_fw_reconfigure runs the same):
// joints matched by control/reshape.hpp, the design by control/shape_design.hpp. C++11, no heap,
// no exceptions.
#include <stdint.h>
#include <string.h>

#include "measure.h"
#include "reconfigure_input.h"

#include "mbgen/control/control.hpp"
#include "mbgen/control/reshape.hpp"
#include "mbgen/control/shape_design.hpp"
#include "mbgen/dynamics/tree/numeric_tree.hpp"
#include "mbgen/topology/descriptor_resolve.hpp"
#include "mbgen_module_library.hpp"

namespace {

namespace ctl = mbgen::control;
namespace desc = mbgen::descriptor;
namespace input = mbgen_reconfigure_input;

typedef input::GeneratedModel GeneratedModel;
typedef GeneratedModel::Scalar Scalar;
enum { kMaxDof = MBGEN_RECONF_MAX_DOF, kMaxModules = MBGEN_RECONF_MAX_MODULES };
enum { kWarmSteps = 20 };
typedef ctl::ModelRef<Scalar> Ref;
typedef ctl::Control<Ref, kMaxDof, Scalar> Controller;
typedef mbgen::tree::NumericTree<Scalar, kMaxDof> Tree;

// A shape as the controller needs it: the decoded descriptor and its joint table.
struct Shape {
  desc::Descriptor<kMaxModules> descriptor;
  desc::JointTable<kMaxDof> table;
};

// What the controller needs for a shape besides its model (Reconfiguration's arrays).
typedef ctl::ShapeDesign<Scalar, kMaxDof> Design;

// The design settings of every shape: the input's strategy, bandwidths and the sensor preset,
// with the model's limits (the host's defaults).
const ctl::DesignSettings kSettings = {
    static_cast<ctl::StrategyKind>(input::kStrategy), input::kBandwidth, input::kDamping, false,
    input::kSensorVariance, input::kEkfBandwidth, input::kSampleTime, true, true};

// Static storage: the target's stack is small, these are large.
desc::ResolveWorkspace<kMaxModules> g_workspace;
Shape g_old, g_new;
Design g_old_design, g_new_design;
GeneratedModel g_generated;
Tree g_old_tree, g_new_tree;
Controller g_control, g_numeric_control, g_copy;
Scalar g_q_d[kMaxDof], g_qd_d[kMaxDof], g_qdd_d[kMaxDof], g_y[kMaxDof], g_tau[kMaxDof];

const desc::ModuleLibrary& library() { return mbgen_module_library::kLibrary; }

void fail(const char* what, int code) {
  sh_write("error ");
  sh_write(what);
  sh_write(" code ");
  sh_write_dec(code);
  sh_newline();
  sh_exit(1);
}

// ---- The stages of an event ---------------------------------------------------------------

int decode(const unsigned char* bytes, unsigned size, Shape& shape) {
  return desc::decode_descriptor(bytes, size, library(), shape.descriptor).error;
}

int resolve(Shape& shape) {
  return desc::resolve_descriptor(shape.descriptor, library(), g_workspace, shape.table).error;
}

const char* joint_module(const Shape& shape, int joint) {
  return shape.descriptor.modules[shape.table.module_of_joint[joint]].id;
}

// Each new joint's index before the event (by module id, docs/reconfiguration.md), or -1.
void match_joints(const Shape& before, const Shape& after, int* previous) {
  const char* ids_before[kMaxDof];
  const char* ids_after[kMaxDof];
  for (int j = 0; j < before.table.nv; ++j) ids_before[j] = joint_module(before, j);
  for (int j = 0; j < after.table.nv; ++j) ids_after[j] = joint_module(after, j);
  ctl::previous_joint_indices(ids_before, before.table.nv, ids_after, after.table.nv, previous);
}

int build(const Shape& shape, Tree& tree) {
  return tree.build(shape.table.joints, shape.table.nv, shape.table.gravity).error;
}

// The host's controller_setup for a shape (control::design_shape): default gains at the
// operating point q_s, the joints' limits, the filter's components and covariances.
void design(const Ref& model, const Shape& shape, const double* q_s, Design& d) {
  if (!ctl::design_shape(model, shape.table.joints, kSettings, q_s, d)) fail("design", 0);
}

bool swap_model(Controller& c, const Ref& model, const Design& d, const Scalar* y) {
  return c.reconfigure(model, ctl::reconfiguration_of(d), y);
}

// The whole event, as a firmware runs it: 0, or the first stage's error code (the descriptor's,
// or -1 for a refused switch); on an error the controller is as it was.
int reconfigure_from(Controller& c, const unsigned char* bytes, unsigned size) {
  int error = decode(bytes, size, g_new);
  if (error == 0) error = resolve(g_new);
  if (error != 0) return error;
  match_joints(g_old, g_new, g_new_design.previous);
  if (build(g_new, g_new_tree) != 0) return desc::kBadJoint;
  design(Ref(g_new_tree), g_new, input::kNewOperatingPoint, g_new_design);
  return swap_model(c, Ref(g_new_tree), g_new_design, g_y) ? 0 : -1;
}

// ---- Set-up and steps -----------------------------------------------------------------------

void start(Controller& c, const Ref& model, const Design& d) {
  if (!c.init(model, static_cast<ctl::StrategyKind>(input::kStrategy), ctl::kEkfEstimator,
              Scalar(input::kSampleTime)))
    fail("init", 0);
  c.set_limits(d.lower, d.upper, d.effort);
  c.strategy().gains() = d.gains;
  ctl::Ekf<Scalar, kMaxDof>& ekf = c.ekf();
  if (!ekf.set_coupling(d.component) || !ekf.set_process_noise(d.Q) ||
      !ekf.set_initial_covariance(d.P0) || !ekf.set_measurement_noise(d.R))
    fail("ekf", 0);
}

// Sample k's desired motion and measurement: a small motion away from 0 (as profile.c's).
void sample(long k, int n) {
  for (int i = 0; i < n; ++i) {
    g_y[i] = Scalar(0.002 * static_cast<double>(k * (i + 1) % 7));
    g_q_d[i] = Scalar(0.001 * static_cast<double>(k * (i + 3) % 5));
    g_qd_d[i] = g_qdd_d[i] = Scalar(0);
  }
}

void step(Controller& c, long k) {
  sample(k, c.dof());
  c.step(g_q_d, g_qd_d, g_qdd_d, g_y, g_tau);
}

// The organism before the event: its shape from its descriptor, the controller on the
// generated model and a second one on the numeric runtime built from the same shape.
void set_up_old() {
  int error = decode(input::kOldDescriptor, sizeof input::kOldDescriptor, g_old);
  if (error == 0) error = resolve(g_old);
  if (error == 0) error = build(g_old, g_old_tree);
  if (error != 0 || g_old.table.nv != GeneratedModel::kNv) fail("old descriptor", error);
  design(Ref(g_generated), g_old, input::kOldOperatingPoint, g_old_design);
  start(g_control, Ref(g_generated), g_old_design);
  start(g_numeric_control, Ref(g_old_tree), g_old_design);
  for (long k = 0; k < kWarmSteps; ++k) {
    step(g_control, k);
    step(g_numeric_control, k);
  }
}

#if !defined(MBGEN_RECONF_ROBUSTNESS)

void measure_event() {
  const unsigned size = sizeof input::kNewDescriptor;
  int error = 0;
  bool swapped = false;
  g_copy = g_control;   // the controller before the event, for the whole event's bracket
  MEASURE("overhead", (void)0);
  MEASURE("control_step_generated", step(g_control, kWarmSteps));
  MEASURE("control_step_numeric", step(g_numeric_control, kWarmSteps));
  MEASURE("decode", error = decode(input::kNewDescriptor, size, g_new));
  if (error != 0) fail("decode", error);
  MEASURE("resolve", error = resolve(g_new));
  if (error != 0) fail("resolve", error);
  sample(kWarmSteps + 1, g_new.table.nv);
  MEASURE("match_joints", match_joints(g_old, g_new, g_new_design.previous));
  MEASURE("build_model", error = build(g_new, g_new_tree));
  if (error != 0) fail("build_model", error);
  MEASURE("gain_design",
          design(Ref(g_new_tree), g_new, input::kNewOperatingPoint, g_new_design));
  MEASURE("reconfigure",
          swapped = swap_model(g_control, Ref(g_new_tree), g_new_design, g_y));
  if (!swapped) fail("reconfigure", -1);
  MEASURE("first_step", step(g_control, kWarmSteps + 1));
  MEASURE("control_step_new_numeric", step(g_control, kWarmSteps + 2));
  step(g_copy, kWarmSteps);   // the copy's sample before the event, as g_control's
  sample(kWarmSteps + 1, g_new.table.nv);
  MEASURE("event_total", error = reconfigure_from(g_copy, input::kNewDescriptor, size);
          step(g_copy, kWarmSteps + 1));
  if (error != 0) fail("event_total", error);
  sh_write("event dof_before ");
  sh_write_dec(g_old.table.nv);
  sh_write(" dof_after ");
  sh_write_dec(g_control.dof());
  sh_newline();
}

#else  // MBGEN_RECONF_ROBUSTNESS

unsigned char g_bad[sizeof input::kNewDescriptor + 8];
long g_sample = kWarmSteps;
int g_cases = 0, g_refused = 0, g_same = 0;

// One bad descriptor: refused with an error code, and the controller's next torque exactly
// what a copy that never saw the event computes.
void try_bad(const char* kind, int index, const unsigned char* bytes, unsigned size) {
  g_copy = g_control;
  step(g_copy, g_sample);
  Scalar expected[kMaxDof];
  memcpy(expected, g_tau, sizeof expected);
  const int error = reconfigure_from(g_control, bytes, size);
  step(g_control, g_sample);
  ++g_sample;
  const bool same = memcmp(expected, g_tau, sizeof expected) == 0 && g_control.dof() ==
                    g_old.table.nv;
  ++g_cases;
  g_refused += error != 0;
  g_same += same;
  sh_write("case ");
  sh_write(kind);
  sh_write(" ");
  sh_write_dec(index);
  sh_write(" error ");
  sh_write_dec(error);
  sh_write(same ? " same 1" : " same 0");
  sh_newline();
}

// The good descriptor with one field changed and the checksum made right again, so that the
// checks behind the checksum see it (docs/descriptor.md's layout).
void try_resealed(int index, unsigned offset, const unsigned char* value, unsigned count) {
  const unsigned size = sizeof input::kNewDescriptor;
  memcpy(g_bad, input::kNewDescriptor, size);
  memcpy(g_bad + offset, value, count);
  desc::write_u32(g_bad + size - 4, desc::crc32(g_bad, size - 4));
  try_bad("resealed", index, g_bad, size);
}

void corrupt_resealed() {
  const unsigned char version[2] = {2, 0}, reserved[2] = {1, 0}, type = 200, flags = 2;
  const unsigned char own_parent[2] = {2, 0}, rotation = 4, dock = 9, count[2] = {0, 0};
  const unsigned char nan[8] = {0, 0, 0, 0, 0, 0, 0xf8, 0x7f};
  const unsigned char huge[8] = {0, 0, 0, 0, 0x80, 0x84, 0x3e, 0x41};   // 2e6, beyond 1e6
  const unsigned record = 92 + 8 * 2;   // module record 2
  try_resealed(0, 4, version, 2);
  try_resealed(1, 18, reserved, 2);
  try_resealed(2, record + 0, &type, 1);
  try_resealed(3, record + 1, &flags, 1);
  try_resealed(4, record + 2, own_parent, 2);
  try_resealed(5, record + 6, &rotation, 1);
  try_resealed(6, record + 5, &dock, 1);
  try_resealed(7, 6, count, 2);
  try_resealed(8, 20, nan, 8);
  try_resealed(9, 44, huge, 8);
}

void run_bad_descriptors() {
  const unsigned size = sizeof input::kNewDescriptor;
  const unsigned cuts[] = {0, 1, 4, 91, 92, size / 2, size - 5, size - 4, size - 1};
  for (unsigned i = 0; i < sizeof cuts / sizeof cuts[0]; ++i)
    try_bad("truncated", static_cast<int>(cuts[i]), input::kNewDescriptor, cuts[i]);
  try_bad("null", 0, 0, size);
  for (unsigned bit = 0; bit < 8 * size; ++bit) {
    memcpy(g_bad, input::kNewDescriptor, size);
    g_bad[bit / 8] = static_cast<unsigned char>(g_bad[bit / 8] ^ (1u << (bit % 8)));
    try_bad("bitflip", static_cast<int>(bit), g_bad, size);
  }
  memcpy(g_bad, input::kNewDescriptor, size);
  g_bad[size] = 0;
  try_bad("trailing", 1, g_bad, size + 1);
  corrupt_resealed();
  try_bad("too_many_modules", 0, input::kTooManyModules, sizeof input::kTooManyModules);
  if (input::kHasTooManyJoints)
    try_bad("too_many_joints", 0, input::kTooManyJoints, sizeof input::kTooManyJoints);
  sh_write("robustness cases ");
  sh_write_dec(g_cases);
  sh_write(" refused ");
  sh_write_dec(g_refused);
  sh_write(" same ");
  sh_write_dec(g_same);
  sh_newline();
}

#endif

}  // namespace

int main() {
  measure_calibrate();
  set_up_old();
#if !defined(MBGEN_RECONF_ROBUSTNESS)
  measure_event();
#else
  run_bad_descriptors();
#endif
  sh_write("done");
  sh_newline();
  sh_exit(0);
}
