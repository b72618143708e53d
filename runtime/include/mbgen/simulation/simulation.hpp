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
// - reconfigurations (docs/reconfiguration.md): at the first sample at or after an event's t the
//   plant, the controller (Control::reconfigure) and the trajectory switch to the new topology.
// The output formats follow docs/simulation-output.md (output.hpp).
#pragma once

#include "mbgen/control/control.hpp"
#include "mbgen/plant/gaussian_noise.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/controller_setup.hpp"
#include "mbgen/simulation/feasibility.hpp"
#include "mbgen/simulation/output.hpp"
#include "mbgen/simulation/plant_interface.hpp"
#include "mbgen/simulation/reconfiguration.hpp"
#include "mbgen/simulation/scenario.hpp"
#include "mbgen/simulation/trajectory.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Core>

#include <cmath>
#include <memory>
#include <optional>
#include <vector>

namespace mbgen::sim {

/// A reconfiguration as it happened (docs/reconfiguration.md).
struct ReconfigurationRecord {
  double t = 0.0;          // s: the controller sample at which it took effect
  long sample = 0;         // its row
  std::string from, to;    // topology names
  std::string model;       // the controller's model from then on: "numeric" or "generated"
  int dof_before = 0, dof_after = 0;
  double bandwidth = 0.0, ekf_bandwidth = 0.0;   // rad/s: the new topology's design
  std::vector<int> persisting;   // the columns of the joints that persist, in the new order
};

struct SimulationResult {
  // One column per joint that ever exists (without reconfigurations: the model's joints in
  // the order of q; with them, new joints appended as they first dock, named by module id).
  std::vector<std::string> joint_names;
  std::vector<double> t;                                    // controller samples
  // samples x columns; NaN where a joint is absent (it has not docked yet, or undocked).
  Eigen::MatrixXd q_des, qd_des, q, qd, y, q_est, qd_est, tau;
  Eigen::VectorXd lower, upper, effort;                     // limits used (+-inf for none)
  Eigen::MatrixXd Kp, Kd, Ki, K;                            // gains used (the first topology's)
  double bandwidth = 0.0, ekf_bandwidth = 0.0;   // rad/s: their design (ControllerSetup's)
  // The load rule's per-joint bandwidths (rad/s) where it applied (ControllerSetup::load_rule),
  // else empty.
  std::vector<double> joint_bandwidth;
  std::optional<LocalDesign> local;                         // local stabilization's design
  std::vector<Disturbance> disturbances_applied;            // with t the sample time
  std::vector<ReconfigurationRecord> reconfigurations;
  bool diverged = false;     // the plant state became non-finite; the run stopped there
  Feasibility feasibility;   // the trajectory's torque over the run against the effort limits
  int dof() const { return static_cast<int>(q.cols()); }
  int samples() const { return static_cast<int>(t.size()); }
};

/// Runs the scenario on its plant (the numeric runtime unless scenario.plant) with
/// `controller_model` inside the controller (any model of control/model_interface.hpp in
/// double behind a handle), switching topology at scenario.reconfigurations. Throws
/// ScenarioError for a bad scenario.
SimulationResult simulate(const ResolvedModel& model,
                          const control::ModelRef<double>& controller_model,
                          const Scenario& scenario);

/// The same for a model of any type (NumericModel, CompiledModel, a generated wrapper).
template <typename ControllerModel>
SimulationResult simulate(const ResolvedModel& model, const ControllerModel& controller_model,
                          const Scenario& scenario) {
  return simulate(model, control::ModelRef<double>(controller_model), scenario);
}

/// The same with the numeric runtime as the controller's model too.
SimulationResult simulate(const ResolvedModel& model, const Scenario& scenario);
}  // namespace mbgen::sim
