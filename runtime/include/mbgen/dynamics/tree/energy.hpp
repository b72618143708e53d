// Kinetic and potential energy (docs/dynamics.md): T = 1/2 sum_i v_i . I_i v_i from the body
// velocities (not from M), V = -sum_i m_i g . c_i with c_i the world centre of mass, so that
// N = dV/dq. C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_ENERGY_HPP
#define MBGEN_DYNAMICS_TREE_ENERGY_HPP

#include "mbgen/dynamics/tree/kinematics.hpp"

namespace mbgen {
namespace tree {

template <typename S, int C>
S kinetic_energy(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, const S* qd) {
  joint_transforms(model, ws, q);
  S energy = S(0);
  for (int i = 0; i < model.n; ++i) {
    const int p = model.parent[i];
    const Motion<S> joint = joint_motion(model, i, qd[i]);
    const Motion<S> v = p < 0 ? joint : to_child(model, ws, i, ws.v[p]) + joint;
    ws.v[i] = v;
    const BodyInertia<S>& b = model.body[i];
    const Vec3<S> v_com = v.v + cross(v.w, b.c);
    energy += S(0.5) * (b.m * dot(v_com, v_com) + dot(v.w, b.Ic * v.w));
  }
  return energy;
}

template <typename S, int C>
S potential_energy(const Model<S, C>& model, Workspace<S, C>& ws, const S* q) {
  joint_transforms(model, ws, q);
  world_kinematics(model, ws);
  S energy = S(0);
  for (int i = 0; i < model.n; ++i) {
    const Vec3<S> com = ws.R_world[i] * model.body[i].c + ws.p_world[i] + model.origin;
    energy -= model.body[i].m * dot(model.gravity, com);
  }
  return energy;
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_ENERGY_HPP
