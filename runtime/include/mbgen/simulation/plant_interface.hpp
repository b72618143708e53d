// What the closed loop needs of a plant (docs/plant.md): start at a joint state, hold a torque
// for one controller sample, take a disturbance, and say what else it saw. The numeric runtime
// integrated by RK4 (NumericPlant, the default) is one; MuJoCo (plant/, mbgen_plant_mujoco) is
// the other. Either way the controller sees the joints only, in the order of q.
#pragma once

#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/scenario.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>

namespace mbgen::sim {

class Plant {
 public:
  virtual ~Plant() = default;
  /// Starts a run at joints (q, qd) under the run's limits and steps (detail::prepare); q, qd
  /// are read back (the plant may keep them within its limits).
  virtual void start(const detail::Setup& setup, const Scenario& scenario, Eigen::VectorXd& q,
                     Eigen::VectorXd& qd) = 0;
  /// Holds tau (n entries) for one controller sample, setup.substeps plant steps; q, qd: the
  /// joints after it.
  virtual void advance(const double* tau, Eigen::VectorXd& q, Eigen::VectorXd& qd) = 0;
  /// Adds delta to a joint's true position (a disturbance); q, qd read back.
  virtual void displace(int joint, double delta, Eigen::VectorXd& q, Eigen::VectorXd& qd) = 0;
  /// A reconfiguration (docs/reconfiguration.md): the plant becomes `model` under the new
  /// topology's limits (setup), at the joints (q, qd) that carry_plant_state gave; q, qd read
  /// back. A plant that cannot change its topology during a run refuses (ScenarioError).
  virtual void switch_topology(const ResolvedModel& /*model*/, const detail::Setup& /*setup*/,
                               Eigen::VectorXd& /*q*/, Eigen::VectorXd& /*qd*/) {
    throw ScenarioError("this plant cannot change its topology during a run (the numeric plant "
                        "can)");
  }
  /// Called at every controller sample, t in s, after the joints were read.
  virtual void sample(double /*t*/) {}
  /// Members the JSON summary adds after its own (docs/simulation-output.md), each line
  /// ",\n  \"key\": value"; and lines the table adds. Empty for the numeric plant.
  virtual std::string json_members() const { return ""; }
  virtual std::string summary() const { return ""; }
};

/// The numeric runtime integrated by RK4 at scenario.dt, software limits kept after every step
/// (plant.hpp): the controller's own equations, a fixed base, no ground.
class NumericPlant : public Plant {
 public:
  explicit NumericPlant(const ResolvedModel& model)
      : model_(std::make_unique<NumericModel>(model)) {}
  void start(const detail::Setup& setup, const Scenario& scenario, Eigen::VectorXd& q,
             Eigen::VectorXd& qd) override;
  void advance(const double* tau, Eigen::VectorXd& q, Eigen::VectorXd& qd) override;
  void displace(int joint, double delta, Eigen::VectorXd& q, Eigen::VectorXd& qd) override;
  void switch_topology(const ResolvedModel& model, const detail::Setup& setup, Eigen::VectorXd& q,
                       Eigen::VectorXd& qd) override;

 private:
  std::unique_ptr<NumericModel> model_;
  Eigen::VectorXd lower_, upper_;
  double dt_ = 1e-3;
  long substeps_ = 1;
};

}  // namespace mbgen::sim
