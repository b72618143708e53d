// The EKF's default covariances and components (docs/control.md, "The estimator"), one rule for
// the host's set-up (sim::controller_setup) and for a module that re-derives them after a
// reconfiguration (docs/reconfiguration.md). C++11, freestanding: no heap, no exceptions.
#pragma once

namespace mbgen {
namespace control {

/// The filter's bandwidth, as a multiple of the control bandwidth, when none is given.
const double kEkfBandwidthRatio = 0.75;
/// R when the sensor model has no noise (rad^2): the filter needs a positive variance.
const double kMinSensorVariance = 1e-8;

/// The filter's bandwidth (rad/s): the given one if positive, else kEkfBandwidthRatio times the
/// control bandwidth.
inline double ekf_bandwidth(double given, double control_bandwidth) {
  return given > 0.0 ? given : kEkfBandwidthRatio * control_bandwidth;
}

/// The diagonals of Q (2n: the angles, then the velocities; P0 = Q) and of R (n) for n joints
/// and sample time h (s). `original`: the original experiments' Q = diag(0.1 per angle, 1e-4 per
/// velocity), R = 1. Otherwise the sensor preset: R = the sensors' noise variance (at least
/// kMinSensorVariance), and random walks of the angle and of the velocity, each of which alone
/// the filter would follow with `bandwidth` w: Q_angle = R (w h)^2, Q_velocity = R (w^2 h)^2.
/// Computed in double, then rounded to T.
template <typename T>
void preset_covariance_diagonals(bool original, int n, double noise_variance, double bandwidth,
                                 double h, T* q_diag, T* r_diag) {
  const double r = noise_variance > kMinSensorVariance ? noise_variance : kMinSensorVariance;
  const double wh = bandwidth * h;
  for (int i = 0; i < n; ++i) {
    q_diag[i] = T(original ? 0.1 : r * wh * wh);
    q_diag[n + i] = T(original ? 1e-4 : r * wh * bandwidth * wh * bandwidth);
    r_diag[i] = T(original ? 1.0 : r);
  }
}

/// The filter's components from the joint tree (parent[i] < i, -1 at the world): joint i's is
/// the root of its subtree (its ancestor attached to the world), whose index names it. Joints
/// of different components never couple through the dynamics (Ekf::set_coupling).
inline void topology_components(const int* parent, int n, int* component) {
  for (int i = 0; i < n; ++i) {
    int root = i;
    while (parent[root] >= 0) root = parent[root];
    component[i] = root;
  }
}

}  // namespace control
}  // namespace mbgen
