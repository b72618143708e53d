// `mbgen firmware`: the emitted folder builds with its own CMakeLists on the host, and its host
// binary (the firmware through the HAL against the double-precision plant) reproduces
// `mbgen simulate` column by column: to 1e-9 with --scalar double, to the float tolerance of
// docs/firmware.md with --scalar float and with the Blackfin target. Also: bad input writes
// nothing, the output is deterministic, the trajectory table and the EKF defaults agree with the
// simulator's. One build per variant, shared by the test cases.
#include "mbgen/control/ekf.hpp"
#include "mbgen/topology/model_io.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/simulation.hpp"
#include "support/csv.hpp"
#include "support/process.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kExamples = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/";
const std::string kQuadruped = kExamples + "quadruped.json";
const std::string kSnake = kExamples + "snake5.json";

using mbgen::testing::RunResult;
using mbgen::testing::TempDir;
using mbgen::testing::describe;
using mbgen::testing::read_text;

RunResult run(const std::vector<std::string>& args) { return mbgen::testing::run_program(args); }

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The scenarios: the folder's controller options (shared with `mbgen simulate`) and the plant's
// options (shared with the host binary).
struct Scenario {
  std::string topology;
  std::vector<std::string> controller, plant;
};

// The main job's scenario and the snake's default sine, with the original sensor noise: the
// firmware's EKF is built for it (--noise), and its host run uses it by default.
const Scenario kQuadrupedGait = {
    kQuadruped,
    {"--controller", "computed-torque", "--estimator", "ekf", "--trajectory", "gait", "--noise",
     "3e-4"},
    {"--duration", "4"}};
const Scenario kSnakeSine = {
    kSnake,
    {"--controller", "computed-torque", "--estimator", "ekf", "--trajectory", "sine", "--noise",
     "3e-4"},
    {"--duration", "4"}};
// Gains and amplitude that keep the snake off its joint limits: hitting a limit is a
// discontinuity that turns rounding differences into different trajectories.
const Scenario kSnakePid = {
    kSnake,
    {"--controller", "pid", "--estimator", "none", "--trajectory", "sine", "--amplitude", "0.1",
     "--frequency", "0.5", "--bandwidth", "10"},
    {"--duration", "2", "--noise", "1e-8", "--seed", "7", "--disturbance", "0.5:2:-0.05",
     "--disturbance", "1.2:m4:0.03"}};

// One emitted and built folder per variant, kept for the whole test program.
struct Built {
  fs::path dir, host;
  std::string build_log;
  RunResult emit;
};

TempDir& scratch() {
  static TempDir dir("fw");
  return dir;
}

// ctest runs every test case in its own process: a case that only reads the folder emits it
// without building (build = false).
const Built& built(const std::string& key, const Scenario& s, const std::string& scalar,
                   const std::string& target, bool build_it = true) {
  static std::map<std::string, std::unique_ptr<Built>> cache;
  auto& slot = cache[key];
  if (slot) return *slot;
  slot = std::make_unique<Built>();
  Built& b = *slot;
  b.dir = scratch() / key;
  b.emit = run(with({MBGEN_EXE, "firmware", s.topology, "-o", b.dir.string(), "--scalar",
                     scalar, "--target", target},
                    s.controller));
  if (b.emit.code != 0 || !build_it) return b;
  const RunResult configure =
      run({"cmake", "-S", b.dir.string(), "-B", (b.dir / "build").string(),
           "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_C_FLAGS_RELEASE=-O1",
           "-DCMAKE_CXX_FLAGS_RELEASE=-O1"});
  b.build_log = configure.out + configure.err;
  if (configure.code != 0) return b;
  const RunResult build = run({"cmake", "--build", (b.dir / "build").string(), "-j2"});
  b.build_log += build.out + build.err;
  if (build.code != 0) return b;
  const std::string prefix = fs::path(s.topology).stem().string();
  b.host = b.dir / "build" / (prefix + "_host");
  return b;
}

using Csv = mbgen::testing::CsvTable;

// Angles (q_des, q, y, q_est) in rad; velocities and torques with their own tolerance.
struct Tolerance {
  double angle, rate;
};

// The largest difference over all cells; fails the test where a column exceeds its tolerance
// (first offence per column reported).
double compare(const Csv& a, const Csv& b, Tolerance tol) {
  EXPECT_EQ(a.header, b.header);
  EXPECT_EQ(a.rows.size(), b.rows.size());
  EXPECT_GT(a.rows.size(), 1000u);
  std::vector<bool> reported(a.header.size(), false);
  double worst = 0.0;
  for (std::size_t k = 0; k < std::min(a.rows.size(), b.rows.size()); ++k) {
    if (a.rows[k].size() != a.header.size() || b.rows[k].size() != a.header.size()) {
      ADD_FAILURE() << "row " << k << " has the wrong number of cells";
      return HUGE_VAL;
    }
    for (std::size_t c = 0; c < a.header.size(); ++c) {
      const std::string& name = a.header[c];
      const bool rate = name.rfind("qd_", 0) == 0 || name.rfind("tau_", 0) == 0;
      const double limit = name == "t" ? 0.0 : rate ? tol.rate : tol.angle;
      const double d = std::abs(a.rows[k][c] - b.rows[k][c]);
      worst = std::max(worst, d);
      if (!(d <= limit) && !reported[c]) {
        reported[c] = true;
        ADD_FAILURE() << name << " at row " << k << ": " << a.rows[k][c] << " against "
                      << b.rows[k][c] << " (tolerance " << limit << ")";
      }
    }
  }
  return worst;
}

Csv run_host(const Built& b, const Scenario& s, const std::string& key) {
  const fs::path csv = scratch() / (key + "-host.csv");
  const RunResult r = run(with({b.host.string()}, with(s.plant, {"--csv", csv.string()})));
  EXPECT_EQ(r.code, 0) << describe(r);
  return mbgen::testing::parse_csv_table(read_text(csv));
}

Csv run_simulate(const Scenario& s, const std::string& key) {
  const fs::path csv = scratch() / (key + "-simulate.csv");
  const RunResult r =
      run(with({MBGEN_EXE, "simulate", s.topology},
               with(s.controller, with(s.plant, {"--csv", csv.string()}))));
  EXPECT_EQ(r.code, 0) << describe(r);
  return mbgen::testing::parse_csv_table(read_text(csv));
}

// Warnings from the firmware's own sources and the host main (the generated model's are the
// generator's business).
std::string firmware_warnings(const std::string& log) {
  std::string found;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("warning:") == std::string::npos) continue;
    if (line.find("/src/") != std::string::npos || line.find("host/main.cpp") !=
                                                            std::string::npos)
      found += line + "\n";
  }
  return found;
}

// The host run against `mbgen simulate`; returns the host run.
Csv expect_matches(const std::string& key, const Scenario& s, const std::string& scalar,
                   const std::string& target, Tolerance tol, double at_least) {
  const Built& b = built(key, s, scalar, target);
  EXPECT_EQ(b.emit.code, 0) << describe(b.emit);
  EXPECT_FALSE(b.host.empty()) << b.build_log;
  if (b.host.empty()) return {};
  EXPECT_EQ(firmware_warnings(b.build_log), "");
  const Csv host = run_host(b, s, key);
  const Csv simulated = run_simulate(s, key);
  const double worst = compare(host, simulated, tol);
  // A float build that matched double to the last digit would not be running in float.
  EXPECT_GE(worst, at_least);
  return host;
}

// What docs/control.md asks of the default scenarios, on a run's CSV: the worst joint's RMS
// tracking error at most 0.02 rad, its velocity estimate's RMS error at most 0.2 rad/s, no
// sample after the first 0.1 s with a torque at the effort limit.
void expect_tracks(const Csv& csv, const std::string& topology, const std::string& label) {
  const mbgen::ResolvedModel model = mbgen::load_model_file(topology);
  const int n = model.nv();
  ASSERT_EQ(csv.header.size(), static_cast<std::size_t>(1 + 7 * n)) << label;
  for (int j = 0; j < n; ++j) {
    const double effort = *model.joints[static_cast<std::size_t>(j)].effort;
    double e = 0, v = 0;
    int saturated = 0;
    for (const std::vector<double>& row : csv.rows) {
      const double* block = row.data() + 1 + 7 * j;   // q_des, q, qd, y, q_est, qd_est, tau
      e += std::pow(block[0] - block[1], 2);
      v += std::pow(block[5] - block[2], 2);
      if (row[0] > 0.1 && std::abs(block[6]) >= effort) ++saturated;
    }
    const double rows = static_cast<double>(csv.rows.size());
    EXPECT_LE(std::sqrt(e / rows), 0.02) << label << " joint " << j;
    EXPECT_LE(std::sqrt(v / rows), 0.2) << label << " joint " << j;
    EXPECT_EQ(saturated, 0) << label << " joint " << j;
  }
}

// Float: the controller computes in float (unit roundoff 6e-8) while the plant and
// `mbgen simulate` stay in double; the measured gaps on these runs are at most 6e-6 rad in angle
// and 1.5e-4 in velocity and torque (docs/firmware.md), so 1e-4 rad and 1e-3 leave a margin of
// 7 or more while still catching any real difference (a sample's offset, a wrong gain).
const Tolerance kDouble = {1e-9, 1e-9};
const Tolerance kFloat = {1e-4, 1e-3};

TEST(FirmwareHost, QuadrupedGaitDoubleMatchesSimulate) {
  expect_matches("quadruped-double", kQuadrupedGait, "double", "portable", kDouble, 0.0);
}

TEST(FirmwareHost, QuadrupedGaitFloatMatchesSimulateToFloatPrecisionAndTracks) {
  const Csv host = expect_matches("quadruped-float", kQuadrupedGait, "float", "portable", kFloat,
                                  1e-9);
  expect_tracks(host, kQuadruped, "quadruped float");
}

TEST(FirmwareHost, SnakeSineFloatMatchesSimulateToFloatPrecisionAndTracks) {
  const Csv host = expect_matches("snake-sine-float", kSnakeSine, "float", "portable", kFloat,
                                  1e-9);
  expect_tracks(host, kSnake, "snake5 float");
}

TEST(FirmwareHost, QuadrupedBlackfinFloatMatchesSimulateToFloatPrecision) {
  expect_matches("quadruped-blackfin", kQuadrupedGait, "float", "blackfin", kFloat, 1e-9);
  const Built& b = built("quadruped-blackfin", kQuadrupedGait, "float", "blackfin");
  for (const char* name : {"dsp/vector.h", "dsp/matrix.h", "dsp/dsp_vector.c", "dsp/dsp_matrix.c"})
    EXPECT_TRUE(fs::exists(b.dir / name)) << name;
  EXPECT_NE(read_text(b.dir / "model/quadruped_dynamics.c").find("#include <matrix.h>"),
            std::string::npos);
  EXPECT_NE(read_text(b.dir / "mbgen_firmware.cmake").find("set(MBGEN_FW_TARGET blackfin)"),
            std::string::npos);
}

TEST(FirmwareHost, SnakePidWithNoiseAndDisturbancesDoubleMatchesSimulate) {
  expect_matches("snake-double", kSnakePid, "double", "portable", kDouble, 0.0);
}

TEST(FirmwareHost, SnakePidWithNoiseAndDisturbancesFloatMatchesSimulate) {
  expect_matches("snake-float", kSnakePid, "float", "portable", kFloat, 1e-9);
}

TEST(FirmwareFolder, ControlHeadersAreVerbatimCopies) {
  const Built& b = built("quadruped-emitted", kQuadrupedGait, "float", "portable", false);
  ASSERT_EQ(b.emit.code, 0) << describe(b.emit);
  // The controllers, the EKF and the trajectory table for the control step; the plant's RK4
  // step, joint limits and noise for the host build.
  const std::pair<const char*, const char*> folders[] = {
      {"runtime/include/mbgen/control", "control/mbgen/control"},
      {"runtime/include/mbgen/plant", "host/mbgen/plant"}};
  for (const auto& [from, to] : folders) {
    const fs::path source = fs::path(MBGEN_SOURCE_DIR) / from;
    int count = 0;
    for (const auto& entry : fs::directory_iterator(source)) {
      const fs::path copy = b.dir / to / entry.path().filename();
      EXPECT_EQ(read_text(copy), read_text(entry.path())) << copy;
      ++count;
    }
    EXPECT_GE(count, 3) << from;
  }
  EXPECT_TRUE(fs::exists(b.dir / "control/mbgen/control/trajectory_table.hpp"));
  for (const char* name : {"rk4.hpp", "joint_limits.hpp", "gaussian_noise.hpp"})
    EXPECT_TRUE(fs::exists(b.dir / "host/mbgen/plant" / name)) << name;
}

TEST(FirmwareFolder, ModuleTableFollowsTheTopology) {
  const Built& b = built("quadruped-emitted", kQuadrupedGait, "float", "portable", false);
  ASSERT_EQ(b.emit.code, 0) << describe(b.emit);
  const mbgen::ResolvedModel model = mbgen::load_model_file(kQuadruped);
  const std::string config = read_text(b.dir / "src/mbgen_config.hpp");
  // The locked torso is the base (module 0, no joint); the others follow in the file's order
  // (spine_f1 1, spine_f2 2, spine_r1 3, ...); fl_hip docks its rear to spine_f2's left side,
  // spine_r1 its rear to the torso's rear.
  int fl_hip = -1, spine_f2 = -1;
  for (const mbgen::ResolvedJoint& j : model.joints) {
    if (j.name == "fl_hip") fl_hip = j.index;
    if (j.name == "spine_f2") spine_f2 = j.index;
  }
  ASSERT_GE(fl_hip, 0);
  ASSERT_GE(spine_f2, 0);
  EXPECT_NE(config.find("{\"torso\", \"backbone\", -1, -1, -1, -1},"), std::string::npos)
      << config.substr(0, 3000);
  EXPECT_NE(config.find(fmt::format("{{\"fl_hip\", \"backbone\", {}, 2, 1, 2}},", fl_hip)),
            std::string::npos);
  EXPECT_NE(config.find(fmt::format("{{\"spine_r1\", \"backbone\", {}, 0, 2, 2}},",
                                    spine_f2 + 1)),
            std::string::npos);
  EXPECT_NE(config.find("static const int kModules = 13;"), std::string::npos);
  EXPECT_NE(read_text(b.dir / "src/mbgen_firmware.h").find("#define MBGEN_FW_DOF 12"),
            std::string::npos);
}

TEST(FirmwareFolder, SameInputGivesByteIdenticalFilesAndUnrelatedFilesStay) {
  TempDir dir;
  const fs::path out = dir / "fw";
  fs::create_directories(out);
  { std::ofstream(out / "notes.txt") << "mine\n"; }
  const std::vector<std::string> args = {MBGEN_EXE, "firmware", kSnake, "-o", out.string(),
                                         "--controller", "pd-gravity", "--trajectory", "sine"};
  const RunResult first = run(args);
  ASSERT_EQ(first.code, 0) << describe(first);
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.is_regular_file()) files[fs::relative(e.path(), out).string()] = read_text(e.path());
  EXPECT_EQ(files["notes.txt"], "mine\n");
  EXPECT_GT(files.size(), 20u);
  // Every written file is listed on stdout.
  int listed = 0;
  for (const auto& [name, text] : files) {
    if (name == "notes.txt") continue;
    EXPECT_NE(first.out.find((out / name).string() + "\n"), std::string::npos) << name;
    ++listed;
  }
  EXPECT_GT(listed, 20);
  const RunResult second = run(args);
  ASSERT_EQ(second.code, 0) << describe(second);
  EXPECT_EQ(second.out, first.out);
  for (const auto& [name, text] : files) EXPECT_EQ(read_text(out / name), text) << name;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.is_regular_file()) {
      EXPECT_EQ(files.count(fs::relative(e.path(), out).string()), 1u) << e.path();
    }
  }
}

TEST(FirmwareFolder, BadInputExitsTwoAndWritesNothing) {
  TempDir dir;
  const fs::path out = dir / "fw";
  const std::vector<std::vector<std::string>> cases = {
      {"firmware", (dir / "missing.json").string(), "-o", out.string()},
      {"firmware", kSnake, "-o", out.string(), "--controller", "fuzzy"},
      {"firmware", kSnake, "-o", out.string(), "--scalar", "half"},
      {"firmware", kSnake, "-o", out.string(), "--control-dt", "-0.001"},
      {"firmware", kSnake, "-o", out.string(), "--kp", "1,2"},
      {"firmware", kSnake, "-o", out.string(), "--trajectory", "gait"},   // no legs
  };
  for (const auto& c : cases) {
    const RunResult r = run(with({MBGEN_EXE}, c));
    EXPECT_EQ(r.code, 2) << fmt::format("{}", fmt::join(c, " ")) << "\n" << describe(r);
    EXPECT_FALSE(r.err.empty());
    EXPECT_FALSE(fs::exists(out)) << fmt::format("{}", fmt::join(c, " "));
  }
}

TEST(FirmwareTrajectory, TableGivesTheTrajectorysValues) {
  const mbgen::ResolvedModel quadruped = mbgen::load_model_file(kQuadruped);
  const std::vector<std::shared_ptr<mbgen::sim::Trajectory>> trajectories = {
      mbgen::sim::step_trajectory(5, 0.3, 0.25), mbgen::sim::sine_trajectory(5, 0.2, 0.7, 0.4),
      mbgen::sim::gait_trajectory(quadruped, 0.25, 1.3, 1.2)};
  for (const auto& trajectory : trajectories) {
    const auto table = trajectory->table();
    ASSERT_TRUE(table) << trajectory->name();
    const int n = trajectory->dof();
    EXPECT_EQ(table->start_at_rest, trajectory->name() == "step");
    std::vector<double> q(n), qd(n), qdd(n), tq(n), tqd(n), tqdd(n);
    for (double t : {0.0, 0.1, 0.25, 0.3337, 1.0, 7.9}) {
      trajectory->evaluate(t, q.data(), qd.data(), qdd.data());
      mbgen::sim::evaluate_table(*table, t, tq.data(), tqd.data(), tqdd.data());
      for (int i = 0; i < n; ++i) {
        // The gait's knee phase is summed in another order: rounding only.
        EXPECT_NEAR(tq[i], q[i], 1e-14) << trajectory->name() << " t " << t << " joint " << i;
        EXPECT_NEAR(tqd[i], qd[i], 1e-13) << trajectory->name() << " t " << t << " joint " << i;
        EXPECT_NEAR(tqdd[i], qdd[i], 1e-12) << trajectory->name() << " t " << t << " joint " << i;
      }
    }
  }
}

// The original preset (--ekf-preset original) is the filter's own initial set.
TEST(FirmwareConfig, OriginalPresetIsTheFiltersOwnDefaults) {
  const mbgen::ResolvedModel model = mbgen::load_model_file(kSnake);
  const mbgen::NumericModel numeric(model);
  const int n = model.nv();
  using Ekf = mbgen::control::Ekf<double, 8>;
  Ekf defaults, set;
  ASSERT_TRUE(defaults.init(n));
  ASSERT_TRUE(set.init(n));
  const mbgen::sim::EkfCovariances c =
      mbgen::sim::ekf_covariances(mbgen::sim::EkfPreset::Original, n, 3e-4, 20.0, 1e-3);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor buffer;
  buffer = c.Q;
  ASSERT_TRUE(set.set_process_noise(buffer.data()));
  buffer = c.P0;
  ASSERT_TRUE(set.set_initial_covariance(buffer.data()));
  buffer = c.R;
  ASSERT_TRUE(set.set_measurement_noise(buffer.data()));
  // Identical filters give identical covariances after a predict and a correct.
  std::vector<double> q(n, 0.1), qd(n, -0.2), tau(n, 0.05), y(n, 0.12);
  mbgen::control::DynamicsTerms<double, 8> terms;
  for (Ekf* f : {&defaults, &set}) {
    f->reset(q.data(), qd.data());
    f->predict(numeric, tau.data(), terms, 1e-3);
    ASSERT_TRUE(f->correct(y.data()));
  }
  for (int i = 0; i < 2 * n; ++i) {
    EXPECT_EQ(set.state()[i], defaults.state()[i]) << i;
    for (int j = 0; j < 2 * n; ++j)
      EXPECT_EQ(set.covariance(i, j), defaults.covariance(i, j)) << i << "," << j;
  }
}

}  // namespace
