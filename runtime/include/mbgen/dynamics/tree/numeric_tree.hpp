// The tree algorithms behind the model interface that generated models offer
// (control/model_interface.hpp, templates/model/model.hpp.in): one Model and its Workspace, so
// that the controllers and the estimator run on a model built at run time, on the host
// (mbgen::NumericModel) or on a module. Arrays are raw pointers of nv() entries, matrices
// row-major. Evaluations allocate nothing. C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_NUMERIC_TREE_HPP
#define MBGEN_DYNAMICS_TREE_NUMERIC_TREE_HPP

#include "mbgen/dynamics/tree/coriolis.hpp"
#include "mbgen/dynamics/tree/crba.hpp"
#include "mbgen/dynamics/tree/energy.hpp"
#include "mbgen/dynamics/tree/forward_dynamics.hpp"
#include "mbgen/dynamics/tree/rnea.hpp"
#include "mbgen/dynamics/tree/rnea_derivatives.hpp"

namespace mbgen {
namespace tree {

template <typename Scalar_, int Capacity>
class NumericTree {
 public:
  typedef Scalar_ Scalar;
  typedef tree::Model<Scalar, Capacity> Model;
  typedef tree::Workspace<Scalar, Capacity> Workspace;

  /// Builds the model (model.hpp); until it succeeds nv() is 0.
  BuildStatus build(const JointSpec* joints, int count, const double gravity[3]) {
    return build_model(joints, count, gravity, model_);
  }

  int nv() const { return model_.n; }
  const Model& model() const { return model_; }

  void mass_matrix(const Scalar* q, Scalar* M) const { tree::mass_matrix(model_, ws_, q, M); }
  void gravity(const Scalar* q, Scalar* N) const { tree::gravity(model_, ws_, q, N); }
  void bias(const Scalar* q, const Scalar* qd, Scalar* b) const {
    tree::bias(model_, ws_, q, qd, b);
  }
  void coriolis(const Scalar* q, const Scalar* qd, Scalar* C) const {
    coriolis_matrix(model_, ws_, q, qd, C);
  }
  void coriolis_times(const Scalar* q, const Scalar* qd, const Scalar* v, Scalar* Cv) const {
    tree::coriolis_times(model_, ws_, q, qd, v, Cv);
  }
  void inverse_dynamics(const Scalar* q, const Scalar* qd, const Scalar* qdd,
                        Scalar* tau) const {
    tree::inverse_dynamics(model_, ws_, q, qd, qdd, tau);
  }
  void inverse_dynamics_derivatives(const Scalar* q, const Scalar* qd, const Scalar* qdd,
                                    Scalar* dtau_dq, Scalar* dtau_dqd) const {
    tree::inverse_dynamics_derivatives(model_, ws_, q, qd, qdd, dtau_dq, dtau_dqd, model_.n);
  }
  void forward_dynamics(const Scalar* q, const Scalar* qd, const Scalar* tau,
                        Scalar* qdd) const {
    tree::forward_dynamics(model_, ws_, q, qd, tau, qdd);
  }
  void state_jacobians(const Scalar* q, const Scalar* qd, const Scalar* tau, Scalar* dfdx,
                       Scalar* dfdu) const {
    tree::state_jacobians(model_, ws_, q, qd, tau, dfdx, dfdu);
  }
  void dynamics_terms(const Scalar* q, const Scalar* qd, Scalar* M, Scalar* C,
                      Scalar* N) const {
    mass_matrix(q, M);
    coriolis(q, qd, C);
    gravity(q, N);
  }
  void energy(const Scalar* q, const Scalar* qd, Scalar* kinetic_potential) const {
    kinetic_potential[0] = kinetic_energy(model_, ws_, q, qd);
    kinetic_potential[1] = potential_energy(model_, ws_, q);
  }

 private:
  Model model_;
  mutable Workspace ws_;   // evaluations are logically const
};

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_NUMERIC_TREE_HPP
