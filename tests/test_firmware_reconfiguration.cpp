// The firmware folder's model registry (docs/firmware.md, "The model registry"):
// `mbgen firmware FILE --also A.json` writes one folder with the generated models of FILE and
// A.json; the registry maps each one's canonical topology hash, computed on the module from the
// descriptor the modules report, to its generated model, whose dynamics agree with the numeric
// fallback built from the same descriptor (two engines). The folder's controller over the
// registry's capacity reproduces `mbgen simulate` of FILE as the single-topology folder does;
// capacities below a registered topology stop the build with a message; bad --also input is
// refused and writes nothing.
//
// The switch itself (docs/reconfiguration.md, "The firmware"): the host build with
// --reconfigure T:FILE.bin against `mbgen simulate --reconfigure T:FILE.json` on the three
// scenarios of examples/reconfiguration/ (double to 1e-9, float to float precision), which
// path the firmware runs after each event, and bad descriptors fed to mbgen_fw_reconfigure:
// refused, reported through the HAL, the torque unchanged.
#include "mbgen/topology/descriptor.hpp"
#include "mbgen/topology/descriptor_io.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/csv.hpp"
#include "support/process.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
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

// ---- The switch in the firmware (mbgen_fw_reconfigure) -----------------------------------

const std::vector<std::string> kCommon = {"--controller", "computed-torque", "--estimator", "ekf",
                                          "--noise", "3e-4"};

// One scenario of examples/reconfiguration/: the firmware's topology and options, its events,
// what the firmware's folder registers and its capacities, and the path of each event.
struct SwitchScenario {
  std::string key, topology;
  std::vector<std::string> options;        // trajectory, bandwidth
  std::vector<std::string> also;           // the registry's other topologies
  std::vector<std::pair<std::string, std::string>> events;   // t, topology
  std::string duration;
  std::vector<std::string> cmake;          // capacities
  std::vector<std::string> paths;          // per event: "numeric" or "generated <prefix>"
};

const std::vector<SwitchScenario>& switch_scenarios() {
  static const std::vector<SwitchScenario> s = {
      {"snake", kSnake, {"--trajectory", "sine", "--bandwidth", "12"}, {kScenarios + "snake6.json"},
       {{"1", kScenarios + "snake6.json"}}, "3", {}, {"generated snake6"}},
      {"quadruped", kTopologies + "quadruped.json", {"--trajectory", "gait"}, {},
       {{"1", kThreeLegs}}, "3", {}, {"numeric"}},
      // The branch is not registered: the capacities make room for it (and for a seventh
      // joint's refusal below).
      {"chain", kChain, {"--trajectory", "sine"}, {}, {{"1", kBranch}, {"2.5", kChain}}, "3.5",
       {"-DMBGEN_FW_MAX_DOF=6", "-DMBGEN_FW_MAX_MODULES=8"}, {"numeric", "generated chain4"}},
      // The gait's rule for a leg that docks (double only): the three-legged quadruped gets its
      // rear right leg back, which eases into the four-legged gait's row.
      {"leg_docks", kThreeLegs, {"--trajectory", "gait"}, {}, {{"1", kTopologies + "quadruped.json"}},
       "2", {"-DMBGEN_FW_MAX_DOF=12", "-DMBGEN_FW_MAX_MODULES=13"}, {"numeric"}}};
  return s;
}

// A CSV with its cells as text: an absent joint's cells are empty (docs/reconfiguration.md).
struct TextCsv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

TextCsv read_csv(const fs::path& path) {
  TextCsv t;
  std::istringstream in(read_text(path));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1)
      cells.push_back(line.substr(start, comma - start));
    cells.push_back(line.substr(start));
    if (t.header.empty()) t.header = cells;
    else t.rows.push_back(cells);
  }
  return t;
}

// Per column kind, the largest difference between two runs, with every cell's presence alike.
struct Gap {
  double angle = 0, rate = 0;
};

Gap compare_runs(const TextCsv& a, const TextCsv& b) {
  EXPECT_EQ(a.header, b.header);
  EXPECT_EQ(a.rows.size(), b.rows.size());
  Gap gap;
  for (std::size_t k = 0; k < std::min(a.rows.size(), b.rows.size()); ++k) {
    if (a.rows[k].size() != a.header.size() || b.rows[k].size() != a.header.size()) {
      ADD_FAILURE() << "row " << k << " has the wrong number of cells";
      return {HUGE_VAL, HUGE_VAL};
    }
    for (std::size_t c = 0; c < a.header.size(); ++c) {
      const std::string &x = a.rows[k][c], &y = b.rows[k][c];
      if (x.empty() != y.empty()) {
        ADD_FAILURE() << a.header[c] << " at row " << k << ": \"" << x << "\" against \"" << y
                      << "\"";
        return {HUGE_VAL, HUGE_VAL};
      }
      if (x.empty()) continue;
      const double d = std::abs(std::strtod(x.c_str(), nullptr) - std::strtod(y.c_str(), nullptr));
      const std::string& name = a.header[c];
      double& worst = name.rfind("qd_", 0) == 0 || name.rfind("tau_", 0) == 0 ? gap.rate : gap.angle;
      if (!(d <= worst)) worst = d;   // NaN sticks
    }
  }
  return gap;
}

class FirmwareSwitch : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() { tmp_ = std::make_unique<TempDir>("fw_switch"); }
  static void TearDownTestSuite() { tmp_.reset(); }

  // The scenario's folder in `scalar`, built; its host binary.
  static fs::path build(const SwitchScenario& s, const std::string& scalar) {
    const fs::path dir = tmp_->path() / (s.key + "-" + scalar);
    std::vector<std::string> emit = {MBGEN_EXE, "firmware", s.topology, "-o", dir.string(),
                                     "--scalar", scalar, "-q"};
    for (const std::string& a : s.also) emit.insert(emit.end(), {"--also", a});
    emit.insert(emit.end(), kCommon.begin(), kCommon.end());
    emit.insert(emit.end(), s.options.begin(), s.options.end());
    const RunResult w = run(emit);
    EXPECT_EQ(w.code, 0) << describe(w);
    std::vector<std::string> configure = {"cmake", "-S", dir.string(), "-B",
                                          (dir / "build").string(), "-DCMAKE_BUILD_TYPE=Release",
                                          "-DCMAKE_C_FLAGS_RELEASE=-O1",
                                          "-DCMAKE_CXX_FLAGS_RELEASE=-O1"};
    configure.insert(configure.end(), s.cmake.begin(), s.cmake.end());
    const RunResult c = run(configure);
    EXPECT_EQ(c.code, 0) << describe(c);
    const RunResult b = run({"cmake", "--build", (dir / "build").string(), "-j2"});
    EXPECT_EQ(b.code, 0) << b.out << b.err;
    EXPECT_EQ((b.out + b.err).find("warning:"), std::string::npos) << b.out << b.err;
    return dir / "build" / (fs::path(s.topology).stem().string() + "_host");
  }

  static fs::path descriptor(const std::string& topology) {
    const fs::path bin = tmp_->path() / (fs::path(topology).stem().string() + ".bin");
    if (!fs::exists(bin)) {
      EXPECT_EQ(run({MBGEN_EXE, "describe", topology, "--descriptor", bin.string()}).code, 0);
    }
    return bin;
  }

  // The host run with the events as descriptors, and `mbgen simulate` with them as topologies
  // (the firmware's registry as --model generated --also); each one's CSV and the host's
  // standard error.
  static void run_both(const SwitchScenario& s, const fs::path& host, const std::string& tag,
                       TextCsv& host_csv, TextCsv& sim_csv, std::string& host_err) {
    const fs::path h = tmp_->path() / (s.key + tag + "-host.csv");
    const fs::path m = tmp_->path() / (s.key + tag + "-sim.csv");
    std::vector<std::string> a = {host.string(), "--duration", s.duration, "--csv", h.string()};
    std::vector<std::string> b = {MBGEN_EXE, "simulate", s.topology, "--duration", s.duration,
                                  "--model", "generated", "--csv", m.string()};
    for (const auto& [t, topology] : s.events) {
      a.insert(a.end(), {"--reconfigure", t + ":" + descriptor(topology).string()});
      b.insert(b.end(), {"--reconfigure", t + ":" + topology});
    }
    for (const std::string& x : s.also) b.insert(b.end(), {"--also", x});
    b.insert(b.end(), kCommon.begin(), kCommon.end());
    b.insert(b.end(), s.options.begin(), s.options.end());
    const RunResult r = run(a);
    ASSERT_EQ(r.code, 0) << describe(r);
    host_err = r.err;
    const RunResult q = run(b);
    ASSERT_EQ(q.code, 0) << describe(q);
    host_csv = read_csv(h);
    sim_csv = read_csv(m);
  }

  // The host build's refusals: a file that is not a descriptor, or one beyond the capacities
  // (the quadruped's 13 modules, the chain's folder holds 8), exits 2 naming it as the options
  // are read; one the firmware refuses at the event (the chain with m3 moved to m2's left
  // dock: not this organism changed, MBGEN_FW_ERROR_NOT_THIS_ORGANISM) exits 1 and writes
  // nothing.
  static void expect_bad_events_refused(const fs::path& host) {
    const fs::path junk = tmp_->path() / "junk.bin", csv = tmp_->path() / "refused.csv";
    mbgen::testing::write_text(junk, "not a descriptor");
    const RunResult a = run({host.string(), "--reconfigure", "1:" + junk.string()});
    EXPECT_EQ(a.code, 2) << describe(a);
    EXPECT_NE(a.err.find("junk.bin"), std::string::npos) << a.err;
    const RunResult b = run({host.string(), "--reconfigure",
                             "1:" + descriptor(kTopologies + "quadruped.json").string()});
    EXPECT_EQ(b.code, 2) << describe(b);
    EXPECT_NE(b.err.find("quadruped.bin: more modules than the capacity"), std::string::npos)
        << b.err;
    const fs::path moved = tmp_->path() / "moved.json";
    std::string text = read_text(kChain);
    const std::string m3 = R"("parent": "m2", "parent_dock": "front")";
    ASSERT_NE(text.find(m3), std::string::npos);
    text.replace(text.find(m3), m3.size(), R"("parent": "m2", "parent_dock": "left")");
    mbgen::testing::write_text(moved, text);
    const RunResult c = run({host.string(), "--reconfigure", "1:" + descriptor(moved.string()).string(),
                             "--csv", csv.string()});
    EXPECT_EQ(c.code, 1) << describe(c);
    EXPECT_NE(c.err.find("error 103"), std::string::npos) << c.err;
    EXPECT_FALSE(fs::exists(csv));
  }

  // Scenario s's host build (of `scalar`, "double" or "float") against `mbgen simulate`: at
  // least `min_rows` samples each, and their largest differences; `host_csv` and `host_err` are
  // the host's CSV and standard error.
  static Gap host_against_simulate(const SwitchScenario& s, const fs::path& host,
                                   const std::string& scalar, std::size_t min_rows,
                                   TextCsv& host_csv, std::string& host_err) {
    TextCsv sim_csv;
    run_both(s, host, "-" + scalar, host_csv, sim_csv, host_err);
    EXPECT_GT(host_csv.rows.size(), min_rows);
    if (host_csv.rows.size() <= min_rows) return {1e300, 1e300};
    return compare_runs(host_csv, sim_csv);
  }

  static std::unique_ptr<TempDir> tmp_;
};
std::unique_ptr<TempDir> FirmwareSwitch::tmp_;

const SwitchScenario& scenario_named(const std::string& key) {
  for (const SwitchScenario& s : switch_scenarios())
    if (s.key == key) return s;
  throw std::invalid_argument(key);
}

// In double the firmware's run across the events is `mbgen simulate`'s to 1e-9 (the CSV has 12
// digits): the same plant rule at each event, the same model path (generated where registered,
// numeric otherwise), the same gains, covariances, trajectory and carried state; and the
// firmware reports the path the simulator's JSON names.
TEST_P(FirmwareSwitch, DoubleHostRunMatchesSimulateAcrossTheEvents) {
  const SwitchScenario& s = scenario_named(GetParam());
  const fs::path host = build(s, "double");
  TextCsv a;
  std::string err;
  const Gap gap = host_against_simulate(s, host, "double", 2000, a, err);
  ASSERT_FALSE(HasFailure());
  EXPECT_LE(gap.angle, 1e-9);
  EXPECT_LE(gap.rate, 1e-9);
  std::istringstream lines(err);
  std::string line;
  std::size_t event = 0;
  while (std::getline(lines, line)) {
    ASSERT_LT(event, s.paths.size()) << err;
    EXPECT_NE(line.find("model " + s.paths[event]), std::string::npos) << line;
    ++event;
  }
  EXPECT_EQ(event, s.paths.size()) << err;
  // An undocked joint's cells are empty, as in the simulator's CSV: the last column block is
  // the quadruped's rr_knee and the chain's b1, gone at the end, the snake's m5 and the docked
  // leg's knee, there.
  const std::string last = a.rows.back()[a.header.size() - 1];
  EXPECT_EQ(last.empty(), s.key == "quadruped" || s.key == "chain");
  std::printf("%s double: %.2g rad, %.2g rad/s or N m\n", s.key.c_str(), gap.angle, gap.rate);
  if (s.key == "chain") expect_bad_events_refused(host);
}

// In float the firmware rounds every operation: the gap stays at float precision (the
// tolerances of test_firmware_host: 1e-4 rad, 1e-3 rad/s and N m) and is above double's.
TEST_P(FirmwareSwitch, FloatHostRunMatchesSimulateToFloatPrecision) {
  const SwitchScenario& s = scenario_named(GetParam());
  TextCsv a;
  std::string err;
  const Gap gap = host_against_simulate(s, build(s, "float"), "float", 2000, a, err);
  EXPECT_LE(gap.angle, 1e-4);
  EXPECT_LE(gap.rate, 1e-3);
  EXPECT_GT(gap.angle, 1e-9);   // it runs in float
  std::printf("%s float: %.2g rad, %.2g rad/s or N m\n", s.key.c_str(), gap.angle, gap.rate);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, FirmwareSwitch,
                         ::testing::Values("snake", "quadruped", "chain"));

// The leg that docks, in double: its hip and knee take the gait's rows of the four-legged
// shape through the firmware's rule as through the simulator's (one source), eased in.
TEST_F(FirmwareSwitch, ALegThatDocksJoinsTheGaitAsInTheSimulator) {
  const SwitchScenario& s = scenario_named("leg_docks");
  TextCsv a;
  std::string err;
  const Gap gap = host_against_simulate(s, build(s, "double"), "double", 1500, a, err);
  EXPECT_LE(gap.angle, 1e-9);
  EXPECT_LE(gap.rate, 1e-9);
  EXPECT_NE(err.find("12 joints, model numeric"), std::string::npos) << err;
  // The docked knee moves: its desired angle at the end is the gait's, not a hold at 0.
  const int column = static_cast<int>(
      std::find(a.header.begin(), a.header.end(), "q_des_rr_knee") - a.header.begin());
  ASSERT_LT(column, static_cast<int>(a.header.size()));
  double largest = 0;
  for (std::size_t k = a.rows.size() / 2; k < a.rows.size(); ++k)
    largest = std::max(largest, std::abs(std::strtod(a.rows[k][column].c_str(), nullptr)));
  EXPECT_GT(largest, 0.1);
}

// A driver over the chain's double folder (capacities 6 joints, 8 modules): which path runs
// after each call, the refusals before the first step and while a switch is pending, and bad
// descriptors: each refused with its code, the code reported through the HAL, and the torque of
// every step exactly that of a run that never saw them.
const char* const kSwitchDriver = R"(#include "mbgen_firmware.h"
#include "mbgen_hal.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
enum { kMax = 1 << 16, kSteps = 1600 };
static unsigned char files[6][kMax], bad[kMax + 8];
static unsigned sizes[6];
static mbgen_scalar reference[kSteps][MBGEN_FW_MAX_DOF];
static void step(long k, mbgen_scalar* tau) {
  mbgen_scalar y[MBGEN_FW_MAX_DOF];
  for (int i = 0; i < mbgen_fw_dof(); ++i) y[i] = 0.02 * sin(0.01 * k * (i + 1));
  mbgen_fw_control_step(k, y, tau);
}
static void path(const char* what, int error) {
  printf("%s error %d hal %d entry %d dof %d modules %d\n", what, error, mbgen_hal_last_error(),
         mbgen_fw_model_entry(), mbgen_fw_dof(), mbgen_fw_modules());
}
static long g_k = 1;
static void try_bad(const char* kind, int index, const unsigned char* bytes, unsigned size) {
  mbgen_scalar tau[MBGEN_FW_MAX_DOF];
  mbgen_hal_report_error(0);
  const int error = mbgen_fw_reconfigure(bytes, size);
  const int hal = mbgen_hal_last_error(), entry = mbgen_fw_model_entry(), dof = mbgen_fw_dof();
  step(g_k, tau);
  const int same = memcmp(tau, reference[g_k], sizeof tau) == 0 && entry == 0 && dof == 4;
  printf("case %s %d error %d hal %d same %d\n", kind, index, error, hal, same);
  ++g_k;
}
int main(int argc, char** argv) {
  for (int a = 1; a < argc && a <= 6; ++a) {
    FILE* f = fopen(argv[a], "rb");
    sizes[a - 1] = f ? (unsigned)fread(files[a - 1], 1, kMax, f) : 0u;
    if (f) fclose(f);
  }
  mbgen_scalar tau[MBGEN_FW_MAX_DOF];
  path("start", 0);
  path("before_step", mbgen_fw_reconfigure(files[0], sizes[0]));
  for (long k = 0; k < 10; ++k) step(k, tau);
  path("branch", mbgen_fw_reconfigure(files[0], sizes[0]));
  path("pending", mbgen_fw_reconfigure(files[1], sizes[1]));
  step(10, tau);
  path("switched", 0);
  path("back", mbgen_fw_reconfigure(files[1], sizes[1]));
  step(11, tau);
  path("switched_back", 0);
  mbgen_fw_reset();
  path("reset", 0);
  for (long k = 0; k < kSteps; ++k) step(k, reference[k]);
  mbgen_fw_reset();
  step(0, tau);
  const unsigned size = sizes[0];
  const unsigned cuts[] = {0, 1, 4, 91, 92, size / 2, size - 5, size - 4, size - 1};
  for (unsigned i = 0; i < sizeof cuts / sizeof cuts[0]; ++i) try_bad("truncated", (int)cuts[i], files[0], cuts[i]);
  try_bad("null", 0, 0, size);
  for (unsigned bit = 0; bit < 8 * size && g_k < kSteps - 10; ++bit) {
    memcpy(bad, files[0], size);
    bad[bit / 8] ^= (unsigned char)(1u << (bit % 8));
    try_bad("bitflip", (int)bit, bad, size);
  }
  memcpy(bad, files[0], size);
  bad[size] = 0;
  try_bad("trailing", 1, bad, size + 1);
  try_bad("too_many_modules", 0, files[2], sizes[2]);
  try_bad("too_many_joints", 0, files[3], sizes[3]);
  try_bad("other_base", 0, files[4], sizes[4]);
  try_bad("moved_module", 0, files[5], sizes[5]);
  printf("done %ld\n", g_k);
  return 0;
}
)";

// A topology file beside the examples' (in the test's folder).
fs::path write_topology(const TempDir& tmp, const std::string& name, const std::string& base,
                        const std::vector<std::string>& modules) {
  std::string json = "{\"name\": \"" + name + "\", \"gravity\": [0.0, 0.0, -9.81],\n"
                     "\"base\": {\"module\": \"" + base + "\", \"position\": [0.0, 0.0, 0.05], "
                     "\"rpy\": [0.0, 0.0, 0.0]},\n\"modules\": [";
  for (std::size_t i = 0; i < modules.size(); ++i) json += (i ? ",\n" : "\n") + modules[i];
  const fs::path path = tmp.path() / (name + ".json");
  mbgen::testing::write_text(path, json + "]}\n");
  return path;
}

std::string module(const std::string& id, const std::string& parent, const std::string& dock) {
  if (parent.empty()) return "{\"id\": \"" + id + "\", \"type\": \"backbone\"}";
  return "{\"id\": \"" + id + "\", \"type\": \"backbone\", \"parent\": \"" + parent +
         "\", \"parent_dock\": \"" + dock + "\", \"dock\": \"rear\"}";
}

TEST(FirmwareSwitchInput, WhichPathAndBadDescriptorsRefusedWithTheTorqueUnchanged) {
  TempDir tmp("fw_switch_driver");
  const SwitchScenario& s = scenario_named("chain");
  const fs::path dir = tmp.path() / "chain";
  std::vector<std::string> emit = {MBGEN_EXE, "firmware", kChain, "-o", dir.string(), "--scalar",
                                   "double", "-q"};
  emit.insert(emit.end(), kCommon.begin(), kCommon.end());
  emit.insert(emit.end(), s.options.begin(), s.options.end());
  ASSERT_EQ(run(emit).code, 0);
  std::vector<std::string> configure = {"cmake", "-S", dir.string(), "-B", (dir / "build").string(),
                                        "-DCMAKE_BUILD_TYPE=Release"};
  configure.insert(configure.end(), s.cmake.begin(), s.cmake.end());
  ASSERT_EQ(run(configure).code, 0);
  const RunResult b = run({"cmake", "--build", (dir / "build").string(), "--target",
                           "mbgen_firmware", "-j2"});
  ASSERT_EQ(b.code, 0) << b.out << b.err;
  mbgen::testing::write_text(tmp.path() / "driver.cpp", kSwitchDriver);
  const fs::path driver = tmp.path() / "driver";
  // The library's capacities are its PUBLIC definitions: the driver needs them too.
  const RunResult c = run({"g++", "-std=c++11", "-fno-exceptions", "-fno-rtti", "-Wall", "-Wextra",
                           "-O1", "-DMBGEN_FW_MAX_DOF=6", "-DMBGEN_FW_MAX_MODULES=8",
                           "-I" + (dir / "src").string(),
                           (tmp.path() / "driver.cpp").string(),
                           (dir / "build" / "libmbgen_firmware.a").string(), "-lm", "-o",
                           driver.string()});
  ASSERT_EQ(c.code, 0) << describe(c);
  // Seven joints in seven modules (beyond the 6 joints), the quadruped's 13 modules (beyond 8),
  // the chain on another base, and the chain with m3 on m2's left dock (a module moved).
  const fs::path seven = write_topology(
      tmp, "chain7", "m0", {module("m0", "", ""), module("m1", "m0", "front"),
                            module("m2", "m1", "front"), module("m3", "m2", "front"),
                            module("m4", "m3", "front"), module("m5", "m4", "front"),
                            module("m6", "m5", "front")});
  const fs::path other = write_topology(
      tmp, "other", "x0", {module("x0", "", ""), module("m1", "x0", "front"),
                           module("m2", "m1", "front"), module("m3", "m2", "front")});
  const fs::path moved = write_topology(
      tmp, "moved", "m0", {module("m0", "", ""), module("m1", "m0", "front"),
                           module("m2", "m1", "front"), module("m3", "m2", "left")});
  std::vector<std::string> args = {driver.string()};
  for (const fs::path& t : {fs::path(kBranch), fs::path(kChain),
                            fs::path(kTopologies + "quadruped.json"), seven, other, moved}) {
    const fs::path bin = tmp.path() / (t.stem().string() + ".bin");
    ASSERT_EQ(run({MBGEN_EXE, "describe", t.string(), "--descriptor", bin.string()}).code, 0) << t;
    args.push_back(bin.string());
  }
  const RunResult r = run(args);
  ASSERT_EQ(r.code, 0) << describe(r);
  std::istringstream lines(r.out);
  std::string line;
  std::vector<std::string> paths;
  int cases = 0, refused = 0, reported = 0, same = 0;
  std::map<std::string, int> code_of;
  while (std::getline(lines, line)) {
    std::istringstream w(line);
    std::string kind, label;
    w >> kind;
    if (kind != "case") {
      if (kind != "done") paths.push_back(line);
      continue;
    }
    int index = 0, error = 0, hal = 0, is_same = 0;
    w >> kind >> index >> label >> error >> label >> hal >> label >> is_same;
    ++cases;
    refused += error != 0;
    reported += hal == error && error != 0;
    same += is_same;
    code_of[kind] = error;
    if (!(error != 0 && hal == error && is_same)) ADD_FAILURE() << line;
  }
  EXPECT_GT(cases, 1200);
  EXPECT_EQ(refused, cases);
  EXPECT_EQ(reported, cases);
  EXPECT_EQ(same, cases);
  EXPECT_EQ(code_of["truncated"], 1);   // the last cut: docs/descriptor.md's kTruncated
  EXPECT_EQ(code_of["trailing"], 4);
  EXPECT_EQ(code_of["too_many_modules"], 7);
  EXPECT_EQ(code_of["too_many_joints"], 24);
  EXPECT_EQ(code_of["other_base"], 103);   // MBGEN_FW_ERROR_NOT_THIS_ORGANISM
  EXPECT_EQ(code_of["moved_module"], 103);
  const std::vector<std::string> expected = {
      "start error 0 hal 0 entry 0 dof 4 modules 4",
      "before_step error 102 hal 102 entry 0 dof 4 modules 4",   // MBGEN_FW_ERROR_NOT_STARTED
      "branch error 0 hal 102 entry -1 dof 6 modules 6",         // numeric, from now on
      "pending error 104 hal 104 entry -1 dof 6 modules 6",      // MBGEN_FW_ERROR_PENDING
      "switched error 0 hal 104 entry -1 dof 6 modules 6",
      "back error 0 hal 104 entry 0 dof 4 modules 4",            // generated again
      "switched_back error 0 hal 104 entry 0 dof 4 modules 4",
      "reset error 0 hal 104 entry 0 dof 4 modules 4"};
  EXPECT_EQ(paths, expected) << r.out.substr(0, 2000);
}

}  // namespace
