// Joint transforms of the tree (model.hpp has the frames): the trigonometry of every joint once
// per call, motions carried from a parent's frame into a child's and forces back, and the world
// poses, motion subspaces and inertias that the world-frame sweeps use. C++11, freestanding.
//
// The per-joint functions take the joint's axis K as a template argument, so that a rotation
// about it compiles to four products and S_i to one entry; each algorithm's loop dispatches on
// Model::axis once per joint (by_axis).
#ifndef MBGEN_DYNAMICS_TREE_KINEMATICS_HPP
#define MBGEN_DYNAMICS_TREE_KINEMATICS_HPP

#include "mbgen/dynamics/tree/workspace.hpp"

namespace mbgen {
namespace tree {

/// Step::template run<K>(args...) with K = k (0, 1 or 2): the joint's axis as a constant.
template <typename Step, typename... Args>
MBGEN_TREE_INLINE void by_axis(int k, Args&... args) {
  if (k == 0) {
    Step::template run<0>(args...);
  } else if (k == 1) {
    Step::template run<1>(args...);
  } else {
    Step::template run<2>(args...);
  }
}

/// cos q_i and s_i sin q_i of every revolute joint, r_i + E_i s_i e_k q_i of every prismatic one
/// (the origin of B_i in B_parent), into ws.cos_q, ws.sin_q, ws.offset.
template <typename S, int C>
void joint_transforms(const Model<S, C>& model, Workspace<S, C>& ws, const S* q) {
  const int n = model.n;
  // All angles first, in a loop without branches (it vectorises); prismatic joints' entries
  // are unused.
  for (int i = 0; i < n; ++i) sin_cos_reduced(q[i], &ws.sin_q[i], &ws.cos_q[i]);
  for (int i = 0; i < n; ++i) {
    if (model.revolute[i]) {
      if (!sin_cos_in_range(q[i])) sin_cos_library(q[i], &ws.sin_q[i], &ws.cos_q[i]);
      ws.sin_q[i] = model.sign[i] * ws.sin_q[i];
      ws.offset[i] = model.r[i];
    } else {
      Vec3<S> d = zero3<S>();
      component(d, model.axis[i]) = model.sign[i] * q[i];
      ws.offset[i] = model.r[i] + (model.rotated[i] ? model.E[i] * d : d);
    }
  }
}

/// A vector in B_parent's axes in B_i's (no translation).
template <int K, typename S, int C>
MBGEN_TREE_INLINE Vec3<S> rotate_to_child(const Model<S, C>& model, const Workspace<S, C>& ws, int i,
                               Vec3<S> a) {
  if (model.rotated[i]) a = transpose_times(model.E[i], a);
  if (model.revolute[i]) a = unrotate_about(K, ws.cos_q[i], ws.sin_q[i], a);
  return a;
}

/// A vector in B_i's axes in B_parent's (no translation).
template <int K, typename S, int C>
MBGEN_TREE_INLINE Vec3<S> rotate_to_parent(const Model<S, C>& model, const Workspace<S, C>& ws, int i,
                                Vec3<S> a) {
  if (model.revolute[i]) a = rotate_about(K, ws.cos_q[i], ws.sin_q[i], a);
  if (model.rotated[i]) a = model.E[i] * a;
  return a;
}

/// A motion in B_parent's coordinates expressed in B_i's.
template <int K, typename S, int C>
MBGEN_TREE_INLINE Motion<S> to_child(const Model<S, C>& model, const Workspace<S, C>& ws, int i,
                          const Motion<S>& m) {
  return motion(rotate_to_child<K>(model, ws, i, m.w),
                rotate_to_child<K>(model, ws, i, m.v + cross(m.w, ws.offset[i])));
}

/// A force in B_i's coordinates expressed in B_parent's.
template <int K, typename S, int C>
MBGEN_TREE_INLINE Force<S> to_parent(const Model<S, C>& model, const Workspace<S, C>& ws, int i,
                          const Force<S>& F) {
  const Vec3<S> f = rotate_to_parent<K>(model, ws, i, F.f);
  return force(rotate_to_parent<K>(model, ws, i, F.n) + cross(ws.offset[i], f), f);
}

/// m + S_i x: S_i = s_i e_K, angular for a revolute joint, linear for a prismatic one.
template <int K, typename S, int C>
MBGEN_TREE_INLINE Motion<S> plus_joint(const Model<S, C>& model, int i, Motion<S> m, S x) {
  component(model.revolute[i] ? m.w : m.v, K) += model.sign[i] * x;
  return m;
}

/// S_i^T F: the joint's share of a force in B_i.
template <int K, typename S, int C>
MBGEN_TREE_INLINE S joint_force(const Model<S, C>& model, int i, const Force<S>& F) {
  return model.sign[i] * component(model.revolute[i] ? F.n : F.f, K);
}

/// a x (x e_K), two products.
template <int K, typename S>
MBGEN_TREE_INLINE Vec3<S> cross_axis(const Vec3<S>& a, S x) {
  if (K == 0) return vec3(S(0), a.z * x, -a.y * x);
  if (K == 1) return vec3(-a.z * x, S(0), a.x * x);
  return vec3(a.y * x, -a.x * x, S(0));
}

/// m x (S_i x): the velocity-product term of a joint moving at rate x.
template <int K, typename S, int C>
MBGEN_TREE_INLINE Motion<S> cross_joint(const Model<S, C>& model, int i, const Motion<S>& m, S x) {
  const S sx = model.sign[i] * x;
  if (model.revolute[i]) return motion(cross_axis<K>(m.w, sx), cross_axis<K>(m.v, sx));
  return motion(zero3<S>(), cross_axis<K>(m.w, sx));
}

namespace detail {

struct WorldPoseStep {
  template <int K, typename S, int C>
  static void run(const Model<S, C>& model, Workspace<S, C>& ws, const int& i) {
    const int p = model.parent[i];
    Mat3<S>& R = ws.R_world[i];
    Vec3<S>& o = ws.p_world[i];
    if (p < 0) {
      R = model.rotated[i] ? model.E[i] : identity3<S>();
      o = ws.offset[i] - model.origin;
    } else {
      const Mat3<S>& Rp = ws.R_world[p];
      R = model.rotated[i] ? Rp * model.E[i] : Rp;
      o = ws.p_world[p] + Rp * ws.offset[i];
    }
    if (model.revolute[i]) rotate_columns<K>(R, ws.cos_q[i], ws.sin_q[i]);
    const S sg = model.sign[i];
    const Vec3<S> axis = vec3(sg * R.m[0][K], sg * R.m[1][K], sg * R.m[2][K]);
    ws.J[i] = model.revolute[i] ? motion(axis, cross(o, axis)) : motion(zero3<S>(), axis);
  }
};

}  // namespace detail

/// After joint_transforms: the pose of every B_i in world axes, with positions from the model's
/// origin (ws.R_world, ws.p_world), and its joint's motion subspace in those coordinates
/// (ws.J).
template <typename S, int C>
void world_kinematics(const Model<S, C>& model, Workspace<S, C>& ws) {
  for (int i = 0; i < model.n; ++i)
    by_axis<detail::WorldPoseStep>(model.axis[i], model, ws, i);
}

/// After world_kinematics: body i's inertia about the model's origin in world axes. Module
/// bodies have diagonal inertias in their own frames; then R diag(I) R^T costs half.
template <typename S, int C>
MBGEN_TREE_INLINE Inertia<S> world_inertia(const Model<S, C>& model, const Workspace<S, C>& ws,
                                           int i) {
  const BodyInertia<S>& b = model.body[i];
  const Mat3<S>& R = ws.R_world[i];
  const Vec3<S> c = R * b.c + ws.p_world[i];
  Inertia<S> Y;
  Y.m = b.m;
  Y.h = b.m * c;
  Sym3<S> I;
  if (model.diagonal[i]) {
    const S d[3] = {b.Ic.xx, b.Ic.yy, b.Ic.zz};
    S RD[3][3];
    for (int row = 0; row < 3; ++row)
      for (int k = 0; k < 3; ++k) RD[row][k] = R.m[row][k] * d[k];
    I.xx = RD[0][0] * R.m[0][0] + RD[0][1] * R.m[0][1] + RD[0][2] * R.m[0][2];
    I.yy = RD[1][0] * R.m[1][0] + RD[1][1] * R.m[1][1] + RD[1][2] * R.m[1][2];
    I.zz = RD[2][0] * R.m[2][0] + RD[2][1] * R.m[2][1] + RD[2][2] * R.m[2][2];
    I.xy = RD[0][0] * R.m[1][0] + RD[0][1] * R.m[1][1] + RD[0][2] * R.m[1][2];
    I.xz = RD[0][0] * R.m[2][0] + RD[0][1] * R.m[2][1] + RD[0][2] * R.m[2][2];
    I.yz = RD[1][0] * R.m[2][0] + RD[1][1] * R.m[2][1] + RD[1][2] * R.m[2][2];
  } else {
    I = rotate(R, b.Ic);
  }
  Y.I = about_origin(I, c, Y.h);
  return Y;
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_KINEMATICS_HPP
