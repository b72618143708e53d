// A reconfiguration on the emulated Cortex-M4F (`mbgen profile --reconfigure-to`,
// docs/profile.md): the 12-joint quadruped loses a leg (examples/reconfiguration/
// quadruped_three_legs.json, a topology the firmware has no generated code for). The event's
// cycles against the 10 ms at 168 MHz, the control step of each model, and every bad
// descriptor of the robustness image refused with the controller's torque unchanged.
//
// One run of the command (one cross build, both images on QEMU) serves every test: ctest runs
// each test in its own process, so the output is kept in $MBGEN_CACHE_DIR under the hash of the
// mbgen binary and the two topologies, made by the first process (the others wait on a lock).
#include "mbgen/targets/cortex_m4.hpp"
#include "mbgen/topology/descriptor_io.hpp"
#include "support/file_lock.hpp"
#include "support/process.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using mbgen::testing::read_text;

const std::string kFrom = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/quadruped.json";
const std::string kTo =
    std::string(MBGEN_SOURCE_DIR) + "/examples/reconfiguration/quadruped_three_legs.json";

std::uint64_t fnv1a(const std::string& text, std::uint64_t h) {
  for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

// Skips without QEMU, except in CI, where the toolchain and QEMU must be there.
void require_emulator() {
  try {
    mbgen::targets::require_qemu(mbgen::targets::find_arm_toolchain());
  } catch (const std::exception& e) {
    const char* ci = std::getenv("CI");
    if (ci && std::string(ci) == "true") FAIL() << "CI needs the ARM toolchain and QEMU: " << e.what();
    GTEST_SKIP() << "no ARM toolchain or QEMU here: " << e.what();
  }
}

// The command's JSON, made once per binary and inputs.
const json& reconfiguration() {
  static const json result = [] {
    const char* base = std::getenv("MBGEN_CACHE_DIR");
    const fs::path cache = base && *base ? fs::path(base) : fs::temp_directory_path();
    fs::create_directories(cache);
    std::uint64_t h = fnv1a(read_text(MBGEN_EXE), 14695981039346656037ull);
    h = fnv1a(read_text(kTo), fnv1a(read_text(kFrom), h));
    const fs::path file = cache / fmt::format("reconfiguration-{:016x}.json", h);
    mbgen::testing::FileLock lock(file.string() + ".lock");
    if (!fs::exists(file)) {
      const mbgen::testing::RunResult r = mbgen::testing::run_program(
          {MBGEN_EXE, "profile", kFrom, "--reconfigure-to", kTo, "--json", "--emulator",
           "--repeat", "1", "--batch-ms", "1"});
      if (r.code != 0) throw std::runtime_error(mbgen::testing::describe(r));
      mbgen::testing::write_text(fs::path(file.string() + ".tmp"), r.out);
      fs::rename(file.string() + ".tmp", file);
    }
    return json::parse(read_text(file)).at("reconfiguration");
  }();
  return result;
}

double cycles(const json& call) { return call.at("cycles").get<double>(); }

TEST(ReconfigurationTarget, QuadrupedLosingALegReachesItsFirstNewStepWithinTenMilliseconds) {
  require_emulator();
  const json& r = reconfiguration();
  EXPECT_EQ(r.at("dof_before"), 12);
  EXPECT_EQ(r.at("dof_after"), 10);
  EXPECT_EQ(r.at("model"), "numeric");
  // 10 ms at 168 MHz.
  EXPECT_LT(cycles(r.at("event")), 1.68e6);
  EXPECT_LT(r.at("event_ms").get<double>(), 10.0);
  EXPECT_TRUE(r.at("fits").get<bool>());
  // The whole event in one bracket (on a copy of the controller before it) is the sum of its
  // stages measured one by one, up to the brackets' own cost: two ways of measuring one thing.
  double sum = 0;
  for (const char* stage : {"decode", "resolve", "match_joints", "build_model", "gain_design",
                            "reconfigure", "first_step"}) {
    const json& s = r.at("stages").at(stage);
    EXPECT_GT(s.at("instructions").get<long>(), 0) << stage;
    // No instruction takes less than one cycle on the Cortex-M4.
    EXPECT_GE(cycles(s), s.at("instructions").get<double>()) << stage;
    sum += cycles(s);
  }
  EXPECT_NEAR(cycles(r.at("event")), sum, 0.01 * sum);
  EXPECT_LE(r.at("event").at("cycles_range")[0].get<double>(), cycles(r.at("event")));
  EXPECT_GE(r.at("event").at("cycles_range")[1].get<double>(), cycles(r.at("event")));
}

TEST(ReconfigurationTarget, FallbackStepCyclesAreReportedBesideTheGeneratedOnes) {
  require_emulator();
  const json& step = reconfiguration().at("control_step");
  for (const char* model : {"generated", "numeric", "new_numeric"})
    EXPECT_GT(cycles(step.at(model)), 0.0) << model;
  EXPECT_TRUE(step.at("new_generated").is_null());
  // The tree runtime computes at run time what the generated code has folded into constants.
  EXPECT_GT(cycles(step.at("numeric")), cycles(step.at("generated")));
  // The same runtime on 10 joints instead of 12: less work (the filter's products are cubic).
  EXPECT_LT(cycles(step.at("new_numeric")), cycles(step.at("numeric")));
}

TEST(ReconfigurationTarget, BadDescriptorsAreRefusedWhileTheControllerKeepsItsTorque) {
  require_emulator();
  const json& robustness = reconfiguration().at("robustness");
  const std::size_t size = mbgen::encode_descriptor_file(kTo).size();
  // The image's cases (targets/cortex-m4/board/reconfigure.cpp): 9 truncations, a null pointer,
  // every single bit flipped, a trailing byte, 10 fields corrupted under a good checksum, and
  // two organisms beyond the capacities.
  std::map<std::string, int> count;
  for (const json& c : robustness.at("errors")) {
    const std::string kind = c[0];
    ++count[kind];
    EXPECT_NE(c[2].get<int>(), 0) << kind << " " << c[1];
    EXPECT_TRUE(c[3].get<bool>()) << kind << " " << c[1] << ": the torque changed";
  }
  EXPECT_EQ(count["truncated"], 9);
  EXPECT_EQ(count["null"], 1);
  EXPECT_EQ(count["bitflip"], static_cast<int>(8 * size));
  EXPECT_EQ(count["trailing"], 1);
  EXPECT_EQ(count["resealed"], 10);
  EXPECT_EQ(count["too_many_modules"], 1);
  EXPECT_EQ(count["too_many_joints"], 1);
  EXPECT_EQ(robustness.at("refused"), robustness.at("cases"));
  EXPECT_EQ(robustness.at("torque_unchanged"), robustness.at("cases"));
  // The codes docs/descriptor.md gives for each corruption.
  std::map<std::string, std::map<int, int>> code;
  for (const json& c : robustness.at("errors")) code[c[0]][c[1]] = c[2];
  for (const auto& [cut, error] : code["truncated"]) EXPECT_EQ(error, 1) << cut;   // kTruncated
  EXPECT_EQ(code["null"][0], 1);
  EXPECT_EQ(code["trailing"][1], 4);                         // kTrailingBytes
  const std::map<int, int> resealed = {{0, 3},   // version 2: kBadVersion
                                       {1, 9},   // reserved: kReservedNotZero
                                       {2, 13},  // type 200: kUnknownType
                                       {3, 14},  // flag bit 1: kBadFlags
                                       {4, 19},  // own parent: kParentNotBefore
                                       {5, 22},  // rotation 4: kBadRotation
                                       {6, 20},  // dock 9: kUnknownDock
                                       {8, 11},  // NaN gravity: kNotFinite
                                       {9, 12}}; // base at 2e6 m: kOutOfRange
  for (const auto& [index, error] : resealed) EXPECT_EQ(code["resealed"][index], error) << index;
  // Module count 0: no modules, or a size that no longer adds up.
  EXPECT_TRUE(code["resealed"][7] == 6 || code["resealed"][7] == 8) << code["resealed"][7];
  EXPECT_EQ(code["too_many_modules"][0], 7);   // kTooManyModules
  EXPECT_EQ(code["too_many_joints"][0], 24);   // kTooManyJoints
}

// Refusals come before any work: no emulator wanted, a broken file, a file without modules
// (a resolved model has no descriptor). Exit 2, the option or file named, stdout empty.
TEST(ReconfigurationTarget, RefusesWhatItCannotProfileNamingTheOptionOrFile) {
  mbgen::testing::TempDir dir("reconfigure");
  const mbgen::testing::RunResult resolved =
      mbgen::testing::run_program({MBGEN_EXE, "describe", kTo, "--json"});
  ASSERT_EQ(resolved.code, 0) << mbgen::testing::describe(resolved);
  const fs::path model = dir.path() / "three_legs_resolved.json";
  mbgen::testing::write_text(model, resolved.out);
  const std::string bad =
      std::string(MBGEN_TEST_DATA) + "/topologies/bad/two_bad_modules.json";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--reconfigure-to", kTo, "--no-emulator"}, "--no-emulator"},
      {{"--reconfigure-to", kTo, "--ekf-preset", "original"}, "sensor preset"},
      {{"--reconfigure-to", bad}, "two_bad_modules.json"},
      {{"--reconfigure-to", model.string()}, "three_legs_resolved.json"},
      {{"--reconfigure-to", (dir.path() / "missing.json").string()}, "missing.json"}};
  for (const auto& [options, named] : cases) {
    std::vector<std::string> command = {MBGEN_EXE, "profile", kFrom, "--repeat", "1",
                                        "--batch-ms", "1"};
    command.insert(command.end(), options.begin(), options.end());
    const mbgen::testing::RunResult r = mbgen::testing::run_program(command);
    EXPECT_EQ(r.code, 2) << named << "\n" << mbgen::testing::describe(r);
    EXPECT_NE(r.err.find(named), std::string::npos) << mbgen::testing::describe(r);
    EXPECT_TRUE(r.out.empty()) << named;
  }
}

}  // namespace
