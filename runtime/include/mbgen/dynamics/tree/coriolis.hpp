// The Christoffel-consistent Coriolis matrix in O(n d) (the world-frame algorithm of Echeandia &
// Wensing 2021 and Pinocchio's computeCoriolisMatrix; docs/dynamics.md derives it): with J_i the
// joint's motion subspace in world coordinates, dJ_i = v_i x J_i, Y_i, Ydot_i and L_i the
// subtree's inertia, its rate and its momentum, and B_i = 1/2 (Ydot_i + (. x* L_i)),
//   C_ji = J_j . (Y_i dJ_i + B_i J_i)          for j = i and every ancestor j of i,
//   C_ij = (Y_i J_i) . dJ_j + (B_i^T J_i) . J_j for every ancestor j of i,
// where B_i J = 1/2 (Ydot_i J + J x* L_i) and B_i^T J = 1/2 (Ydot_i J - J x* L_i) because
// Ydot_i is symmetric and (. x* L) skew. Entries between branches are structural zeros.
// C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_CORIOLIS_HPP
#define MBGEN_DYNAMICS_TREE_CORIOLIS_HPP

#include "mbgen/dynamics/tree/kinematics.hpp"

namespace mbgen {
namespace tree {

namespace detail {

// Velocities, dJ, inertias, their rates and momenta, in world coordinates; after
// world_kinematics.
template <typename S, int C>
void world_velocity_sweep(const Model<S, C>& model, Workspace<S, C>& ws, const S* qd) {
  for (int i = 0; i < model.n; ++i) {
    const int p = model.parent[i];
    const Motion<S> vp = p < 0 ? zero_motion<S>() : ws.v_world[p];
    ws.dJ[i] = cross(vp, ws.J[i]);   // = v_i x J_i, since J_i x J_i = 0
    const Motion<S> v = vp + qd[i] * ws.J[i];
    ws.v_world[i] = v;
    const Inertia<S> Y = world_inertia(model, ws, i);
    ws.Y_sub[i] = Y;
    ws.Ydot_sub[i] = inertia_rate(Y, v);
    ws.h_sub[i] = Y * v;
  }
}

template <typename S, int C>
void add_subtree_to_parent(const Model<S, C>& model, Workspace<S, C>& ws, int i) {
  const int p = model.parent[i];
  if (p < 0) return;
  ws.Y_sub[p] += ws.Y_sub[i];
  ws.Ydot_sub[p] += ws.Ydot_sub[i];
  ws.h_sub[p] += ws.h_sub[i];
}

// Zeroes an n x n row-major matrix's entries between joints on different branches.
template <typename S, int C>
void zero_structural_zeros(const Model<S, C>& model, S* A) {
  if (model.chain) return;
  for (int k = 0; k < model.n * model.n; ++k) A[k] = S(0);
}

}  // namespace detail

/// C(q, q'), row-major n x n.
template <typename S, int C>
void coriolis_matrix(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, const S* qd,
                     S* Cm) {
  const int n = model.n;
  joint_transforms(model, ws, q);
  world_kinematics(model, ws);
  detail::world_velocity_sweep(model, ws, qd);
  detail::zero_structural_zeros(model, Cm);
  for (int i = n - 1; i >= 0; --i) {
    const Motion<S>& J = ws.J[i];
    const Force<S> YJ = ws.Y_sub[i] * J;
    const Force<S> YdotJ = ws.Ydot_sub[i] * J;
    const Force<S> JxL = cross(J, ws.h_sub[i]);
    const Force<S> dFdv = ws.Y_sub[i] * ws.dJ[i] + S(0.5) * (YdotJ + JxL);
    const Force<S> BtJ = S(0.5) * (YdotJ - JxL);
    Cm[i * n + i] = dot(J, dFdv);
    const int* up = model.ancestor + model.row_offset[i];
    for (int t = 1; t <= model.depth[i]; ++t) {
      const int j = up[t];
      Cm[j * n + i] = dot(ws.J[j], dFdv);
      Cm[i * n + j] = dot(ws.dJ[j], YJ) + dot(ws.J[j], BtJ);
    }
    detail::add_subtree_to_parent(model, ws, i);
  }
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_CORIOLIS_HPP
