// The composite rigid-body algorithm in world axes (Featherstone 2008, 6.2; the world form of
// Pinocchio's crba): Y_i, the inertia of the subtree of i about the model's origin (the first
// joint's point), is a plain sum, F_i = Y_i J_i, and M_ij = J_j . F_i for i and every ancestor j
// of i. Entries between joints on different branches are structural zeros and never computed;
// each symmetric pair is computed once. O(n d). The same sweeps can carry the world-frame
// Newton-Euler bias C q' + N (forward dynamics needs both, and then the poses and inertias are
// computed once). Fills ws.R_world, ws.p_world, ws.J, ws.Y_sub (and with the bias ws.v_world,
// a_world, dJ, h_sub, f_sub). C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_CRBA_HPP
#define MBGEN_DYNAMICS_TREE_CRBA_HPP

#include "mbgen/dynamics/tree/kinematics.hpp"

namespace mbgen {
namespace tree {

namespace detail {

// Where the CRBA puts M_ij (j = ancestor t levels up from i, t = 0 for the diagonal).
template <typename S>
struct DenseSink {
  S* M;
  int n;
  void operator()(int i, int j, int, S x) const {
    M[i * n + j] = x;
    M[j * n + i] = x;
  }
};
template <typename S>
struct PackedSink {
  S* packed;
  const int* offset;
  void operator()(int i, int, int t, S x) const { packed[offset[i] + t] = x; }
};

// After joint_transforms: M into `sink` and, unless qd is null, b = C q' + N into `b`. The
// bias's forces are summed over subtrees like the inertias, so b_i = J_i . f_sub_i.
template <typename S, int C, typename Sink>
void crba(const Model<S, C>& model, Workspace<S, C>& ws, const Sink& sink, const S* qd, S* b) {
  const Motion<S> base = motion(zero3<S>(), -model.gravity);
  for (int i = 0; i < model.n; ++i) {
    world_pose(model, ws, i);
    if (qd) {
      world_newton_euler(model, ws, i, base, qd[i], S(0));
    } else {
      ws.Y_sub[i] = world_inertia(model, ws, i);
    }
  }
  for (int i = model.n - 1; i >= 0; --i) {
    const Force<S> F = ws.Y_sub[i] * ws.J[i];   // Y_sub[i] is complete: children come after i
    sink(i, i, 0, dot(ws.J[i], F));
    const int* up = model.ancestor + model.row_offset[i];
    for (int t = 1; t <= model.depth[i]; ++t) sink(i, up[t], t, dot(ws.J[up[t]], F));
    const int p = model.parent[i];
    if (qd) b[i] = dot(ws.J[i], ws.f_sub[i]);
    if (p < 0) continue;
    ws.Y_sub[p] += ws.Y_sub[i];
    if (qd) ws.f_sub[p] += ws.f_sub[i];
  }
}

}  // namespace detail

/// M(q), both triangles, row-major n x n.
template <typename S, int C>
void mass_matrix(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, S* M) {
  joint_transforms(model, ws, q);
  if (!model.chain)
    for (int k = 0; k < model.n * model.n; ++k) M[k] = S(0);
  const detail::DenseSink<S> sink = {M, model.n};
  detail::crba(model, ws, sink, static_cast<const S*>(0), static_cast<S*>(0));
}

/// M(q)'s tree-sparse rows (Model::row_offset) into `packed` and, unless qd is null, the bias
/// b = C(q, q') q' + N(q) into `b`; after joint_transforms.
template <typename S, int C>
void mass_matrix_packed(const Model<S, C>& model, Workspace<S, C>& ws, S* packed,
                        const S* qd = 0, S* b = 0) {
  const detail::PackedSink<S> sink = {packed, model.row_offset};
  detail::crba(model, ws, sink, qd, b);
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_CRBA_HPP
