// The load rule (docs/control.md, "Loads the model lacks"): default gains and EKF process noise
// for a plant that carries loads the controller's fixed-base model does not know (the ground's
// reaction and friction). The design cannot know the load, so each joint is made stiff enough
// that any load its motor can hold moves it by at most kLoadTolerance, within what the sample
// rate allows; the filter's velocity noise is the acceleration such a load, anywhere in the
// joint's subtree, gives the model's joint over a sample. C++11, freestanding: no heap, no
// exceptions, bounded loops.
#pragma once

#include "mbgen/control/ekf_covariances.hpp"
#include "mbgen/control/strategies.hpp"

#include <math.h>

namespace mbgen {
namespace control {

/// delta (rad): the static error a load up to the joint's effort limit may cause.
const double kLoadTolerance = 0.05;
/// The largest w_i h: the sampled loop stays close to the continuous one it is designed as.
const double kMaxLoadBandwidthStep = 0.2;

/// What the rule needs to know about one joint.
struct LoadRuleInput {
  StrategyKind strategy;
  double noise_variance;   // the sensors' (rad^2): R of the sensor preset
  double h;                // sample time (s)
  double bandwidth;        // the design's w (rad/s): every joint's floor
  double ekf_bandwidth;    // the filter's if given (rad/s), else 0: ratio x w (ekf_bandwidth)
  double mass;             // M_ii(q_s): the model's inertia of the joint
  double effort;           // its effort limit (N m); <= 0 or infinite: the rule leaves it
  // The largest load acceleration in the joint's subtree (load_accelerations): a load on a
  // distal module moves every joint between it and the base, unknown to the model.
  double subtree_acceleration;
};

/// The rule's choice for one joint.
struct LoadRuleJoint {
  double load_acceleration;    // a_i = effort_i / M_ii (rad/s^2), 0 where the rule leaves it
  double bandwidth;            // w_i (rad/s): the gains' per-joint bandwidth
  double q_angle, q_velocity;  // the EKF's Q (and P0) diagonal for the joint
};

/// Each joint's a_i = effort_i / M_ii (0 without a finite positive effort or inertia), and in
/// `subtree` the largest a_j over its subtree (parent[j] < j, -1 at the world). M is n x n,
/// row-major.
inline void load_accelerations(int n, const int* parent, const double* M, const double* effort,
                               double* own, double* subtree) {
  for (int i = 0; i < n; ++i) {
    const double m = M[i * n + i];
    own[i] = effort[i] > 0.0 && effort[i] < 1e300 && m > 0.0 ? effort[i] / m : 0.0;
    subtree[i] = own[i];
  }
  for (int i = n - 1; i > 0; --i) {
    const int p = parent[i];
    if (p >= 0 && p < i && subtree[i] > subtree[p]) subtree[p] = subtree[i];
  }
}

/// One joint's bandwidth and Q (docs/control.md, "Loads the model lacks"):
///   w_i = max(w, sqrt(a_i / (c delta))), c = kp / w^2 of the law (1; PID 3), so that the
///         stiffness M_ii kp_i >= effort_i / delta; at most kMaxLoadBandwidthStep / h;
///   Q_velocity = max(the sensor preset's, (A_i h)^2), A_i the subtree's largest a_j: the
///         velocity such a load adds over a sample; Q_angle the preset's.
/// A joint without a finite positive effort limit or inertia keeps w and the preset.
inline LoadRuleJoint load_rule_joint(const LoadRuleInput& in) {
  const PresetEntries preset =
      preset_entries(false, in.noise_variance, ekf_bandwidth(in.ekf_bandwidth, in.bandwidth),
                     in.h);
  LoadRuleJoint out;
  out.load_acceleration = 0.0;
  out.bandwidth = in.bandwidth;
  out.q_angle = preset.angle;
  out.q_velocity = preset.velocity;
  if (!(in.effort > 0.0) || !(in.effort < 1e300) || !(in.mass > 0.0) || !(in.h > 0.0))
    return out;
  double kp, kd, ki;
  acceleration_gains(in.strategy, 1.0, 1.0, &kp, &kd, &ki);
  if (!(kp > 0.0)) return out;   // open loop, local stabilization: no per-joint gains
  const double a = in.effort / in.mass;
  out.load_acceleration = a;
  double w = sqrt(a / (kp * kLoadTolerance));
  const double ceiling = kMaxLoadBandwidthStep / in.h;
  if (w > ceiling) w = ceiling;
  if (w > in.bandwidth) out.bandwidth = w;
  const double A = in.subtree_acceleration > a ? in.subtree_acceleration : a;
  const double step = A * in.h;
  if (step * step > out.q_velocity) out.q_velocity = step * step;
  return out;
}

}  // namespace control
}  // namespace mbgen
