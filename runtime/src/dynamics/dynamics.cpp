// The host's Eigen-facing algorithms: each one calls the tree runtime on raw arrays (Eigen
// vectors and row-major matrices are contiguous) and returns the Data member it filled.
#include "mbgen/dynamics/dynamics.hpp"

#include "mbgen/dynamics/tree/coriolis.hpp"
#include "mbgen/dynamics/tree/crba.hpp"
#include "mbgen/dynamics/tree/energy.hpp"
#include "mbgen/dynamics/tree/forward_dynamics.hpp"
#include "mbgen/dynamics/tree/rnea.hpp"
#include "mbgen/dynamics/tree/rnea_derivatives.hpp"

#include <cassert>

namespace mbgen {

const Eigen::VectorXd& inverse_dynamics(const Model& model, Data& data, const ConstVectorRef& q,
                                        const ConstVectorRef& qd, const ConstVectorRef& qdd) {
  assert(q.size() == model.nv && qd.size() == model.nv && qdd.size() == model.nv);
  tree::inverse_dynamics(*model.tree, *data.ws, q.data(), qd.data(), qdd.data(),
                         data.tau.data());
  return data.tau;
}

const Eigen::VectorXd& bias_forces(const Model& model, Data& data, const ConstVectorRef& q,
                                   const ConstVectorRef& qd) {
  assert(q.size() == model.nv && qd.size() == model.nv);
  tree::bias(*model.tree, *data.ws, q.data(), qd.data(), data.bias.data());
  return data.bias;
}

const Eigen::VectorXd& gravity_forces(const Model& model, Data& data, const ConstVectorRef& q) {
  assert(q.size() == model.nv);
  tree::gravity(*model.tree, *data.ws, q.data(), data.gravity_torque.data());
  return data.gravity_torque;
}

const RowMatrix& mass_matrix(const Model& model, Data& data, const ConstVectorRef& q) {
  assert(q.size() == model.nv);
  tree::mass_matrix(*model.tree, *data.ws, q.data(), data.M.data());
  return data.M;
}

const RowMatrix& coriolis_matrix(const Model& model, Data& data, const ConstVectorRef& q,
                                 const ConstVectorRef& qd) {
  assert(q.size() == model.nv && qd.size() == model.nv);
  tree::coriolis_matrix(*model.tree, *data.ws, q.data(), qd.data(), data.C.data());
  return data.C;
}

const Eigen::VectorXd& coriolis_times(const Model& model, Data& data, const ConstVectorRef& q,
                                      const ConstVectorRef& qd, const ConstVectorRef& v) {
  assert(q.size() == model.nv && qd.size() == model.nv && v.size() == model.nv);
  tree::coriolis_times(*model.tree, *data.ws, q.data(), qd.data(), v.data(), data.Cv.data());
  return data.Cv;
}

void inverse_dynamics_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                                  const ConstVectorRef& qd, const ConstVectorRef& qdd) {
  assert(q.size() == model.nv && qd.size() == model.nv && qdd.size() == model.nv);
  tree::inverse_dynamics_derivatives(*model.tree, *data.ws, q.data(), qd.data(), qdd.data(),
                                     data.dtau_dq.data(), data.dtau_dqd.data(), model.nv);
}

const Eigen::VectorXd& forward_dynamics(const Model& model, Data& data, const ConstVectorRef& q,
                                        const ConstVectorRef& qd, const ConstVectorRef& tau) {
  assert(q.size() == model.nv && qd.size() == model.nv && tau.size() == model.nv);
  tree::forward_dynamics(*model.tree, *data.ws, q.data(), qd.data(), tau.data(),
                         data.qdd.data());
  return data.qdd;
}

void state_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                       const ConstVectorRef& qd, const ConstVectorRef& tau) {
  assert(q.size() == model.nv && qd.size() == model.nv && tau.size() == model.nv);
  tree::state_jacobians(*model.tree, *data.ws, q.data(), qd.data(), tau.data(),
                        data.dfdx.data(), data.dfdu.data());
  // What the Jacobians were built from, for checks: q'', M and dID at that q''.
  forward_dynamics(model, data, q, qd, tau);
  inverse_dynamics_derivatives(model, data, q, qd, data.qdd);
  mass_matrix(model, data, q);
}

double kinetic_energy(const Model& model, Data& data, const ConstVectorRef& q,
                      const ConstVectorRef& qd) {
  assert(q.size() == model.nv && qd.size() == model.nv);
  return tree::kinetic_energy(*model.tree, *data.ws, q.data(), qd.data());
}

double potential_energy(const Model& model, Data& data, const ConstVectorRef& q) {
  assert(q.size() == model.nv);
  return tree::potential_energy(*model.tree, *data.ws, q.data());
}

}  // namespace mbgen
