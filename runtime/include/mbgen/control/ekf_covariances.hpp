// The EKF's default covariances and components (docs/control.md, "The estimator"), one rule for
// the host's set-up (sim::controller_setup) and for a module that re-derives them after a
// reconfiguration (docs/reconfiguration.md). C++11, freestanding: no heap, no exceptions.
#pragma once

namespace mbgen {
namespace control {

/// The filter's bandwidth, as a multiple of the control bandwidth, when none is given. 1, not
/// the former 0.75: with the noise-aware bandwidth (noise_bandwidth.hpp) bounding the torque
/// noise, the faster filter recovers from the double pendulum's disturbances within 0.45 s with
/// every seed without saturating the snakes (docs/control.md, "The noise-aware bandwidth").
const double kEkfBandwidthRatio = 1.0;
/// R when the sensor model has no noise (rad^2): the filter needs a positive variance.
const double kMinSensorVariance = 1e-8;

/// The filter's bandwidth (rad/s): the given one if positive, else kEkfBandwidthRatio times the
/// control bandwidth.
inline double ekf_bandwidth(double given, double control_bandwidth) {
  return given > 0.0 ? given : kEkfBandwidthRatio * control_bandwidth;
}

/// One joint's entries of the preset covariances (docs/control.md, "The estimator").
struct PresetEntries {
  double angle, velocity, sensor;  // Q's (and P0's) diagonal for the angle, the velocity; R's
};

/// `original`: the original experiments' Q = diag(0.1 per angle, 1e-4 per velocity), R = 1.
/// Otherwise the sensor preset: R = the sensors' noise variance (at least kMinSensorVariance),
/// and random walks of the angle and of the velocity, each of which alone the filter would
/// follow with `bandwidth` w at the sample time h (s): Q_angle = R (w h)^2,
/// Q_velocity = R (w^2 h)^2.
inline PresetEntries preset_entries(bool original, double noise_variance, double bandwidth,
                                    double h) {
  const double r = noise_variance > kMinSensorVariance ? noise_variance : kMinSensorVariance;
  const double wh = bandwidth * h;
  PresetEntries e;
  e.angle = original ? 0.1 : r * wh * wh;
  e.velocity = original ? 1e-4 : r * wh * bandwidth * wh * bandwidth;
  e.sensor = original ? 1.0 : r;
  return e;
}

/// The diagonals of Q (2n: the angles, then the velocities; P0 = Q) and of R (n) for n joints,
/// by preset_entries; computed in double, then rounded to T.
template <typename T>
void preset_covariance_diagonals(bool original, int n, double noise_variance, double bandwidth,
                                 double h, T* q_diag, T* r_diag) {
  const PresetEntries e = preset_entries(original, noise_variance, bandwidth, h);
  for (int i = 0; i < n; ++i) {
    q_diag[i] = T(e.angle);
    q_diag[n + i] = T(e.velocity);
    r_diag[i] = T(e.sensor);
  }
}

/// The same covariances as full row-major matrices, the form Control::reconfigure takes:
/// Q and P0 are 2n x 2n, R is n x n, zero off the diagonal.
template <typename T>
void preset_covariance_matrices(bool original, int n, double noise_variance, double bandwidth,
                                double h, T* Q, T* P0, T* R) {
  const PresetEntries e = preset_entries(original, noise_variance, bandwidth, h);
  const int m = 2 * n;
  for (int i = 0; i < m * m; ++i) Q[i] = P0[i] = T(0);
  for (int i = 0; i < n * n; ++i) R[i] = T(0);
  for (int i = 0; i < n; ++i) {
    Q[i * m + i] = P0[i * m + i] = T(e.angle);
    Q[(n + i) * m + n + i] = P0[(n + i) * m + n + i] = T(e.velocity);
    R[i * n + i] = T(e.sensor);
  }
}

/// The filter's components from the joint tree (parent[i] < i, -1 at the world): joint i's is
/// the root of its subtree (its ancestor attached to the world), whose index names it. Joints
/// of different components never couple through the dynamics (Ekf::set_coupling). The walk is
/// bounded by n steps, so a corrupt parent list cannot hang a module.
inline void topology_components(const int* parent, int n, int* component) {
  for (int i = 0; i < n; ++i) {
    int root = i;
    for (int steps = 0; parent[root] >= 0 && steps < n; ++steps) root = parent[root];
    component[i] = root;
  }
}

}  // namespace control
}  // namespace mbgen
