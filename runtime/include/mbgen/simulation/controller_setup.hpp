// The controller's configuration for a scenario (limits, gains, local design, EKF covariances),
// computed once for `mbgen simulate`, `mbgen firmware` and `mbgen profile`, and set on a
// control::Control by configure_controller.
#pragma once

#include "mbgen/control/control.hpp"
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
  Eigen::VectorXd lower, upper, effort;     // +-HUGE_VAL for none
  bool anti_windup = true;
  Eigen::MatrixXd Kp, Kd, Ki;               // n x n
  Eigen::MatrixXd K;                        // n x 2n (local stabilization, else zero)
  Eigen::VectorXd u_s;                      // n (local stabilization, else zero)
  std::optional<LocalDesign> local;         // local stabilization's design
  // The EKF's covariances (the defaults of control/ekf.hpp unless the scenario gives them).
  Eigen::MatrixXd Q, W, P0;                 // 2n x 2n
  Eigen::MatrixXd R, V;                     // n x n
};

/// The EKF's default covariances for n joints, those of control/ekf.hpp's Ekf::init:
/// Q = diag(0.1 per angle, 1e-4 per velocity), W = I, P0 = Q; R = I, V = I.
void default_ekf_covariances(int n, Eigen::MatrixXd& Q, Eigen::MatrixXd& W, Eigen::MatrixXd& P0,
                             Eigen::MatrixXd& R, Eigen::MatrixXd& V);

namespace detail {
// The parts of controller_setup that do not depend on the controller's model type.
void setup_limits_and_ekf(const Setup& setup, const Scenario& scenario, ControllerSetup& c);
void override_gains(const Scenario& scenario, ControllerSetup& c);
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
  detail::setup_limits_and_ekf(setup, scenario, c);
  const Eigen::VectorXd q_s = scenario.trajectory->operating_point();
  auto gains = std::make_unique<control::Gains<double, kMaxDof>>();
  std::vector<double> work(static_cast<std::size_t>(n) * n);
  control::default_gains(controller_model, c.strategy, q_s.data(), scenario.bandwidth,
                         scenario.damping, *gains, work.data());
  c.Kp = Eigen::Map<const RowMajor>(gains->Kp.data(), n, n);
  c.Kd = Eigen::Map<const RowMajor>(gains->Kd.data(), n, n);
  c.Ki = Eigen::Map<const RowMajor>(gains->Ki.data(), n, n);
  detail::override_gains(scenario, c);
  c.K = Eigen::MatrixXd::Zero(n, 2 * n);
  c.u_s = Eigen::VectorXd::Zero(n);
  if (c.strategy == control::kLocal) {
    c.local = design_local_stabilization(controller_model, q_s, scenario.bandwidth,
                                         scenario.damping);
    if (!c.local->ok())
      throw ScenarioError("local stabilization at the operating point failed: " +
                          c.local->lqr.message);
    c.K = c.local->lqr.K;
    c.u_s = c.local->u_s;
  }
  return c;
}

/// Sets `setup` on a control::Control bound to `controller_model` (init, limits, gains, EKF
/// covariances). Returns false if the controller cannot be set up (too many joints).
template <typename ControlType, typename ControllerModel>
bool configure_controller(ControlType& controller, const ControllerModel& controller_model,
                          const ControllerSetup& setup) {
  using T = typename ControlType::Scalar;
  using RowMajor = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int n = setup.n;
  if (!controller.init(controller_model, setup.strategy, setup.estimator, T(setup.h)))
    return false;
  const Eigen::Matrix<T, Eigen::Dynamic, 1> lower = setup.lower.cast<T>(),
                                            upper = setup.upper.cast<T>(),
                                            effort = setup.effort.cast<T>();
  controller.set_limits(lower.data(), upper.data(), effort.data());
  controller.strategy().set_anti_windup(setup.anti_windup);
  auto& g = controller.strategy().gains();
  Eigen::Map<RowMajor>(g.Kp.data(), n, n) = setup.Kp.cast<T>();
  Eigen::Map<RowMajor>(g.Kd.data(), n, n) = setup.Kd.cast<T>();
  Eigen::Map<RowMajor>(g.Ki.data(), n, n) = setup.Ki.cast<T>();
  Eigen::Map<RowMajor>(g.K.data(), n, 2 * n) = setup.K.cast<T>();
  Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>>(g.u_s.data(), n) = setup.u_s.cast<T>();
  if (setup.estimator == control::kEkfEstimator) {
    RowMajor buffer;
    buffer = setup.Q.cast<T>();
    controller.ekf().set_process_noise(buffer.data());
    buffer = setup.W.cast<T>();
    controller.ekf().set_process_noise_input(buffer.data());
    buffer = setup.P0.cast<T>();
    controller.ekf().set_initial_covariance(buffer.data());
    buffer = setup.R.cast<T>();
    controller.ekf().set_measurement_noise(buffer.data());
    buffer = setup.V.cast<T>();
    controller.ekf().set_measurement_noise_input(buffer.data());
  }
  return true;
}
}  // namespace mbgen::sim
