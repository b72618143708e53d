// The noise-aware default bandwidth (control/noise_bandwidth.hpp, docs/control.md "The
// noise-aware bandwidth"): its Lyapunov solver against solutions by hand, its filter gain
// against the alpha-beta filter's closed form and the plain Riccati recursion, its loop against
// the step-by-step loop's impulse response, its prediction against the simulator's torque
// noise, and the default snake6 run it gives.
#include "mbgen/control/noise_bandwidth.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/controller_setup.hpp"
#include "mbgen/simulation/simulation.hpp"
#include "mbgen/simulation/trajectory.hpp"
#include "mbgen/support/process.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/process.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace mbgen {
namespace {

const double kPi = 3.14159265358979323846;

ResolvedModel load(const std::string& path) {
  return load_model_file(std::string(MBGEN_SOURCE_DIR) + "/" + path);
}

// S = Phi S Phi^T + W with Phi diagonal: S_ij = W_ij / (1 - a_i a_j), by summing the geometric
// series entry by entry.
TEST(NoiseBandwidthTest, LyapunovSolvesADiagonalLoopByHand) {
  const double a[3] = {0.9, -0.5, 0.999};
  const double g[3] = {1.0, 2.0, -0.5};
  double Phi[9] = {0}, W[9], S[9];
  for (int i = 0; i < 3; ++i) {
    Phi[i * 3 + i] = a[i];
    for (int j = 0; j < 3; ++j) W[i * 3 + j] = g[i] * g[j];
  }
  ASSERT_TRUE(control::discrete_lyapunov(Phi, W, 3, S));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double expected = g[i] * g[j] / (1.0 - a[i] * a[j]);
      EXPECT_NEAR(S[i * 3 + j], expected, 1e-9 * std::fabs(expected)) << i << ", " << j;
    }
  const double unstable[1] = {1.01}, one[1] = {1.0};
  double s[1];
  EXPECT_FALSE(control::discrete_lyapunov(unstable, one, 1, s));
}

// The piecewise-constant white acceleration model Q = s_a^2 [h^4/4 h^3/2; h^3/2 h^2], R = s_v^2
// has the steady-state alpha-beta filter of Kalata's tracking index l = s_a h^2 / s_v:
// alpha = -(l^2 + 8 l - (l + 4) sqrt(l^2 + 8 l)) / 8, beta = (l^2 + 4 l - l sqrt(l^2 + 8 l)) / 4,
// K = [alpha, beta / h].
TEST(NoiseBandwidthTest, KalmanGainIsTheAlphaBetaFiltersClosedForm) {
  const double h = 1e-3;
  for (double sa : {0.5, 30.0, 2000.0}) {
    const double sv = std::sqrt(3e-4);
    const double Q[4] = {sa * sa * h * h * h * h / 4, sa * sa * h * h * h / 2,
                         sa * sa * h * h * h / 2, sa * sa * h * h};
    double K[2];
    ASSERT_TRUE(control::steady_state_kalman_gain(Q, sv * sv, h, K)) << sa;
    const double l = sa * h * h / sv, root = std::sqrt(l * l + 8 * l);
    const double alpha = -(l * l + 8 * l - (l + 4) * root) / 8;
    const double beta = (l * l + 4 * l - l * root) / 4;
    EXPECT_NEAR(K[0], alpha, 1e-7 * alpha) << sa;
    EXPECT_NEAR(K[1], beta / h, 1e-7 * beta / h) << sa;
  }
}

// The sensor preset's diagonal Q: the gain equals that of the Riccati recursion run until it
// settles (the EKF's own predict and correct, a second method).
TEST(NoiseBandwidthTest, KalmanGainIsTheSettledRiccatiRecursion) {
  const double h = 1e-3, r = 3e-4;
  for (double w : {5.0, 15.0}) {
    const control::PresetEntries e = control::preset_entries(false, r, w, h);
    const double Q[4] = {e.angle, 0.0, 0.0, e.velocity};
    double K[2];
    ASSERT_TRUE(control::steady_state_kalman_gain(Q, r, h, K));
    double P[4] = {e.angle, 0.0, 0.0, e.velocity}, k0 = 0.0, k1 = 0.0;
    for (int step = 0; step < 200000; ++step) {
      // P- = A P A^T + Q, A = [1 h; 0 1]
      const double p00 = P[0] + 2 * h * P[1] + h * h * P[3] + Q[0];
      const double p01 = P[1] + h * P[3], p11 = P[3] + Q[3];
      k0 = p00 / (p00 + r);
      k1 = p01 / (p00 + r);
      P[0] = (1 - k0) * p00;
      P[1] = P[2] = (1 - k0) * p01;
      P[3] = p11 - k1 * p01;
    }
    EXPECT_NEAR(K[0], k0, 1e-9 * k0) << w;
    EXPECT_NEAR(K[1], k1, 1e-9 * k1) << w;
  }
}

// Var(u) = r times the sum of the squared impulse response from one sensor sample to u, with
// the loop run step by step as Control::step runs it (law on the estimate, the plant and the
// filter's prediction over h with u held, the correction with the next measurement).
double impulse_response_variance(const control::LoopGains& g, const double* K, double h,
                                 double r) {
  double e = 0, ev = 0, eh = 0, evh = 0, z = 0, sum = 0;
  for (int k = 0; k < 400000; ++k) {
    z += h * eh;   // PID's integral is updated before the law
    const double u = -g.kp * eh - g.kd * evh - g.ki * z;
    sum += u * u;
    e += h * ev + 0.5 * h * h * u;
    ev += h * u;
    const double ph = eh + h * evh + 0.5 * h * h * u, pv = evh + h * u;
    const double innovation = e + (k == 0 ? 1.0 : 0.0) - ph;
    eh = ph + K[0] * innovation;
    evh = pv + K[1] * innovation;
  }
  return r * sum;
}

TEST(NoiseBandwidthTest, LoopNoiseIsTheStepByStepLoopsImpulseResponse) {
  const double h = 1e-3, r = 3e-4, w = 12.0;
  const control::PresetEntries e = control::preset_entries(false, r, control::ekf_bandwidth(0.0, w), h);
  const double Q[4] = {e.angle, 0.0, 0.0, e.velocity};
  double K[2];
  ASSERT_TRUE(control::steady_state_kalman_gain(Q, r, h, K));
  for (control::StrategyKind kind : {control::kComputedTorque, control::kPid}) {
    control::LoopGains g;
    control::acceleration_gains(kind, w, 1.0, &g.kp, &g.kd, &g.ki);
    control::LoopNoise noise;
    ASSERT_TRUE(control::loop_noise(g, K, h, r, &noise)) << control::strategy_name(kind);
    const double expected = std::sqrt(impulse_response_variance(g, K, h, r));
    EXPECT_NEAR(noise.sigma_u, expected, 1e-6 * expected) << control::strategy_name(kind);
  }
}

// Per joint, the standard deviation over t in [0.5 s, end] of the torque of a noisy run minus
// that of the same run without noise (the same filter: its covariances given).
Eigen::VectorXd torque_noise(const ResolvedModel& model, sim::Scenario s) {
  const NumericModel numeric(model);
  const sim::SimulationResult noisy = sim::simulate(model, numeric, s);
  const int n = model.nv();
  const sim::EkfCovariances c = sim::ekf_covariances(
      sim::EkfPreset::Sensor, n, s.noise_variance, control::ekf_bandwidth(0.0, s.bandwidth),
      s.control_dt);
  s.ekf_Q = c.Q;
  s.ekf_R = c.R;
  s.noise_variance = 0.0;
  const sim::SimulationResult clean = sim::simulate(model, numeric, s);
  Eigen::VectorXd sigma(n);
  const int first = static_cast<int>(0.5 / s.control_dt);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd d =
        (noisy.tau.col(i) - clean.tau.col(i)).segment(first, noisy.samples() - first);
    sigma(i) = std::sqrt((d.array() - d.mean()).square().mean());
  }
  return sigma;
}

// The prediction (torque_noise: sigma_u ||row i of M(q_s)|| and the gravity's dN/dq term)
// against the simulator's torque noise, computed torque + EKF (sensor preset) with the sensors'
// variance 3e-4: the snakes on their sines, the quadruped on its gait, within 20 %. The double
// pendulum held against gravity: its first joint's noise is 21 % below the prediction (the
// filter's model holds gravity's spring, which the per-joint loop leaves out), so there the
// prediction errs on the safe side by up to 30 %.
TEST(NoiseBandwidthTest, PredictedTorqueNoiseMatchesTheSimulation) {
  struct Case {
    const char* file;
    double bandwidth;
    const char* trajectory;
    double below;   // how far below the prediction the measurement may be
  };
  for (const Case& k : {Case{"examples/reconfiguration/snake6.json", 12.0, "sine", 0.2},
                        Case{"examples/topologies/snake5.json", 20.0, "sine", 0.2},
                        Case{"examples/topologies/quadruped.json", 20.0, "gait", 0.2},
                        Case{"examples/topologies/pendulum2.json", 20.0, "step", 0.3}}) {
    const ResolvedModel model = load(k.file);
    const int n = model.nv();
    sim::Scenario s;
    s.controller = control::kComputedTorque;
    s.estimator = control::kEkfEstimator;
    s.noise_variance = 3e-4;
    s.duration = 3.0;
    s.bandwidth = k.bandwidth;
    const std::string trajectory = k.trajectory;
    if (trajectory == "sine") s.trajectory = sim::sine_trajectory(n, 0.3, 0.25, kPi / 4);
    if (trajectory == "gait") s.trajectory = sim::gait_trajectory(model, 0.3, 1.0, kPi / 2);
    if (trajectory == "step") s.trajectory = sim::step_trajectory(n, 0.2);
    const Eigen::VectorXd measured = torque_noise(model, s);
    control::NoiseBandwidthInput in = {};
    in.strategy = s.controller;
    in.damping = 1.0;
    in.noise_variance = s.noise_variance;
    in.h = s.control_dt;
    control::LoopNoise noise;
    ASSERT_TRUE(control::predicted_loop_noise(in, k.bandwidth, &noise));
    const NumericModel numeric(model);
    const Eigen::VectorXd q_s = s.trajectory->operating_point();
    std::vector<double> M(static_cast<std::size_t>(n * n)), G(M.size());
    numeric.mass_matrix(q_s.data(), M.data());
    // dN/dq by the runtime's analytic derivative of the inverse dynamics at rest (symmetric:
    // the Hessian of the potential energy).
    const std::vector<double> zero(static_cast<std::size_t>(n), 0.0);
    std::vector<double> dtau_dqd(G.size());
    numeric.inverse_dynamics_derivatives(q_s.data(), zero.data(), zero.data(), G.data(),
                                         dtau_dqd.data());
    in.n = n;
    in.M = M.data();
    in.gravity_stiffness = G.data();
    for (int i = 0; i < n; ++i) {
      const double predicted = control::torque_noise(in, noise, i);
      EXPECT_LE(measured(i), 1.2 * predicted) << k.file << " joint " << i;
      EXPECT_GE(measured(i), (1.0 - k.below) * predicted) << k.file << " joint " << i;
      in.gravity_stiffness = nullptr;   // and without gravity: sigma_u ||row i of M||
      const double without = control::torque_noise(in, noise, i);
      in.gravity_stiffness = G.data();
      double row = 0.0;
      for (int j = 0; j < n; ++j) row += std::pow(M[static_cast<std::size_t>(i * n + j)], 2);
      EXPECT_NEAR(without, noise.sigma_u * std::sqrt(row), 1e-12 * without);
    }
  }
}

sim::Scenario snake6_default(std::uint64_t seed) {
  sim::Scenario s;
  s.controller = control::kComputedTorque;
  s.estimator = control::kEkfEstimator;
  s.noise_variance = 3e-4;
  s.seed = seed;
  s.duration = 4.0;
  s.noise_aware_bandwidth = true;
  s.trajectory = sim::sine_trajectory(6, 0.3, 0.25, kPi / 4);
  return s;
}

// The snake6's default sine (computed torque + EKF, noise 3e-4), which at 20 rad/s held its base
// joint at the 1.5 N m limit with every seed: the rule's bandwidth keeps every sample off the
// limits after 0.1 s and tracks within 0.02 rad RMS (issue 12's criteria).
TEST(NoiseBandwidthTest, Snake6DefaultRunStaysOffTheEffortLimits) {
  const ResolvedModel model = load("examples/reconfiguration/snake6.json");
  const NumericModel numeric(model);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const sim::Scenario s = snake6_default(seed);
    const sim::SimulationResult r = sim::simulate(model, numeric, s);
    EXPECT_LT(r.bandwidth, 20.0);
    EXPECT_DOUBLE_EQ(r.ekf_bandwidth, control::kEkfBandwidthRatio * r.bandwidth);
    for (int i = 0; i < r.dof(); ++i) {
      double worst = 0.0, squares = 0.0;
      for (int k = 0; k < r.samples(); ++k) {
        squares += std::pow(r.q_des(k, i) - r.q(k, i), 2);
        if (r.t[static_cast<std::size_t>(k)] > 0.1) worst = std::max(worst, std::fabs(r.tau(k, i)));
      }
      EXPECT_LT(worst, r.effort(i) - 1e-6) << "seed " << seed << " joint " << i;
      EXPECT_LE(std::sqrt(squares / r.samples()), 0.02) << "seed " << seed << " joint " << i;
    }
  }
}

// The rule applies only where its loop is the run's: an explicit bandwidth, no noise, the
// original preset, given gains or local stabilization keep the scenario's bandwidth.
TEST(NoiseBandwidthTest, TheRuleKeepsTheGivenBandwidthWhereItDoesNotApply) {
  const ResolvedModel model = load("examples/reconfiguration/snake6.json");
  const NumericModel numeric(model);
  const double chosen = sim::controller_setup(model, numeric, snake6_default(1)).bandwidth;
  EXPECT_LT(chosen, 20.0);
  EXPECT_GT(chosen, control::kNoiseBandwidthFloorRatio * 20.0);
  auto bandwidth_with = [&](auto change) {
    sim::Scenario s = snake6_default(1);
    change(s);
    return sim::controller_setup(model, numeric, s).bandwidth;
  };
  EXPECT_EQ(bandwidth_with([](sim::Scenario& s) { s.noise_aware_bandwidth = false; }), 20.0);
  EXPECT_EQ(bandwidth_with([](sim::Scenario& s) { s.noise_variance = 0.0; }), 20.0);
  EXPECT_EQ(bandwidth_with([](sim::Scenario& s) { s.ekf_preset = sim::EkfPreset::Original; }),
            20.0);
  EXPECT_EQ(bandwidth_with([](sim::Scenario& s) { s.Kp = Eigen::MatrixXd::Identity(6, 6); }),
            20.0);
  EXPECT_EQ(bandwidth_with([](sim::Scenario& s) { s.controller = control::kLocal; }), 20.0);
  EXPECT_EQ(bandwidth_with([](sim::Scenario& s) { s.effort_limits = false; }), 20.0);
  // PD's loop is the same double integrator at the operating point: the same choice.
  EXPECT_EQ(bandwidth_with([](sim::Scenario& s) { s.controller = control::kPd; }), chosen);
}

// A module applies the same rule after a reconfiguration: the header builds as firmware does
// (C++11, no exceptions, no RTTI, warnings as errors, no library but libm) and gives the host's
// bandwidth for one joint's numbers where the rule binds.
TEST(NoiseBandwidthTest, TheRuleBuildsFreestandingAndAgreesWithTheHost) {
  if (find_program("c++").empty()) GTEST_SKIP() << "no c++";
  testing::TempDir dir("noise_bandwidth");
  testing::write_text(dir / "main.cpp", R"(#include "mbgen/control/noise_bandwidth.hpp"
#include <stdio.h>
int main() {
  const double M[1] = {0.2}, margin[1] = {1.0};
  mbgen::control::NoiseBandwidthInput in;
  in.strategy = mbgen::control::kComputedTorque;
  in.damping = 1.0;
  in.noise_variance = 3e-4;
  in.h = 1e-3;
  in.ekf_bandwidth = 0.0;
  in.n = 1;
  in.M = M;
  in.gravity_stiffness = 0;
  in.margin = margin;
  printf("%.17g\n", mbgen::control::noise_aware_bandwidth(in, 20.0));
  return 0;
}
)");
  const testing::RunOptions in_dir = {dir.path(), {}, {}};
  testing::RunResult r = testing::run_program(
      {"c++", "-std=c++11", "-O1", "-fno-exceptions", "-fno-rtti", "-Wall", "-Wextra", "-Werror",
       "-I" + std::string(MBGEN_SOURCE_DIR) + "/runtime/include", "main.cpp", "-lm", "-o",
       "rule"},
      in_dir);
  ASSERT_EQ(r.code, 0) << testing::describe(r);
  r = testing::run_program({(dir / "rule").string()}, in_dir);
  ASSERT_EQ(r.code, 0) << testing::describe(r);
  const double M[1] = {0.2}, margin[1] = {1.0};
  control::NoiseBandwidthInput in = {};
  in.strategy = control::kComputedTorque;
  in.damping = 1.0;
  in.noise_variance = 3e-4;
  in.h = 1e-3;
  in.n = 1;
  in.M = M;
  in.margin = margin;
  const double host = control::noise_aware_bandwidth(in, 20.0);
  EXPECT_LT(host, 20.0);   // the rule binds for these numbers, above its floor
  EXPECT_GT(host, control::kNoiseBandwidthFloorRatio * 20.0);
  double firmware = 0.0;
  std::istringstream(r.out) >> firmware;
  EXPECT_NEAR(firmware, host, 1e-9 * host);
}

}  // namespace
}  // namespace mbgen
