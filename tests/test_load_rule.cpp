// The load rule (control/load_rule.hpp, docs/control.md "Loads the model lacks"): its per-joint
// bandwidths, gains and EKF process noise against values derived by hand for the double
// pendulum, the subtree's largest load acceleration on a small tree, the per-joint gains
// against default_gains, and the fixed-base set-up left as it was.
#include "mbgen/control/load_rule.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/controller_setup.hpp"
#include "mbgen/simulation/trajectory.hpp"
#include "mbgen/topology/model_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace mbgen {
namespace {

const double kPi = 3.14159265358979323846;

ResolvedModel pendulum() {
  return load_model_file(std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/pendulum2.json");
}

// The double pendulum hanging at q = 0 under a sine (its operating point 0), computed torque
// with the EKF, noise 3e-4, w = 20 rad/s given, efforts 1.5 N m, sample 1 ms.
sim::Scenario pendulum_scenario(control::StrategyKind law) {
  sim::Scenario s;
  s.controller = law;
  s.estimator = control::kEkfEstimator;
  s.trajectory = sim::sine_trajectory(2, 0.1, 0.25, kPi / 4);
  s.noise_variance = 3e-4;
  s.bandwidth = 20.0;
  s.effort = Eigen::Vector2d(1.5, 1.5);
  s.unmodelled_loads = true;
  return s;
}

// By hand: at q = 0 the pendulum's M (two 0.5 kg, 0.1 m cubes in a row, the first joint at the
// mount's face) has M_00 = 17/1200 and M_11 = 1/480 kg m^2 (mbgen eval). So
//   a_1 = 1.5 * 480 = 720 rad/s^2,   w_1 = sqrt(720 / 0.05) = 120 rad/s (below 0.2 / h = 200),
//   a_0 = 1.5 * 1200 / 17,           w_0 = sqrt(a_0 / 0.05) = sqrt(36000 / 17) = 46.02 rad/s,
//   joint 0's subtree holds joint 1: both Q_velocity = (720 * 1e-3)^2 = 0.5184,
//   Q_angle = the sensor preset's at 20 rad/s: 3e-4 (20 * 1e-3)^2 = 1.2e-7.
TEST(LoadRuleTest, ComputedTorqueGainsAndProcessNoiseMatchTheHandDerivation) {
  const ResolvedModel model = pendulum();
  const NumericModel numeric(model);
  const sim::ControllerSetup c = sim::controller_setup(model, numeric, pendulum_scenario(
                                                                         control::kComputedTorque));
  ASSERT_EQ(c.load_rule.size(), 2u);
  const double w0 = std::sqrt(36000.0 / 17.0);
  EXPECT_NEAR(c.load_rule[0].load_acceleration, 1800.0 / 17.0, 1e-9);
  EXPECT_NEAR(c.load_rule[1].load_acceleration, 720.0, 1e-9);
  EXPECT_NEAR(c.load_rule[0].bandwidth, w0, 1e-9);
  EXPECT_NEAR(c.load_rule[1].bandwidth, 120.0, 1e-9);
  EXPECT_NEAR(c.Kp(0, 0), 36000.0 / 17.0, 1e-6);
  EXPECT_NEAR(c.Kp(1, 1), 14400.0, 1e-6);
  EXPECT_NEAR(c.Kd(0, 0), 2 * w0, 1e-9);
  EXPECT_NEAR(c.Kd(1, 1), 240.0, 1e-9);
  EXPECT_EQ(c.Kp(0, 1), 0.0);
  EXPECT_EQ(c.Kd(1, 0), 0.0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(c.Q(i, i), 1.2e-7, 1e-18) << i;
    EXPECT_NEAR(c.Q(2 + i, 2 + i), 0.5184, 1e-12) << i;
    EXPECT_NEAR(c.P0(2 + i, 2 + i), 0.5184, 1e-12) << i;
  }
  EXPECT_NEAR(c.R(0, 0), 3e-4, 1e-18);
}

// PID's kp is 3 w^2, so w_1 = sqrt(720 / (3 * 0.05)) = sqrt(4800); its torque gains are
// M(q_s) diag(kp_j): Kp_01 = M_01 kp_1 with M_01 = 11/2400 (mbgen eval: 0.0045833).
TEST(LoadRuleTest, TorqueLawsScaleTheColumnsOfTheMassMatrix) {
  const ResolvedModel model = pendulum();
  const NumericModel numeric(model);
  const sim::ControllerSetup c =
      sim::controller_setup(model, numeric, pendulum_scenario(control::kPid));
  const double w1 = std::sqrt(4800.0), kp1 = 3 * 4800.0, kd1 = 3 * w1, ki1 = w1 * w1 * w1;
  EXPECT_NEAR(c.load_rule[1].bandwidth, w1, 1e-9);
  EXPECT_NEAR(c.Kp(0, 1), 11.0 / 2400.0 * kp1, 1e-9);
  EXPECT_NEAR(c.Kp(1, 1), 1.0 / 480.0 * kp1, 1e-9);
  EXPECT_NEAR(c.Kd(0, 1), 11.0 / 2400.0 * kd1, 1e-9);
  EXPECT_NEAR(c.Ki(1, 1), 1.0 / 480.0 * ki1, 1e-6);
}

// At h = 2 ms the sample-rate bound 0.2 / h = 100 rad/s caps joint 1's 120; a joint without an
// effort limit keeps w and the preset (Q_velocity = 3e-4 (20^2 * 2e-3)^2 = 1.92e-4).
TEST(LoadRuleTest, SampleRateCapsAndUnlimitedJointsKeepTheDesign) {
  control::LoadRuleInput in;
  in.strategy = control::kComputedTorque;
  in.noise_variance = 3e-4;
  in.h = 2e-3;
  in.bandwidth = 20.0;
  in.ekf_bandwidth = 0.0;
  in.mass = 1.0 / 480.0;
  in.effort = 1.5;
  in.subtree_acceleration = 0.0;
  const control::LoadRuleJoint capped = control::load_rule_joint(in);
  EXPECT_NEAR(capped.bandwidth, 100.0, 1e-12);
  EXPECT_NEAR(capped.q_velocity, 720.0 * 2e-3 * 720.0 * 2e-3, 1e-12);
  in.effort = HUGE_VAL;
  const control::LoadRuleJoint free = control::load_rule_joint(in);
  EXPECT_EQ(free.bandwidth, 20.0);
  EXPECT_EQ(free.load_acceleration, 0.0);
  EXPECT_NEAR(free.q_velocity, 1.92e-4, 1e-15);
  // A heavy joint whose load needs less than w keeps w: a = 1.5 / 1 -> sqrt(30) < 20.
  in.effort = 1.5;
  in.mass = 1.0;
  EXPECT_EQ(control::load_rule_joint(in).bandwidth, 20.0);
}

// A tree 0 -> {1, 2}, 2 -> 3 with a_i = effort / M_ii = (1, 8, 2, 5): the subtrees' largest
// are (8, 8, 5, 5); a joint without an effort has a = 0 but keeps its subtree's.
TEST(LoadRuleTest, SubtreeAccelerationIsTheLargestBelowTheJoint) {
  const int parent[4] = {-1, 0, 0, 2};
  double M[16] = {0};
  const double diag[4] = {2.0, 0.25, 1.0, 0.4}, effort[4] = {2.0, 2.0, 2.0, 2.0};
  for (int i = 0; i < 4; ++i) M[i * 4 + i] = diag[i];
  double own[4], subtree[4];
  control::load_accelerations(4, parent, M, effort, own, subtree);
  const double own_by_hand[4] = {1.0, 8.0, 2.0, 5.0}, subtree_by_hand[4] = {8.0, 8.0, 5.0, 5.0};
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(own[i], own_by_hand[i]) << i;
    EXPECT_DOUBLE_EQ(subtree[i], subtree_by_hand[i]) << i;
  }
  const double no_effort[4] = {0.0, 2.0, HUGE_VAL, 2.0};
  control::load_accelerations(4, parent, M, no_effort, own, subtree);
  EXPECT_EQ(own[0], 0.0);
  EXPECT_EQ(own[2], 0.0);
  EXPECT_DOUBLE_EQ(subtree[0], 8.0);
  EXPECT_DOUBLE_EQ(subtree[2], 5.0);
}

// Without the plant's loads the set-up is the fixed-base one: w^2 I, 2 z w I, the preset's Q,
// no per-joint choice; and default_gains_per_joint with one w everywhere is default_gains to
// the bit for a law scaled by M(q_s).
TEST(LoadRuleTest, FixedBaseDefaultsAreUnchanged) {
  const ResolvedModel model = pendulum();
  const NumericModel numeric(model);
  sim::Scenario s = pendulum_scenario(control::kComputedTorque);
  s.unmodelled_loads = false;
  const sim::ControllerSetup c = sim::controller_setup(model, numeric, s);
  EXPECT_TRUE(c.load_rule.empty());
  EXPECT_EQ(c.Kp(0, 0), 400.0);
  EXPECT_EQ(c.Kp(1, 1), 400.0);
  EXPECT_EQ(c.Kd(1, 1), 40.0);
  EXPECT_NEAR(c.Q(3, 3), 3e-4 * 0.4 * 0.4, 1e-18);
  // The rule needs the filter when there is noise: without it the velocity is a difference.
  s.unmodelled_loads = true;
  s.estimator = control::kNoEstimator;
  EXPECT_TRUE(sim::controller_setup(model, numeric, s).load_rule.empty());

  const double q[2] = {0.3, -0.7}, w[2] = {13.0, 13.0};
  control::Gains<double, 4> uniform, per_joint;
  double work[4];
  control::default_gains(numeric, control::kPid, q, 13.0, 0.8, uniform, work);
  control::default_gains_per_joint(numeric, control::kPid, q, w, 0.8, per_joint, work);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(uniform.Kp[i], per_joint.Kp[i]);
    EXPECT_EQ(uniform.Kd[i], per_joint.Kd[i]);
    EXPECT_EQ(uniform.Ki[i], per_joint.Ki[i]);
  }
}

}  // namespace
}  // namespace mbgen
