// The parts of controller_setup that do not depend on the controller's model type.
#include "mbgen/simulation/controller_setup.hpp"

#include "mbgen/control/load_rule.hpp"
#include "mbgen/control/noise_bandwidth.hpp"
#include "mbgen/plant/joint_limits.hpp"
#include "mbgen/simulation/feasibility.hpp"

#include <algorithm>
#include <cmath>

namespace mbgen::sim {

using Matrix = Eigen::MatrixXd;

namespace detail {

namespace {

// Does the noise-aware rule apply? Its loop is the EKF's with the sensor preset's Q and R and
// default_gains' gains: given gains or covariance matrices are another loop.
bool noise_rule_applies(const Scenario& s) {
  return s.noise_aware_bandwidth && s.estimator == control::kEkfEstimator &&
         s.ekf_preset == EkfPreset::Sensor && s.noise_variance > 0.0 &&
         control::noise_bandwidth_covers(s.controller) && s.Kp.size() == 0 &&
         s.Kd.size() == 0 && s.Ki.size() == 0 && s.ekf_Q.size() == 0 && s.ekf_R.size() == 0 &&
         s.ekf_W.size() == 0 && s.ekf_V.size() == 0;
}

// The scenario's matrix, checked for its size, or `fallback`.
Matrix given_or(const Matrix& given, int size, const char* what, const Matrix& fallback) {
  if (given.size() == 0) return fallback;
  std::vector<double> checked(static_cast<std::size_t>(size) * size);
  copy_covariance(given, size, what, checked.data());
  return given;
}

// Joins the components of joints that `m` (over x = [q; qd], 2n x 2n) couples.
void join_coupled(const Matrix& m, int n, std::vector<int>& component) {
  auto root = [&](int i) {
    while (component[static_cast<std::size_t>(i)] != i) i = component[static_cast<std::size_t>(i)];
    return i;
  };
  for (int i = 0; i < 2 * n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      if (m(i, j) == 0.0) continue;
      const int a = root(i % n), b = root(j % n);
      if (a != b) component[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  for (int i = 0; i < n; ++i) component[static_cast<std::size_t>(i)] = root(i);
}

}  // namespace

double design_bandwidth(const ResolvedModel& model, const Setup& setup, const Scenario& scenario,
                        const double* M_s, const double* gravity_stiffness) {
  if (!noise_rule_applies(scenario)) return scenario.bandwidth;
  const int n = setup.n;
  const Feasibility f = check_feasibility(model, scenario);
  std::vector<double> margin(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    margin[static_cast<std::size_t>(i)] = f.effort(i) - f.required_torque(i);
  control::NoiseBandwidthInput in;
  in.M = M_s;
  in.gravity_stiffness =
      control::law_adds_gravity(scenario.controller) ? gravity_stiffness : nullptr;
  in.strategy = scenario.controller;
  in.damping = scenario.damping;
  in.noise_variance = scenario.noise_variance;
  in.h = scenario.control_dt;
  in.ekf_bandwidth = scenario.ekf_bandwidth;
  in.n = n;
  in.margin = margin.data();
  return control::noise_aware_bandwidth(in, scenario.bandwidth);
}

void apply_load_rule(const ResolvedModel& model, const Setup& setup, const Scenario& scenario,
                     const double* M_s, ControllerSetup& c) {
  c.load_rule.clear();
  // Without the filter the velocity is a backward difference, whose noise through stiff gains
  // is not the loop the rule is designed with: the rule needs the EKF, or no noise.
  const bool filtered = scenario.estimator == control::kEkfEstimator ||
                        !(scenario.noise_variance > 0.0);
  if (!scenario.unmodelled_loads || !filtered ||
      !control::noise_bandwidth_covers(scenario.controller))
    return;
  const int n = setup.n;
  std::vector<int> parent;
  for (const ResolvedJoint& joint : model.joints) parent.push_back(joint.parent);
  std::vector<double> own(static_cast<std::size_t>(n)), subtree(static_cast<std::size_t>(n));
  control::load_accelerations(n, parent.data(), M_s, setup.effort.data(), own.data(),
                              subtree.data());
  control::LoadRuleInput in;
  in.strategy = scenario.controller;
  in.noise_variance = scenario.noise_variance;
  in.h = scenario.control_dt;
  in.bandwidth = c.bandwidth;
  in.ekf_bandwidth = scenario.ekf_bandwidth;
  for (int i = 0; i < n; ++i) {
    in.mass = M_s[i * n + i];
    in.effort = setup.effort(i);
    in.subtree_acceleration = subtree[static_cast<std::size_t>(i)];
    c.load_rule.push_back(control::load_rule_joint(in));
  }
}

void setup_limits_and_ekf(const ResolvedModel& model, const Setup& setup,
                          const Scenario& scenario, ControllerSetup& c) {
  const int n = setup.n;
  c.lower = setup.lower;
  c.upper = setup.upper;
  c.effort = setup.effort;
  c.ekf_bandwidth = control::ekf_bandwidth(scenario.ekf_bandwidth, c.bandwidth);
  EkfCovariances d = ekf_covariances(scenario.ekf_preset, n, scenario.noise_variance,
                                     c.ekf_bandwidth, scenario.control_dt);
  if (scenario.ekf_preset == EkfPreset::Sensor && !c.load_rule.empty()) {
    for (int i = 0; i < n; ++i) {
      const control::LoadRuleJoint& joint = c.load_rule[static_cast<std::size_t>(i)];
      d.Q(i, i) = d.P0(i, i) = joint.q_angle;
      d.Q(n + i, n + i) = d.P0(n + i, n + i) = joint.q_velocity;
    }
  }
  const Matrix W = given_or(scenario.ekf_W, 2 * n, "the EKF's W", Matrix::Identity(2 * n, 2 * n));
  const Matrix V = given_or(scenario.ekf_V, n, "the EKF's V", Matrix::Identity(n, n));
  c.Q = W * given_or(scenario.ekf_Q, 2 * n, "the EKF's Q", d.Q) * W.transpose();
  c.P0 = given_or(scenario.ekf_P0, 2 * n, "the EKF's P0", d.P0);
  c.R = V * given_or(scenario.ekf_R, n, "the EKF's R", d.R) * V.transpose();
  const Matrix off_diagonal = c.R - Matrix(c.R.diagonal().asDiagonal());
  if (off_diagonal.cwiseAbs().maxCoeff() > 0.0)
    throw ScenarioError("the EKF needs uncorrelated sensors: V R V^T must be diagonal");
  if ((c.R.diagonal().array() <= 0.0).any())
    throw ScenarioError("the EKF's measurement variances must be positive");
  c.Q = (c.Q + c.Q.transpose()) / 2;   // the filter reads one triangle
  c.P0 = (c.P0 + c.P0.transpose()) / 2;
  c.coupling = topology_coupling(model);
  join_coupled(c.Q, n, c.coupling);
  join_coupled(c.P0, n, c.coupling);
}

void override_gains(const Scenario& scenario, ControllerSetup& c) {
  const int n = c.n;
  auto override_gain = [n](const Eigen::MatrixXd& user, const char* what, Eigen::MatrixXd& to) {
    if (user.size() == 0) return;
    if (user.rows() != n || user.cols() != n)
      throw ScenarioError(std::string(what) + " must be " + std::to_string(n) + " x " +
                          std::to_string(n));
    to = user;
  };
  override_gain(scenario.Kp, "Kp", c.Kp);
  override_gain(scenario.Kd, "Kd", c.Kd);
  override_gain(scenario.Ki, "Ki", c.Ki);
}

void plant_initial_state(const Setup& setup, const Scenario& scenario, Eigen::VectorXd& q,
                         Eigen::VectorXd& qd) {
  scenario.trajectory->initial_state(q, qd);
  plant::apply_joint_limits(setup.n, setup.lower.data(), setup.upper.data(), q.data(), qd.data());
}

}  // namespace detail

EkfCovariances ekf_covariances(EkfPreset preset, int n, double noise_variance, double bandwidth,
                               double h) {
  Eigen::VectorXd q(2 * n), r(n);
  control::preset_covariance_diagonals(preset == EkfPreset::Original, n, noise_variance,
                                       bandwidth, h, q.data(), r.data());
  EkfCovariances c;
  c.Q = q.asDiagonal();
  c.R = r.asDiagonal();
  c.P0 = c.Q;
  return c;
}

std::vector<int> topology_coupling(const ResolvedModel& model) {
  std::vector<int> parent, component(model.joints.size());
  for (const ResolvedJoint& joint : model.joints) parent.push_back(joint.parent);
  control::topology_components(parent.data(), static_cast<int>(parent.size()), component.data());
  return component;
}

}  // namespace mbgen::sim
