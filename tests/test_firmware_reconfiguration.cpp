// The firmware folder's model registry (docs/firmware.md, "The model registry"):
// `mbgen firmware FILE --also A.json` writes one folder with the generated models of FILE and
// A.json; the registry maps each one's canonical topology hash, computed on the module from the
// descriptor the modules report, to its generated model, whose dynamics agree with the numeric
// fallback built from the same descriptor (two engines). The folder's controller over the
// registry's capacity reproduces `mbgen simulate` of FILE as the single-topology folder does;
// capacities below a registered topology stop the build with a message; bad --also input is
// refused and writes nothing.
#include "mbgen/topology/descriptor.hpp"
#include "mbgen/topology/descriptor_io.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/csv.hpp"
#include "support/process.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using mbgen::testing::RunResult;
using mbgen::testing::TempDir;
using mbgen::testing::describe;
using mbgen::testing::read_text;

const std::string kTopologies = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/";
const std::string kScenarios = std::string(MBGEN_SOURCE_DIR) + "/examples/reconfiguration/";
const std::string kChain = kScenarios + "chain4.json";
const std::string kBranch = kScenarios + "chain4_branch.json";
const std::string kThreeLegs = kScenarios + "quadruped_three_legs.json";
const std::string kSnake = kTopologies + "snake5.json";

const std::vector<std::string> kController = {"--controller", "computed-torque", "--estimator",
                                              "ekf", "--trajectory", "sine", "--noise", "3e-4"};

RunResult run(const std::vector<std::string>& args) { return mbgen::testing::run_program(args); }

// Per descriptor file: its hash, the registry's entry, and (for a registered one) the largest
// difference between the entry's generated M and bias and the numeric fallback's built from
// the same descriptor, relative to the largest entry.
const char* const kDriver = R"(#include "mbgen_firmware.h"
#include "mbgen_numeric.h"
#include "mbgen_registry.hpp"
#include <math.h>
#include <stdio.h>
static unsigned char buffer[65536];
static double worst(const mbgen_scalar* a, const mbgen_scalar* b, int n) {
  double scale = 0, d = 0;
  for (int k = 0; k < n; ++k) scale = fabs(b[k]) > scale ? fabs(b[k]) : scale;
  for (int k = 0; k < n; ++k) d = fabs(a[k] - b[k]) > d ? fabs(a[k] - b[k]) : d;
  return scale > 0 ? d / scale : d;
}
int main(int argc, char** argv) {
  for (int a = 1; a < argc; ++a) {
    FILE* f = fopen(argv[a], "rb");
    const unsigned n = f ? static_cast<unsigned>(fread(buffer, 1, sizeof buffer, f)) : 0u;
    if (f) fclose(f);
    unsigned long long hash = 0;
    const int hashed = mbgen_numeric_descriptor_hash(buffer, n, &hash);
    const int entry = mbgen_fw_registry_find(hash);
    printf("%d %016llx %d %s %d", hashed, hash, entry, entry >= 0 ? mbgen_fw_registry_name(entry) : "-",
           mbgen_fw_registry_dof(entry));
    if (entry >= 0 && mbgen_numeric_build_from_descriptor(buffer, n) == 0) {
      const mbgen_registry::Model model(entry);
      const int dof = model.nv();
      mbgen_scalar q[MBGEN_FW_MAX_DOF], qd[MBGEN_FW_MAX_DOF], b[MBGEN_FW_MAX_DOF];
      mbgen_scalar bn[MBGEN_FW_MAX_DOF];
      mbgen_scalar M[MBGEN_FW_MAX_DOF * MBGEN_FW_MAX_DOF], Mn[MBGEN_FW_MAX_DOF * MBGEN_FW_MAX_DOF];
      for (int i = 0; i < dof; ++i) {
        q[i] = 0.1 * (i + 1) - 0.3;
        qd[i] = 0.2 * i - 0.5;
      }
      model.mass_matrix(q, M);
      model.bias(q, qd, b);
      mbgen_numeric_mass_matrix(q, Mn);
      mbgen_numeric_bias(q, qd, bn);
      printf(" %d %d %.3g %.3g", dof, mbgen_numeric_dof(), worst(M, Mn, dof * dof), worst(b, bn, dof));
    }
    printf("\n");
  }
  return 0;
}
)";

struct Folder {
  fs::path dir;
  std::string log;
  bool ok = false;
};

// The chain's folder with the branch registered, in double, built with CMake (extra cache
// options in `cmake_args`).
Folder build_folder(const TempDir& tmp, const std::string& name,
                    const std::vector<std::string>& cmake_args) {
  Folder f;
  f.dir = tmp.path() / name;
  std::vector<std::string> emit = {MBGEN_EXE, "firmware", kChain, "-o", f.dir.string(),
                                   "--scalar", "double", "--also", kBranch, "-q"};
  emit.insert(emit.end(), kController.begin(), kController.end());
  const RunResult w = run(emit);
  f.log = describe(w);
  if (w.code != 0) return f;
  std::vector<std::string> configure = {"cmake", "-S", f.dir.string(), "-B",
                                        (f.dir / "build").string(), "-DCMAKE_BUILD_TYPE=Release",
                                        "-DCMAKE_C_FLAGS_RELEASE=-O1",
                                        "-DCMAKE_CXX_FLAGS_RELEASE=-O1"};
  configure.insert(configure.end(), cmake_args.begin(), cmake_args.end());
  const RunResult c = run(configure);
  f.log += describe(c);
  if (c.code != 0) return f;
  const RunResult b = run({"cmake", "--build", (f.dir / "build").string(), "-j2"});
  f.log += b.out + b.err;
  f.ok = b.code == 0;
  return f;
}

class FirmwareRegistry : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = std::make_unique<TempDir>("fw_registry");
    folder_ = std::make_unique<Folder>(build_folder(*tmp_, "chain4", {}));
  }
  static void TearDownTestSuite() {
    folder_.reset();
    tmp_.reset();
  }
  static std::unique_ptr<TempDir> tmp_;
  static std::unique_ptr<Folder> folder_;
};
std::unique_ptr<TempDir> FirmwareRegistry::tmp_;
std::unique_ptr<Folder> FirmwareRegistry::folder_;

std::string hash_text(const std::string& topology) {
  return mbgen::topology_hash_text(mbgen::topology_hash(mbgen::encode_descriptor_file(topology)));
}

TEST_F(FirmwareRegistry, OneFolderHoldsEveryListedModelAndTheFallback) {
  ASSERT_TRUE(folder_->ok) << folder_->log;
  for (const char* file : {"model/chain4_dynamics.c", "model/chain4_branch_dynamics.c",
                           "model/chain4_branch_model.hpp", "src/mbgen_registry.hpp",
                           "src/mbgen_numeric.cpp", "numeric/mbgen/topology/descriptor_hash.hpp"})
    EXPECT_TRUE(fs::exists(folder_->dir / file)) << file;
  const std::string header = read_text(folder_->dir / "src/mbgen_firmware.h");
  EXPECT_NE(header.find("#define MBGEN_FW_MAX_DOF 6"), std::string::npos);   // the branch's 6
  EXPECT_NE(header.find("#define MBGEN_FW_REGISTERED 2"), std::string::npos);
  EXPECT_NE(read_text(folder_->dir / "mbgen_firmware.cmake")
                .find("set(MBGEN_FW_MODELS chain4 chain4_branch)"),
            std::string::npos);
}

// The module's hash of each descriptor finds its generated model, whose dynamics are the
// numeric runtime's from the same descriptor; an unregistered topology finds none.
TEST_F(FirmwareRegistry, TheHashOfADescriptorFindsItsGeneratedModel) {
  ASSERT_TRUE(folder_->ok) << folder_->log;
  const fs::path driver = tmp_->path() / "driver";
  mbgen::testing::write_text(tmp_->path() / "driver.cpp", kDriver);
  const fs::path d = folder_->dir;
  const RunResult c = run({"g++", "-std=c++11", "-fno-exceptions", "-fno-rtti", "-Wall",
                           "-Wextra", "-Werror", "-O1", "-I" + (d / "src").string(),
                           "-I" + (d / "model").string(), "-I" + (d / "control").string(),
                           "-I" + (d / "numeric").string(),
                           (tmp_->path() / "driver.cpp").string(),
                           (d / "build" / "libmbgen_firmware.a").string(), "-lm", "-o",
                           driver.string()});
  ASSERT_EQ(c.code, 0) << describe(c);
  std::vector<std::string> args = {driver.string()};
  for (const std::string& topology : {kChain, kBranch, kSnake, kThreeLegs}) {
    const fs::path bin = tmp_->path() / (fs::path(topology).stem().string() + ".bin");
    ASSERT_EQ(run({MBGEN_EXE, "describe", topology, "--descriptor", bin.string()}).code, 0);
    args.push_back(bin.string());
  }
  const RunResult r = run(args);
  ASSERT_EQ(r.code, 0) << describe(r);
  std::istringstream lines(r.out);
  // The snake fits the capacities but is not registered; the three-legged quadruped's 11
  // modules exceed MBGEN_FW_MAX_MODULES (6): its descriptor is refused (docs/descriptor.md's
  // kTooManyModules) before any hash.
  const struct { std::string topology, name; int dof; } expected[] = {
      {kChain, "chain4", 4}, {kBranch, "chain4_branch", 6}, {kSnake, "-", 0},
      {kThreeLegs, "-", 0}};
  for (const auto& e : expected) {
    SCOPED_TRACE(e.topology);
    std::string line;
    ASSERT_TRUE(std::getline(lines, line));
    std::istringstream w(line);
    int hashed = -1, entry = -2, dof = -1, built_dof = -1, numeric_dof = -1;
    std::string hash, name;
    double dM = 1, db = 1;
    w >> hashed >> hash >> entry >> name >> dof;
    EXPECT_EQ(name, e.name);
    EXPECT_EQ(dof, e.dof);
    if (e.topology == kThreeLegs) {
      EXPECT_EQ(hashed, static_cast<int>(mbgen::descriptor::kTooManyModules));
      EXPECT_EQ(entry, -1);
      continue;
    }
    EXPECT_EQ(hashed, 0);
    EXPECT_EQ(hash, hash_text(e.topology));   // the module's hash is the host's
    if (e.dof == 0) {
      EXPECT_EQ(entry, -1);
      continue;
    }
    ASSERT_TRUE(w >> built_dof >> numeric_dof >> dM >> db) << line;
    EXPECT_EQ(built_dof, e.dof);
    EXPECT_EQ(numeric_dof, e.dof);
    EXPECT_LE(dM, 1e-12);
    EXPECT_LE(db, 1e-12);
  }
}

// With the controller at the registry's capacity (6 joints, over a model handle), the chain's
// run is still `mbgen simulate`'s to 1e-9.
TEST_F(FirmwareRegistry, TheHostRunAtTheRegistrysCapacityMatchesSimulate) {
  ASSERT_TRUE(folder_->ok) << folder_->log;
  const fs::path host_csv = tmp_->path() / "host.csv", sim_csv = tmp_->path() / "sim.csv";
  const RunResult h = run({(folder_->dir / "build" / "chain4_host").string(), "--duration", "2",
                           "--csv", host_csv.string()});
  ASSERT_EQ(h.code, 0) << describe(h);
  std::vector<std::string> simulate = {MBGEN_EXE, "simulate", kChain, "--duration", "2",
                                       "--csv", sim_csv.string()};
  simulate.insert(simulate.end(), kController.begin(), kController.end());
  ASSERT_EQ(run(simulate).code, 0);
  const auto a = mbgen::testing::parse_csv_table(read_text(host_csv));
  const auto b = mbgen::testing::parse_csv_table(read_text(sim_csv));
  ASSERT_EQ(a.header, b.header);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_GT(a.rows.size(), 1000u);
  double worst = 0;
  for (std::size_t k = 0; k < a.rows.size(); ++k)
    for (std::size_t c = 0; c < a.header.size(); ++c)
      worst = std::max(worst, std::abs(a.rows[k][c] - b.rows[k][c]));
  EXPECT_LE(worst, 1e-9);
}

// A capacity below a registered topology stops the build, naming it.
TEST_F(FirmwareRegistry, ACapacityBelowARegisteredTopologyIsRefusedAtCompileTime) {
  const Folder small = build_folder(*tmp_, "chain4-small", {"-DMBGEN_FW_MAX_DOF=5"});
  EXPECT_FALSE(small.ok);
  EXPECT_NE(small.log.find("MBGEN_FW_MAX_DOF is below the 6 joints of a registered topology "
                           "(chain4_branch)"),
            std::string::npos)
      << small.log;
}

// --also refusals: the main topology again (the same hash), a resolved-model file (no
// descriptor); exit 2, nothing written.
TEST(FirmwareRegistryInput, BadAlsoFilesExitTwoAndWriteNothing) {
  TempDir tmp("fw_registry_bad");
  const fs::path resolved = tmp.path() / "resolved.json";
  const RunResult d = run({MBGEN_EXE, "describe", kChain, "--json"});
  ASSERT_EQ(d.code, 0);
  mbgen::testing::write_text(resolved, d.out);
  const struct { std::string also, message; } cases[] = {
      {kChain, "is the topology of"}, {resolved.string(), "resolved.json"}};
  for (const auto& c : cases) {
    const fs::path out = tmp.path() / "out";
    const RunResult r = run({MBGEN_EXE, "firmware", kChain, "-o", out.string(), "--also", c.also});
    EXPECT_EQ(r.code, 2) << describe(r);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
