// The CMake package from another project's side (examples/consumer): this build installed with
// `cmake --install`, and a MBGEN_RUNTIME_ONLY build configured, built and installed from the same
// sources; the consumer's M(q) against `mbgen eval`'s, its generated operation counts against
// `mbgen generate --stats`. Label `install` (each test runs CMake builds).
#include "support/process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <map>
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

const fs::path kSource = MBGEN_SOURCE_DIR;
const std::string kPendulum = (kSource / "examples/topologies/pendulum2.json").string();

// Runs a step of a build; fails the test (with the output) unless it exits 0.
RunResult run_ok(const std::vector<std::string>& argv, const fs::path& cwd = {}) {
  RunOptions options;
  options.cwd = cwd;
  const RunResult r = run_program(argv, options);
  EXPECT_EQ(r.code, 0) << argv[0] << " " << (argv.size() > 1 ? argv[1] : "") << "\n"
                       << describe(r);
  return r;
}

// The build type, compiler and launcher (ccache, if this build uses one) of this build, for
// every build the test makes.
std::vector<std::string> build_flags() {
  return {"-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_CXX_COMPILER=" MBGEN_CXX_COMPILER,
          "-DCMAKE_CXX_COMPILER_LAUNCHER=" MBGEN_CXX_COMPILER_LAUNCHER};
}

// The consumer's: those, and this build's sanitizers (a sanitized mbgen::runtime links only
// into sanitized programs).
std::vector<std::string> consumer_flags() {
  std::vector<std::string> flags = build_flags();
  const std::string sanitize = MBGEN_SANITIZE_FLAGS;
  if (!sanitize.empty()) {
    flags.push_back("-DCMAKE_CXX_FLAGS=-fsanitize=" + sanitize);
    flags.push_back("-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=" + sanitize);
  }
  return flags;
}

// Configures and builds examples/consumer against the package installed under `prefix`.
RunResult build_consumer(const fs::path& prefix, const fs::path& build,
                         const std::vector<std::string>& extra = {}) {
  std::vector<std::string> configure = {"cmake", "-S", (kSource / "examples/consumer").string(),
                                        "-B", build.string(),
                                        "-DCMAKE_PREFIX_PATH=" + prefix.string()};
  for (const std::string& flag : consumer_flags()) configure.push_back(flag);
  configure.insert(configure.end(), extra.begin(), extra.end());
  RunOptions options;
  const RunResult r = run_program(configure, options);
  if (r.code != 0) return r;
  return run_program({"cmake", "--build", build.string(), "-j2"}, options);
}

// M at q = (0.3, -0.5) as `mbgen eval` prints it.
std::vector<std::vector<double>> eval_mass_matrix() {
  const RunResult r = run_ok({MBGEN_EXE, "eval", kPendulum, "--q", "0.3,-0.5"});
  return nlohmann::json::parse(r.out).at("M").get<std::vector<std::vector<double>>>();
}

// The consumer's M at the same q: rows of numbers.
void expect_consumer_mass_matrix(const fs::path& build) {
  const RunResult r = run_ok({(build / "mass_matrix").string(), kPendulum, "0.3", "-0.5"});
  const std::vector<std::vector<double>> expected = eval_mass_matrix();
  std::istringstream rows(r.out);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    for (std::size_t j = 0; j < expected[i].size(); ++j) {
      double value = NAN;
      ASSERT_TRUE(rows >> value) << r.out;
      // The same runtime in both: equal to the last digits.
      EXPECT_NEAR(value, expected[i][j], 1e-15 * std::abs(expected[i][j])) << i << "," << j;
    }
  }
  double extra = 0.0;
  EXPECT_FALSE(rows >> extra) << "more than " << expected.size() << " rows: " << r.out;
}

// function -> add + mul + div + sin/cos + sqrt from `mbgen generate --stats`.
std::map<std::string, long> generator_stats(const fs::path& out) {
  const RunResult r =
      run_ok({MBGEN_EXE, "generate", kPendulum, "-o", out.string(), "--stats"});
  std::map<std::string, long> ops;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream cells(line);
    std::string name;
    long add = 0, mul = 0, div = 0, trig = 0, sqrt = 0;
    if (cells >> name >> add >> mul >> div >> trig >> sqrt)
      ops[name] = add + mul + div + trig + sqrt;
  }
  return ops;
}

TEST(InstallTest, FullInstallServesTheRuntimeTheGeneratorAndTheTool) {
  const TempDir dir("install");
  const fs::path prefix = dir / "prefix";
  run_ok({"cmake", "--install", MBGEN_BINARY_DIR, "--prefix", prefix.string()});
  for (const char* file : {"lib/cmake/mbgen/mbgenConfig.cmake",
                           "lib/cmake/mbgen/mbgenConfigVersion.cmake",
                           "include/mbgen/control/control.hpp", "include/mbgen/plant/rk4.hpp",
                           "include/mbgen/generator/emit.hpp", "bin/mbgen"}) {
    EXPECT_TRUE(fs::exists(prefix / file)) << file;
  }
  EXPECT_EQ(run_ok({(prefix / "bin/mbgen").string(), "--version"}).out,
            run_ok({MBGEN_EXE, "--version"}).out);

  const RunResult built = build_consumer(prefix, dir / "consumer");
  ASSERT_EQ(built.code, 0) << describe(built);
  expect_consumer_mass_matrix(dir / "consumer");

  // The generator through the package gives the tool's operation counts.
  const RunResult generated = run_ok({(dir / "consumer/generate_model").string(), kPendulum});
  const std::map<std::string, long> expected = generator_stats(dir / "generated");
  ASSERT_FALSE(expected.empty());
  std::map<std::string, long> got;
  std::istringstream lines(generated.out);
  std::string name;
  long ops = 0;
  while (lines >> name >> ops) got[name] = ops;
  EXPECT_EQ(got, expected);
}

TEST(InstallTest, RuntimeOnlyBuildNeedsNoGeneratorAndServesTheRuntime) {
  const TempDir dir("install_runtime");
  // The runtime-only build lives beside this build and is kept, so that a rerun rebuilds only
  // what changed; the install and the consumer are fresh each time.
  const fs::path build = fs::path(MBGEN_BINARY_DIR) / "test-install-runtime-only";
  const fs::path prefix = dir / "prefix";
  std::vector<std::string> configure = {"cmake", "-S", kSource.string(), "-B", build.string(),
                                        "-DMBGEN_RUNTIME_ONLY=ON",
                                        "-DMBGEN_SANITIZE=" MBGEN_SANITIZE_FLAGS};
  for (const std::string& flag : build_flags()) configure.push_back(flag);
  ASSERT_EQ(run_ok(configure).code, 0);
  // None of the generator's, the tool's or the tests' dependencies was even looked for.
  const std::string cache = read_text(build / "CMakeCache.txt");
  for (const char* dependency : {"GINAC", "CLI11_DIR", "GTest_DIR", "orocos_kdl_DIR",
                                 "benchmark_DIR", "mujoco_DIR", "DART_DIR"}) {
    EXPECT_EQ(cache.find(dependency), std::string::npos) << dependency;
  }
  ASSERT_EQ(run_ok({"cmake", "--build", build.string(), "-j2"}).code, 0);
  ASSERT_EQ(run_ok({"cmake", "--install", build.string(), "--prefix", prefix.string()}).code, 0);
  EXPECT_TRUE(fs::exists(prefix / "include/mbgen/control/control.hpp"));
  for (const char* file : {"include/mbgen/generator", "bin/mbgen",
                           "lib/cmake/mbgen/mbgenGeneratorTargets.cmake"}) {
    EXPECT_FALSE(fs::exists(prefix / file)) << file;
  }

  const RunResult built = build_consumer(prefix, dir / "consumer");
  ASSERT_EQ(built.code, 0) << describe(built);
  EXPECT_FALSE(fs::exists(dir / "consumer/generate_model"));
  expect_consumer_mass_matrix(dir / "consumer");

  // Asking for the generator component of a runtime-only install fails at configure time.
  const RunResult refused =
      build_consumer(prefix, dir / "consumer_generator", {"-DCONSUMER_REQUIRE_GENERATOR=ON"});
  EXPECT_NE(refused.code, 0);
  EXPECT_NE((refused.out + refused.err).find("generator"), std::string::npos) << describe(refused);
}

}  // namespace
