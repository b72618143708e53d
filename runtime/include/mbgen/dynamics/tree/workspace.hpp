// Every buffer the tree algorithms use, sized by the model's compile-time capacity: the caller
// owns one (static storage on the module, one allocation on the host) and the algorithms never
// allocate. Fields are grouped by the algorithms that fill them; each algorithm's header says
// which it reads. C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_WORKSPACE_HPP
#define MBGEN_DYNAMICS_TREE_WORKSPACE_HPP

#include "mbgen/dynamics/tree/model.hpp"

namespace mbgen {
namespace tree {

template <typename S, int Capacity>
struct Workspace {
  // Joint angles' cosine and signed sine (s_i sin q_i), and the prismatic joints' offsets r_i +
  // E_i s_i e_k q_i: the joint transforms (kinematics.hpp).
  S cos_q[Capacity], sin_q[Capacity];
  Vec3<S> offset[Capacity];

  // Local-frame recursions (rnea.hpp, aba.hpp, energy.hpp): body velocity, acceleration (with
  // the fictitious base acceleration -g), force, all in the body's own frame B_i.
  Motion<S> v[Capacity], a[Capacity];
  Force<S> f[Capacity];
  Motion<S> v2[Capacity];          // a second velocity field (coriolis_times)

  // World-frame kinematics (kinematics.hpp): pose of B_i, the joint's motion subspace and the
  // body's inertia about the model's origin (Model::origin).
  Mat3<S> R_world[Capacity];
  Vec3<S> p_world[Capacity];
  Motion<S> J[Capacity];
  Inertia<S> Y[Capacity];

  // World-frame sweeps (crba.hpp, coriolis.hpp, rnea_derivatives.hpp): velocity, acceleration,
  // composite inertias of subtrees and their time derivative, summed momenta and forces, and
  // the derivatives of a body's motion with respect to its joint (docs/dynamics.md).
  Motion<S> v_world[Capacity], a_world[Capacity];
  Motion<S> dJ[Capacity];          // v_i x J_i = v_parent x J_i
  Motion<S> dA_dq[Capacity];       // a_parent x J_i + v_parent x dJ_i
  Inertia<S> Y_sub[Capacity];      // composite inertia of the subtree of i
  Inertia<S> Ydot_sub[Capacity];   // its time derivative (mass 0)
  Force<S> h_sub[Capacity];        // the subtree's momentum
  Force<S> f_sub[Capacity];        // the subtree's force (the joint's transmitted force)

  // Articulated-body algorithm (aba.hpp), in each body's frame: articulated inertia as blocks
  // [[A, B], [B^T, C]] acting on (w, v), bias force, and the joint's projections.
  Sym3<S> IA_A[Capacity], IA_C[Capacity];
  Mat3<S> IA_B[Capacity];
  Force<S> pA[Capacity];
  Motion<S> c[Capacity];           // velocity-product acceleration v_i x S_i q'_i
  Force<S> U[Capacity];
  S D_inv[Capacity], u[Capacity];

  // Packed rows of the mass matrix's tree-sparse factor (ltdl.hpp; Model::row_offset).
  S ltdl[Model<S, Capacity>::kPacked];
  S work[Capacity];
};

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_WORKSPACE_HPP
