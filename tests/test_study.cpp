// The findings of the original double-pendulum study (issue 4), each asserted with numbers on
// examples/topologies/pendulum2.json (two backbone cubes, +-45 deg software limits, 1.5 N m
// actuators), and the same scenarios on the snake and the four-legged organism.
#include "mbgen/topology/model_io.hpp"
#include "mbgen/simulation/feasibility.hpp"
#include "mbgen/simulation/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace mbgen {
namespace {

using Controller = control::StrategyKind;
using Estimator = control::EstimatorKind;

std::string example(const std::string& name) {
  return std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/" + name;
}

const ResolvedModel& pendulum() {
  static const ResolvedModel model = load_model_file(example("pendulum2.json"));
  return model;
}

// The study's disturbances: -0.15 rad on joint 0 at 0.55 s, +0.15 rad on joint 1 at 1.0 s.
const std::vector<sim::Disturbance> kDisturbances = {{0.55, 0, -0.15}, {1.0, 1, 0.15}};

sim::Scenario scenario(Controller c, std::shared_ptr<sim::Trajectory> trajectory,
                       Estimator e = control::kNoEstimator) {
  sim::Scenario s;
  s.controller = c;
  s.estimator = e;
  s.trajectory = std::move(trajectory);
  return s;
}

std::shared_ptr<sim::Trajectory> sine(double amplitude = 0.3, int n = 2, double f = 1.0) {
  return sim::sine_trajectory(n, amplitude, f, 0.7853981633974483);
}

// RMS over the samples with t in [t0, t1) of column j of (a - b).
double rms_between(const sim::SimulationResult& r, const Eigen::MatrixXd& a,
                   const Eigen::MatrixXd& b, int j, double t0, double t1) {
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < r.samples(); ++k) {
    if (r.t[k] < t0 - 1e-12 || r.t[k] >= t1 - 1e-12) continue;
    sum += std::pow(a(k, j) - b(k, j), 2);
    ++count;
  }
  return std::sqrt(sum / std::max(count, 1));
}

TEST(StudyTest, Finding1_OpenLoopDoesNotCorrectADisturbance) {
  sim::Scenario s = scenario(control::kOpenLoop, sine());
  s.disturbances = kDisturbances;
  const sim::SimulationResult r = sim::simulate(pendulum(), s);
  const sim::Metrics m = sim::compute_metrics(r, s);
  // On the trajectory until disturbed (the plant starts on it and the model is exact) ...
  EXPECT_LT(rms_between(r, r.q_des, r.q, 0, 0.0, 0.55), 0.01 * 0.15);
  // ... and the offset persists: joint 0's error stays of the size of the disturbance.
  const double after = rms_between(r, r.q_des, r.q, 0, 1.5, 2.0);
  EXPECT_GT(after, 0.3 * 0.15) << after;
  EXPECT_FALSE(m.disturbances[0].recovery_time.has_value());
  EXPECT_FALSE(m.disturbances[1].recovery_time.has_value());
}

TEST(StudyTest, Finding2_GravityCompensationRemovesPdSteadyStateError) {
  const sim::Scenario pd = scenario(control::kPd, sim::step_trajectory(2, 0.3));
  const sim::Scenario pdg = scenario(control::kPdGravity, sim::step_trajectory(2, 0.3));
  const sim::Metrics a = sim::compute_metrics(sim::simulate(pendulum(), pd), pd);
  const sim::Metrics b = sim::compute_metrics(sim::simulate(pendulum(), pdg), pdg);
  for (int j = 0; j < 2; ++j) {
    EXPECT_GT(a.steady_state_error(j), 1e-2) << "PD, joint " << j;
    EXPECT_LT(b.steady_state_error(j), 1e-4) << "PD + gravity, joint " << j;
  }
  // PD's offset is what its stiffness leaves against gravity: Kp e = N(q) at rest.
  const sim::SimulationResult r = sim::simulate(pendulum(), pd);
  NumericModel model(pendulum());
  const Eigen::VectorXd q = r.q.bottomRows(1).transpose();
  Eigen::VectorXd N(2);
  model.gravity(q.data(), N.data());
  const Eigen::VectorXd e = r.q_des.bottomRows(1).transpose() - q;
  EXPECT_LT((r.Kp * e - N).norm(), 1e-3 * N.norm());
}

TEST(StudyTest, Finding3_AugmentedPdTracksASineBetterThanPdWithGravity) {
  for (bool disturbed : {false, true}) {
    sim::Scenario pdg = scenario(control::kPdGravity, sine());
    sim::Scenario apd = scenario(control::kAugmentedPd, sine());
    if (disturbed) pdg.disturbances = apd.disturbances = kDisturbances;
    const sim::Metrics a = sim::compute_metrics(sim::simulate(pendulum(), pdg), pdg);
    const sim::Metrics b = sim::compute_metrics(sim::simulate(pendulum(), apd), apd);
    for (int j = 0; j < 2; ++j) {
      EXPECT_LT(b.rms_error(j), a.rms_error(j)) << "joint " << j << " disturbed " << disturbed;
      // Undisturbed, the feedforward makes the difference: ten times smaller at least.
      if (!disturbed) {
        EXPECT_LT(10 * b.rms_error(j), a.rms_error(j)) << "joint " << j;
      }
    }
  }
}

// Joint 0 asked beyond its +45 deg limit for 1 s, then back to 0.3 rad; joint 1 at 0.
class HeldThenReleased : public sim::Trajectory {
 public:
  std::string name() const override { return "held-then-released"; }
  int dof() const override { return 2; }
  void evaluate(double t, double* q, double* qd, double* qdd) const override {
    q[0] = t < 1.0 ? 1.2 : 0.3;
    q[1] = 0.0;
    qd[0] = qd[1] = qdd[0] = qdd[1] = 0.0;
  }
  Eigen::VectorXd operating_point() const override { return Eigen::Vector2d(0.3, 0.0); }
  void initial_state(Eigen::VectorXd& q, Eigen::VectorXd& qd) const override {
    q = Eigen::Vector2d(0.3, 0.0);
    qd = Eigen::Vector2d::Zero();
  }
};

TEST(StudyTest, Finding4_PidRemovesTheOffsetAndAntiWindupCutsTheOvershoot) {
  const sim::Scenario pid = scenario(control::kPid, sim::step_trajectory(2, 0.3));
  const sim::Metrics m = sim::compute_metrics(sim::simulate(pendulum(), pid), pid);
  for (int j = 0; j < 2; ++j) EXPECT_LT(m.steady_state_error(j), 1e-4) << "joint " << j;

  sim::Scenario held = scenario(control::kPid, std::make_shared<HeldThenReleased>());
  held.duration = 2.5;
  // Decoupled gains (the diagonals of the defaults): with the full M(q_s) scaling, joint 0's
  // large error also saturates joint 1, whose reaction then pulls the upper link down.
  {
    const sim::SimulationResult defaults = sim::simulate(pendulum(), held);
    held.Kp = defaults.Kp.diagonal().asDiagonal();
    held.Kd = defaults.Kd.diagonal().asDiagonal();
    held.Ki = defaults.Ki.diagonal().asDiagonal();
  }
  // The overshoot: the largest |q - 0.3| of joint 0 once it has had 0.3 s to travel back.
  auto overshoot = [&](bool anti_windup, double* held_at, double* integral_error) {
    held.anti_windup = anti_windup;
    const sim::SimulationResult r = sim::simulate(pendulum(), held);
    double worst = 0.0;
    *held_at = 0.0;
    *integral_error = 0.0;
    for (int k = 0; k < r.samples(); ++k) {
      if (r.t[k] > 0.5 && r.t[k] < 1.0) *held_at = std::max(*held_at, r.q(k, 0));
      if (r.t[k] >= 1.3) worst = std::max(worst, std::abs(r.q(k, 0) - 0.3));
      if (r.t[k] >= 1.0) *integral_error += std::abs(r.q(k, 0) - 0.3) * held.control_dt;
    }
    return worst;
  };
  double held_with = 0, held_without = 0, iae_with = 0, iae_without = 0;
  const double with = overshoot(true, &held_with, &iae_with);
  const double without = overshoot(false, &held_without, &iae_without);
  // The joint really was held at its limit in both runs.
  EXPECT_DOUBLE_EQ(held_with, pendulum().joints[0].limits->at(1));
  EXPECT_DOUBLE_EQ(held_without, pendulum().joints[0].limits->at(1));
  EXPECT_LT(with, 0.5 * without) << "with " << with << ", without " << without;
  EXPECT_LT(iae_with, 0.5 * iae_without) << "with " << iae_with << ", without " << iae_without;
}

TEST(StudyTest, Finding5_LocalStabilizationTracksSmallAmplitudesFarBetter) {
  const sim::Scenario small = scenario(control::kLocal, sine(0.05));
  const sim::Scenario large = scenario(control::kLocal, sine(0.6));
  const sim::SimulationResult rs = sim::simulate(pendulum(), small);
  const sim::Metrics a = sim::compute_metrics(rs, small);
  const sim::Metrics b = sim::compute_metrics(sim::simulate(pendulum(), large), large);
  ASSERT_TRUE(rs.local.has_value());
  EXPECT_TRUE(rs.local->hautus.controllable);
  EXPECT_LT(rs.local->lqr.riccati_residual, 1e-10);
  for (int j = 0; j < 2; ++j) {
    // Ten times smaller at least (the amplitudes differ by a factor 12).
    EXPECT_LT(10 * a.rms_error(j), b.rms_error(j)) << "joint " << j;
    EXPECT_LT(10 * a.max_error(j), b.max_error(j)) << "joint " << j;
  }
}

TEST(StudyTest, Finding6_ComputedTorqueErrorDecaysAtTheRateKpKdSet) {
  // e'' + Kd e' + Kp e = 0 with Kp = 400, Kd = 50: roots -10 and -40; after a position jump
  // (e(0) = -delta, e'(0) = 0) the slow mode dominates: |e| ~ exp(-10 t).
  const double kp = 400.0, kd = 50.0;
  const double rate = (kd - std::sqrt(kd * kd - 4 * kp)) / 2;
  sim::Scenario s = scenario(control::kComputedTorque, sim::step_trajectory(2, 0.3));
  s.Kp = kp * Eigen::Matrix2d::Identity();
  s.Kd = kd * Eigen::Matrix2d::Identity();
  s.duration = 2.0;
  s.disturbances = {{1.0, 0, -0.15}};
  const sim::SimulationResult r = sim::simulate(pendulum(), s);
  // Least-squares fit of log|e| = a - rate t over 0.15 .. 0.6 s after the disturbance.
  double st = 0, sy = 0, stt = 0, sty = 0;
  int count = 0;
  for (int k = 0; k < r.samples(); ++k) {
    const double t = r.t[k] - 1.0;
    if (t < 0.15 || t > 0.6) continue;
    const double y = std::log(std::abs(r.q_des(k, 0) - r.q(k, 0)));
    st += t;
    sy += y;
    stt += t * t;
    sty += t * y;
    ++count;
  }
  const double slope = (count * sty - st * sy) / (count * stt - st * st);
  EXPECT_NEAR(-slope, rate, 0.1 * rate) << "fitted " << -slope << ", expected " << rate;
}

// RMS over the run of the velocity error of qd_est and of the backward difference of y.
void velocity_errors(const sim::SimulationResult& r, int j, double h, double* ekf, double* fd) {
  double se = 0.0, sf = 0.0;
  for (int k = 1; k < r.samples(); ++k) {
    se += std::pow(r.qd_est(k, j) - r.qd(k, j), 2);
    sf += std::pow((r.y(k, j) - r.y(k - 1, j)) / h - r.qd(k, j), 2);
  }
  *ekf = std::sqrt(se / (r.samples() - 1));
  *fd = std::sqrt(sf / (r.samples() - 1));
}

TEST(StudyTest, Finding7_EkfVelocityBeatsTheDifferenceOfNoisyAngles) {
  sim::Scenario s = scenario(control::kComputedTorque, sine(), control::kEkfEstimator);
  s.ekf_preset = sim::EkfPreset::Original;   // the original experiments' covariances
  s.noise_variance = 0.0003;
  s.disturbances = kDisturbances;
  const sim::SimulationResult r = sim::simulate(pendulum(), s);
  ASSERT_FALSE(r.diverged);
  for (int j = 0; j < 2; ++j) {
    double ekf = 0, fd = 0;
    velocity_errors(r, j, s.control_dt, &ekf, &fd);
    EXPECT_LT(ekf, fd) << "joint " << j;
    EXPECT_LT(2 * ekf, fd) << "joint " << j << ": EKF " << ekf << ", difference " << fd;
  }
  // The noise has the requested variance.
  const Eigen::MatrixXd noise = r.y - r.q;
  const double variance = noise.squaredNorm() / noise.size();
  EXPECT_NEAR(variance, 0.0003, 0.0003 * 0.1);
}

// The same scenarios on the snake (a sine wave along the body) and the quadruped (the gait).
// The snake's first actuator (1.5 N m) carries the whole body, so it runs at 0.5 Hz and a
// bandwidth of 8 rad/s that its actuators can afford.
TEST(StudyTest, SameScenariosRunOnTheSnakeAndTheQuadruped) {
  struct Case {
    const char* file;
    double bandwidth;
  };
  for (const Case& c : {Case{"snake5.json", 8.0}, Case{"quadruped.json", 20.0}}) {
    const ResolvedModel model = load_model_file(example(c.file));
    const int n = model.nv();
    auto trajectory = std::string(c.file) == "snake5.json"
                          ? std::shared_ptr<sim::Trajectory>(sine(0.3, n, 0.5))
                          : sim::gait_trajectory(model, 0.3, 1.0, 1.5707963267948966);
    for (Controller controller : {control::kOpenLoop, control::kPd, control::kPdGravity,
                                  control::kAugmentedPd, control::kPid,
                                  control::kComputedTorque, control::kLocal}) {
      sim::Scenario s = scenario(controller, trajectory);
      s.bandwidth = c.bandwidth;
      s.disturbances = kDisturbances;
      const sim::SimulationResult r = sim::simulate(model, s);
      const sim::Metrics m = sim::compute_metrics(r, s);
      const std::string label = std::string(c.file) + " " + control::strategy_name(controller);
      ASSERT_FALSE(r.diverged) << label;
      EXPECT_TRUE(r.q.allFinite() && r.qd.allFinite() && r.tau.allFinite()) << label;
      for (int j = 0; j < n; ++j) {
        EXPECT_LE(r.tau.col(j).cwiseAbs().maxCoeff(), r.effort(j)) << label;
        EXPECT_LE(r.q.col(j).maxCoeff(), r.upper(j)) << label;
        EXPECT_GE(r.q.col(j).minCoeff(), r.lower(j)) << label;
      }
      if (controller == control::kComputedTorque || controller == control::kAugmentedPd) {
        // The model-based laws recover from both disturbances and settle.
        EXPECT_TRUE(m.disturbances[0].recovery_time && m.disturbances[1].recovery_time) << label;
        EXPECT_LT(m.steady_state_error.maxCoeff(), 0.01) << label;
      }
    }
    // The EKF with computed torque under noise: stable, and its velocity beats the difference.
    sim::Scenario s = scenario(control::kComputedTorque, trajectory, control::kEkfEstimator);
    s.bandwidth = c.bandwidth;
    s.noise_variance = 0.0003;
    s.disturbances = kDisturbances;
    const sim::SimulationResult r = sim::simulate(model, s);
    ASSERT_FALSE(r.diverged) << c.file;
    for (int j = 0; j < n; ++j) {
      double ekf = 0, fd = 0;
      velocity_errors(r, j, s.control_dt, &ekf, &fd);
      EXPECT_LT(ekf, fd) << c.file << " joint " << j;
    }
  }
}

}  // namespace
}  // namespace mbgen

namespace mbgen {
namespace {

// What a user looks at in a run, for the defaults below.
struct Tracking {
  double worst_rms_error = 0, worst_velocity_error = 0;
  int saturated_after_start = 0;   // samples after 0.1 s with some |tau| at its effort limit
};

Tracking tracking(const sim::SimulationResult& r) {
  Tracking t;
  for (int j = 0; j < r.dof(); ++j) {
    double e = 0, v = 0;
    for (int k = 0; k < r.samples(); ++k) {
      e += std::pow(r.q_des(k, j) - r.q(k, j), 2);
      v += std::pow(r.qd_est(k, j) - r.qd(k, j), 2);
      if (r.t[k] > 0.1 && std::abs(r.tau(k, j)) >= r.effort(j)) ++t.saturated_after_start;
    }
    t.worst_rms_error = std::max(t.worst_rms_error, std::sqrt(e / r.samples()));
    t.worst_velocity_error = std::max(t.worst_velocity_error, std::sqrt(v / r.samples()));
  }
  return t;
}

std::shared_ptr<sim::Trajectory> default_trajectory(const ResolvedModel& model,
                                                    const std::string& name) {
  const sim::TrajectoryDefaults d = sim::trajectory_defaults(name);
  return name == "gait" ? sim::gait_trajectory(model, d.amplitude, d.frequency, d.phase)
                        : sim::sine_trajectory(model.nv(), d.amplitude, d.frequency, d.phase);
}

// The main job's scenario (the quadruped's gait, scripts/run.sh), the snake's default sine and
// the six-module snake's (examples/reconfiguration/snake6.json, whose base joint saturated at
// 20 rad/s): computed torque with the EKF at its defaults (the sensor preset, the noise-aware
// bandwidth as `mbgen simulate` sets it without --bandwidth), the original noise, 4 s.
TEST(DefaultScenariosTest, OrganismsFollowTheirTrajectoriesWithinTheActuators) {
  const std::string snake6 = std::string(MBGEN_SOURCE_DIR) + "/examples/reconfiguration/snake6.json";
  for (const auto& [file, trajectory] :
       {std::pair<std::string, const char*>{example("quadruped.json"), "gait"},
        {example("snake5.json"), "sine"},
        {snake6, "sine"}}) {
    const ResolvedModel model = load_model_file(file);
    sim::Scenario s = scenario(control::kComputedTorque, default_trajectory(model, trajectory),
                               control::kEkfEstimator);
    s.noise_variance = 3e-4;
    s.duration = 4.0;
    s.noise_aware_bandwidth = true;
    const sim::SimulationResult r = sim::simulate(model, s);
    ASSERT_FALSE(r.diverged) << file;
    EXPECT_TRUE(r.feasibility.feasible) << file;
    const Tracking t = tracking(r);
    EXPECT_LE(t.worst_rms_error, 0.02) << file;
    EXPECT_LE(t.worst_velocity_error, 0.2) << file;
    EXPECT_EQ(t.saturated_after_start, 0) << file;
    // The first estimate is the plant's initial state, not (y, 0).
    for (int j = 0; j < model.nv(); ++j) {
      EXPECT_EQ(r.q_est(0, j), r.q(0, j)) << file;
      EXPECT_EQ(r.qd_est(0, j), r.qd(0, j)) << file;
    }
  }
}

// The double pendulum's 1 Hz sine under computed torque with the EKF at its defaults and the
// original disturbances: it recovers from each within 0.45 s.
TEST(DefaultScenariosTest, PendulumRecoversFromTheStudysDisturbancesWithTheDefaultFilter) {
  sim::Scenario s = scenario(control::kComputedTorque, sine(), control::kEkfEstimator);
  s.disturbances = kDisturbances;
  const sim::SimulationResult r = sim::simulate(pendulum(), s);
  const sim::Metrics m = sim::compute_metrics(r, s);
  ASSERT_EQ(m.disturbances.size(), 2u);
  for (const sim::DisturbanceMetric& d : m.disturbances) {
    ASSERT_TRUE(d.recovery_time.has_value()) << "joint " << d.disturbance.joint;
    EXPECT_LT(*d.recovery_time, 0.45) << "joint " << d.disturbance.joint;
  }
  EXPECT_EQ(r.q_est(0, 0), r.q(0, 0));
  EXPECT_EQ(r.qd_est(0, 1), r.qd(0, 1));
  EXPECT_NE(r.qd(0, 1), 0.0);   // the plant starts moving: (y, 0) would be wrong
}

// Issue 12's criterion: the same with the sensors' noise (variance 3e-4) and seeds 1 to 5,
// where the noise-aware rule keeps 20 rad/s (the pendulum's margins are wide) and the filter's
// bandwidth, kEkfBandwidthRatio = 1 times it, follows the disturbances' jumps: each recovers
// within 0.45 s (at 0.75 x, joint 0 took 0.60 s with seed 1; docs/control.md).
TEST(DefaultScenariosTest, PendulumRecoversFromTheStudysDisturbancesWithNoise) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    sim::Scenario s = scenario(control::kComputedTorque, sine(), control::kEkfEstimator);
    s.disturbances = kDisturbances;
    s.noise_variance = 3e-4;
    s.seed = seed;
    s.noise_aware_bandwidth = true;
    const sim::SimulationResult r = sim::simulate(pendulum(), s);
    const sim::Metrics m = sim::compute_metrics(r, s);
    ASSERT_EQ(m.disturbances.size(), 2u);
    for (const sim::DisturbanceMetric& d : m.disturbances) {
      ASSERT_TRUE(d.recovery_time.has_value()) << "seed " << seed;
      EXPECT_LT(*d.recovery_time, 0.45) << "seed " << seed << ", joint " << d.disturbance.joint;
    }
  }
}

// The torque a trajectory needs against a single module's hand-derived inertia: one backbone
// cube turning about a vertical axis through its rear face (no gravity torque), I = m (a^2 +
// b^2) / 12 + m d^2 = 0.5 (0.01 + 0.01) / 12 + 0.5 0.05^2, on A sin(w t): I A w^2.
TEST(FeasibilityTest, RequiredTorqueIsTheInverseDynamicsAlongTheTrajectory) {
  const ResolvedModel one = load_model_text(
      R"({"name": "one", "base": {"module": "m0", "position": [0, 0, 0.05]},
          "modules": [{"id": "m0", "type": "backbone"}]})", "one");
  const double inertia = 0.5 * 0.02 / 12 + 0.5 * 0.0025, w = 2 * M_PI;
  const auto sine1 = sim::sine_trajectory(1, 0.3, 1.0, 0.0);
  const sim::Feasibility f =
      sim::check_feasibility(one, *sine1, Eigen::VectorXd::Constant(1, 1.5), 1.0, 1e-3);
  EXPECT_NEAR(f.required_torque(0), inertia * 0.3 * w * w, 1e-12);
  EXPECT_TRUE(f.feasible);
  const sim::Feasibility tight =
      sim::check_feasibility(one, *sine1, Eigen::VectorXd::Constant(1, 0.02), 1.0, 1e-3);
  EXPECT_FALSE(tight.feasible);
  EXPECT_NE(sim::feasibility_warning(tight, one).find("joint 0 (m0)"), std::string::npos);
  EXPECT_EQ(sim::feasibility_horizon(*sine1, 1e-3), 1.0);   // one period
}

// The examples' default scenarios ask no joint for more than it has; the snake's sine at the
// former 1 Hz default did (4.1 N m of its first joint's 1.5 N m).
TEST(FeasibilityTest, TheExamplesDefaultScenariosAreFeasible) {
  for (const auto& [file, trajectory] : {std::pair<const char*, const char*>{"quadruped.json", "gait"},
                                         {"snake5.json", "sine"},
                                         {"pendulum2.json", "sine"}}) {
    const ResolvedModel model = load_model_file(example(file));
    const sim::Scenario s = scenario(control::kComputedTorque,
                                     default_trajectory(model, trajectory));
    const sim::Feasibility f = sim::check_feasibility(model, s);
    EXPECT_TRUE(f.feasible) << file << ": " << sim::feasibility_warning(f, model);
    // With room for the feedback: at most 60 % of any joint's effort.
    EXPECT_LT((f.required_torque.array() / f.effort.array()).maxCoeff(), 0.6) << file;
  }
  const ResolvedModel snake = load_model_file(example("snake5.json"));
  const sim::Scenario fast =
      scenario(control::kComputedTorque, sim::sine_trajectory(5, 0.3, 1.0, M_PI / 4));
  const sim::Feasibility f = sim::check_feasibility(snake, fast);
  EXPECT_FALSE(f.feasible);
  EXPECT_GT(f.required_torque(0), 4.0);
}

}  // namespace
}  // namespace mbgen
