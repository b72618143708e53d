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

/// After joint_transforms and joint i's parent: joint i's share of world_kinematics.
template <typename S, int C>
MBGEN_TREE_INLINE void world_pose(const Model<S, C>& model, Workspace<S, C>& ws, int i) {
  by_axis<detail::WorldPoseStep>(model.axis[i], model, ws, i);
}

/// After joint_transforms: the pose of every B_i in world axes, with positions from the model's
/// origin (ws.R_world, ws.p_world), and its joint's motion subspace in those coordinates
/// (ws.J).
template <typename S, int C>
void world_kinematics(const Model<S, C>& model, Workspace<S, C>& ws) {
  for (int i = 0; i < model.n; ++i) world_pose(model, ws, i);
}

/// After world_kinematics: body i's inertia about the model's origin in world axes, from its
/// principal-axis split (Model::spread): R I_c R^T + m (|c|^2 1 - c c^T) = (least + h . c) 1 +
/// u u^T + w w^T - h c^T with u, w the spread vectors in world axes and h = m c. Two rotated
/// vectors instead of a rotated matrix; one scaled column each for a diagonal I_c.
template <typename S, int C>
MBGEN_TREE_INLINE Inertia<S> world_inertia(const Model<S, C>& model, const Workspace<S, C>& ws,
                                           int i) {
  const BodyInertia<S>& b = model.body[i];
  const Mat3<S>& R = ws.R_world[i];
  const Vec3<S> c = R * b.c + ws.p_world[i];
  Vec3<S> u, w;
  if (model.diagonal[i]) {
    const int k0 = model.spread_axis[i][0], k1 = model.spread_axis[i][1];
    u = component(model.spread[i][0], k0) * column(R, k0);
    w = component(model.spread[i][1], k1) * column(R, k1);
  } else {
    u = R * model.spread[i][0];
    w = R * model.spread[i][1];
  }
  Inertia<S> Y;
  Y.m = b.m;
  Y.h = b.m * c;
  const S diagonal = model.least[i] + dot(Y.h, c);
  Y.I.xx = diagonal + u.x * u.x + w.x * w.x - Y.h.x * c.x;
  Y.I.yy = diagonal + u.y * u.y + w.y * w.y - Y.h.y * c.y;
  Y.I.zz = diagonal + u.z * u.z + w.z * w.z - Y.h.z * c.z;
  Y.I.xy = u.x * u.y + w.x * w.y - Y.h.x * c.y;
  Y.I.xz = u.x * u.z + w.x * w.z - Y.h.x * c.z;
  Y.I.yz = u.y * u.z + w.y * w.z - Y.h.y * c.z;
  return Y;
}

/// After world_pose of i and this step of its parent: body i's step of the Newton-Euler sweep in
/// world coordinates (docs/dynamics.md), with `base` the base's acceleration (-g for gravity):
/// v_i = v_p + J_i q'_i, dJ_i = v_i x J_i = v_p x J_i, a_i = a_p + J_i q''_i + dJ_i q'_i, the
/// inertia Y_i, the momentum L_i = Y_i v_i and the body force Y_i a_i + v_i x* L_i, into
/// ws.v_world, dJ, a_world, Y_sub, h_sub and f_sub.
template <typename S, int C>
MBGEN_TREE_INLINE void world_newton_euler(const Model<S, C>& model, Workspace<S, C>& ws, int i,
                                          const Motion<S>& base, S qd, S qdd) {
  const int p = model.parent[i];
  const Motion<S> vp = p < 0 ? zero_motion<S>() : ws.v_world[p];
  const Motion<S> ap = p < 0 ? base : ws.a_world[p];
  const Motion<S>& J = ws.J[i];
  const Motion<S> dJ = cross(vp, J);
  const Motion<S> v = vp + qd * J;
  const Motion<S> a = ap + qdd * J + qd * dJ;
  const Inertia<S> Y = world_inertia(model, ws, i);
  const Force<S> L = Y * v;
  ws.dJ[i] = dJ;
  ws.v_world[i] = v;
  ws.a_world[i] = a;
  ws.Y_sub[i] = Y;
  ws.h_sub[i] = L;
  ws.f_sub[i] = Y * a + cross(v, L);
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_KINEMATICS_HPP
