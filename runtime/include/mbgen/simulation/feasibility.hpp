// Can the actuators give what the desired trajectory asks? The torque it needs is the inverse
// dynamics along it, tau(t) = M(q_d) q''_d + C(q_d, q'_d) q'_d + N(q_d): if a joint's largest
// |tau| exceeds its effort limit, no controller can follow the trajectory, and the feedback
// that should correct errors saturates first (docs/control.md). Checked before every run, by
// `mbgen firmware` and by `mbgen profile`.
#pragma once

#include "mbgen/simulation/scenario.hpp"
#include "mbgen/simulation/trajectory.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Core>

#include <string>

namespace mbgen::sim {

struct Feasibility {
  Eigen::VectorXd required_torque;   // per joint, the largest |tau| along the trajectory
  Eigen::VectorXd effort;            // the effort limits it was held against (inf: none)
  bool feasible = true;              // every joint's required_torque <= its effort
  double horizon = 0.0;              // s, the time checked (from t = 0)
};

/// The trajectory's inverse dynamics at t = 0, h, 2h, ... up to `horizon` (s), against the
/// effort limits (n entries; +inf for none).
Feasibility check_feasibility(const ResolvedModel& model, const Trajectory& trajectory,
                              const Eigen::VectorXd& effort, double horizon, double h);

/// The scenario's trajectory against its effort limits (the model's unless the scenario sets
/// them), up to `horizon` at the control sample time; a horizon <= 0 checks
/// feasibility_horizon. Throws ScenarioError for a bad scenario.
Feasibility check_feasibility(const ResolvedModel& model, const Scenario& scenario,
                              double horizon = 0.0);

/// The time a check must cover when no run length is given (the firmware, the profile): one
/// period of a periodic trajectory (its slowest joint's), else up to just after the step.
double feasibility_horizon(const Trajectory& trajectory, double h);

/// The warning for an infeasible trajectory, one line per joint beyond its limit, naming the
/// joints (empty when feasible).
std::string feasibility_warning(const Feasibility& f, const ResolvedModel& model);

}  // namespace mbgen::sim
