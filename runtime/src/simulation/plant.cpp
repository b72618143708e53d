// The numeric plant (plant_interface.hpp): the runtime integrated by the shared RK4 step, the
// software limits after every step and after a disturbance (mbgen/plant/, which the firmware
// folder's host build runs too).
#include "mbgen/simulation/plant_interface.hpp"

#include "mbgen/plant/joint_limits.hpp"
#include "mbgen/plant/rk4.hpp"

namespace mbgen::sim {

namespace {

void keep_within(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, Eigen::VectorXd& q,
                 Eigen::VectorXd& qd) {
  plant::apply_joint_limits(static_cast<int>(q.size()), lower.data(), upper.data(), q.data(),
                            qd.data());
}

}  // namespace

void NumericPlant::start(const detail::Setup& setup, const Scenario& scenario, Eigen::VectorXd& q,
                         Eigen::VectorXd& qd) {
  lower_ = setup.lower;
  upper_ = setup.upper;
  dt_ = scenario.dt;
  substeps_ = setup.substeps;
  keep_within(lower_, upper_, q, qd);
}

void NumericPlant::advance(const double* tau, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  const auto forward_dynamics = [this](const double* a, const double* b, const double* u,
                                       double* qdd) { model_->forward_dynamics(a, b, u, qdd); };
  for (long s = 0; s < substeps_; ++s) {
    plant::rk4_step<kMaxDof>(forward_dynamics, static_cast<int>(q.size()), dt_, tau, q.data(),
                             qd.data());
    keep_within(lower_, upper_, q, qd);
  }
}

void NumericPlant::switch_topology(const ResolvedModel& model, const detail::Setup& setup,
                                   Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  model_ = std::make_unique<NumericModel>(model);
  lower_ = setup.lower;
  upper_ = setup.upper;
  keep_within(lower_, upper_, q, qd);
}

void NumericPlant::displace(int joint, double delta, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  q(joint) += delta;
  keep_within(lower_, upper_, q, qd);
}

}  // namespace mbgen::sim
