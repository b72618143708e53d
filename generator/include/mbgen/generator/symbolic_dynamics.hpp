// The recursive dynamics algorithms of runtime/src/dynamics/dynamics.cpp, run on GiNaC expressions: the
// same sweeps, but in frames chosen for short code. Body i's frame has its origin at joint i's
// point and the world's axes at q = 0, so the joint twist is [0; w] (revolute) or [w; 0]
// (prismatic) and the offset between neighbouring frames is a constant; the numeric runtime's
// frames all sit at the world origin instead. The tests check one against the other.
#pragma once

#include "mbgen/generator/symbolic_spatial.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <vector>

namespace mbgen::generator {

using SVector = std::vector<ex>;
using SMatrix = std::vector<std::vector<ex>>;   // row-major, [row][col]

class SymbolicDynamics {
 public:
  /// `inertial_parameters`: if non-empty, 10 expressions per joint (m, h_x, h_y, h_z, Ibar_xx,
  /// Ibar_xy, Ibar_xz, Ibar_yy, Ibar_yz, Ibar_zz; h = m (c - p) and Ibar the rotational inertia
  /// about the joint's point p, world axes at q = 0) used in place of the model's numbers.
  SymbolicDynamics(const ResolvedModel& model, ExpressionBuilder& builder,
                   const SVector& inertial_parameters = {});

  int nv() const { return n_; }

  /// Joint transforms at q (sin and cos of each angle become temporaries). Call first.
  void set_configuration(const SVector& q);

  /// RNEA; an empty qd or qdd means zero. Leaves V, A, F for the tangent sweeps.
  SVector inverse_dynamics(const SVector& qd, const SVector& qdd, bool gravity);
  /// CRBA: M with M[i][j] and M[j][i] the same expression.
  SMatrix mass_matrix();
  /// Tangent sweep about the last inverse_dynamics call: d(tau) along dq = e_dq_joint (or none,
  /// -1) and dq' = dqd (empty = e_dqd_joint, or none when dqd_joint = -1 too).
  SVector tangent(const SVector& qd, int dq_joint, const SVector& dqd, int dqd_joint);

  /// C = 1/2 dtau/dq' (needs inverse_dynamics(qd, ...) first).
  SMatrix coriolis_matrix(const SVector& qd);
  /// C(q, q') v.
  SVector coriolis_times(const SVector& qd, const SVector& v);
  /// dtau/dq and dtau/dq' at (q, q', q'') (runs inverse_dynamics itself).
  void inverse_dynamics_derivatives(const SVector& qd, const SVector& qdd, SMatrix& dtau_dq,
                                    SMatrix& dtau_dqd);

  /// Sparse L^T D L factorisation of M in place (lower triangle, tree pattern) and the solve,
  /// with each 1 / D_k computed once so that a solve costs no division.
  struct Factor {
    SMatrix L;          // L[i][j] for j an ancestor of i; L[i][i] holds 1 / D_i
  };
  Factor factor(const SMatrix& M);
  SVector solve(const Factor& factor, const SVector& b);

  ex kinetic_energy(const SVector& qd);
  ex potential_energy();

 private:
  ExpressionBuilder& b_;
  SpatialOps ops_;
  int n_ = 0;
  std::vector<int> parent_;
  std::vector<SVec6> S_;
  std::vector<bool> revolute_;
  std::vector<SVec3> axis_;
  std::vector<SVec3> offset_;      // joint point minus the parent's joint point (world, q = 0)
  std::vector<SInertia> inertia_;
  SVec6 base_acceleration_;
  SVec3 gravity_;
  std::vector<SMotion> X_parent_, X_world_;
  std::vector<SVec6> V_, A_, F_;
};

}  // namespace mbgen::generator
