// The simulated plant (plant.hpp).
#include "mbgen/simulation/plant.hpp"

#include "mbgen/plant/joint_limits.hpp"
#include "mbgen/plant/rk4.hpp"
#include "mbgen/simulation/trajectory.hpp"

#include <cmath>

namespace mbgen::sim {

SimulatedPlant::SimulatedPlant(const ResolvedModel& model, const detail::Setup& setup,
                               const Scenario& scenario)
    : dynamics_(model), lower_(setup.lower), upper_(setup.upper), dt_(scenario.dt),
      substeps_(setup.substeps), noise_(scenario.seed),
      sigma_(std::sqrt(scenario.noise_variance)) {
  scenario.trajectory->initial_state(q_, qd_);
  apply_limits();
}

void SimulatedPlant::apply_limits() {
  plant::apply_joint_limits(static_cast<int>(q_.size()), lower_.data(), upper_.data(), q_.data(),
                            qd_.data());
}

void SimulatedPlant::disturb(int joint, double delta) {
  q_(joint) += delta;
  apply_limits();
}

void SimulatedPlant::measure(double* y) {
  for (Eigen::Index i = 0; i < q_.size(); ++i)
    y[i] = sigma_ > 0.0 ? q_(i) + sigma_ * noise_.next() : q_(i);
}

void SimulatedPlant::advance(const double* tau) {
  const auto forward_dynamics = [this](const double* q, const double* qd, const double* u,
                                       double* qdd) {
    dynamics_.forward_dynamics(q, qd, u, qdd);
  };
  for (long s = 0; s < substeps_; ++s) {
    plant::rk4_step<kMaxDof>(forward_dynamics, static_cast<int>(q_.size()), dt_, tau,
                             q_.data(), qd_.data());
    apply_limits();
  }
}

}  // namespace mbgen::sim
