// The EKF's covariances by the sensor preset and the filter's components by topology
// (docs/control.md, docs/reconfiguration.md): the rules sim::ekf_covariances and
// sim::topology_coupling apply on the host, freestanding so that a firmware derives them for a
// shape it meets at run time. C++11, no heap, no exceptions.
#pragma once

namespace mbgen {
namespace control {
inline namespace MBGEN_CONTROL_BACKEND {

/// The sensor preset for n joints: random walks of the angle and of the velocity, each of which
/// alone the filter would follow with the bandwidth w (rad/s) at the sample time h:
/// Q_angle = r (w h)^2, Q_velocity = r (w^2 h)^2, R = r I, P0 = Q. `r` is the sensors' variance
/// (rad^2, positive). Q and P0 are 2n x 2n, R n x n, row-major; every other entry is 0.
template <typename T>
void sensor_preset_covariances(int n, T r, T w, T h, T* Q, T* P0, T* R) {
  const int m = 2 * n;
  for (int i = 0; i < m * m; ++i) Q[i] = P0[i] = T(0);
  for (int i = 0; i < n * n; ++i) R[i] = T(0);
  const T wh = w * h;
  for (int i = 0; i < n; ++i) {
    Q[i * m + i] = r * wh * wh;
    Q[(n + i) * m + (n + i)] = r * wh * w * wh * w;
    R[i * n + i] = r;
  }
  for (int i = 0; i < m * m; ++i) P0[i] = Q[i];
}

/// The filter's components of a tree: joint j's is the root joint of its subtree (its ancestor
/// with parent -1), so joints of subtrees that meet only at the world never couple. `parent`
/// lists each joint's parent joint (-1 for the world; a tree, so every walk up ends).
inline void topology_components(int n, const int* parent, int* component) {
  for (int j = 0; j < n; ++j) {
    int root = j;
    for (int steps = 0; parent[root] >= 0 && steps < n; ++steps) root = parent[root];
    component[j] = root;
  }
}

}  // inline namespace MBGEN_CONTROL_BACKEND
}  // namespace control
}  // namespace mbgen
