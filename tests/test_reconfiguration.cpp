// Reconfiguration while running (docs/reconfiguration.md): the model handle, Control::reconfigure
// against a copy of the controller that only predicts, the topology checks, the rebuilt
// trajectory against its pattern and central differences, the CLI's refusals, and the three
// scenarios of examples/reconfiguration/ through `mbgen simulate`.
#include "mbgen/control/control.hpp"
#include "mbgen/control/reshape.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/generator/compiled_model.hpp"
#include "mbgen/simulation/simulation.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/counting_allocator.hpp"
#include "support/process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <memory>
#include <random>
#include <sstream>

namespace mbgen {
namespace {

using testing::run_program;
using testing::TempDir;

std::string example(const std::string& file) {
  return std::string(MBGEN_SOURCE_DIR) + "/examples/" + file;
}
ResolvedModel load(const std::string& file) { return load_model_file(example(file)); }

// ---- The model handle --------------------------------------------------------------------

TEST(ModelRefTest, GivesTheModelsOwnResultsBitForBit) {
  const ResolvedModel model = load("topologies/quadruped.json");
  const NumericModel numeric(model);
  const control::ModelRef<double> ref(numeric);
  ASSERT_TRUE(ref.bound());
  const int n = ref.nv();
  ASSERT_EQ(n, 12);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> q(n), qd(n), tau(n), a(n * n), b(n * n), c(4 * n * n), d(4 * n * n);
  for (int i = 0; i < n; ++i) q[i] = u(rng), qd[i] = u(rng), tau[i] = u(rng);
  numeric.mass_matrix(q.data(), a.data());
  ref.mass_matrix(q.data(), b.data());
  EXPECT_EQ(a, b);
  std::vector<double> e(2 * n * n), f(2 * n * n);   // df/du: 2n x n
  numeric.state_jacobians(q.data(), qd.data(), tau.data(), c.data(), e.data());
  ref.state_jacobians(q.data(), qd.data(), tau.data(), d.data(), f.data());
  EXPECT_EQ(c, d);
  EXPECT_EQ(e, f);
  std::vector<double> x(n), y(n);
  numeric.forward_dynamics(q.data(), qd.data(), tau.data(), x.data());
  ref.forward_dynamics(q.data(), qd.data(), tau.data(), y.data());
  EXPECT_EQ(x, y);
  EXPECT_FALSE(control::ModelRef<double>().bound());
}

// ---- Control::reconfigure ----------------------------------------------------------------

using Handle = control::ModelRef<double>;
using ControlType = control::Control<Handle, 16, double>;

// A controller on chain4 after `steps` steps of a sine, with the EKF or without.
struct Fixture {
  ResolvedModel before = load("reconfiguration/chain4.json");
  ResolvedModel after = load("reconfiguration/chain4_branch.json");
  NumericModel model_before{before}, model_after{after};
  sim::Scenario scenario;
  std::unique_ptr<ControlType> control = std::make_unique<ControlType>();

  explicit Fixture(control::StrategyKind strategy, int steps = 300) {
    scenario.controller = strategy;
    scenario.estimator = control::kEkfEstimator;
    scenario.noise_variance = 3e-4;
    scenario.trajectory = sim::sine_trajectory(4, 0.3, 0.25, 0.785);
    const sim::ControllerSetup setup =
        sim::controller_setup(before, model_before, scenario);
    EXPECT_TRUE(sim::configure_controller(*control, Handle(model_before), setup));
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0.0, 0.017);
    double q_d[4], qd_d[4], qdd_d[4], y[4], tau[4];
    for (int k = 0; k < steps; ++k) {
      scenario.trajectory->evaluate(k * 1e-3, q_d, qd_d, qdd_d);
      for (int i = 0; i < 4; ++i) y[i] = q_d[i] + noise(rng);
      control->step(q_d, qd_d, qdd_d, y, tau);
    }
  }
};

// The change to chain4_branch (b0, b1 new) as the simulator builds it.
struct Change {
  std::vector<int> previous;
  sim::ControllerSetup setup;
  control::Gains<double, 16> gains;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Q, P0, R;
  control::Reconfiguration<double, 16> change{};

  Change(const Fixture& f) {
    previous = sim::previous_joint_indices(f.before, f.after);
    sim::Scenario s = f.scenario;
    s.trajectory = sim::reshape_trajectory(*f.scenario.trajectory, f.after, previous, 0.3);
    setup = sim::controller_setup(f.after, f.model_after, s);
    sim::set_gains(gains, setup);
    Q = setup.Q;
    P0 = setup.P0;
    R = setup.R;
    change = {previous.data(), setup.lower.data(), setup.upper.data(), setup.effort.data(),
              &gains, setup.coupling.data(), Q.data(), P0.data(), R.data()};
  }
};

TEST(ControlReconfigureTest, CarriesEstimateAndCovarianceBlockOfPersistingJoints) {
  Fixture f(control::kComputedTorque);
  const Change c(f);
  ASSERT_EQ(c.previous, (std::vector<int>{0, 1, 2, 3, -1, -1}));
  // Expected: the old filter predicted over the last sample on the old model, nothing else.
  auto expected = std::make_unique<ControlType>(*f.control);
  expected->ekf().predict(f.model_before, expected->tau(), expected->terms(), 1e-3);
  const double y[6] = {0.01, 0.02, 0.03, 0.04, 0.05, 0.06};
  ASSERT_TRUE(f.control->reconfigure(Handle(f.model_after), c.change, y));
  const auto& ekf = f.control->ekf();
  ASSERT_EQ(ekf.dof(), 6);
  const int n = 6, m = 4;
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(ekf.q()[i], expected->ekf().q()[i]);
    EXPECT_EQ(ekf.qd()[i], expected->ekf().qd()[i]);
    for (int j = 0; j < 4; ++j) {   // angle-angle, angle-velocity, velocity-velocity blocks
      EXPECT_EQ(ekf.covariance(i, j), expected->ekf().covariance(i, j));
      EXPECT_EQ(ekf.covariance(i, n + j), expected->ekf().covariance(i, m + j));
      EXPECT_EQ(ekf.covariance(n + i, n + j), expected->ekf().covariance(m + i, m + j));
    }
    EXPECT_NE(ekf.covariance(0, 3), 0.0);   // a cross term really is carried
    EXPECT_EQ(f.control->tau()[i], expected->tau()[i]);
  }
  for (int i = 4; i < 6; ++i) {   // new joints: measured angle, at rest, P0, no torque
    EXPECT_EQ(ekf.q()[i], y[i]);
    EXPECT_EQ(ekf.qd()[i], 0.0);
    EXPECT_EQ(ekf.covariance(i, i), c.P0(i, i));
    EXPECT_EQ(ekf.covariance(n + i, n + i), c.P0(n + i, n + i));
    EXPECT_EQ(ekf.covariance(0, i), 0.0);
    EXPECT_EQ(f.control->tau()[i], 0.0);
  }
  // The next step corrects the carried estimate without predicting again and is no first step.
  auto corrected = std::make_unique<control::Ekf<double, 16>>(f.control->ekf());
  corrected->correct(y);
  double q_d[6] = {}, qd_d[6] = {}, qdd_d[6] = {}, tau[6];
  f.control->step(q_d, qd_d, qdd_d, y, tau);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(f.control->ekf().state()[i], corrected->state()[i]);
}

TEST(ControlReconfigureTest, KeepsThePidIntegralAndTakesTheNewGains) {
  Fixture f(control::kPid);
  const Change c(f);
  std::vector<double> integral(f.control->strategy().integral(),
                               f.control->strategy().integral() + 4);
  const double y[6] = {};
  ASSERT_TRUE(f.control->reconfigure(Handle(f.model_after), c.change, y));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(f.control->strategy().integral()[i], integral[i]);
  EXPECT_NE(integral[0], 0.0);
  EXPECT_EQ(f.control->strategy().integral()[4], 0.0);
  EXPECT_EQ(f.control->strategy().gains().Kp(5, 5), c.setup.Kp(5, 5));
  EXPECT_EQ(f.control->dof(), 6);
}

TEST(ControlReconfigureTest, TheSwitchAndTheNextStepNeverTouchTheHeap) {
  Fixture f(control::kComputedTorque);
  const Change c(f);
  const double y[6] = {}, q_d[6] = {}, qd_d[6] = {}, qdd_d[6] = {};
  double tau[6];
  const Handle after(f.model_after);
  namespace counter = testing::allocation_counter;
  counter::allocations = 0;
  counter::counting = true;
  const bool ok = f.control->reconfigure(after, c.change, y);
  f.control->step(q_d, qd_d, qdd_d, y, tau);
  counter::counting = false;
  EXPECT_TRUE(ok);
  EXPECT_EQ(counter::allocations.load(), 0);
}

TEST(ControlReconfigureTest, RefusesBadChangesAndChangesNothing) {
  Fixture f(control::kComputedTorque);
  Change c(f);
  const double y[6] = {};
  const double q0 = f.control->ekf().q()[0];
  c.previous[4] = 7;   // no joint 7 before
  c.change.previous_index = c.previous.data();
  EXPECT_FALSE(f.control->reconfigure(Handle(f.model_after), c.change, y));
  c.previous[4] = -1;
  c.Q(0, 5) = c.Q(5, 0) = 1e-3;   // b1 and m0 are one component: allowed
  std::vector<int> split = c.setup.coupling;
  split[5] = 5;                    // b1 on its own, but Q couples it to m0
  c.change.coupling = split.data();
  EXPECT_FALSE(f.control->reconfigure(Handle(f.model_after), c.change, y));
  EXPECT_EQ(f.control->dof(), 4);
  EXPECT_EQ(f.control->ekf().q()[0], q0);
  Fixture fresh(control::kComputedTorque, 0);   // before the first step
  const Change c2(fresh);
  EXPECT_FALSE(fresh.control->reconfigure(Handle(fresh.model_after), c2.change, y));
}

// ---- Topologies, the plant's state, the rebuilt trajectory --------------------------------

TEST(ReconfigurationTopologyTest, ChecksThatAShapeCanFollowAnother) {
  const ResolvedModel snake5 = load("topologies/snake5.json");
  EXPECT_EQ(sim::reconfiguration_problem(snake5, load("reconfiguration/snake6.json")), "");
  EXPECT_NE(sim::reconfiguration_problem(snake5, load("topologies/quadruped.json"))
                .find("base module is \"torso\""), std::string::npos);
  EXPECT_NE(sim::reconfiguration_problem(snake5, load("models/double_pendulum.json"))
                .find("topology files"), std::string::npos);
  ResolvedModel moved = load("reconfiguration/snake6.json");
  moved.modules[3].parent_dock = "left";
  EXPECT_NE(sim::reconfiguration_problem(snake5, moved).find("module \"m3\""),
            std::string::npos);
  EXPECT_TRUE(sim::same_topology(snake5, load("topologies/snake5.json")));
  EXPECT_FALSE(sim::same_topology(snake5, load("reconfiguration/snake6.json")));
  const ResolvedModel q = load("topologies/quadruped.json");
  const std::vector<int> p =
      sim::previous_joint_indices(q, load("reconfiguration/quadruped_three_legs.json"));
  EXPECT_EQ(p, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
}

// control::organism_change on hand-made shapes: a base "b" with "c" on its front dock. Each
// change below is one the rule must name, with the module it concerns.
struct HandShape {
  std::vector<control::Docking> docked;
  double g[3] = {0.0, 0.0, -9.81};
  int modules() const { return static_cast<int>(docked.size()); }
  control::Docking module(int m) const { return docked[static_cast<std::size_t>(m)]; }
  const double* gravity() const { return g; }
};

TEST(ReconfigurationTopologyTest, TheOrganismRuleNamesEachChangeAndItsModule) {
  const control::Docking base = {"b", "", 0, -1, -1, 0.0, false};
  const control::Docking c = {"c", "b", 0, 0, 1, 0.0, false};
  const control::Docking d = {"d", "c", 1, 0, 1, 0.0, false};
  const HandShape before{{base, c}};
  const control::OrganismCheck grown = control::organism_change(before, HandShape{{base, c, d}});
  EXPECT_EQ(grown.change, control::kSameOrganism);
  EXPECT_EQ(grown.persisting, 2);   // d docked
  EXPECT_EQ(control::organism_change(before, HandShape{{base}}).persisting, 1);   // c undocked
  const control::Docking other_base = {"c", "", 0, -1, -1, 0.0, false};
  EXPECT_EQ(control::organism_change(before, HandShape{{other_base}}).change, control::kOtherBase);
  HandShape tilted{{base, c}};
  tilted.g[0] = 1.0;
  EXPECT_EQ(control::organism_change(before, tilted).change, control::kOtherGravity);
  control::Docking changed = c;
  changed.type = 1;
  const control::OrganismCheck typed =
      control::organism_change(before, HandShape{{base, d, changed}});
  EXPECT_EQ(typed.change, control::kOtherType);
  EXPECT_EQ(typed.module, 2);
  changed = c;
  changed.dock = 2;
  EXPECT_EQ(control::organism_change(before, HandShape{{base, changed}}).change,
            control::kOtherDocking);
  changed = c;
  changed.rotation = 90.0;
  EXPECT_EQ(control::organism_change(before, HandShape{{base, changed}}).change,
            control::kOtherRotationOrLock);
  changed = c;
  changed.locked = true;
  EXPECT_EQ(control::organism_change(before, HandShape{{base, changed}}).change,
            control::kOtherRotationOrLock);
}

TEST(ReconfigurationPlantTest, PersistingJointsKeepTheirStateAndNewOnesArriveAtRest) {
  Eigen::VectorXd q(3), qd(3);
  q << 0.1, 0.2, 0.3;
  qd << 1.0, 2.0, 3.0;
  sim::carry_plant_state({2, -1, 0}, q, qd);
  EXPECT_EQ(q, Eigen::Vector3d(0.3, 0.0, 0.1));
  EXPECT_EQ(qd, Eigen::Vector3d(3.0, 0.0, 1.0));
}

TEST(ReshapeTrajectoryTest, PersistingJointsGoOnAndANewJointRampsIntoTheSineAlongTheChain) {
  const ResolvedModel before = load("reconfiguration/chain4.json");
  const ResolvedModel after = load("reconfiguration/chain4_branch.json");
  const double phase = 0.785, t_event = 1.0;
  const auto sine = sim::sine_trajectory(4, 0.3, 0.25, phase);
  const auto reshaped = sim::reshape_trajectory(
      *sine, after, sim::previous_joint_indices(before, after), t_event);
  ASSERT_EQ(reshaped->dof(), 6);
  double a[4], ad[4], add[4], b[6], bd[6], bdd[6];
  for (double t : {1.0, 1.13, 2.7}) {
    sine->evaluate(t, a, ad, add);
    reshaped->evaluate(t, b, bd, bdd);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(b[i], a[i], 1e-15);
  }
  reshaped->evaluate(t_event, b, bd, bdd);   // b0 and b1 arrive at rest at 0
  EXPECT_EQ(b[4], 0.0);
  EXPECT_EQ(bd[5], 0.0);
  EXPECT_EQ(bdd[5], 0.0);
  // After the ramp: b0 hangs from m2, one phase later; b1 one more.
  const double omega = 2 * M_PI * 0.25, t = t_event + sim::kRampInDuration + 0.2;
  reshaped->evaluate(t, b, bd, bdd);
  EXPECT_NEAR(b[4], 0.3 * std::sin(omega * t - 3 * phase), 1e-15);
  EXPECT_NEAR(b[5], 0.3 * std::sin(omega * t - 4 * phase), 1e-15);
  // Inside the ramp the derivatives are those of q_d (central differences, O(h^2)).
  const double h = 1e-5, tm = t_event + 0.1;
  double p[6], m[6], unused[6];
  reshaped->evaluate(tm + h, p, unused, unused);
  reshaped->evaluate(tm - h, m, unused, unused);
  reshaped->evaluate(tm, b, bd, bdd);
  EXPECT_NEAR(bd[4], (p[4] - m[4]) / (2 * h), 1e-8);
  EXPECT_NEAR(bdd[4], (p[4] - 2 * b[4] + m[4]) / (h * h), 1e-4);
}

TEST(ReshapeTrajectoryTest, TheLegsThatPersistKeepTheirPhaseOfTheGait) {
  const ResolvedModel before = load("topologies/quadruped.json");
  const ResolvedModel after = load("reconfiguration/quadruped_three_legs.json");
  const auto gait = sim::gait_trajectory(before, 0.3, 1.0, M_PI / 2);
  const auto reshaped = sim::reshape_trajectory(
      *gait, after, sim::previous_joint_indices(before, after), 1.0);
  double a[12], ad[12], add[12], b[10], bd[10], bdd[10];
  for (double t : {1.0, 1.37}) {
    gait->evaluate(t, a, ad, add);
    reshaped->evaluate(t, b, bd, bdd);
    for (int i = 0; i < 10; ++i) EXPECT_NEAR(b[i], a[i], 1e-15) << i;
  }
}

// ---- `mbgen simulate --reconfigure` --------------------------------------------------------

testing::RunResult simulate(std::vector<std::string> args) {
  args.insert(args.begin(), {MBGEN_EXE, "simulate"});
  return run_program(args);
}

TEST(ReconfigureCommandTest, RefusesBadEventsNamingThem) {
  const std::string snake5 = example("topologies/snake5.json");
  const std::string snake6 = example("reconfiguration/snake6.json");
  const std::vector<std::string> base = {snake5, "--controller", "pd", "--duration", "1"};
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--reconfigure", "x:" + snake6}, "--reconfigure (time)"},
      {{"--reconfigure", snake6}, "is not T:FILE"},
      {{"--reconfigure", "0.5:/no/such.json"}, "/no/such.json: no such file"},
      {{"--reconfigure", "1.5:" + snake6}, "within the run"},
      {{"--reconfigure", "0.5:" + example("topologies/quadruped.json")}, "base module"},
      {{"--reconfigure", "0.5:" + example("models/double_pendulum.json")}, "topology files"},
      {{"--reconfigure", "0.6:" + snake6, "--reconfigure", "0.5:" + snake5}, "time order"},
      {{"--also", snake6}, "--model generated"},
      {{"--reconfigure", "0.5:" + snake6, "--kp", "100"}, "sized for one topology"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = base;
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto run = simulate(args);
    EXPECT_EQ(run.code, 2) << testing::describe(run);
    EXPECT_NE(run.err.find(c.message), std::string::npos) << testing::describe(run);
  }
}

TEST(ReconfigureCommandTest, CsvHasAColumnBlockPerModuleEmptyWhereAbsent) {
  TempDir dir("reconfigure");
  const auto run = simulate({example("reconfiguration/chain4.json"), "--controller", "pd",
                             "--duration", "0.01", "--reconfigure",
                             "0.004:" + example("reconfiguration/chain4_branch.json"),
                             "--reconfigure", "0.008:" + example("reconfiguration/chain4.json"),
                             "--csv", (dir / "run.csv").string()});
  ASSERT_EQ(run.code, 0) << testing::describe(run);
  std::istringstream csv(testing::read_text(dir / "run.csv"));
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,q_des_m0,q_m0,qd_m0,y_m0,q_est_m0,qd_est_m0,tau_m0,", 0), 0u)
      << header;
  EXPECT_NE(header.find(",q_des_b0,q_b0,"), std::string::npos);
  std::vector<std::string> rows;
  while (std::getline(csv, row)) rows.push_back(row);
  ASSERT_EQ(rows.size(), 11u);
  const std::string absent = std::string(14, ',');   // b0 and b1: 7 empty cells each
  EXPECT_EQ(rows[3].substr(rows[3].size() - 14), absent) << rows[3];
  EXPECT_NE(rows[4].substr(rows[4].size() - 14), absent) << rows[4];
  EXPECT_EQ(rows[8].substr(rows[8].size() - 14), absent) << rows[8];
}

// A scenario of examples/reconfiguration/ (README.md there): computed torque + EKF, the
// original noise.
struct ScenarioRun {
  nlohmann::json summary;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;   // NaN where a cell is empty
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells(1);
  for (char ch : line) {
    if (ch == ',') {
      cells.emplace_back();
    } else {
      cells.back().push_back(ch);
    }
  }
  return cells;
}

ScenarioRun run_scenario(std::vector<std::string> args) {
  TempDir dir("reconfigure-scenario");
  const std::vector<std::string> common = {"--controller", "computed-torque", "--estimator",
                                           "ekf", "--noise", "3e-4", "--json", "--csv",
                                           (dir / "run.csv").string()};
  args.insert(args.end(), common.begin(), common.end());
  const auto run = simulate(args);
  EXPECT_EQ(run.code, 0) << testing::describe(run);
  ScenarioRun r;
  r.summary = nlohmann::json::parse(run.out);
  std::istringstream csv(testing::read_text(dir / "run.csv"));
  std::string line;
  std::getline(csv, line);
  r.header = split(line);
  while (std::getline(csv, line)) {
    std::vector<double> row;
    for (const std::string& cell : split(line))
      row.push_back(cell.empty() ? std::nan("") : std::stod(cell));
    r.rows.push_back(row);
  }
  return r;
}

// What must show of every scenario: no divergence, recovery within 0.5 s, the model path, and
// a bounded torque step: at most the joint's own largest sample-to-sample change over the
// 0.5 s before the event (the noise moves the torque that much every run) plus a tenth of its
// actuator's 1.5 N m. A controller that restarted its estimate at (y, 0) would jump by the
// velocity feedback Kd qd M, several N m on these organisms.
void expect_good_events(const ScenarioRun& r, const std::vector<std::string>& models) {
  EXPECT_FALSE(r.summary["diverged"].get<bool>());
  const auto& events = r.summary["reconfigurations"];
  ASSERT_EQ(events.size(), models.size());
  for (std::size_t e = 0; e < events.size(); ++e) {
    const auto& event = events[e];
    EXPECT_EQ(event["model"], models[e]);
    ASSERT_TRUE(event["recovery_time"].is_number()) << event;
    EXPECT_LT(event["recovery_time"].get<double>(), 0.5) << event;
    const long k = std::lround(event["t"].get<double>() / 1e-3);
    for (std::size_t p = 0; p < event["persisting"].size(); ++p) {
      const int c = r.column("tau_" + event["persisting"][p].get<std::string>());
      ASSERT_GE(c, 0);
      double jitter = 0.0;
      for (long j = k - 500; j < k; ++j)
        jitter = std::max(jitter, std::abs(r.rows[j][c] - r.rows[j - 1][c]));
      const double step = event["torque_step"][p].get<double>();
      EXPECT_NEAR(step, std::abs(r.rows[k][c] - r.rows[k - 1][c]), 1e-9);
      EXPECT_LE(step, jitter + 0.15) << event["persisting"][p] << " at " << event["t"];
    }
  }
}

TEST(ReconfigurationScenarioTest, QuadrupedLosesALegAndTheNumericFallbackTakesOver) {
  const ScenarioRun r = run_scenario(
      {example("topologies/quadruped.json"), "--trajectory", "gait", "--duration", "2",
       "--reconfigure", "1:" + example("reconfiguration/quadruped_three_legs.json")});
  expect_good_events(r, {"numeric"});
  EXPECT_EQ(r.summary["reconfigurations"][0]["dof_after"], 10);
}

TEST(ReconfigurationScenarioTest, ChainDocksABranchThenUndocksIt) {
  const ScenarioRun r = run_scenario(
      {example("reconfiguration/chain4.json"), "--trajectory", "sine", "--duration", "3.5",
       "--reconfigure", "1:" + example("reconfiguration/chain4_branch.json"), "--reconfigure",
       "2.5:" + example("reconfiguration/chain4.json")});
  expect_good_events(r, {"numeric", "numeric"});
  const auto& rms = r.summary["rms_error"];
  for (const auto& e : rms) EXPECT_LT(e.get<double>(), 0.01);   // the branch's joints too
}

// ---- With generated code (label generated) ------------------------------------------------

TEST(ReconfigurationGeneratedTest, SnakeDocksASixthModuleAndRunsItsGeneratedModel) {
  const std::string snake6 = example("reconfiguration/snake6.json");
  const ScenarioRun r = run_scenario(
      {example("topologies/snake5.json"), "--trajectory", "sine", "--duration", "2",
       "--bandwidth", "12", "--model", "generated", "--also", snake6, "--reconfigure",
       "1:" + snake6});
  expect_good_events(r, {"generated"});
}

TEST(ReconfigurationGeneratedTest, TheBranchIsUnseenTheChainIsTheFirmwaresOwn) {
  const ScenarioRun r = run_scenario(
      {example("reconfiguration/chain4.json"), "--trajectory", "sine", "--duration", "3.5",
       "--model", "generated", "--reconfigure",
       "1:" + example("reconfiguration/chain4_branch.json"), "--reconfigure",
       "2.5:" + example("reconfiguration/chain4.json")});
  expect_good_events(r, {"numeric", "generated"});
}

// The numeric fallback after the quadruped loses a leg against the generated model of the
// three-legged topology in the same run (the same state at the event): the two model paths.
TEST(ReconfigurationGeneratedTest, NumericFallbackAgreesWithTheGeneratedModelAfterTheEvent) {
  const ResolvedModel quadruped = load("topologies/quadruped.json");
  auto three_legs =
      std::make_shared<const ResolvedModel>(load("reconfiguration/quadruped_three_legs.json"));
  sim::Scenario s;
  s.controller = control::kComputedTorque;
  s.estimator = control::kEkfEstimator;
  s.noise_variance = 3e-4;
  s.duration = 1.5;
  s.trajectory = sim::gait_trajectory(quadruped, 0.3, 1.0, M_PI / 2);
  s.reconfigurations = {{1.0, three_legs}};
  const NumericModel numeric(quadruped);
  const sim::SimulationResult fallback = sim::simulate(quadruped, numeric, s);
  std::shared_ptr<const generator::CompiledModel> compiled =
      generator::CompiledModel::build(*three_legs, generator::GenerateOptions{});
  s.controller_models = [compiled](const ResolvedModel&) {
    sim::ControllerModelChoice c;
    c.model = control::ModelRef<double>(*compiled);
    c.kind = "generated";
    c.owner = compiled;
    return c;
  };
  const sim::SimulationResult generated = sim::simulate(quadruped, numeric, s);
  ASSERT_EQ(fallback.reconfigurations.size(), 1u);
  EXPECT_EQ(fallback.reconfigurations[0].model, "numeric");
  EXPECT_EQ(generated.reconfigurations[0].model, "generated");
  const long k = fallback.reconfigurations[0].sample;
  ASSERT_EQ(fallback.samples(), generated.samples());
  const int rows = fallback.samples() - static_cast<int>(k);
  for (int c = 0; c < 10; ++c) {
    EXPECT_EQ(fallback.q.col(c).head(k), generated.q.col(c).head(k));   // the same state
    for (const auto& [a, b] : {std::pair{&fallback.q, &generated.q},
                               std::pair{&fallback.q_est, &generated.q_est},
                               std::pair{&fallback.qd_est, &generated.qd_est},
                               std::pair{&fallback.tau, &generated.tau}})
      EXPECT_LT((a->col(c).tail(rows) - b->col(c).tail(rows)).cwiseAbs().maxCoeff(), 1e-9) << c;
  }
  EXPECT_TRUE(fallback.tau.col(10).tail(rows).array().isNaN().all());   // rr_hip undocked
}

}  // namespace
}  // namespace mbgen
