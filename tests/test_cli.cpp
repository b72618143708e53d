// The `mbgen` command-line tool, run as a real process (MBGEN_EXE): exit codes, messages,
// summaries, the JSON it prints and whether its numbers agree with the library and with physics.
#include "mbgen/dynamics/chen_yang.hpp"
#include "mbgen/dynamics/dynamics.hpp"
#include "mbgen/dynamics/model.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/compare.hpp"
#include "support/examples.hpp"
#include "support/process.hpp"
#include "support/random_models.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using mbgen::testing::RunOptions;
using mbgen::testing::RunResult;
using mbgen::testing::TempDir;
using mbgen::testing::describe;
using mbgen::testing::read_text;
using mbgen::testing::run_program;
using mbgen::testing::write_text;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

// Runs mbgen with `args` in `dir`, so that relative paths in args refer to it.
RunResult run_mbgen(const TempDir& dir, const std::vector<std::string>& args) {
  std::vector<std::string> command = {MBGEN_EXE};
  command.insert(command.end(), args.begin(), args.end());
  RunOptions options;
  options.cwd = dir.path();
  return run_program(command, options);
}

std::string csv(const VectorXd& v) {
  std::string text;
  for (Eigen::Index i = 0; i < v.size(); ++i) text += (i ? "," : "") + fmt::format("{:.17g}", v[i]);
  return text;
}

VectorXd json_vector(const json& j) {
  VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[i] = j.at(i).get<double>();
  return v;
}

// A matrix printed as an array of rows; fails the test unless every row has `cols` entries.
MatrixXd json_matrix(const json& j, Eigen::Index rows, Eigen::Index cols) {
  EXPECT_TRUE(j.is_array());
  EXPECT_EQ(static_cast<Eigen::Index>(j.size()), rows);
  MatrixXd m = MatrixXd::Zero(rows, cols);
  for (Eigen::Index i = 0; i < rows && i < static_cast<Eigen::Index>(j.size()); ++i) {
    EXPECT_EQ(static_cast<Eigen::Index>(j.at(i).size()), cols) << "row " << i;
    for (Eigen::Index k = 0; k < cols && k < static_cast<Eigen::Index>(j.at(i).size()); ++k)
      m(i, k) = j.at(i).at(k).get<double>();
  }
  return m;
}

// Exact equality of two matrices (or vectors) of the same size, with the first difference.
::testing::AssertionResult Exactly(const MatrixXd& a, const MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << fmt::format("sizes differ: {}x{} and {}x{}", a.rows(), a.cols(), b.rows(), b.cols());
  }
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index k = 0; k < a.cols(); ++k)
      if (!(a(i, k) == b(i, k)))
        return ::testing::AssertionFailure()
               << fmt::format("({}, {}): {:.17g} != {:.17g}", i, k, a(i, k), b(i, k));
  return ::testing::AssertionSuccess();
}

std::vector<fs::path> example_files() {
  std::vector<fs::path> files;
  for (const std::string& path : mbgen::testing::example_model_paths()) files.push_back(path);
  return files;
}

// The models the CLI tests run on, written by the test itself as resolved-model files.
class CliTest : public ::testing::Test {
 protected:
  static constexpr double kM1 = 1.0, kL1 = 0.5, kM2 = 2.0, kL2 = 0.4;

  void SetUp() override {
    pendulum_ = (dir_ / "pendulum2.json").string();
    write_text(pendulum_, mbgen::to_json(mbgen::testing::double_pendulum(kM1, kL1, kM2, kL2))
                              .dump(2));
    mbgen::testing::RandomTreeOptions options;
    options.dof = 6;
    options.prismatic_fraction = 0.3;
    tree_ = (dir_ / "tree6.json").string();
    write_text(tree_, mbgen::to_json(mbgen::testing::random_tree(20240611, options)).dump(2));
  }

  RunResult run(const std::vector<std::string>& args) const { return run_mbgen(dir_, args); }

  // Runs eval and parses its output, failing the test if it does not exit 0 with valid JSON.
  json eval(const std::vector<std::string>& args) const {
    std::vector<std::string> full = {"eval"};
    full.insert(full.end(), args.begin(), args.end());
    const RunResult r = run(full);
    EXPECT_EQ(r.code, 0) << describe(r);
    EXPECT_EQ(r.err, "");
    try {
      return json::parse(r.out);
    } catch (const json::parse_error& e) {
      ADD_FAILURE() << "eval printed invalid JSON: " << e.what() << "\n" << r.out;
      return json::object();
    }
  }

  TempDir dir_;
  std::string pendulum_, tree_;
};

TEST_F(CliTest, VersionPrintsProjectVersion) {
  const RunResult r = run({"--version"});
  EXPECT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(r.out, std::string("mbgen ") + MBGEN_VERSION + "\n");
}

TEST_F(CliTest, HelpOfEveryCommandExitsZero) {
  const std::vector<std::vector<std::string>> cases = {
      {"--help"}, {"check", "--help"}, {"describe", "--help"}, {"eval", "--help"},
      {"generate", "--help"}};
  for (const auto& args : cases) {
    const RunResult r = run(args);
    EXPECT_EQ(r.code, 0) << args[0] << "\n" << describe(r);
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
  }
  EXPECT_NE(run({"eval", "--help"}).out.find("--engine"), std::string::npos);
}

TEST_F(CliTest, NoArgumentsPrintsHelpListingTheCommands) {
  const RunResult r = run({});
  EXPECT_EQ(r.code, 0) << describe(r);
  for (const char* command : {"check", "describe", "eval", "generate"})
    EXPECT_NE(r.out.find(command), std::string::npos) << r.out;
}

TEST_F(CliTest, CheckPrintsOneLineSummaryOfResolvedModel) {
  const RunResult r = run({"check", pendulum_});
  EXPECT_EQ(r.code, 0) << describe(r);
  // 1 kg + 2 kg, written out by hand.
  EXPECT_EQ(r.out, "pendulum2.json: ok: resolved model, 2 degrees of freedom, "
                   "total mass 3.000 kg\n");
  EXPECT_EQ(r.err, "");
}

TEST_F(CliTest, CheckPrintsSummaryForEveryExample) {
  const auto files = example_files();
  if (files.empty()) GTEST_SKIP() << "no examples/topologies/*.json or examples/models/*.json";
  for (const fs::path& file : files) {
    const mbgen::ResolvedModel model = mbgen::load_model_file(file.string());
    const std::string what =
        model.modules.empty() ? "resolved model"
                              : fmt::format("{} module{}", model.modules.size(),
                                            model.modules.size() == 1 ? "" : "s");
    const std::string expected = fmt::format(
        "{}: ok: {}, {} degree{} of freedom, total mass {:.3f} kg\n", file.filename().string(),
        what, model.nv(), model.nv() == 1 ? "" : "s", model.total_mass());
    const RunResult r = run({"check", file.string()});
    EXPECT_EQ(r.code, 0) << file << "\n" << describe(r);
    EXPECT_EQ(r.out, expected);
    EXPECT_EQ(r.err, "");
  }
}

// Every error the reader finds, and nothing else, one per line on stderr; nothing on stdout.
// Returns how many messages the library gave.
std::size_t expect_refused_like_library(const RunResult& r, const std::string& path) {
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_EQ(r.out, "");
  try {
    mbgen::load_model_file(path);
    ADD_FAILURE() << path << " was accepted by the library";
  } catch (const mbgen::InputError& e) {
    std::string expected;
    for (const std::string& m : e.messages()) expected += m + "\n";
    EXPECT_EQ(r.err, expected);
    return e.messages().size();
  }
  return 0;
}

TEST_F(CliTest, CheckOnBadTopologyNamesFileAndJsonPath) {
  const fs::path bad = dir_ / "bad_dock.json";
  write_text(bad, R"({
    "name": "bad",
    "gravity": [0, 0, -9.81],
    "base": {"module": "m0", "position": [0, 0, 0.05], "rpy": [0, 0, 0]},
    "modules": [
      {"id": "m0", "type": "backbone"},
      {"id": "m1", "type": "backbone", "parent": "m0", "parent_dock": "top", "dock": "rear"}
    ]
  })");
  const RunResult r = run({"check", bad.string()});
  expect_refused_like_library(r, bad.string());
  EXPECT_NE(r.err.find("bad_dock.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("modules[1].parent_dock"), std::string::npos) << r.err;
}

TEST_F(CliTest, CheckOnBadResolvedModelNamesFileAndJsonPath) {
  json doc = mbgen::to_json(mbgen::testing::double_pendulum(kM1, kL1, kM2, kL2));
  doc.at("joints").at(1).at("parent") = 7;
  const fs::path bad = dir_ / "bad_parent.json";
  write_text(bad, doc.dump(2));
  const RunResult r = run({"check", bad.string()});
  expect_refused_like_library(r, bad.string());
  EXPECT_NE(r.err.find("bad_parent.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("joints[1].parent"), std::string::npos) << r.err;
}

TEST_F(CliTest, CheckReportsEveryErrorOfAFile) {
  // Two independent mistakes: an unknown module type and an unknown top-level key.
  const fs::path bad = dir_ / "two_errors.json";
  write_text(bad, R"({
    "name": "bad", "colour": "red",
    "base": {"module": "m0", "position": [0, 0, 0.05], "rpy": [0, 0, 0]},
    "modules": [
      {"id": "m0", "type": "backbone"},
      {"id": "m1", "type": "hexapod", "parent": "m0", "parent_dock": "front"}
    ]
  })");
  const RunResult r = run({"check", bad.string()});
  EXPECT_EQ(expect_refused_like_library(r, bad.string()), 2u) << r.err;
  EXPECT_NE(r.err.find("colour"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("modules[1].type"), std::string::npos) << r.err;
}

TEST_F(CliTest, CheckOnFileThatIsNotJsonExitsTwo) {
  const fs::path bad = dir_ / "broken.json";
  write_text(bad, "{\n  \"name\": \"x\",\n  oops\n}\n");
  const RunResult r = run({"check", bad.string()});
  expect_refused_like_library(r, bad.string());
  EXPECT_NE(r.err.find("broken.json"), std::string::npos) << r.err;
}

TEST_F(CliTest, MissingFileExitsTwoNamingIt) {
  for (const char* command : {"check", "describe", "eval"}) {
    const RunResult r = run({command, "nope.json"});
    EXPECT_EQ(r.code, 2) << command << "\n" << describe(r);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find("nope.json"), std::string::npos) << r.err;
  }
}

// A first word within edit distance 2 of a command's name is taken for a typo of it (docs/cli.md),
// never for the firmware job's FILE; one that is farther off is left to the FILE's check.
TEST_F(CliTest, AMistypedCommandIsNamedWithTheCommandItMeant) {
  RunResult r = run({"simualte", pendulum_});   // a swap: distance 2
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("unknown command \"simualte\": did you mean \"simulate\"?"),
            std::string::npos) << r.err;
  r = run({"chek", pendulum_});                  // one deletion
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("did you mean \"check\"?"), std::string::npos) << r.err;
  r = run({"xyzzyplugh"});                       // far from every command: a missing FILE
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
}

TEST_F(CliTest, BadUsageExitsTwoWithMessage) {
  RunResult r = run({"check"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("file"), std::string::npos) << r.err;
  r = run({"check", pendulum_, "--frobnicate"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("--frobnicate"), std::string::npos) << r.err;
  r = run({"frobnicate", "--now"});
  EXPECT_EQ(r.code, 2) << describe(r);
  r = run({"eval", pendulum_, "--q"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("--q"), std::string::npos) << r.err;
}

void expect_same_model(const mbgen::ResolvedModel& a, const mbgen::ResolvedModel& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_TRUE(Exactly(a.gravity, b.gravity));
  ASSERT_EQ(a.nv(), b.nv());
  for (int i = 0; i < a.nv(); ++i) {
    const mbgen::ResolvedJoint &x = a.joints[i], &y = b.joints[i];
    SCOPED_TRACE("joint " + std::to_string(i));
    EXPECT_EQ(x.index, y.index);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.type, y.type);
    EXPECT_LE((x.axis - y.axis).norm(), 1e-15);
    EXPECT_TRUE(Exactly(x.point, y.point));
    EXPECT_EQ(x.limits, y.limits);
    EXPECT_EQ(x.mechanical_limits, y.mechanical_limits);
    EXPECT_EQ(x.effort, y.effort);
    EXPECT_EQ(x.body.mass, y.body.mass);
    EXPECT_TRUE(Exactly(x.body.com, y.body.com));
    EXPECT_TRUE(Exactly(x.body.inertia, y.body.inertia));
  }
}

TEST_F(CliTest, DescribeJsonIsTheResolvedModelAndLoadsBack) {
  std::vector<std::string> files = {pendulum_, tree_};
  for (const fs::path& f : example_files()) files.push_back(f.string());
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const RunResult r = run({"describe", file, "--json"});
    ASSERT_EQ(r.code, 0) << describe(r);
    const mbgen::ResolvedModel original = mbgen::load_model_file(file);
    const json printed = json::parse(r.out);
    EXPECT_EQ(printed, mbgen::to_json(original));
    const fs::path copy = dir_ / "described.json";
    write_text(copy, r.out);
    expect_same_model(mbgen::load_model_file(copy.string()), original);
    // And the copy is itself a file every command takes.
    EXPECT_EQ(run({"check", copy.string()}).code, 0);
  }
}

TEST_F(CliTest, DescribeTableListsEveryJointOrModule) {
  std::vector<std::string> files = {pendulum_, tree_};
  for (const fs::path& f : example_files()) files.push_back(f.string());
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const RunResult r = run({"describe", file});
    ASSERT_EQ(r.code, 0) << describe(r);
    const mbgen::ResolvedModel model = mbgen::load_model_file(file);
    std::istringstream lines(r.out);
    std::vector<std::string> first_words;
    for (std::string line; std::getline(lines, line);) {
      std::istringstream words(line);
      std::string word;
      words >> word;
      first_words.push_back(word);
    }
    auto listed = [&](const std::string& word) {
      return std::find(first_words.begin(), first_words.end(), word) != first_words.end();
    };
    if (model.modules.empty()) {
      for (const auto& j : model.joints) EXPECT_TRUE(listed(std::to_string(j.index))) << r.out;
      for (const auto& j : model.joints) EXPECT_NE(r.out.find(j.name), std::string::npos);
    } else {
      for (const auto& m : model.modules) EXPECT_TRUE(listed(m.id)) << m.id << "\n" << r.out;
    }
  }
}

TEST_F(CliTest, EvalPrintsTheRightKeysAndSizes) {
  const json a = eval({pendulum_, "--q", "0.1,0.2", "--qd", "0,0.3"});
  for (const char* key : {"M", "C", "N", "bias", "q", "qd"}) EXPECT_TRUE(a.contains(key)) << key;
  for (const char* key : {"tau", "qdd", "dfdx", "dfdu"}) EXPECT_FALSE(a.contains(key)) << key;
  json_matrix(a.at("M"), 2, 2);
  json_matrix(a.at("C"), 2, 2);
  EXPECT_EQ(a.at("N").size(), 2u);
  EXPECT_EQ(a.at("bias").size(), 2u);
  EXPECT_TRUE(Exactly(json_vector(a.at("q")), (VectorXd(2) << 0.1, 0.2).finished()));

  const json b = eval({tree_, "--qdd", "1,2,3,4,5,6", "--tau", "0,1,0,1,0,1", "--jacobian"});
  json_matrix(b.at("M"), 6, 6);
  json_matrix(b.at("C"), 6, 6);
  EXPECT_EQ(b.at("tau").size(), 6u);
  EXPECT_EQ(b.at("qdd").size(), 6u);
  json_matrix(b.at("dfdx"), 12, 12);
  json_matrix(b.at("dfdu"), 12, 6);
  // A missing --q or --qd means zeros.
  EXPECT_TRUE(Exactly(json_vector(b.at("q")), VectorXd::Zero(6)));
  EXPECT_TRUE(Exactly(json_vector(b.at("qd")), VectorXd::Zero(6)));
}

TEST_F(CliTest, EvalMassMatrixOfDoublePendulumMatchesTextbook) {
  const double q1 = 0.3, q2 = -0.7;
  const json r = eval({pendulum_, "--q", fmt::format("{},{}", q1, q2), "--qd", "0.5,-1.5"});
  const MatrixXd M = json_matrix(r.at("M"), 2, 2);
  // Uniform rods about their ends (Spong, Hutchinson & Vidyasagar, 7.3).
  const double c2 = std::cos(q2);
  const double m11 = kM1 * kL1 * kL1 / 3 + kM2 * (kL1 * kL1 + kL2 * kL2 / 3 + kL1 * kL2 * c2);
  const double m12 = kM2 * (kL2 * kL2 / 3 + kL1 * kL2 * c2 / 2);
  const double m22 = kM2 * kL2 * kL2 / 3;
  EXPECT_NEAR(M(0, 0), m11, 1e-12);
  EXPECT_NEAR(M(0, 1), m12, 1e-12);
  EXPECT_NEAR(M(1, 0), m12, 1e-12);
  EXPECT_NEAR(M(1, 1), m22, 1e-12);
  // Hanging along -z, joints about +y: V = -g (m1 l1/2 cos q1 + m2 (l1 cos q1 + l2/2 cos q12)).
  const double g = 9.81, s1 = std::sin(q1), s12 = std::sin(q1 + q2);
  const VectorXd N = json_vector(r.at("N"));
  EXPECT_NEAR(N[0], g * ((kM1 * kL1 / 2 + kM2 * kL1) * s1 + kM2 * kL2 / 2 * s12), 1e-12);
  EXPECT_NEAR(N[1], g * kM2 * kL2 / 2 * s12, 1e-12);
}

TEST_F(CliTest, EvalInverseAndForwardDynamicsAgreeWithPrintedTerms) {
  std::mt19937 rng(7);
  for (const std::string& file : {pendulum_, tree_}) {
    const int n = mbgen::load_model_file(file).nv();
    for (int trial = 0; trial < 3; ++trial) {
      const VectorXd q = mbgen::testing::random_vector(rng, n, 1.5);
      const VectorXd qd = mbgen::testing::random_vector(rng, n, 2.0);
      const VectorXd qdd = mbgen::testing::random_vector(rng, n, 3.0);
      const VectorXd tau = mbgen::testing::random_vector(rng, n, 5.0);
      const json r = eval({file, "--q", csv(q), "--qd", csv(qd), "--qdd", csv(qdd), "--tau",
                           csv(tau)});
      const MatrixXd M = json_matrix(r.at("M"), n, n), C = json_matrix(r.at("C"), n, n);
      const VectorXd N = json_vector(r.at("N")), bias = json_vector(r.at("bias"));
      const double scale = 1.0 + M.norm();
      EXPECT_LE((M - M.transpose()).norm(), 1e-13 * scale) << "M is not symmetric";
      // The printed state is the given one, exactly.
      EXPECT_TRUE(Exactly(json_vector(r.at("q")), q));
      EXPECT_TRUE(Exactly(json_vector(r.at("qd")), qd));
      // Plain loops, not the library's arithmetic.
      for (int i = 0; i < n; ++i) {
        double cqd = 0.0, m_qdd = 0.0;
        for (int k = 0; k < n; ++k) {
          cqd += C(i, k) * qd[k];
          m_qdd += M(i, k) * qdd[k];
        }
        EXPECT_NEAR(bias[i], cqd + N[i], 1e-10 * (1.0 + std::abs(bias[i]))) << i;
        EXPECT_NEAR(r.at("tau").at(i).get<double>(), m_qdd + bias[i], 1e-10 * scale) << i;
      }
      const VectorXd printed_qdd = json_vector(r.at("qdd"));
      for (int i = 0; i < n; ++i) {
        double m_qdd = 0.0;
        for (int k = 0; k < n; ++k) m_qdd += M(i, k) * printed_qdd[k];
        EXPECT_NEAR(m_qdd + bias[i], tau[i], 1e-9 * scale) << i;
      }
    }
  }
}

TEST_F(CliTest, EvalNumbersRoundTripExactlyToTheLibrary) {
  std::mt19937 rng(11);
  for (const std::string& file : {pendulum_, tree_}) {
    const mbgen::ResolvedModel resolved = mbgen::load_model_file(file);
    const int n = resolved.nv();
    const VectorXd q = mbgen::testing::random_vector(rng, n, 1.5);
    const VectorXd qd = mbgen::testing::random_vector(rng, n, 2.0);
    const VectorXd qdd = mbgen::testing::random_vector(rng, n, 3.0);
    const VectorXd tau = mbgen::testing::random_vector(rng, n, 5.0);
    const json r = eval({file, "--q", csv(q), "--qd", csv(qd), "--qdd", csv(qdd), "--tau",
                         csv(tau), "--jacobian"});

    const mbgen::Model model = mbgen::build_model(resolved);
    mbgen::Data data(model);
    // Each result copied out before the next algorithm runs, as the CLI does.
    const MatrixXd M = mbgen::mass_matrix(model, data, q);
    const MatrixXd C = mbgen::coriolis_matrix(model, data, q, qd);
    const VectorXd N = mbgen::gravity_forces(model, data, q);
    const VectorXd bias = mbgen::bias_forces(model, data, q, qd);
    const VectorXd id = mbgen::inverse_dynamics(model, data, q, qd, qdd);
    const VectorXd fd = mbgen::forward_dynamics(model, data, q, qd, tau);
    EXPECT_TRUE(Exactly(json_matrix(r.at("M"), n, n), M));
    EXPECT_TRUE(Exactly(json_matrix(r.at("C"), n, n), C));
    EXPECT_TRUE(Exactly(json_vector(r.at("N")), N));
    EXPECT_TRUE(Exactly(json_vector(r.at("bias")), bias));
    EXPECT_TRUE(Exactly(json_vector(r.at("tau")), id));
    EXPECT_TRUE(Exactly(json_vector(r.at("qdd")), fd));
    mbgen::state_derivatives(model, data, q, qd, tau);
    EXPECT_TRUE(Exactly(json_matrix(r.at("dfdx"), 2 * n, 2 * n), data.dfdx));
    EXPECT_TRUE(Exactly(json_matrix(r.at("dfdu"), 2 * n, n), data.dfdu));

    const json cy = eval({file, "--q", csv(q), "--qd", csv(qd), "--qdd", csv(qdd), "--tau",
                          csv(tau), "--engine", "chen-yang"});
    const mbgen::ChenYangModel chen_yang(resolved);
    const mbgen::ChenYangTerms terms = chen_yang.evaluate(q, qd);
    EXPECT_TRUE(Exactly(json_matrix(cy.at("M"), n, n), terms.M));
    EXPECT_TRUE(Exactly(json_matrix(cy.at("C"), n, n), terms.C));
    EXPECT_TRUE(Exactly(json_vector(cy.at("N")), terms.N));
    EXPECT_TRUE(Exactly(json_vector(cy.at("bias")), terms.bias));
    EXPECT_TRUE(Exactly(json_vector(cy.at("tau")), chen_yang.inverse_dynamics(q, qd, qdd)));
    EXPECT_TRUE(Exactly(json_vector(cy.at("qdd")), chen_yang.forward_dynamics(q, qd, tau)));
  }
}

TEST_F(CliTest, EvalChenYangEngineAgreesWithNumeric) {
  std::vector<std::string> files = {pendulum_, tree_};
  for (const fs::path& f : example_files()) files.push_back(f.string());
  std::mt19937 rng(3);
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const int n = mbgen::load_model_file(file).nv();
    const std::vector<std::string> state = {
        file,
        "--q", csv(mbgen::testing::random_vector(rng, n, 1.0)),
        "--qd", csv(mbgen::testing::random_vector(rng, n, 1.0)),
        "--qdd", csv(mbgen::testing::random_vector(rng, n, 1.0)),
        "--tau", csv(mbgen::testing::random_vector(rng, n, 1.0))};
    const json numeric = eval(state);
    std::vector<std::string> cy_args = state;
    cy_args.insert(cy_args.end(), {"--engine", "chen-yang"});
    const json cy = eval(cy_args);
    EXPECT_EQ(cy.at("engine"), "chen-yang");
    EXPECT_EQ(numeric.at("engine"), "numeric");
    for (const char* key : {"M", "C"}) {
      const MatrixXd difference =
          json_matrix(numeric.at(key), n, n) - json_matrix(cy.at(key), n, n);
      EXPECT_LE(difference.cwiseAbs().maxCoeff(), 1e-10) << key;
    }
    for (const char* key : {"N", "bias", "tau", "qdd"}) {
      const VectorXd difference = json_vector(numeric.at(key)) - json_vector(cy.at(key));
      EXPECT_LE(difference.cwiseAbs().maxCoeff(), 1e-10) << key;
    }
  }
}

TEST_F(CliTest, EvalJacobiansHaveStateSpaceStructureAndMatchFiniteDifferences) {
  const int n = 2;
  const VectorXd q = (VectorXd(n) << 0.4, -0.9).finished();
  const VectorXd qd = (VectorXd(n) << 1.1, 0.6).finished();
  const VectorXd tau = (VectorXd(n) << 0.3, -0.2).finished();
  const json r = eval({pendulum_, "--q", csv(q), "--qd", csv(qd), "--tau", csv(tau),
                       "--jacobian"});
  const MatrixXd dfdx = json_matrix(r.at("dfdx"), 2 * n, 2 * n);
  const MatrixXd dfdu = json_matrix(r.at("dfdu"), 2 * n, n);
  const MatrixXd M = json_matrix(r.at("M"), n, n);
  EXPECT_TRUE(Exactly(dfdx.topLeftCorner(n, n), MatrixXd::Zero(n, n)));
  EXPECT_TRUE(Exactly(dfdx.topRightCorner(n, n), MatrixXd::Identity(n, n)));
  EXPECT_TRUE(Exactly(dfdu.topRows(n), MatrixXd::Zero(n, n)));
  EXPECT_LE((M * dfdu.bottomRows(n) - MatrixXd::Identity(n, n)).norm(), 1e-12);

  // Central differences of the printed forward dynamics, one CLI run per perturbation.
  const double h = 1e-6;
  auto qdd_at = [&](const VectorXd& qq, const VectorXd& vv, const VectorXd& uu) {
    return json_vector(eval({pendulum_, "--q", csv(qq), "--qd", csv(vv), "--tau", csv(uu)})["qdd"]);
  };
  for (int k = 0; k < 2 * n; ++k) {
    VectorXd xp(2 * n), xm(2 * n);
    xp << q, qd;
    xm = xp;
    xp[k] += h;
    xm[k] -= h;
    const VectorXd column = (qdd_at(xp.head(n), xp.tail(n), tau) -
                             qdd_at(xm.head(n), xm.tail(n), tau)) / (2 * h);
    EXPECT_LE((dfdx.col(k).tail(n) - column).norm(), 1e-6 * (1.0 + column.norm())) << k;
  }
}

TEST_F(CliTest, EvalJacobiansWithoutTauAreTakenAtTheTorqueOfQdd) {
  std::mt19937 rng(5);
  const mbgen::ResolvedModel resolved = mbgen::load_model_file(tree_);
  const int n = resolved.nv();
  const VectorXd q = mbgen::testing::random_vector(rng, n);
  const VectorXd qd = mbgen::testing::random_vector(rng, n);
  const VectorXd qdd = mbgen::testing::random_vector(rng, n);
  const mbgen::Model model = mbgen::build_model(resolved);
  mbgen::Data data(model);

  const json with_qdd = eval({tree_, "--q", csv(q), "--qd", csv(qd), "--qdd", csv(qdd),
                              "--jacobian"});
  const VectorXd tau = mbgen::inverse_dynamics(model, data, q, qd, qdd);
  mbgen::state_derivatives(model, data, q, qd, tau);
  EXPECT_TRUE(Exactly(json_matrix(with_qdd.at("dfdx"), 2 * n, 2 * n), data.dfdx));

  const json unforced = eval({tree_, "--q", csv(q), "--qd", csv(qd), "--jacobian"});
  mbgen::state_derivatives(model, data, q, qd, VectorXd::Zero(n));
  EXPECT_TRUE(Exactly(json_matrix(unforced.at("dfdx"), 2 * n, 2 * n), data.dfdx));
}

TEST_F(CliTest, EvalAcceptsSpacesAndNegativeValuesAfterTheOption) {
  const json spaced = eval({pendulum_, "--q", "-0.25, 0.5", "--qd", " 1.5 ,-2"});
  EXPECT_TRUE(Exactly(json_vector(spaced.at("q")), (VectorXd(2) << -0.25, 0.5).finished()));
  EXPECT_TRUE(Exactly(json_vector(spaced.at("qd")), (VectorXd(2) << 1.5, -2.0).finished()));
  const json joined = eval({pendulum_, "--q=-0.25,0.5", "--qd=1.5,-2"});
  EXPECT_EQ(spaced, joined);
  const json plus = eval({pendulum_, "--q", "+0.5,-.5e0"});
  EXPECT_TRUE(Exactly(json_vector(plus.at("q")), (VectorXd(2) << 0.5, -0.5).finished()));
}

TEST_F(CliTest, EvalRefusesBadVectorsEnginesAndOptionsWithExitTwo) {
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> message_parts;
  };
  const std::vector<Case> cases = {
      {{"--q", "0.1"}, {"--q", "expected 2", "got 1"}},
      {{"--qd", "0.1,0.2,0.3"}, {"--qd", "expected 2", "got 3"}},
      {{"--qdd", "0.1,abc"}, {"--qdd", "\"abc\"", "not a number"}},
      {{"--tau", "1,2x"}, {"--tau", "\"2x\"", "not a number"}},
      {{"--q", "0.1,,0.2"}, {"--q", "empty"}},
      {{"--q", "0.1,"}, {"--q", "empty"}},
      {{"--q", "nan,0"}, {"--q", "nan", "not a finite number"}},
      {{"--q", "0,-inf"}, {"--q", "-inf", "not a finite number"}},
      {{"--q", "0,1e999"}, {"--q", "1e999", "range"}},
      {{"--engine", "symbolic"}, {"--engine", "symbolic"}},
      {{"--engine", "chen-yang", "--jacobian"}, {"--jacobian", "chen-yang", "numeric"}},
      {{"--frobnicate"}, {"--frobnicate"}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"eval", pendulum_};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const RunResult r = run(args);
    SCOPED_TRACE(fmt::format("{}", fmt::join(c.args, " ")));
    EXPECT_EQ(r.code, 2) << describe(r);
    EXPECT_EQ(r.out, "");
    for (const std::string& part : c.message_parts)
      EXPECT_NE(r.err.find(part), std::string::npos) << "missing \"" << part << "\"\n" << r.err;
  }
}

TEST_F(CliTest, KneeOffsetIsAFiniteAngleOfTheGaitOnly) {
  const std::string quadruped = std::string(MBGEN_SOURCE_DIR) +
                                "/examples/topologies/quadruped.json";
  const std::vector<std::vector<std::string>> cases = {
      {"--trajectory", "gait", "--knee-offset", "nan"},
      {"--trajectory", "gait", "--knee-offset", "inf"},
      {"--trajectory", "sine", "--knee-offset", "0.3"}};
  for (const std::vector<std::string>& extra : cases) {
    std::vector<std::string> args = {"simulate", quadruped, "--controller", "pd"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = run(args);
    EXPECT_EQ(r.code, 2) << describe(r);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find("--knee-offset"), std::string::npos) << r.err;
  }
}

TEST_F(CliTest, EvalRefusesNonFiniteResultsInsteadOfPrintingInvalidJson) {
  // q'^2 overflows a double in the Coriolis and centrifugal forces.
  const RunResult r = run({"eval", pendulum_, "--qd", "1e200,1e200"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;
}

}  // namespace

// ---- generate and the generated engine --------------------------------------------------

TEST_F(CliTest, GenerateWritesTheThreeFilesAndListsThem) {
  const RunResult r = run({"generate", pendulum_, "-o", "out", "--quiet"});
  ASSERT_EQ(r.code, 0) << describe(r);
  for (const char* name : {"double_pendulum_dynamics.h", "double_pendulum_dynamics.c",
                           "double_pendulum_model.hpp"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / name)) << name;
    EXPECT_NE(r.out.find(std::string("out/") + name), std::string::npos) << r.out;
  }
  // Nothing but the three files: no temporary left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "out")) (void)entry, ++files;
  EXPECT_EQ(files, 3);
}

TEST_F(CliTest, FileAloneIsTheFirmwareCommandWithItsDefaults) {
  const RunResult r = run({pendulum_});
  ASSERT_EQ(r.code, 0) << describe(r);
  const fs::path folder = dir_ / "firmware" / "double_pendulum";
  const std::string c = read_text(folder / "model" / "double_pendulum_dynamics.c");
  EXPECT_NE(c.find("Target portable, scalar float"), std::string::npos);   // embedded default
  EXPECT_TRUE(fs::exists(folder / "CMakeLists.txt"));
  EXPECT_TRUE(fs::exists(folder / "README.md"));
  // The same files, byte for byte, as the firmware command; options pass through.
  ASSERT_EQ(run({"firmware", pendulum_, "-o", "explicit"}).code, 0);
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), folder);
    const std::string mine = read_text(entry.path());
    std::string theirs = read_text(dir_ / "explicit" / relative);
    // Only the banners' regenerate line names the output folder.
    for (std::size_t at = theirs.find("-o explicit"); at != std::string::npos;
         at = theirs.find("-o explicit", at))
      theirs.replace(at, 11, "-o firmware/double_pendulum");
    EXPECT_EQ(mine, theirs) << relative;
  }
  const RunResult d = run({pendulum_, "--scalar", "double", "-o", "double_folder"});
  ASSERT_EQ(d.code, 0) << describe(d);
  EXPECT_NE(read_text(dir_ / "double_folder" / "model" / "double_pendulum_dynamics.c")
                .find("Target portable, scalar double"),
            std::string::npos);
  EXPECT_EQ(run({pendulum_, "--no-such-option"}).code, 2);
}

TEST_F(CliTest, GenerateOnABadFileWritesNothingAndExitsTwo) {
  const fs::path bad = fs::path(MBGEN_TEST_DATA) / "topologies" / "bad" / "two_bad_modules.json";
  const RunResult r = run({"generate", bad.string(), "-o", "never"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("two_bad_modules.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "never"));
  EXPECT_EQ(r.out, "");
}

TEST_F(CliTest, GenerateRefusesAnUnknownTargetOrScalar) {
  EXPECT_EQ(run({"generate", pendulum_, "--target", "dsp56k"}).code, 2);
  EXPECT_EQ(run({"generate", pendulum_, "--scalar", "half"}).code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "generated"));
}

TEST_F(CliTest, GeneratedEngineAgreesWithNumericEngine) {
  const std::vector<std::string> state = {tree_, "--q", "0.3,-0.2,0.5,0.1,-0.4,0.2",
                                          "--qd", "0.5,0.1,-0.3,0.2,0.4,-0.1",
                                          "--tau", "0.1,0,-0.2,0.3,0,0.1", "--jacobian"};
  const json numeric = eval(state);
  std::vector<std::string> generated_args = state;
  generated_args.insert(generated_args.end(), {"--engine", "generated"});
  const json generated = eval(generated_args);
  EXPECT_EQ(generated.at("engine"), "generated");
  for (const char* key : {"M", "C", "dfdx", "dfdu"}) {
    const auto rows = static_cast<Eigen::Index>(numeric.at(key).size());
    const auto cols = static_cast<Eigen::Index>(numeric.at(key).at(0).size());
    EXPECT_TRUE(mbgen::testing::agree(json_matrix(generated.at(key), rows, cols),
                                      json_matrix(numeric.at(key), rows, cols), 1e-10)) << key;
  }
  for (const char* key : {"N", "bias", "qdd"})
    EXPECT_TRUE(mbgen::testing::agree(json_vector(generated.at(key)),
                                      json_vector(numeric.at(key)), 1e-10)) << key;
}

TEST_F(CliTest, ScalarAndTargetNeedTheGeneratedEngine) {
  const RunResult r = run({"eval", pendulum_, "--scalar", "float"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("--engine generated"), std::string::npos) << r.err;
}
