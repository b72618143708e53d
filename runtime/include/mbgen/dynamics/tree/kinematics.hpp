// Joint transforms of the tree (model.hpp has the frames): the trigonometry of every joint once
// per call, motions carried from a parent's frame into a child's and forces back, and the world
// poses, motion subspaces and inertias that the world-frame sweeps use. C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_KINEMATICS_HPP
#define MBGEN_DYNAMICS_TREE_KINEMATICS_HPP

#include "mbgen/dynamics/tree/workspace.hpp"

namespace mbgen {
namespace tree {

/// cos q_i and s_i sin q_i of every revolute joint, r_i + E_i s_i e_k q_i of every prismatic one
/// (the origin of B_i in B_parent), into ws.cos_q, ws.sin_q, ws.offset.
template <typename S, int C>
void joint_transforms(const Model<S, C>& model, Workspace<S, C>& ws, const S* q) {
  for (int i = 0; i < model.n; ++i) {
    if (model.revolute[i]) {
      S s, c;
      sin_cos(q[i], &s, &c);
      ws.cos_q[i] = c;
      ws.sin_q[i] = model.sign[i] * s;
      ws.offset[i] = model.r[i];
    } else {
      Vec3<S> d = zero3<S>();
      component(d, model.axis[i]) = model.sign[i] * q[i];
      ws.offset[i] = model.r[i] + (model.rotated[i] ? model.E[i] * d : d);
    }
  }
}

/// A motion in B_parent's coordinates expressed in B_i's.
template <typename S, int C>
inline Motion<S> to_child(const Model<S, C>& model, const Workspace<S, C>& ws, int i,
                          const Motion<S>& m) {
  Vec3<S> w = m.w, v = m.v + cross(m.w, ws.offset[i]);
  if (model.rotated[i]) {
    w = transpose_times(model.E[i], w);
    v = transpose_times(model.E[i], v);
  }
  if (model.revolute[i]) {
    const int k = model.axis[i];
    w = unrotate_about(k, ws.cos_q[i], ws.sin_q[i], w);
    v = unrotate_about(k, ws.cos_q[i], ws.sin_q[i], v);
  }
  return motion(w, v);
}

/// A force in B_i's coordinates expressed in B_parent's.
template <typename S, int C>
inline Force<S> to_parent(const Model<S, C>& model, const Workspace<S, C>& ws, int i,
                          const Force<S>& F) {
  Vec3<S> n = F.n, f = F.f;
  if (model.revolute[i]) {
    const int k = model.axis[i];
    n = rotate_about(k, ws.cos_q[i], ws.sin_q[i], n);
    f = rotate_about(k, ws.cos_q[i], ws.sin_q[i], f);
  }
  if (model.rotated[i]) {
    n = model.E[i] * n;
    f = model.E[i] * f;
  }
  return force(n + cross(ws.offset[i], f), f);
}

/// S_i q for the joint's motion subspace in B_i: s_i e_k, angular or linear.
template <typename S, int C>
inline Motion<S> joint_motion(const Model<S, C>& model, int i, S x) {
  Motion<S> m = zero_motion<S>();
  component(model.revolute[i] ? m.w : m.v, model.axis[i]) = model.sign[i] * x;
  return m;
}

/// S_i^T F: the joint's share of a force in B_i.
template <typename S, int C>
inline S joint_force(const Model<S, C>& model, int i, const Force<S>& F) {
  return model.sign[i] * component(model.revolute[i] ? F.n : F.f, model.axis[i]);
}

/// After joint_transforms: the pose of every B_i in world axes, with positions from the model's
/// origin (ws.R_world, ws.p_world), and its joint's motion subspace in those coordinates
/// (ws.J).
template <typename S, int C>
void world_kinematics(const Model<S, C>& model, Workspace<S, C>& ws) {
  for (int i = 0; i < model.n; ++i) {
    const int p = model.parent[i];
    const Mat3<S> Rp = p < 0 ? identity3<S>() : ws.R_world[p];
    const Vec3<S> pp = p < 0 ? -model.origin : ws.p_world[p];
    Mat3<S> R = model.rotated[i] ? Rp * model.E[i] : Rp;
    const int k = model.axis[i];
    if (model.revolute[i]) R = times_rotation_about(R, k, ws.cos_q[i], ws.sin_q[i]);
    ws.R_world[i] = R;
    ws.p_world[i] = pp + Rp * ws.offset[i];
    const Vec3<S> axis = model.sign[i] * column(R, k);
    ws.J[i] = model.revolute[i] ? motion(axis, cross(ws.p_world[i], axis))
                                : motion(zero3<S>(), axis);
  }
}

/// After world_kinematics: body i's inertia about the model's origin in world axes.
template <typename S, int C>
inline Inertia<S> world_inertia(const Model<S, C>& model, const Workspace<S, C>& ws, int i) {
  const BodyInertia<S>& b = model.body[i];
  const Vec3<S> c = ws.R_world[i] * b.c + ws.p_world[i];
  Inertia<S> Y;
  Y.m = b.m;
  Y.h = b.m * c;
  Y.I = about_origin(rotate(ws.R_world[i], b.Ic), c, Y.h);
  return Y;
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_KINEMATICS_HPP
