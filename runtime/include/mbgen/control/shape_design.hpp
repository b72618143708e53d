// The controller's numbers for a new shape of the organism, derived on the module after a
// reconfiguration as the host's sim::controller_setup derives them at the start of a run
// (docs/reconfiguration.md): the joints' software and effort limits, the default gains of the
// new model at the new trajectory's operating point (default_gains), the EKF's components by
// topology and its covariances by preset (ekf_covariances.hpp); then the Reconfiguration that
// Control::reconfigure takes. The firmware's mbgen_fw_reconfigure and the Cortex-M4F's
// reconfiguration image run this one rule. C++11, freestanding: no heap, no exceptions.
#pragma once

#include "mbgen/control/control.hpp"
#include "mbgen/control/ekf_covariances.hpp"
#include "mbgen/dynamics/tree/joint_spec.hpp"

#include <math.h>

namespace mbgen {
namespace control {

/// The software limit of a joint whose model gives none, rad: +-45 deg.
const double kDefaultJointLimit = 0.78539816339744830962;

/// What the design of every shape shares: the scenario's settings that are not per joint.
struct DesignSettings {
  StrategyKind strategy;
  double bandwidth, damping;      // rad/s, 1 (default_gains)
  bool original_preset;           // the EKF's preset: the original experiments' or the sensors'
  double noise_variance;          // rad^2 (the sensor preset's R)
  double ekf_bandwidth;           // rad/s, as ekf_bandwidth() resolved it
  double h;                       // sample time, s
  bool joint_limits, effort_limits;   // false: none (--no-limits, --no-effort-limits)
};

/// One joint's software limits and effort limit (HUGE_VAL for none) under `s`: the model's
/// limits, else +-kDefaultJointLimit; none at all without joint limits.
inline void joint_limits(const tree::JointSpec& joint, const DesignSettings& s, double& lower,
                         double& upper, double& effort) {
  const bool given = joint.lower > -HUGE_VAL || joint.upper < HUGE_VAL;
  lower = !s.joint_limits ? -HUGE_VAL : given ? joint.lower : -kDefaultJointLimit;
  upper = !s.joint_limits ? HUGE_VAL : given ? joint.upper : kDefaultJointLimit;
  effort = s.effort_limits ? joint.effort : HUGE_VAL;
}

/// A shape's design: what Control::reconfigure takes besides the model, for n joints.
template <typename T, int MaxDof>
struct ShapeDesign {
  int n;
  Gains<T, MaxDof> gains;
  T lower[MaxDof], upper[MaxDof], effort[MaxDof];
  int parent[MaxDof], component[MaxDof];
  int previous[MaxDof];   // per joint: its index before the event, or -1 (the caller's)
  T Q[4 * MaxDof * MaxDof], P0[4 * MaxDof * MaxDof], R[MaxDof * MaxDof];
  T M_work[MaxDof * MaxDof];
};

/// Designs the shape of `model` (n = model.nv() joints of `joints`) at the operating point q_s
/// (n entries): limits, default gains, the EKF's components and covariances. False, with the
/// design unusable, for a size beyond MaxDof or a strategy whose design is not freestanding
/// (local stabilization: its LQR runs on the host, design/control_design.hpp).
template <typename Model, typename T, int MaxDof>
bool design_shape(const Model& model, const tree::JointSpec* joints, const DesignSettings& s,
                  const double* q_s, ShapeDesign<T, MaxDof>& d) {
  const int n = model.nv();
  if (n < 1 || n > MaxDof || s.strategy == kLocal) return false;
  d.n = n;
  T q[MaxDof];
  for (int i = 0; i < n; ++i) {
    double lower, upper, effort;
    joint_limits(joints[i], s, lower, upper, effort);
    d.lower[i] = T(lower);
    d.upper[i] = T(upper);
    d.effort[i] = T(effort);
    d.parent[i] = joints[i].parent;
    q[i] = T(q_s[i]);
  }
  default_gains(model, s.strategy, q, T(s.bandwidth), T(s.damping), d.gains, d.M_work);
  topology_components(d.parent, n, d.component);
  preset_covariance_matrices(s.original_preset, n, s.noise_variance, s.ekf_bandwidth, s.h, d.Q,
                             d.P0, d.R);
  return true;
}

/// The change Control::reconfigure takes from a design (it points into `d`).
template <typename T, int MaxDof>
Reconfiguration<T, MaxDof> reconfiguration_of(const ShapeDesign<T, MaxDof>& d) {
  Reconfiguration<T, MaxDof> change;
  change.previous_index = d.previous;
  change.lower = d.lower;
  change.upper = d.upper;
  change.effort = d.effort;
  change.gains = &d.gains;
  change.coupling = d.component;
  change.Q = d.Q;
  change.P0 = d.P0;
  change.R = d.R;
  return change;
}

}  // namespace control
}  // namespace mbgen
