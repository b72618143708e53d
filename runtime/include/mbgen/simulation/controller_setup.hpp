// The controller's configuration for a scenario (limits, gains, local design, EKF covariances),
// computed once for `mbgen simulate`, `mbgen firmware` and `mbgen profile`, and set on a
// control::Control by configure_controller.
#pragma once

#include "mbgen/control/control.hpp"
#include "mbgen/control/ekf_covariances.hpp"
#include "mbgen/control/ekf_dense.hpp"
#include "mbgen/control/load_rule.hpp"
#include "mbgen/design/control_design.hpp"
#include "mbgen/simulation/scenario.hpp"
#include "mbgen/simulation/trajectory.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <vector>

namespace mbgen::sim {

/// The controller's whole configuration for a scenario, as numbers: what `mbgen simulate` sets
/// on its control::Control and what `mbgen firmware` bakes into mbgen_config.hpp, computed by
/// this one function for both.
struct ControllerSetup {
  int n = 0;
  control::StrategyKind strategy = control::kComputedTorque;
  control::EstimatorKind estimator = control::kNoEstimator;
  double h = 1e-3;                          // sample time (s)
  // The default gains' bandwidth (the scenario's, or the noise-aware rule's choice) and the
  // EKF's (rad/s), both as designed: the JSON's `bandwidth` and `ekf_bandwidth`.
  double bandwidth = 20.0, ekf_bandwidth = 20.0;
  // Where the load rule applies (Scenario::unmodelled_loads, a law it covers): each joint's
  // choice (control::load_rule_joint), from which the default gains and the sensor preset's Q
  // come unless the scenario gives them; empty otherwise.
  std::vector<control::LoadRuleJoint> load_rule;
  Eigen::VectorXd lower, upper, effort;     // +-HUGE_VAL for none
  bool anti_windup = true;
  Eigen::MatrixXd Kp, Kd, Ki;               // n x n
  Eigen::MatrixXd K;                        // n x 2n (local stabilization, else zero)
  Eigen::VectorXd u_s;                      // n (local stabilization, else zero)
  std::optional<LocalDesign> local;         // local stabilization's design
  // The plant's initial state (the trajectory's, inside the software limits): the controller's
  // first estimate (Control::set_initial_state).
  Eigen::VectorXd q0, qd0;
  // The EKF's covariances as the filter takes them: Q = W Q W^T and P0 (2n x 2n), R = V R V^T
  // (n x n, diagonal), from ekf_covariances unless the scenario gives them.
  Eigen::MatrixXd Q, P0, R;
  // The EKF's components (Ekf::set_coupling): joints that never couple through the dynamics
  // (subtrees that meet only at the fixed base) and that Q and P0 do not couple either.
  std::vector<int> coupling;
};

/// The filter's bandwidth ratio and least sensor variance (control/ekf_covariances.hpp).
using control::kEkfBandwidthRatio;
using control::kMinSensorVariance;

struct EkfCovariances {
  Eigen::MatrixXd Q, P0, R;   // 2n x 2n, 2n x 2n, n x n
};

/// The EKF's covariances for n joints and sample time h (docs/control.md):
/// - Original: the original experiments' Q = diag(0.1 per angle, 1e-4 per velocity), P0 = Q,
///   R = I (control/ekf.hpp's Ekf::init);
/// - Sensor: R = the sensors' noise variance (at least kMinSensorVariance); per joint Q is the
///   white-noise-acceleration model q [h^3/3, h^2/2; h^2/2, h] whose density
///   q = bandwidth^4 R h gives the steady-state filter that bandwidth (rad/s); P0 = Q, since the
///   first estimate is the plant's known initial state.
/// The rule is control::preset_covariance_diagonals's (the firmware's too).
EkfCovariances ekf_covariances(EkfPreset preset, int n, double noise_variance, double bandwidth,
                               double h);

/// The EKF's components from the topology: joint i's is the root of its subtree (its ancestor
/// attached to the world), whose index names it (control::topology_components).
std::vector<int> topology_coupling(const ResolvedModel& model);

namespace detail {
// The parts of controller_setup that do not depend on the controller's model type.
// The gains' bandwidth: the scenario's, or where the noise-aware rule applies (Scenario::
// noise_aware_bandwidth) control::noise_aware_bandwidth's with M(q_s) and dN/dq(q_s) (n x n,
// row-major) and the margins from the trajectory's feasibility.
double design_bandwidth(const ResolvedModel& model, const Setup& setup, const Scenario& scenario,
                        const double* M_s, const double* gravity_stiffness);
// dN/dq at q (n x n, row-major) by central differences of the model's gravity.
template <typename ControllerModel>
std::vector<double> gravity_stiffness(const ControllerModel& model, const Eigen::VectorXd& q) {
  const int n = static_cast<int>(q.size());
  const double step = 1e-6;
  std::vector<double> G(static_cast<std::size_t>(n) * n), plus(n), minus(n);
  Eigen::VectorXd x = q;
  for (int j = 0; j < n; ++j) {
    x(j) = q(j) + step;
    model.gravity(x.data(), plus.data());
    x(j) = q(j) - step;
    model.gravity(x.data(), minus.data());
    x(j) = q(j);
    for (int i = 0; i < n; ++i)
      G[static_cast<std::size_t>(i * n + j)] = (plus[i] - minus[i]) / (2 * step);
  }
  return G;
}
// The load rule's choice per joint (c.load_rule) where it applies, from M(q_s) (n x n,
// row-major) and the effort limits; reads c.bandwidth.
void apply_load_rule(const ResolvedModel& model, const Setup& setup, const Scenario& scenario,
                     const double* M_s, ControllerSetup& c);
// Reads c.bandwidth (the filter's bandwidth follows it unless the scenario gives one) and
// c.load_rule (its Q where the preset's would apply).
void setup_limits_and_ekf(const ResolvedModel& model, const Setup& setup,
                          const Scenario& scenario, ControllerSetup& c);
void override_gains(const Scenario& scenario, ControllerSetup& c);
// The plant's initial state: the trajectory's, put inside the software limits.
void plant_initial_state(const Setup& setup, const Scenario& scenario, Eigen::VectorXd& q,
                         Eigen::VectorXd& qd);
}  // namespace detail

/// The configuration for `scenario`: limits, gains from the controller's model at the
/// trajectory's operating point (control::default_gains) unless given, the local design, the EKF
/// covariances. Throws ScenarioError for a bad scenario.
template <typename ControllerModel>
ControllerSetup controller_setup(const ResolvedModel& model,
                                 const ControllerModel& controller_model,
                                 const Scenario& scenario) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const detail::Setup setup = detail::prepare(model, scenario);
  const int n = setup.n;
  if (controller_model.nv() != n)
    throw ScenarioError("the controller's model has a different number of joints");
  ControllerSetup c;
  c.n = n;
  c.strategy = scenario.controller;
  c.estimator = scenario.estimator;
  c.h = scenario.control_dt;
  c.anti_windup = scenario.anti_windup;
  const Eigen::VectorXd q_s = scenario.trajectory->operating_point();
  std::vector<double> work(static_cast<std::size_t>(n) * n);
  controller_model.mass_matrix(q_s.data(), work.data());
  c.bandwidth = detail::design_bandwidth(model, setup, scenario, work.data(),
                                         detail::gravity_stiffness(controller_model, q_s).data());
  detail::apply_load_rule(model, setup, scenario, work.data(), c);
  detail::setup_limits_and_ekf(model, setup, scenario, c);
  detail::plant_initial_state(setup, scenario, c.q0, c.qd0);
  auto gains = std::make_unique<control::Gains<double, kMaxDof>>();
  std::vector<double> joint_bandwidth(static_cast<std::size_t>(n), c.bandwidth);
  for (std::size_t i = 0; i < c.load_rule.size(); ++i)
    joint_bandwidth[i] = c.load_rule[i].bandwidth;
  control::default_gains_per_joint(controller_model, c.strategy, q_s.data(),
                                   joint_bandwidth.data(), scenario.damping, *gains, work.data());
  c.Kp = Eigen::Map<const RowMajor>(gains->Kp.data(), n, n);
  c.Kd = Eigen::Map<const RowMajor>(gains->Kd.data(), n, n);
  c.Ki = Eigen::Map<const RowMajor>(gains->Ki.data(), n, n);
  detail::override_gains(scenario, c);
  c.K = Eigen::MatrixXd::Zero(n, 2 * n);
  c.u_s = Eigen::VectorXd::Zero(n);
  if (c.strategy == control::kLocal) {
    c.local = design_local_stabilization(controller_model, q_s, c.bandwidth,
                                         scenario.damping);
    if (!c.local->ok())
      throw ScenarioError("local stabilization at the operating point failed: " +
                          c.local->lqr.message);
    c.K = c.local->lqr.K;
    c.u_s = c.local->u_s;
  }
  return c;
}

/// Sets the setup's covariances (and components) on the filter. False if the filter refuses
/// them (a covariance coupling two components, a non-diagonal R: controller_setup prevents
/// both).
template <typename T, int MaxDof>
bool configure_filter(control::Ekf<T, MaxDof>& ekf, const ControllerSetup& setup) {
  using RowMajor = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  if (!ekf.set_coupling(setup.coupling.data())) return false;
  RowMajor buffer;
  buffer = setup.Q.cast<T>();
  bool ok = ekf.set_process_noise(buffer.data());
  buffer = setup.P0.cast<T>();
  ok = ekf.set_initial_covariance(buffer.data()) && ok;
  buffer = setup.R.cast<T>();
  return ekf.set_measurement_noise(buffer.data()) && ok;
}

/// The same for the dense filter of the first version (W = I, V = I: folded into Q and R).
template <typename T, int MaxDof>
bool configure_filter(control::DenseEkf<T, MaxDof>& ekf, const ControllerSetup& setup) {
  using RowMajor = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor buffer;
  buffer = setup.Q.cast<T>();
  ekf.set_process_noise(buffer.data());
  buffer = setup.P0.cast<T>();
  ekf.set_initial_covariance(buffer.data());
  buffer = setup.R.cast<T>();
  ekf.set_measurement_noise(buffer.data());
  return true;
}

/// The setup's gains (Kp, Kd, Ki, K, u_s) as the controller holds them.
template <typename T, int MaxDof>
void set_gains(control::Gains<T, MaxDof>& g, const ControllerSetup& setup) {
  using RowMajor = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int n = setup.n;
  g.resize(n);
  Eigen::Map<RowMajor>(g.Kp.data(), n, n) = setup.Kp.cast<T>();
  Eigen::Map<RowMajor>(g.Kd.data(), n, n) = setup.Kd.cast<T>();
  Eigen::Map<RowMajor>(g.Ki.data(), n, n) = setup.Ki.cast<T>();
  Eigen::Map<RowMajor>(g.K.data(), n, 2 * n) = setup.K.cast<T>();
  Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>>(g.u_s.data(), n) = setup.u_s.cast<T>();
}

/// Sets `setup` on a control::Control bound to `controller_model` (init, limits, the initial
/// state, gains, EKF covariances). Returns false if the controller cannot be set up (too many
/// joints).
template <typename ControlType, typename ControllerModel>
bool configure_controller(ControlType& controller, const ControllerModel& controller_model,
                          const ControllerSetup& setup) {
  using T = typename ControlType::Scalar;
  const int n = setup.n;
  if (!controller.init(controller_model, setup.strategy, setup.estimator, T(setup.h)))
    return false;
  const Eigen::Matrix<T, Eigen::Dynamic, 1> lower = setup.lower.cast<T>(),
                                            upper = setup.upper.cast<T>(),
                                            effort = setup.effort.cast<T>();
  controller.set_limits(lower.data(), upper.data(), effort.data());
  if (setup.q0.size() == n && setup.qd0.size() == n) {
    const Eigen::Matrix<T, Eigen::Dynamic, 1> q0 = setup.q0.cast<T>(), qd0 = setup.qd0.cast<T>();
    controller.set_initial_state(q0.data(), qd0.data());
  }
  controller.strategy().set_anti_windup(setup.anti_windup);
  set_gains(controller.strategy().gains(), setup);
  if (setup.estimator == control::kEkfEstimator) return configure_filter(controller.ekf(), setup);
  return true;
}
}  // namespace mbgen::sim
