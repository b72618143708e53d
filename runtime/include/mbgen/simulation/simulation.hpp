// Closed-loop simulation (host only: Eigen and the STL). The plant is the numeric runtime
// integrated by RK4 at a fixed step (NumericPlant), or another of plant_interface.hpp (MuJoCo,
// docs/plant.md); the controller (mbgen/control/control.hpp, the
// code the firmware runs) samples at its own rate with the plant's torque held in between.
// Conventions (docs/control.md):
// - software joint limits (the model's, else +-45 deg): after every plant step a joint beyond a
//   limit is put back on it and its velocity into the limit is zeroed, so it is held there;
// - effort limits: the controller clamps tau to the model's effort;
// - a disturbance (t, joint, delta) adds delta to the joint's true position at the first
//   controller sample at or after t;
// - measurement noise y = q + N(0, variance), one draw per joint per sample.
// The output formats follow docs/simulation-output.md (output.hpp).
#pragma once

#include "mbgen/control/control.hpp"
#include "mbgen/plant/gaussian_noise.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/controller_setup.hpp"
#include "mbgen/simulation/feasibility.hpp"
#include "mbgen/simulation/output.hpp"
#include "mbgen/simulation/plant_interface.hpp"
#include "mbgen/simulation/scenario.hpp"
#include "mbgen/simulation/trajectory.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Core>

#include <cmath>
#include <memory>
#include <optional>
#include <vector>

namespace mbgen::sim {

struct SimulationResult {
  std::vector<std::string> joint_names;
  std::vector<double> t;                                    // controller samples
  Eigen::MatrixXd q_des, qd_des, q, qd, y, q_est, qd_est, tau;   // samples x n
  Eigen::VectorXd lower, upper, effort;                     // limits used (+-inf for none)
  Eigen::MatrixXd Kp, Kd, Ki, K;                            // gains used
  std::optional<LocalDesign> local;                         // local stabilization's design
  std::vector<Disturbance> disturbances_applied;            // with t the sample time
  bool diverged = false;     // the plant state became non-finite; the run stopped there
  Feasibility feasibility;   // the trajectory's torque over the run against the effort limits
  int dof() const { return static_cast<int>(q.cols()); }
  int samples() const { return static_cast<int>(t.size()); }
};

/// Runs the scenario on its plant (the numeric runtime unless scenario.plant) with
/// `controller_model` inside the controller (NumericModel, CompiledModel, or any model of
/// control/model_interface.hpp in double). Throws ScenarioError for a bad scenario.
template <typename ControllerModel>
SimulationResult simulate(const ResolvedModel& model, const ControllerModel& controller_model,
                          const Scenario& scenario) {
  using ControlType = control::Control<ControllerModel, kMaxDof, double>;
  const detail::Setup setup = detail::prepare(model, scenario);
  const int n = setup.n;
  const ControllerSetup config = controller_setup(model, controller_model, scenario);
  std::unique_ptr<NumericPlant> numeric_plant;
  if (!scenario.plant) numeric_plant = std::make_unique<NumericPlant>(model);
  Plant& plant = scenario.plant ? *scenario.plant : *numeric_plant;

  SimulationResult r;
  for (const ResolvedJoint& joint : model.joints) r.joint_names.push_back(joint.name);
  r.lower = setup.lower;
  r.upper = setup.upper;
  r.effort = setup.effort;
  r.feasibility = check_feasibility(model, *scenario.trajectory, setup.effort, scenario.duration,
                                    scenario.control_dt);

  auto controller = std::make_unique<ControlType>();
  if (!configure_controller(*controller, controller_model, config))
    throw ScenarioError("the controller cannot be set up for this model (too many joints?)");
  r.Kp = config.Kp;
  r.Kd = config.Kd;
  r.Ki = config.Ki;
  r.K = config.K;
  r.local = config.local;

  const long rows = setup.samples + 1;
  for (Eigen::MatrixXd* m : {&r.q_des, &r.qd_des, &r.q, &r.qd, &r.y, &r.q_est, &r.qd_est, &r.tau})
    m->setZero(rows, n);
  r.t.reserve(static_cast<std::size_t>(rows));

  Eigen::VectorXd q(n), qd(n), q_d(n), qd_d(n), qdd_d(n), y(n), tau(n);
  scenario.trajectory->initial_state(q, qd);
  plant.start(setup, scenario, q, qd);
  std::vector<bool> applied(scenario.disturbances.size(), false);
  mbgen::plant::GaussianNoise noise(scenario.seed);
  const double sigma = std::sqrt(scenario.noise_variance);
  for (long k = 0; k < rows; ++k) {
    const double t = static_cast<double>(k) * scenario.control_dt;
    for (std::size_t d = 0; d < scenario.disturbances.size(); ++d) {
      const Disturbance& dist = scenario.disturbances[d];
      if (applied[d] || dist.t > t + 1e-9 * scenario.control_dt) continue;
      applied[d] = true;
      plant.displace(dist.joint, dist.delta, q, qd);
      r.disturbances_applied.push_back({t, dist.joint, dist.delta});
    }
    scenario.trajectory->evaluate(t, q_d.data(), qd_d.data(), qdd_d.data());
    for (int i = 0; i < n; ++i) y(i) = sigma > 0.0 ? q(i) + sigma * noise.next() : q(i);
    controller->step(q_d.data(), qd_d.data(), qdd_d.data(), y.data(), tau.data());

    r.t.push_back(t);
    r.q_des.row(k) = q_d;
    r.qd_des.row(k) = qd_d;
    r.q.row(k) = q;
    r.qd.row(k) = qd;
    r.y.row(k) = y;
    r.q_est.row(k) = Eigen::Map<const Eigen::VectorXd>(controller->q(), n);
    r.qd_est.row(k) = Eigen::Map<const Eigen::VectorXd>(controller->qd(), n);
    r.tau.row(k) = tau;
    plant.sample(t);
    if (k + 1 == rows) break;
    plant.advance(tau.data(), q, qd);
    if (!q.allFinite() || !qd.allFinite() || !tau.allFinite()) {
      r.diverged = true;
      const long kept = k + 1;
      for (Eigen::MatrixXd* m :
           {&r.q_des, &r.qd_des, &r.q, &r.qd, &r.y, &r.q_est, &r.qd_est, &r.tau})
        m->conservativeResize(kept, n);
      break;
    }
  }
  return r;
}

/// The same with the numeric runtime as the controller's model too.
SimulationResult simulate(const ResolvedModel& model, const Scenario& scenario);
}  // namespace mbgen::sim
