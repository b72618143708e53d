// Forward dynamics and the state-space Jacobians (docs/dynamics.md). q'' = M^-1 (tau - b) by
// whichever of two exact algorithms costs less on the model's tree: the articulated-body
// algorithm, O(n), or the bias, the CRBA and the tree-sparse L^T D L factorisation, O(n d^2),
// which is cheaper on shallow trees. The Jacobians need M^-1 itself and use the factorisation.
// C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_FORWARD_DYNAMICS_HPP
#define MBGEN_DYNAMICS_TREE_FORWARD_DYNAMICS_HPP

#include "mbgen/dynamics/tree/aba.hpp"
#include "mbgen/dynamics/tree/crba.hpp"
#include "mbgen/dynamics/tree/ltdl.hpp"
#include "mbgen/dynamics/tree/rnea.hpp"
#include "mbgen/dynamics/tree/rnea_derivatives.hpp"

namespace mbgen {
namespace tree {

/// Whether the articulated-body algorithm is the cheaper forward dynamics for this tree. Per
/// joint the ABA costs about 140 ns on the benchmark machine, the bias + CRBA + factorisation
/// about 115 ns plus 0.37 ns per squared depth (fitted to forward_dynamics_aba and
/// forward_dynamics_ltdl in docs/benchmarks.md): the ABA wins once the squared depths average
/// above about 70, e.g. on chains longer than 14 joints.
template <typename S, int C>
bool prefers_articulated_body(const Model<S, C>& model) {
  long squared_depths = 0;
  for (int i = 0; i < model.n; ++i) squared_depths += long(model.depth[i]) * model.depth[i];
  return squared_depths > 70L * model.n;
}

/// q'' by the bias, M and its factor (left in ws.ltdl); the bias comes from the CRBA's sweeps,
/// which compute the world poses and inertias it needs anyway.
template <typename S, int C>
void forward_dynamics_ltdl(const Model<S, C>& model, Workspace<S, C>& ws, const S* q,
                           const S* qd, const S* tau, S* qdd) {
  joint_transforms(model, ws, q);
  mass_matrix_packed(model, ws, ws.ltdl, qd, qdd);
  for (int i = 0; i < model.n; ++i) qdd[i] = tau[i] - qdd[i];
  factor_ltdl(model, ws.ltdl);
  solve_ltdl(model, ws.ltdl, qdd);
}

/// q'' = M(q)^-1 (tau - C(q, q') q' - N(q)).
template <typename S, int C>
void forward_dynamics(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, const S* qd,
                      const S* tau, S* qdd) {
  if (prefers_articulated_body(model)) {
    forward_dynamics_aba(model, ws, q, qd, tau, qdd);
  } else {
    forward_dynamics_ltdl(model, ws, q, qd, tau, qdd);
  }
}

/// The Jacobians of x' = f(x, tau) = [q'; q''(q, q', tau)], x = [q; q']: dfdx (2n x 2n) =
/// [[0, 1], [-M^-1 dID/dq, -M^-1 dID/dq']] at q'' = forward dynamics, dfdu (2n x n) =
/// [[0], [M^-1]], both row-major. dID/dq and dID/dq' are computed into dfdx's lower half and
/// solved for in place.
template <typename S, int C>
void state_jacobians(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, const S* qd,
                     const S* tau, S* dfdx, S* dfdu) {
  const int n = model.n, n2 = 2 * n;
  S* qdd = ws.work;
  forward_dynamics_ltdl(model, ws, q, qd, tau, qdd);   // keeps the factor of M in ws.ltdl
  S* lower = dfdx + n * n2;
  inverse_dynamics_derivatives(model, ws, q, qd, qdd, lower, lower + n, n2);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n2; ++j) dfdx[i * n2 + j] = S(j == n + i ? 1 : 0);
    for (int j = 0; j < n2; ++j) lower[i * n2 + j] = -lower[i * n2 + j];
  }
  for (int j = 0; j < n2; ++j) solve_ltdl(model, ws.ltdl, lower + j, n2);
  for (int k = 0; k < n * n; ++k) dfdu[k] = S(0);
  S* inverse = dfdu + n * n;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) inverse[i * n + j] = S(i == j ? 1 : 0);
    solve_ltdl(model, ws.ltdl, inverse + j, n);
  }
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_FORWARD_DYNAMICS_HPP
