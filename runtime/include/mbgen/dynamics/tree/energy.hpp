// Kinetic and potential energy (docs/dynamics.md): T = 1/2 sum_i v_i . I_i v_i from the body
// velocities (not from M), V = -sum_i m_i g . c_i with c_i the world centre of mass, so that
// N = dV/dq. C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_ENERGY_HPP
#define MBGEN_DYNAMICS_TREE_ENERGY_HPP

#include "mbgen/dynamics/tree/kinematics.hpp"

namespace mbgen {
namespace tree {

namespace detail {

struct KineticEnergyStep {
  template <int K, typename S, int C>
  static void run(const Model<S, C>& model, Workspace<S, C>& ws, const S* const& qd, S& energy,
                  const int& i) {
    const int p = model.parent[i];
    Motion<S> v = p < 0 ? zero_motion<S>() : to_child<K>(model, ws, i, ws.v[p]);
    v = plus_joint<K>(model, i, v, qd[i]);
    ws.v[i] = v;
    const BodyInertia<S>& b = model.body[i];
    const Vec3<S> v_com = v.v + cross(v.w, b.c);
    energy += S(0.5) * (b.m * dot(v_com, v_com) + dot(v.w, b.Ic * v.w));
  }
};

}  // namespace detail

template <typename S, int C>
S kinetic_energy(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, const S* qd) {
  joint_transforms(model, ws, q);
  S energy = S(0);
  for (int i = 0; i < model.n; ++i)
    by_axis<detail::KineticEnergyStep>(model.axis[i], model, ws, qd, energy, i);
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
