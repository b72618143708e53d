// The checks that make a scenario runnable.
#include "mbgen/simulation/scenario.hpp"

#include "mbgen/control/shape_design.hpp"
#include "mbgen/dynamics/model.hpp"   // tree_joint_specs
#include "mbgen/simulation/trajectory.hpp"

#include <fmt/format.h>

#include <cmath>

namespace mbgen::sim {


const char* to_string(EkfPreset preset) {
  return preset == EkfPreset::Original ? "original" : "sensor";
}

std::optional<EkfPreset> parse_ekf_preset(const std::string& name) {
  if (name == "sensor") return EkfPreset::Sensor;
  if (name == "original") return EkfPreset::Original;
  return std::nullopt;
}

namespace detail {

namespace {

// Duration, plant step and sample time: positive, commensurate, and within the work and memory
// limits of scenario.hpp, checked in floating point before anything is rounded to a count.
void check_time_steps(const Scenario& scenario, int n, Setup& s) {
  if (!(scenario.duration > 0.0) || !std::isfinite(scenario.duration))
    throw ScenarioError("the duration must be a positive number of seconds");
  if (!(scenario.dt > 0.0) || !std::isfinite(scenario.dt) || !(scenario.control_dt > 0.0) ||
      !std::isfinite(scenario.control_dt))
    throw ScenarioError("the time steps must be positive numbers of seconds");
  const double samples = scenario.duration / scenario.control_dt;
  const double substeps = scenario.control_dt / scenario.dt;
  if (samples < 0.5)
    throw ScenarioError(fmt::format("the duration {} s is shorter than one controller sample "
                                    "({} s)", scenario.duration, scenario.control_dt));
  if (samples * substeps > kMaxPlantSteps)
    throw ScenarioError(fmt::format(
        "the run needs {:.3g} plant steps (duration / dt), more than the limit of {:.0e}: "
        "lengthen dt or shorten the duration", samples * substeps, kMaxPlantSteps));
  if ((samples + 1) * n > kMaxRecordedValues)
    throw ScenarioError(fmt::format(
        "the run records {:.3g} samples of {} joints, more than the limit of {:.0e} values: "
        "lengthen the controller sample time or shorten the duration", samples + 1, n,
        kMaxRecordedValues));
  s.substeps = std::lround(substeps);
  if (s.substeps < 1 || std::abs(substeps - static_cast<double>(s.substeps)) > 1e-9 * substeps)
    throw ScenarioError("the control sample time must be an integer multiple of the plant step");
  s.samples = std::lround(samples);
}

}  // namespace

Setup prepare(const ResolvedModel& model, const Scenario& scenario) {
  Setup s;
  s.n = model.nv();
  const int n = s.n;
  if (n < 1) throw ScenarioError("the model has no joints to control");
  if (n > kMaxDof)
    throw ScenarioError("the simulator's controller holds at most " + std::to_string(kMaxDof) +
                        " joints; the model has " + std::to_string(n));
  if (!scenario.trajectory) throw ScenarioError("no trajectory");
  if (scenario.trajectory->dof() != n) throw ScenarioError("the trajectory has the wrong size");
  check_time_steps(scenario, n, s);
  if (!(scenario.noise_variance >= 0.0) || !std::isfinite(scenario.noise_variance))
    throw ScenarioError("the noise variance must be a non-negative number");
  if (!(scenario.ekf_bandwidth >= 0.0) || !std::isfinite(scenario.ekf_bandwidth))
    throw ScenarioError("the EKF's bandwidth must be a non-negative number");
  for (const Disturbance& d : scenario.disturbances) {
    if (d.joint < 0 || d.joint >= n)
      throw ScenarioError("disturbance joint " + std::to_string(d.joint) + " is not in 0.." +
                          std::to_string(n - 1));
    if (!std::isfinite(d.t) || !std::isfinite(d.delta))
      throw ScenarioError("a disturbance has a non-finite time or size");
    if (d.t > scenario.duration)
      throw ScenarioError(fmt::format("the disturbance at t = {} s comes after the end of the run "
                                      "(duration {} s)", d.t, scenario.duration));
  }
  // The model's limits by the rule the firmware applies to a new shape too
  // (control::joint_limits: +-45 deg where the model gives none).
  s.lower.resize(n);
  s.upper.resize(n);
  s.effort.resize(n);
  control::DesignSettings limits{};
  limits.joint_limits = scenario.joint_limits;
  limits.effort_limits = scenario.effort_limits;
  const std::vector<tree::JointSpec> joints = tree_joint_specs(model);
  for (int i = 0; i < n; ++i)
    control::joint_limits(joints[static_cast<std::size_t>(i)], limits, s.lower(i), s.upper(i),
                          s.effort(i));
  auto override_vector = [n](const Eigen::VectorXd& user, const char* what, Eigen::VectorXd& to) {
    if (user.size() == 0) return;
    if (user.size() != n) throw ScenarioError(std::string(what) + " has the wrong size");
    to = user;
  };
  if (scenario.joint_limits) {
    override_vector(scenario.lower, "the lower limit", s.lower);
    override_vector(scenario.upper, "the upper limit", s.upper);
  }
  if (scenario.effort_limits) override_vector(scenario.effort, "the effort limit", s.effort);
  return s;
}
void copy_covariance(const Eigen::MatrixXd& from, int size, const char* what, double* to) {
  if (from.rows() != size || from.cols() != size)
    throw ScenarioError(std::string(what) + " must be " + std::to_string(size) + " x " +
                        std::to_string(size));
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Map<RowMajor>(to, size, size) = from;
}
}  // namespace detail

}  // namespace mbgen::sim
