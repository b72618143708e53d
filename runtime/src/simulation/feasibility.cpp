// The torque a desired trajectory needs, against the effort limits (feasibility.hpp).
#include "mbgen/simulation/feasibility.hpp"

#include "mbgen/dynamics/numeric_model.hpp"

#include <fmt/format.h>

#include <cmath>

namespace mbgen::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

Feasibility check_feasibility(const ResolvedModel& model, const Trajectory& trajectory,
                              const Eigen::VectorXd& effort, double horizon, double h) {
  const NumericModel numeric(model);
  const int n = numeric.nv();
  Feasibility f;
  f.required_torque = Eigen::VectorXd::Zero(n);
  f.effort = effort;
  f.horizon = horizon;
  Eigen::VectorXd q(n), qd(n), qdd(n), tau(n);
  const long samples = std::lround(horizon / h);
  for (long k = 0; k <= samples; ++k) {
    trajectory.evaluate(static_cast<double>(k) * h, q.data(), qd.data(), qdd.data());
    numeric.inverse_dynamics(q.data(), qd.data(), qdd.data(), tau.data());
    f.required_torque = f.required_torque.cwiseMax(tau.cwiseAbs());
  }
  for (int i = 0; i < n; ++i) f.feasible = f.feasible && f.required_torque(i) <= effort(i);
  return f;
}

Feasibility check_feasibility(const ResolvedModel& model, const Scenario& scenario,
                              double horizon) {
  const detail::Setup setup = detail::prepare(model, scenario);
  const double h = scenario.control_dt;
  return check_feasibility(model, *scenario.trajectory, setup.effort,
                           horizon > 0.0 ? horizon : feasibility_horizon(*scenario.trajectory, h),
                           h);
}

double feasibility_horizon(const Trajectory& trajectory, double h) {
  const std::optional<TrajectoryTable> table = trajectory.table();
  if (!table) return 2.0;   // a trajectory of another form: the simulator's default run
  double slowest = 0.0;
  for (std::size_t i = 0; i < table->omega.size(); ++i) {
    const double w = std::abs(table->omega[i]);
    if (table->amplitude[i] != 0.0 && w > 0.0 && (slowest == 0.0 || w < slowest)) slowest = w;
  }
  const double period = slowest > 0.0 ? 2 * kPi / slowest : 0.0;
  return std::max(period, table->t_step + h);
}

std::string feasibility_warning(const Feasibility& f, const ResolvedModel& model) {
  std::string out;
  for (int i = 0; i < f.required_torque.size(); ++i) {
    if (f.required_torque(i) <= f.effort(i)) continue;
    out += fmt::format("warning: the trajectory needs {:.3g} N m at joint {} ({}), beyond its "
                       "effort limit of {:.3g} N m: it cannot be followed (lower --amplitude or "
                       "--frequency)\n",
                       f.required_torque(i), i, model.joints[static_cast<std::size_t>(i)].name,
                       f.effort(i));
  }
  return out;
}

}  // namespace mbgen::sim
