// The recursive algorithms over the kinematic tree with Eigen inputs and results (Featherstone
// 2008; docs/dynamics.md): each is a function of (const Model&, Data&, inputs), runs the tree
// runtime (tree/*.hpp), writes into Data and returns a reference to its result; none allocates.
//
// Inputs q, q', q'', tau, v are vectors of length model.nv in the order of q.
#pragma once

#include "mbgen/dynamics/model.hpp"

#include <Eigen/Core>

namespace mbgen {

using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;

/// Recursive Newton-Euler: tau = M(q) q'' + C(q, q') q' + N(q), into data.tau.
const Eigen::VectorXd& inverse_dynamics(const Model& model, Data& data, const ConstVectorRef& q,
                                        const ConstVectorRef& qd, const ConstVectorRef& qdd);

/// b(q, q') = C(q, q') q' + N(q), into data.bias.
const Eigen::VectorXd& bias_forces(const Model& model, Data& data, const ConstVectorRef& q,
                                   const ConstVectorRef& qd);

/// N(q), the generalized gravity force, into data.gravity_torque.
const Eigen::VectorXd& gravity_forces(const Model& model, Data& data, const ConstVectorRef& q);

/// Composite rigid-body algorithm: M(q) into data.M (both triangles); entries between branches
/// are structural zeros and never computed.
const RowMatrix& mass_matrix(const Model& model, Data& data, const ConstVectorRef& q);

/// The Christoffel-consistent Coriolis matrix, C_ij = sum_k Gamma_ijk q'_k, for which M' - 2C is
/// skew-symmetric, into data.C (O(n d), world-frame sweep).
const RowMatrix& coriolis_matrix(const Model& model, Data& data, const ConstVectorRef& q,
                                 const ConstVectorRef& qd);

/// C(q, q') v for a second vector v (augmented PD needs C(q, q') q'_d), in one O(n) sweep,
/// into data.Cv.
const Eigen::VectorXd& coriolis_times(const Model& model, Data& data, const ConstVectorRef& q,
                                      const ConstVectorRef& qd, const ConstVectorRef& v);

/// d(tau)/dq and d(tau)/dq' of inverse dynamics at (q, q', q''), into data.dtau_dq and
/// data.dtau_dqd, analytically (exact, no finite differences; O(n d)).
void inverse_dynamics_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                                  const ConstVectorRef& qd, const ConstVectorRef& qdd);

/// q'' = M^-1 (tau - b), into data.qdd: the articulated-body algorithm or the tree-sparse
/// L^T D L factorisation of M, whichever is cheaper on the model's tree.
const Eigen::VectorXd& forward_dynamics(const Model& model, Data& data, const ConstVectorRef& q,
                                        const ConstVectorRef& qd, const ConstVectorRef& tau);

/// Jacobians of the state-space form x' = f(x) + g(x) tau with x = [q; q']:
/// data.dfdx = [[0, I], [-M^-1 dID/dq, -M^-1 dID/dq']] at q'' = forward dynamics, and
/// data.dfdu = [[0], [M^-1]]. Also leaves q'' in data.qdd, M in data.M and dID/dq, dID/dq' at
/// that q'' in data.dtau_dq, data.dtau_dqd (NumericModel::state_jacobians computes the
/// Jacobians alone).
void state_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                       const ConstVectorRef& qd, const ConstVectorRef& tau);

/// Kinetic energy 1/2 q'^T M q' (computed from body velocities, not from M).
double kinetic_energy(const Model& model, Data& data, const ConstVectorRef& q,
                      const ConstVectorRef& qd);

/// Potential energy V(q) = -sum_i m_i g . c_i(q) (zero when every centre of mass is at the
/// world origin), so that N(q) = dV/dq.
double potential_energy(const Model& model, Data& data, const ConstVectorRef& q);

}  // namespace mbgen
