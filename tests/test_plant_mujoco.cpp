// MuJoCo as the simulator's plant (docs/plant.md): with a fixed base and no ground it gives the
// numeric plant's trajectory (both RK4 at the same step), and MuJoCo's semi-implicit Euler
// converges to it at first order; a floating organism keeps its centre of mass without gravity
// (momentum), rests on the ground without creeping, reads the joint its free base replaced as
// the base's turn; bad numbers stop the run; and the command line's options, JSON and
// pictures.
#include "mbgen/plant/mujoco_plant.hpp"
#include "mbgen/plant/views.hpp"
#include "mbgen/simulation/simulation.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/process.hpp"
#include "support/random_models.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

namespace mbgen {
namespace {

namespace fs = std::filesystem;
using plant::MujocoPlant;
using plant::MujocoPlantOptions;

const std::string kExamples = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/";

ResolvedModel example(const std::string& name) { return load_model_file(kExamples + name); }

sim::Scenario scenario(control::StrategyKind controller,
                       std::shared_ptr<sim::Trajectory> trajectory, double duration) {
  sim::Scenario s;
  s.controller = controller;
  s.trajectory = std::move(trajectory);
  s.duration = duration;
  return s;
}

double max_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return HUGE_VAL;
  return (a - b).cwiseAbs().maxCoeff();
}

// The run on MuJoCo (fixed base, no ground) against the same run on the numeric plant.
double fixed_base_difference(const ResolvedModel& model, sim::Scenario s,
                             plant::Integrator integrator = plant::Integrator::Rk4) {
  const sim::SimulationResult numeric = sim::simulate(model, s);
  MujocoPlantOptions o;
  o.integrator = integrator;
  s.plant = std::make_shared<MujocoPlant>(model, o);
  const sim::SimulationResult mujoco = sim::simulate(model, s);
  EXPECT_FALSE(numeric.diverged || mujoco.diverged);
  // Off the joint limits, where the plants agree on the physics (docs/plant.md).
  EXPECT_LT(numeric.q.cwiseAbs().maxCoeff(), 0.7);
  return std::max(max_difference(numeric.q, mujoco.q), max_difference(numeric.qd, mujoco.qd));
}

TEST(MujocoPlantTest, FixedBaseWithoutGroundFollowsTheNumericPlant) {
  // Both integrate M qdd + b = tau by classical RK4 at dt with tau held: the same trajectory to
  // rounding. Different controllers, disturbances and noise, so every path is exercised.
  sim::Scenario pendulum =
      scenario(control::kComputedTorque, sim::sine_trajectory(2, 0.3, 1.0, 0.5), 2.0);
  pendulum.disturbances = {{0.5, 1, 0.1}};
  pendulum.noise_variance = 1e-6;
  EXPECT_LT(fixed_base_difference(example("pendulum2.json"), pendulum), 1e-9);
  sim::Scenario snake =
      scenario(control::kPid, sim::sine_trajectory(5, 0.1, 0.5, 0.785), 2.0);
  snake.bandwidth = 10.0;
  snake.estimator = control::kEkfEstimator;
  EXPECT_LT(fixed_base_difference(example("snake5.json"), snake), 1e-9);
  const ResolvedModel quadruped = example("quadruped.json");
  sim::Scenario gait = scenario(control::kComputedTorque,
                                sim::gait_trajectory(quadruped, 0.2, 0.5, 1.57), 1.0);
  EXPECT_LT(fixed_base_difference(quadruped, gait), 1e-9);
  testing::RandomTreeOptions tree;
  tree.dof = 5;
  tree.prismatic_fraction = 0.0;
  const ResolvedModel random = testing::random_tree(4, tree);
  sim::Scenario hold = scenario(control::kPdGravity, sim::step_trajectory(5, 0.2), 1.0);
  EXPECT_LT(fixed_base_difference(random, hold), 1e-9);
}

TEST(MujocoPlantTest, EulerConvergesToTheRk4TrajectoryAtFirstOrder) {
  const ResolvedModel model = example("pendulum2.json");
  sim::Scenario s =
      scenario(control::kPd, sim::sine_trajectory(2, 0.3, 1.0, 0.5), 1.0);
  s.control_dt = 1e-3;
  s.dt = 1e-3;
  const double coarse = fixed_base_difference(model, s, plant::Integrator::Euler);
  s.dt = 2.5e-4;
  const double fine = fixed_base_difference(model, s, plant::Integrator::Euler);
  // The numeric reference at dt = 2.5e-4 is exact to far below these errors.
  EXPECT_GT(coarse, 1e-5);
  EXPECT_NEAR(coarse / fine, 4.0, 1.0);
}

// The centre of mass of everything in MuJoCo.
Eigen::Vector3d centre_of_mass(const MujocoPlant& p) {
  const mjData* d = p.organism().data();
  return {d->subtree_com[0], d->subtree_com[1], d->subtree_com[2]};
}

// How far the centre of mass of a floating organism without gravity moves in 1 s of a step
// response at plant step dt (the joints driven by their motors, internal torques only).
double centre_of_mass_drift(const std::string& name, double dt) {
  ResolvedModel model = example(name);
  model.gravity.setZero();
  MujocoPlantOptions o;
  o.model.floating_base = true;
  auto p = std::make_shared<MujocoPlant>(model, o);
  sim::Scenario s = scenario(control::kPd, sim::step_trajectory(model.nv(), 0.3), 1.0);
  s.dt = dt;
  s.plant = p;
  sim::Scenario start = s;
  start.duration = 1e-3;
  sim::simulate(model, start);
  const Eigen::Vector3d before = centre_of_mass(*p);
  const sim::SimulationResult r = sim::simulate(model, s);
  EXPECT_FALSE(r.diverged) << name;
  EXPECT_GT(r.q.bottomRows(1).cwiseAbs().maxCoeff(), 0.1) << name << ": nothing moved";
  return (centre_of_mass(*p) - before).norm();
}

TEST(MujocoPlantTest, FloatingOrganismWithoutGravityKeepsItsCentreOfMass) {
  // Starting at rest with internal torques only, the momentum stays zero and the centre of
  // mass where it is: up to the integrator's error, which RK4 shrinks by more than 2^3 when
  // the step halves. The quadruped floats its locked torso; the snake's free base replaces
  // its first joint.
  for (const std::string name : {"quadruped.json", "snake5.json"}) {
    const double coarse = centre_of_mass_drift(name, 1e-3);
    const double fine = centre_of_mass_drift(name, 5e-4);
    EXPECT_LT(coarse, 1e-4) << name;
    EXPECT_LT(fine, std::max(coarse / 8.0, 1e-10)) << name << ": " << coarse << " then " << fine;
  }
}

TEST(MujocoPlantTest, OrganismRestsOnTheGroundWithoutCreeping) {
  for (bool wheels : {false, true}) {
    const ResolvedModel model = example("snake5.json");
    MujocoPlantOptions o;
    o.model.floating_base = o.model.ground = true;
    o.model.wheels = wheels;
    auto p = std::make_shared<MujocoPlant>(model, o);
    sim::Scenario s = scenario(control::kPd, sim::step_trajectory(5, 0.0), 2.0);
    s.plant = p;
    const sim::SimulationResult r = sim::simulate(model, s);
    ASSERT_FALSE(r.diverged);
    const double rest = wheels ? 0.055 : 0.05;   // the wheels lift the boxes by 5 mm
    EXPECT_NEAR(p->base().min_height, rest, 1e-3) << wheels;
    EXPECT_NEAR(p->base().max_height, rest, 1e-3) << wheels;
    EXPECT_LT(p->base().max_tilt, 1e-3) << wheels;
    EXPECT_LT(p->base().distance(), 1e-4) << wheels;
    EXPECT_FALSE(p->base().fell);
  }
}

// How far the snake lying on the ground travels in 1 s of the sine (computed torque, tail
// joints stiffened as in docs/plant.md), with or without the passive wheels.
double snake_distance(bool wheels) {
  const ResolvedModel model = example("snake5.json");
  MujocoPlantOptions o;
  o.model.floating_base = o.model.ground = true;
  o.model.wheels = wheels;
  auto p = std::make_shared<MujocoPlant>(model, o);
  sim::Scenario s = scenario(control::kComputedTorque,
                             sim::sine_trajectory(5, 0.3, 1.0, 0.785398), 1.0);
  s.plant = p;
  s.trajectory = plant::hold_joint(s.trajectory, p->passive_joint());
  s.Kp = Eigen::Vector<double, 5>(400, 400, 400, 1600, 6400).asDiagonal();
  s.Kd = Eigen::Vector<double, 5>(40, 40, 40, 80, 160).asDiagonal();
  plant::leave_joint_uncontrolled(model, NumericModel(model), p->passive_joint(), s);
  const sim::SimulationResult r = sim::simulate(model, s);
  EXPECT_FALSE(r.diverged || p->base().fell) << wheels;
  return p->base().distance();
}

TEST(MujocoPlantTest, WheelsLetTheSnakeTravelWhereFrictionHoldsIt) {
  // The original's finding: on its belly the snake's joints only drag it sideways against
  // Coulomb friction; on passive wheels that roll along the body and grip across it, the
  // travelling wave pushes it forward. Without wheels it must stay within half a module length
  // in 1 s (0.023 m measured), with them move more than one module length, 0.1 m (0.147 m).
  EXPECT_LT(snake_distance(false), 0.05);
  EXPECT_GT(snake_distance(true), 0.1);
}

TEST(MujocoPlantTest, KneeOffsetStandsTheQuadrupedOnItsFeet) {
  // Knee k pressed down by the angle a rotates the 0.1 m knee cube about its inner face's
  // centre, which sits at the torso centre's height: its lowest edge is 0.1 sin a + 0.05 cos a
  // below that centre. The gait starts the two groups at a = K -+ A, so the lowest foot (the
  // larger a) puts the torso centre at 0.1 sin(K + A) + 0.05 cos(K + A) = 0.1113 m for
  // K = 0.9, A = 0.3, where lying on the ground it would be 0.05 m.
  const ResolvedModel model = example("quadruped.json");
  MujocoPlantOptions o;
  o.model.floating_base = o.model.ground = true;
  auto p = std::make_shared<MujocoPlant>(model, o);
  sim::Scenario s = scenario(control::kComputedTorque,
                             sim::gait_trajectory(model, 0.3, 1.0, 1.5707963267948966, 0.9), 1e-3);
  s.plant = p;
  s.joint_limits = false;   // the knee works beyond the +-45 degree software limit
  sim::simulate(model, s);
  const double standing = 0.1 * std::sin(1.2) + 0.05 * std::cos(1.2);
  EXPECT_NEAR(p->base().max_height, standing, 1e-3);   // MuJoCo's soft contact sinks < 1 mm
  // With the fixed-base defaults the knees are too soft for the organism's weight (docs/plant.md):
  // over a gait cycle with the EKF and the original noise the torso sinks and tips. The load rule
  // (docs/control.md, "Loads the model lacks") stiffens them from their effort limits, and the
  // same run holds the torso within a few mm of standing (far above the lying 0.05 m) without
  // tipping.
  s.duration = 1.0;
  s.estimator = control::kEkfEstimator;
  s.noise_variance = 3e-4;
  s.noise_aware_bandwidth = true;
  const sim::SimulationResult soft = sim::simulate(model, s);
  ASSERT_FALSE(soft.diverged);
  EXPECT_LT(p->base().min_height, standing - 0.015);   // measured: 0.019 below
  EXPECT_GT(p->base().max_tilt, 0.1);
  s.unmodelled_loads = true;
  const sim::SimulationResult r = sim::simulate(model, s);
  ASSERT_FALSE(r.diverged);
  ASSERT_EQ(r.joint_bandwidth.size(), 12u);
  EXPECT_GT(p->base().min_height, standing - 0.005);
  EXPECT_LT(p->base().max_tilt, 0.05);
  EXPECT_FALSE(p->base().fell);
}

TEST(MujocoPlantTest, ReplacedJointReadsTheBasesTurn) {
  const ResolvedModel model = example("snake5.json");
  MujocoPlantOptions o;
  o.model.floating_base = true;
  MujocoPlant p(model, o);
  ASSERT_EQ(p.passive_joint(), 0);
  sim::Scenario s = scenario(control::kOpenLoop, sim::step_trajectory(5, 0.0), 1.0);
  const sim::detail::Setup setup = sim::detail::prepare(model, s);
  Eigen::VectorXd q(5), qd(5);
  q << 0.2, 0.1, 0.0, 0.0, 0.0;
  qd << 0.5, 0.0, 0.0, 0.0, 0.0;
  p.start(setup, s, q, qd);
  EXPECT_NEAR(q(0), 0.2, 1e-12);
  EXPECT_NEAR(qd(0), 0.5, 1e-12);
  EXPECT_NEAR(q(1), 0.1, 1e-12);
  p.displace(0, 0.3, q, qd);
  EXPECT_NEAR(q(0), 0.5, 1e-12);
  // Past a half turn the reading keeps counting rather than wrapping.
  p.displace(0, 3.0, q, qd);
  EXPECT_NEAR(q(0), 3.5, 1e-12);
}

TEST(MujocoPlantTest, BadNumbersStopTheRun) {
  const ResolvedModel model = example("pendulum2.json");
  MujocoPlant p(model, {});
  sim::Scenario s = scenario(control::kOpenLoop, sim::step_trajectory(2, 0.0), 1.0);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2), qd = Eigen::VectorXd::Zero(2);
  p.start(sim::detail::prepare(model, s), s, q, qd);
  const double tau[2] = {std::nan(""), 0.0};
  p.advance(tau, q, qd);   // MuJoCo warns on standard error and resets: we stop
  EXPECT_FALSE(q.allFinite());
}

// ---- The command line. -------------------------------------------------------------------

testing::RunResult mbgen(const std::vector<std::string>& args) {
  std::vector<std::string> command = {MBGEN_EXE};
  command.insert(command.end(), args.begin(), args.end());
  return testing::run_program(command);
}

TEST(MujocoPlantCliTest, PhysicsOptionsNeedThePhysicsPlant) {
  const std::string snake = kExamples + "snake5.json";
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--ground"}, {"--floating-base"}, {"--wheels"},
        {"--friction", "0.5"}, {"--plant", "mujoco", "--wheels"},
        {"--plant", "mujoco", "--ground", "--friction", "-1"}}) {
    std::vector<std::string> args = {"simulate", snake, "--controller", "pd"};
    args.insert(args.end(), extra.begin(), extra.end());
    const testing::RunResult r = mbgen(args);
    EXPECT_EQ(r.code, 2) << testing::describe(r);
    EXPECT_TRUE(r.out.empty());
  }
}

TEST(MujocoPlantCliTest, JsonCarriesTheBaseAndPicturesAreDrawn) {
  const testing::TempDir dir("plant-cli");
  const testing::RunResult r =
      mbgen({"simulate", kExamples + "quadruped.json", "--controller", "computed-torque",
             "--trajectory", "gait", "--duration", "0.5", "--plant", "mujoco", "--floating-base",
             "--ground", "--json", "--plot", (dir / "run.png").string()});
  ASSERT_EQ(r.code, 0) << testing::describe(r);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["plant"], "mujoco");
  EXPECT_TRUE(j["floating_base"].get<bool>());
  ASSERT_TRUE(j["base_xy"].is_array());
  ASSERT_GE(j["base_xy"].size(), 10u);   // every 0.05 s and the end
  EXPECT_DOUBLE_EQ(j["base_xy"].back()[0].get<double>(), 0.5);
  const auto& first = j["base_xy"].front();
  const auto& last = j["base_xy"].back();
  EXPECT_NEAR(j["distance"].get<double>(),
              std::hypot(last[1].get<double>() - first[1].get<double>(),
                         last[2].get<double>() - first[2].get<double>()),
              1e-12);
  EXPECT_LE(j["base_height"]["min"].get<double>(), j["base_height"]["max"].get<double>());
  EXPECT_LE(j["base_tilt"]["min"].get<double>(), j["base_tilt"]["max"].get<double>());
  EXPECT_TRUE(j["fell"].is_boolean());
  EXPECT_TRUE(j.contains("distance_per_cycle"));
  // On the ground the defaults are the load rule's: the knees (M_kk = 1/480 kg m^2, 1.5 N m)
  // at sqrt(720 / 0.05) = 120 rad/s, the heavy front spine joint at the design's bandwidth.
  EXPECT_EQ(j["gain_rule"], "load");
  ASSERT_EQ(j["joint_bandwidth"].size(), 12u);
  EXPECT_NEAR(j["joint_bandwidth"][5].get<double>(), 120.0, 1e-6);
  EXPECT_DOUBLE_EQ(j["joint_bandwidth"][0].get<double>(), j["bandwidth"].get<double>());
  for (const char* png : {"run.png", "run_top.png", "run_side.png"}) {
    ASSERT_TRUE(fs::exists(dir / png)) << png;
    EXPECT_GT(fs::file_size(dir / png), 10000u) << png;
  }
  // The snake has no legs: a top view only.
  const testing::RunResult snake =
      mbgen({"simulate", kExamples + "snake5.json", "--controller", "pd", "--duration", "0.2",
             "--plant", "mujoco", "--plot", (dir / "snake.png").string()});
  ASSERT_EQ(snake.code, 0) << testing::describe(snake);
  EXPECT_TRUE(fs::exists(dir / "snake_top.png"));
  EXPECT_FALSE(fs::exists(dir / "snake_side.png"));
}

// The pictures are outputs of the run like the CSV and the plot: when the side view cannot be
// put in place (its name is taken by a folder), none of them is (docs/cli.md, all or nothing).
TEST(MujocoPlantCliTest, APictureThatCannotBeWrittenLeavesNoOutput) {
  const testing::TempDir dir("plant-cli-atomic");
  fs::create_directories(dir / "run_side.png" / "inside");
  const testing::RunResult r =
      mbgen({"simulate", kExamples + "quadruped.json", "--controller", "computed-torque",
             "--trajectory", "gait", "--duration", "0.2", "--plant", "mujoco", "--floating-base",
             "--ground", "--csv", (dir / "run.csv").string(), "--plot",
             (dir / "run.png").string()});
  EXPECT_NE(r.code, 0) << testing::describe(r);
  EXPECT_NE(r.err.find((dir / "run_side.png").string()), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(".mbgen-"), std::string::npos) << "names a temporary: " << r.err;
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir.path()))
    left.push_back(entry.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"run_side.png"});   // the folder, and nothing else
  EXPECT_TRUE(fs::exists(dir / "run_side.png" / "inside"));
}

}  // namespace
}  // namespace mbgen
