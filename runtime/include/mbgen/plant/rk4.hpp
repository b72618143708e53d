// One classical Runge-Kutta (RK4) step of the plant q'' = f(q, q', tau), the torque held over
// the step (docs/control.md). The simulator (runtime/src/simulation/) and the firmware folder's
// host build (host/main.cpp, where this file is a verbatim copy) integrate with it. C++11,
// freestanding: no heap.
#pragma once

namespace mbgen {
namespace plant {

/// Advances q and qd (n <= MaxDof entries) by h. `forward_dynamics(q, qd, tau, qdd)` is any
/// callable that writes the n accelerations.
template <int MaxDof, typename ForwardDynamics>
void rk4_step(const ForwardDynamics& forward_dynamics, int n, double h, const double* tau,
              double* q, double* qd) {
  double a1[MaxDof], a2[MaxDof], a3[MaxDof], a4[MaxDof];
  double qs[MaxDof], vs[MaxDof], v2[MaxDof], v3[MaxDof], v4[MaxDof];
  forward_dynamics(q, qd, tau, a1);
  for (int i = 0; i < n; ++i) {
    qs[i] = q[i] + h / 2 * qd[i];
    vs[i] = qd[i] + h / 2 * a1[i];
    v2[i] = vs[i];
  }
  forward_dynamics(qs, vs, tau, a2);
  for (int i = 0; i < n; ++i) {
    qs[i] = q[i] + h / 2 * v2[i];
    vs[i] = qd[i] + h / 2 * a2[i];
    v3[i] = vs[i];
  }
  forward_dynamics(qs, vs, tau, a3);
  for (int i = 0; i < n; ++i) {
    qs[i] = q[i] + h * v3[i];
    vs[i] = qd[i] + h * a3[i];
    v4[i] = vs[i];
  }
  forward_dynamics(qs, vs, tau, a4);
  for (int i = 0; i < n; ++i) {
    q[i] += h / 6 * (qd[i] + 2 * v2[i] + 2 * v3[i] + v4[i]);
    qd[i] += h / 6 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
  }
}

}  // namespace plant
}  // namespace mbgen
