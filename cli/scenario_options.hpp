// The options that fix a controller scenario (strategy, estimator, trajectory, sample time,
// gains, limits, EKF covariances), shared by `mbgen simulate` and `mbgen firmware` so that both
// read them the same way and build the same sim::Scenario from them.
#pragma once

#include "cli_common.hpp"

#include "mbgen/simulation/simulation.hpp"

#include <string>

namespace mbgen::cli {

struct ScenarioOptions {
  std::string controller, estimator = "none", trajectory = "step";
  double amplitude = 0.3, frequency = 1.0, phase = 0.0, knee_offset = 0.0;
  CLI::Option* frequency_option = nullptr;   // unset: sim::trajectory_defaults
  CLI::Option* phase_option = nullptr;
  double control_dt = 1e-3;
  CLI::Option* control_dt_option = nullptr;
  double bandwidth = 20.0, damping = 1.0;
  CLI::Option* bandwidth_option = nullptr;   // unset: the noise-aware rule, bandwidth its ceiling
  std::string kp, kd, ki;
  bool no_anti_windup = false, no_limits = false, no_effort_limits = false;
  std::string ekf_q, ekf_r, ekf_preset = "sensor";
  double ekf_bandwidth = 0.0;
};

/// How the two commands differ: simulate requires --controller, has no estimator by default
/// and samples at --dt unless told; firmware defaults to computed torque with the EKF at 1 ms.
struct ScenarioDefaults {
  bool controller_required = true;
  std::string estimator = "none";
  std::string control_dt_help;   // the --control-dt help text
  bool control_dt_shows_default = false;
};

/// --controller, --estimator, --trajectory, --amplitude, --frequency, --phase.
void add_strategy_options(CLI::App& app, ScenarioOptions& o, const ScenarioDefaults& d);
/// --control-dt.
void add_control_dt_option(CLI::App& app, ScenarioOptions& o, const ScenarioDefaults& d);
/// --bandwidth, --damping, --kp, --kd, --ki, --no-anti-windup, --no-limits, --no-effort-limits,
/// --ekf-preset, --ekf-bandwidth, --ekf-q, --ekf-r.
void add_gain_options(CLI::App& app, ScenarioOptions& o);

/// Sets the controller, estimator, gains, limits flags and EKF covariances of `s` from the
/// options (s.control_dt is left to the caller, which knows its default). Throws UsageError.
void apply_controller_options(const ScenarioOptions& o, const ResolvedModel& model,
                              sim::Scenario& s);
/// The trajectory of the options. Throws UsageError.
std::shared_ptr<sim::Trajectory> make_trajectory(const ScenarioOptions& o,
                                                 const ResolvedModel& model);

/// Splits "a,b,c" and parses it, whatever the count.
Eigen::VectorXd parse_numbers(const std::string& option, const std::string& text);

/// A gain: one value k (k I), n values (a diagonal) or n * n values (row-major).
Eigen::MatrixXd parse_gain(const std::string& option, const std::string& text, int n);

/// --disturbance T:JOINT:RAD: at T s the joint (an index or a joint name) is displaced by RAD.
/// Throws UsageError naming the text.
sim::Disturbance parse_disturbance(const std::string& text, const ResolvedModel& model);

}  // namespace mbgen::cli
