// The numeric runtime behind the small model interface that generated models also offer
// (templates/model/model.hpp.in, control/model_interface.hpp): controllers, the estimator and
// the simulator are written against these member functions, so they take a numeric or a
// generated model alike. The firmware's counterpart is tree::NumericTree (tree/numeric_tree.hpp)
// over the same algorithms; this one is built from a resolved model and keeps its buffers on
// the heap.
//
// Arrays are raw pointers of nv() entries (matrices row-major, nv() x nv(); dfdx 2n x 2n,
// dfdu 2n x n), the layout of the generated C functions. Evaluations do not allocate.
#pragma once

#include "mbgen/dynamics/model.hpp"
#include "mbgen/dynamics/tree/coriolis.hpp"
#include "mbgen/dynamics/tree/crba.hpp"
#include "mbgen/dynamics/tree/energy.hpp"
#include "mbgen/dynamics/tree/forward_dynamics.hpp"
#include "mbgen/dynamics/tree/rnea.hpp"
#include "mbgen/dynamics/tree/rnea_derivatives.hpp"

namespace mbgen {

class NumericModel {
 public:
  using Scalar = double;

  explicit NumericModel(const ResolvedModel& resolved)
      : model_(build_model(resolved)), data_(model_) {}

  int nv() const { return model_.nv; }
  const Model& model() const { return model_; }

  void mass_matrix(const double* q, double* M) const { tree::mass_matrix(tree(), ws(), q, M); }
  void gravity(const double* q, double* N) const { tree::gravity(tree(), ws(), q, N); }
  void bias(const double* q, const double* qd, double* b) const {
    tree::bias(tree(), ws(), q, qd, b);
  }
  void coriolis(const double* q, const double* qd, double* C) const {
    tree::coriolis_matrix(tree(), ws(), q, qd, C);
  }
  void coriolis_times(const double* q, const double* qd, const double* v, double* Cv) const {
    tree::coriolis_times(tree(), ws(), q, qd, v, Cv);
  }
  void inverse_dynamics(const double* q, const double* qd, const double* qdd, double* tau) const {
    tree::inverse_dynamics(tree(), ws(), q, qd, qdd, tau);
  }
  void inverse_dynamics_derivatives(const double* q, const double* qd, const double* qdd,
                                    double* dtau_dq, double* dtau_dqd) const {
    tree::inverse_dynamics_derivatives(tree(), ws(), q, qd, qdd, dtau_dq, dtau_dqd, model_.nv);
  }
  void forward_dynamics(const double* q, const double* qd, const double* tau, double* qdd) const {
    tree::forward_dynamics(tree(), ws(), q, qd, tau, qdd);
  }
  void state_jacobians(const double* q, const double* qd, const double* tau, double* dfdx,
                       double* dfdu) const {
    tree::state_jacobians(tree(), ws(), q, qd, tau, dfdx, dfdu);
  }
  void dynamics_terms(const double* q, const double* qd, double* M, double* C, double* N) const {
    mass_matrix(q, M);
    coriolis(q, qd, C);
    gravity(q, N);
  }
  void energy(const double* q, const double* qd, double* kinetic_potential) const {
    kinetic_potential[0] = tree::kinetic_energy(tree(), ws(), q, qd);
    kinetic_potential[1] = tree::potential_energy(tree(), ws(), q);
  }

 private:
  const TreeModel& tree() const { return *model_.tree; }
  TreeWorkspace& ws() const { return *data_.ws; }

  Model model_;
  mutable Data data_;   // the workspace; evaluations are logically const
};

}  // namespace mbgen
