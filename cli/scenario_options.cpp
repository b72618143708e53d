// The scenario options of `mbgen simulate` and `mbgen firmware` (scenario_options.hpp).
#include "scenario_options.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>

namespace mbgen::cli {

Eigen::VectorXd parse_numbers(const std::string& option, const std::string& text) {
  int count = 1;
  for (char c : text) count += c == ',' ? 1 : 0;
  return parse_vector(option, text, count);
}

Eigen::MatrixXd parse_gain(const std::string& option, const std::string& text, int n) {
  const Eigen::VectorXd v = parse_numbers(option, text);
  if (v.size() == 1) return v(0) * Eigen::MatrixXd::Identity(n, n);
  if (v.size() == n) return v.asDiagonal();
  if (v.size() == static_cast<Eigen::Index>(n) * n) {
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                          Eigen::RowMajor>>(v.data(), n, n);
  }
  throw UsageError(fmt::format("{}: expected 1 value (times the identity), {} (a diagonal) or {} "
                               "(the matrix, row by row), got {}",
                               option, n, n * n, v.size()));
}

void add_strategy_options(CLI::App& app, ScenarioOptions& o, const ScenarioDefaults& d) {
  CLI::Option* controller = app.add_option("--controller", o.controller, "The control strategy");
  if (d.controller_required) {
    controller->required();
  } else {
    o.controller = "computed-torque";
    controller->capture_default_str();
  }
  controller->check(CLI::IsMember(strategy_names()));
  o.estimator = d.estimator;
  app.add_option("--estimator", o.estimator, "none (the measured angles and their backward "
                                             "difference) or ekf")
      ->check(CLI::IsMember(estimator_names()))
      ->capture_default_str();
  app.add_option("--trajectory", o.trajectory, "step, sine (a wave along the joints) or gait "
                                               "(legged organisms)")
      ->check(CLI::IsMember({"step", "sine", "gait"}))
      ->capture_default_str();
  for (const char* name : {"--amplitude", "--phase", "--knee-offset", "--kp", "--kd", "--ki"})
    number_list_options().insert(name);
  app.add_option("--amplitude", o.amplitude, "Amplitude (rad): the step's size, the sine's "
                                             "and the gait's amplitude")
      ->check(finite_number())
      ->capture_default_str();
  o.frequency_option =
      app.add_option("--frequency", o.frequency, "Frequency of sine and gait (Hz); default 0.25 "
                                                 "for the sine, 1 for the gait")
          ->check(positive_number());
  app.add_option("--knee-offset", o.knee_offset,
                 "Gait: press every knee down by this angle (rad), so that on the ground the legs "
                 "carry the torso (the knees' operating point)")
      ->capture_default_str();
  o.phase_option = app.add_option(
      "--phase", o.phase, "Phase (rad): between neighbouring joints of the sine (default pi/4), "
                          "between a leg's hip and knee in the gait (default pi/2)")
      ->check(finite_number());
}

void add_control_dt_option(CLI::App& app, ScenarioOptions& o, const ScenarioDefaults& d) {
  o.control_dt_option = app.add_option("--control-dt", o.control_dt, d.control_dt_help);
  if (d.control_dt_shows_default) o.control_dt_option->capture_default_str();
}

void add_gain_options(CLI::App& app, ScenarioOptions& o) {
  o.bandwidth_option =
      app.add_option("--bandwidth", o.bandwidth,
                     "Closed-loop bandwidth (rad/s) from which the default gains come. Unset: "
                     "with the EKF (sensor preset), noise and no gains or covariances given, the "
                     "largest bandwidth up to 20 whose predicted torque noise (4 sigma) takes at "
                     "most half of each joint's effort margin (docs/control.md); 20 otherwise. "
                     "Given: used as it is");
  app.add_option("--damping", o.damping, "Damping ratio of the default gains")
      ->capture_default_str();
  app.add_option("--kp", o.kp, "Proportional gain: k, n diagonal values or n*n values")
      ->type_name("K1,..");
  app.add_option("--kd", o.kd, "Derivative gain, as --kp")->type_name("K1,..");
  app.add_option("--ki", o.ki, "Integral gain (pid), as --kp")->type_name("K1,..");
  app.add_flag("--no-anti-windup", o.no_anti_windup, "Let PID's integral grow while a joint "
                                                     "is held at a limit or saturates");
  app.add_flag("--no-limits", o.no_limits, "No software joint limits");
  app.add_flag("--no-effort-limits", o.no_effort_limits, "No actuator effort limits");
  app.add_option("--ekf-preset", o.ekf_preset,
                 "The EKF's covariances: sensor (R = the sensors' noise variance, Q from the "
                 "filter's bandwidth) or original (the original experiments' Q = 0.1,0.0001, "
                 "R = 1)")
      ->check(CLI::IsMember({"sensor", "original"}))
      ->capture_default_str();
  app.add_option("--ekf-bandwidth", o.ekf_bandwidth,
                 "The EKF's bandwidth (rad/s) from which the sensor preset's Q comes; default "
                 "the gains' bandwidth (--bandwidth, or the noise-aware one without it)")
      ->type_name("W");
  app.add_option("--ekf-q", o.ekf_q, "The EKF's process noise (and P0) instead of the preset's: "
                                     "angle,velocity variances per sample")
      ->type_name("QA,QV");
  app.add_option("--ekf-r", o.ekf_r, "The EKF's measurement noise variance instead of the "
                                     "preset's")
      ->type_name("R");
}

namespace {

// A gain or covariance the chosen controller or estimator does not use would be silently
// ignored: refuse it instead.
void refuse_options_that_do_not_apply(const ScenarioOptions& o, const sim::Scenario& s) {
  if (!o.ki.empty() && s.controller != control::kPid)
    throw UsageError("--ki applies to --controller pid only");
  if ((!o.ekf_q.empty() || !o.ekf_r.empty()) && s.estimator != control::kEkfEstimator)
    throw UsageError("--ekf-q and --ekf-r apply to --estimator ekf only");
}

}  // namespace

void apply_controller_options(const ScenarioOptions& o, const ResolvedModel& model,
                              sim::Scenario& s) {
  const int n = model.nv();
  s.controller = parse_strategy("--controller", o.controller);
  s.estimator = parse_estimator("--estimator", o.estimator);
  refuse_options_that_do_not_apply(o, s);
  if (!(o.bandwidth > 0.0)) throw UsageError("--bandwidth must be positive");
  if (!(o.damping > 0.0)) throw UsageError("--damping must be positive");
  s.bandwidth = o.bandwidth;
  s.noise_aware_bandwidth = o.bandwidth_option && o.bandwidth_option->count() == 0;
  s.damping = o.damping;
  if (!o.kp.empty()) s.Kp = parse_gain("--kp", o.kp, n);
  if (!o.kd.empty()) s.Kd = parse_gain("--kd", o.kd, n);
  if (!o.ki.empty()) s.Ki = parse_gain("--ki", o.ki, n);
  s.anti_windup = !o.no_anti_windup;
  s.joint_limits = !o.no_limits;
  s.effort_limits = !o.no_effort_limits;
  s.ekf_preset = *sim::parse_ekf_preset(o.ekf_preset);
  if (!(o.ekf_bandwidth >= 0.0) || !std::isfinite(o.ekf_bandwidth))
    throw UsageError("--ekf-bandwidth must be positive");
  s.ekf_bandwidth = o.ekf_bandwidth;
  if (!o.ekf_q.empty()) {
    const Eigen::VectorXd v =
        parse_vector("--ekf-q", o.ekf_q, 2, "the angle's and the velocity's variance");
    if ((v.array() < 0.0).any()) throw UsageError("--ekf-q: variances must be >= 0");
    Eigen::VectorXd d(2 * n);
    d << Eigen::VectorXd::Constant(n, v(0)), Eigen::VectorXd::Constant(n, v(1));
    s.ekf_Q = d.asDiagonal();
    s.ekf_P0 = s.ekf_Q;
  }
  if (!o.ekf_r.empty()) {
    const double r = parse_vector("--ekf-r", o.ekf_r, 1, "the sensor's variance")(0);
    if (!(r > 0.0)) throw UsageError("--ekf-r: the variance must be positive");
    s.ekf_R = r * Eigen::MatrixXd::Identity(n, n);
  }
}

std::shared_ptr<sim::Trajectory> make_trajectory(const ScenarioOptions& o,
                                                 const ResolvedModel& model) {
  const int n = model.nv();
  if (!std::isfinite(o.knee_offset))
    throw UsageError("--knee-offset must be a finite angle (rad)");
  if (o.knee_offset != 0.0 && o.trajectory != "gait")
    throw UsageError("--knee-offset shapes the gait trajectory; --trajectory is " + o.trajectory);
  if (o.trajectory == "step") return sim::step_trajectory(n, o.amplitude);
  const sim::TrajectoryDefaults d = sim::trajectory_defaults(o.trajectory);
  const double frequency = o.frequency_option->count() > 0 ? o.frequency : d.frequency;
  const double phase = o.phase_option->count() > 0 ? o.phase : d.phase;
  if (o.trajectory == "sine") return sim::sine_trajectory(n, o.amplitude, frequency, phase);
  try {
    return sim::gait_trajectory(model, o.amplitude, frequency, phase, o.knee_offset);
  } catch (const sim::ScenarioError& e) {
    throw UsageError(e.what());
  }
}

// "t:joint:rad"; the joint by index or by name (its module id). An index is at most 9 digits
// (std::stoi's range) before it is compared with the model's size.
sim::Disturbance parse_disturbance(const std::string& text, const ResolvedModel& model) {
  const auto first = text.find(':');
  const auto second = first == std::string::npos ? first : text.find(':', first + 1);
  if (second == std::string::npos || text.find(':', second + 1) != std::string::npos) {
    throw UsageError(fmt::format("--disturbance: \"{}\" is not t:joint:rad (e.g. 0.55:0:-0.15)",
                                 text));
  }
  sim::Disturbance d;
  d.t = parse_vector("--disturbance (time)", text.substr(0, first), 1)(0);
  d.delta = parse_vector("--disturbance (size)", text.substr(second + 1), 1)(0);
  const std::string joint = text.substr(first + 1, second - first - 1);
  bool digits = !joint.empty();
  for (char c : joint) digits = digits && std::isdigit(static_cast<unsigned char>(c));
  d.joint = -1;
  if (digits) {
    if (joint.size() <= 9) d.joint = std::stoi(joint);
  } else {
    for (const ResolvedJoint& j : model.joints)
      if (j.name == joint) d.joint = j.index;
  }
  if (d.joint < 0 || d.joint >= model.nv()) {
    throw UsageError(fmt::format("--disturbance: \"{}\": no joint \"{}\" (give an index 0..{} or "
                                 "a joint name of `mbgen describe`)",
                                 text, joint, model.nv() - 1));
  }
  return d;
}

}  // namespace mbgen::cli
