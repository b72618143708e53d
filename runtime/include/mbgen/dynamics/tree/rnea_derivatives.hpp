// The partial derivatives of inverse dynamics, d(tau)/dq and d(tau)/dq', in O(n d) (Carpentier
// & Mansard 2018, the world-frame algorithm of Pinocchio's computeRNEADerivatives; derived in
// docs/dynamics.md). In world coordinates, with a_i including the base acceleration -g,
//   dV_i = dJ_i = v_i x J_i = v_parent x J_i (ws.dJ),  dA_i = a_parent x J_i + v_parent x dV_i,
// Y_i, Ydot_i, L_i, F_i the subtree's inertia, its rate, momentum and force, and
// B_i m = Ydot_i m + m x* L_i:
//   dtau_j/dq_i  = J_j . (Y_i dA_i + B_i dV_i + J_i x* F_i)   j an ancestor of i
//   dtau_i/dq_i  = J_i . (Y_i dA_i + B_i dV_i)
//   dtau_i/dq_j  = (Y_i J_i) . dA_j + (B_i^T J_i) . dV_j       j an ancestor of i
//   dtau_j/dq'_i = J_j . (Y_i 2 dJ_i + B_i J_i)                j = i or an ancestor of i
//   dtau_i/dq'_j = (Y_i J_i) . 2 dJ_j + (B_i^T J_i) . J_j      j an ancestor of i
// C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_RNEA_DERIVATIVES_HPP
#define MBGEN_DYNAMICS_TREE_RNEA_DERIVATIVES_HPP

#include "mbgen/dynamics/tree/coriolis.hpp"

namespace mbgen {
namespace tree {

namespace detail {

// The forward sweep: world velocities and accelerations, the motion derivatives, inertias,
// their rates, momenta and body forces; after world_kinematics.
template <typename S, int C>
void derivatives_forward(const Model<S, C>& model, Workspace<S, C>& ws, const S* qd,
                         const S* qdd) {
  const Motion<S> base = motion(zero3<S>(), -model.gravity);
  for (int i = 0; i < model.n; ++i) {
    world_newton_euler(model, ws, i, base, qd[i], qdd[i]);
    const int p = model.parent[i];
    const Motion<S> vp = p < 0 ? zero_motion<S>() : ws.v_world[p];
    const Motion<S> ap = p < 0 ? base : ws.a_world[p];
    ws.dA_dq[i] = cross(ap, ws.J[i]) + cross(vp, ws.dJ[i]);
    ws.Ydot_sub[i] = inertia_rate(ws.Y_sub[i], ws.v_world[i]);
  }
}

}  // namespace detail

/// d(tau)/dq and d(tau)/dq' at (q, q', q''), row-major n x n, row i of each `stride` entries
/// apart (stride = n for plain n x n matrices).
template <typename S, int C>
void inverse_dynamics_derivatives(const Model<S, C>& model, Workspace<S, C>& ws, const S* q,
                                  const S* qd, const S* qdd, S* dtau_dq, S* dtau_dqd,
                                  int stride) {
  const int n = model.n;
  joint_transforms(model, ws, q);
  world_kinematics(model, ws);
  detail::derivatives_forward(model, ws, qd, qdd);
  if (!model.chain) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) dtau_dq[i * stride + j] = dtau_dqd[i * stride + j] = S(0);
  }
  for (int i = n - 1; i >= 0; --i) {
    const Motion<S>& J = ws.J[i];
    const Inertia<S>& Y = ws.Y_sub[i];
    const Force<S>& L = ws.h_sub[i];
    const Force<S> YJ = Y * J;
    const Force<S> YdotJ = ws.Ydot_sub[i] * J;
    const Force<S> JxL = cross(J, L);
    const Force<S> BtJ = YdotJ - JxL;
    const Motion<S>& dV = ws.dJ[i];
    const Force<S> dFdq = Y * ws.dA_dq[i] + ws.Ydot_sub[i] * dV + cross(dV, L);
    const Force<S> dFdq_up = dFdq + cross(J, ws.f_sub[i]);
    const Force<S> dFdv = Y * (S(2) * dV) + YdotJ + JxL;
    dtau_dq[i * stride + i] = dot(J, dFdq);
    dtau_dqd[i * stride + i] = dot(J, dFdv);
    const int* up = model.ancestor + model.row_offset[i];
    for (int t = 1; t <= model.depth[i]; ++t) {
      const int j = up[t];
      const Motion<S>& Jj = ws.J[j];
      dtau_dq[j * stride + i] = dot(Jj, dFdq_up);
      dtau_dq[i * stride + j] = dot(ws.dA_dq[j], YJ) + dot(ws.dJ[j], BtJ);
      dtau_dqd[j * stride + i] = dot(Jj, dFdv);
      dtau_dqd[i * stride + j] = dot(S(2) * ws.dJ[j], YJ) + dot(Jj, BtJ);
    }
    detail::add_subtree_to_parent(model, ws, i);
    const int p = model.parent[i];
    if (p >= 0) ws.f_sub[p] += ws.f_sub[i];
  }
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_RNEA_DERIVATIVES_HPP
