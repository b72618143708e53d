// The emitted firmware on an embedded target: cross compiled for an Arm Cortex-M4F with the
// folder's board support (targets/cortex-m4), its linked image checked (sizes, worst stack depth,
// no recursion, no allocation), its sources held to the freestanding rules (C99 and C++11,
// -Wall -Wextra -Werror -pedantic, no exceptions or RTTI), and its control step run on QEMU's
// MPS2 AN386 against a host build of the same code (docs/targets.md); the folder's numeric
// fallback runs there against the host's numeric runtime. The quadruped's folder is
// emitted per process and cross built once per build tree (the builds are cached, see Suite).
// Without the Arm toolchain or QEMU the tests skip, except in CI (CI=true), where they fail.
// MBGEN_KEEP_TEST_DIRS=1 keeps the temporary folders for inspection.
#include "mbgen/dynamics/model.hpp"
#include "mbgen/dynamics/tree/numeric_tree.hpp"
#include "mbgen/firmware/firmware.hpp"
#include "mbgen/targets/cortex_m4.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/file_lock.hpp"
#include "support/random_models.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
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
using namespace mbgen::targets;
using mbgen::ToolRun;
using mbgen::run_tool;

const char* const kTopology = MBGEN_SOURCE_DIR "/examples/topologies/quadruped.json";
const int kDof = 12;
// The scenario of the folder and of the recorded run it replays (the quadruped's gait with
// computed torque and the EKF; a little measurement noise so the EKF corrects something).
const std::vector<std::string> kScenario = {"--controller", "computed-torque", "--estimator",
                                            "ekf", "--trajectory", "gait"};
const int kReplaySteps = 100;

bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

ToolRun run(const std::vector<std::string>& argv, int timeout_seconds = 600) {
  return run_tool(argv, "", timeout_seconds);
}

std::string describe(const std::vector<std::string>& argv, const ToolRun& r) {
  std::string command;
  for (const std::string& a : argv) command += a + " ";
  return fmt::format("{}\nexit {}{}\n{}{}", command, r.exit_code,
                     r.timed_out ? " (timed out)" : "", r.out, r.err);
}

// The measured angles y_<i> of every row of `mbgen simulate --csv` (spec simulation-output.md).
std::vector<std::vector<double>> measured_angles(const std::string& csv, int n) {
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  std::vector<std::string> header;
  {
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) header.push_back(cell);
  }
  std::vector<int> columns;
  for (int i = 0; i < n; ++i) {
    const auto it = std::find(header.begin(), header.end(), fmt::format("y_{}", i));
    if (it == header.end()) throw std::runtime_error(fmt::format("no column y_{}", i));
    columns.push_back(static_cast<int>(it - header.begin()));
  }
  std::vector<std::vector<double>> y;
  while (std::getline(lines, line)) {
    std::vector<double> cells;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) cells.push_back(std::stod(cell));
    std::vector<double> values;
    for (int c : columns) values.push_back(cells.at(c));
    y.push_back(values);
  }
  return y;
}

// Everything the tests share. ctest runs every test in its own process, so the expensive part
// (the cross build and the host replay build) lives in $MBGEN_CACHE_DIR under the hash of the
// emitted folder and the replay input, built by the first process (others wait on a lock) and
// reused, unchanged, by the rest; without MBGEN_CACHE_DIR it is built once per process.
struct Suite {
  std::string tools_error;     // toolchain or QEMU missing
  std::string error;           // emission or build failed
  ArmToolchain toolchain;
  fs::path root;               // this process's, removed at the end
  fs::path portable, blackfin; // emitted folders (float); portable: the cached copy
  fs::path cache;              // the shared builds
  fs::path replay_input;
  CortexM4Build build;

  ~Suite() {
    std::error_code ignored;
    if (!root.empty() && !std::getenv("MBGEN_KEEP_TEST_DIRS")) fs::remove_all(root, ignored);
  }
};

Suite* g_suite = nullptr;

void emit(const fs::path& dir, const std::string& target) {
  std::vector<std::string> argv = {MBGEN_EXE, "firmware", kTopology, "-o", dir.string(),
                                   "--scalar", "float", "--target", target};
  argv.insert(argv.end(), kScenario.begin(), kScenario.end());
  const ToolRun r = run(argv);
  if (r.exit_code != 0) throw std::runtime_error("mbgen firmware failed: " + describe(argv, r));
}

// FNV-1a over the relative paths and contents of every file under `dir`, in sorted order, with
// `dir` itself left out of the contents (emitted headers name their -o folder).
std::uint64_t hash_tree(const fs::path& dir, std::uint64_t h = 14695981039346656037ull) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    std::string text = read_text(file);
    for (size_t at; (at = text.find(dir.string())) != std::string::npos;) {
      text.erase(at, dir.string().size());
    }
    for (const char c : fs::relative(file, dir).string() + '\0' + text + '\0') {
      h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    }
  }
  return h;
}

using mbgen::testing::FileLock;

void set_up_suite() {
  g_suite = new Suite;
  Suite& s = *g_suite;
  try {
    s.toolchain = find_arm_toolchain();
    require_qemu(s.toolchain);
  } catch (const std::exception& e) {
    // Only a missing tool skips; anything else is a failure.
    (std::string(e.what()).find("install the Debian package") != std::string::npos
         ? s.tools_error : s.error) = e.what();
    return;
  }
  try {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/mbgen_m4_XXXXXX";
    if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    s.root = pattern;
    const fs::path emitted = s.root / "quadruped";
    s.blackfin = s.root / "quadruped_blackfin";
    emit(emitted, "portable");
    emit(s.blackfin, "blackfin");

    // The recorded measurements: `mbgen simulate` of the same scenario, with noise.
    const fs::path csv = s.root / "recorded.csv";
    std::vector<std::string> argv = {MBGEN_EXE, "simulate", kTopology, "--duration",
                                     fmt::format("{}", kReplaySteps * 0.001),
                                     "--noise", "1e-6", "--seed", "7", "--csv", csv.string()};
    argv.insert(argv.end(), kScenario.begin(), kScenario.end());
    const ToolRun r = run(argv);
    if (r.exit_code != 0) throw std::runtime_error("mbgen simulate failed: " + describe(argv, r));
    std::vector<std::vector<double>> y = measured_angles(read_text(csv), kDof);
    if (y.size() < static_cast<size_t>(kReplaySteps)) {
      throw std::runtime_error(fmt::format("{} has {} rows, expected at least {}", csv.string(),
                                           y.size(), kReplaySteps));
    }
    y.resize(kReplaySteps);
    const fs::path input = s.root / "replay-input";
    write_replay_input(input.string(), y, kDof);

    const char* cache_base = std::getenv("MBGEN_CACHE_DIR");
    const fs::path shared = cache_base && *cache_base ? fs::path(cache_base) : s.root;
    s.cache = shared / fmt::format("cortex-m4-{:016x}", hash_tree(input, hash_tree(emitted)));
    fs::create_directories(shared);
    FileLock lock(s.cache.string() + ".lock");
    s.portable = s.cache / "quadruped";
    s.replay_input = s.cache / "replay-input";
    if (!fs::exists(s.cache / "complete")) {
      fs::remove_all(s.cache);
      fs::create_directories(s.cache);
      fs::copy(emitted, s.portable, fs::copy_options::recursive);
      fs::copy(input, s.replay_input, fs::copy_options::recursive);
    }
    CortexM4Options options;
    options.replay_input_dir = s.replay_input.string();
    s.build = build_cortex_m4(s.portable.string(), (s.cache / "build-m4").string(), options);
    std::ofstream(s.cache / "complete") << "built\n";
  } catch (const std::exception& e) {
    s.error = e.what();
  }
}

class FirmwareTargets : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!g_suite) set_up_suite();
  }
  static void TearDownTestSuite() {
    delete g_suite;
    g_suite = nullptr;
  }
  void SetUp() override {
    if (!g_suite->tools_error.empty()) {
      if (in_ci()) FAIL() << "CI needs the Cortex-M4 tools: " << g_suite->tools_error;
      GTEST_SKIP() << g_suite->tools_error;
    }
    ASSERT_TRUE(g_suite->error.empty()) << g_suite->error;
  }
  const Suite& suite() const { return *g_suite; }
};

std::string path_text(const StackReport& report) {
  std::string text;
  for (const std::string& f : report.path) text += "\n    " + f;
  for (const std::string& p : report.problems) text += "\n  problem: " + p;
  return text;
}

// ---- The linked image -------------------------------------------------------------------

TEST_F(FirmwareTargets, CrossCompilesAndReportsSizes) {
  const CortexM4Build& b = suite().build;
  ASSERT_TRUE(fs::exists(b.firmware_elf));
  EXPECT_GT(b.sizes.text, 0);
  // The controller, its EKF and the model's buffers are static: they are in .bss, not a heap.
  EXPECT_GT(b.sizes.bss, 0);
  RecordProperty("text", std::to_string(b.sizes.text));
  RecordProperty("data", std::to_string(b.sizes.data));
  RecordProperty("bss", std::to_string(b.sizes.bss));
  std::printf("%s: .text %ld  .data %ld  .bss %ld bytes\n",
              fs::path(b.firmware_elf).filename().c_str(), b.sizes.text, b.sizes.data,
              b.sizes.bss);
}

TEST_F(FirmwareTargets, ControlStepStackIsBoundedAndAcyclic) {
  const CortexM4Build& b = suite().build;
  for (const StackReport* report : {&b.control_step_stack, &b.organism_step_stack,
                                    &b.main_stack}) {
    EXPECT_TRUE(report->cycle.empty()) << report->root << path_text(*report);
    EXPECT_TRUE(report->bounded) << report->root << path_text(*report);
    EXPECT_GT(report->bytes, 0) << report->root;
    // It must fit the board's RAM beside .data and .bss (4 MB on the AN386).
    EXPECT_LT(report->bytes + b.sizes.data + b.sizes.bss, 4L << 20) << report->root;
    std::printf("worst stack from %s: %ld bytes, through%s\n", report->root.c_str(),
                report->bytes, path_text(*report).c_str());
  }
  RecordProperty("control_step_stack", std::to_string(b.control_step_stack.bytes));
  RecordProperty("organism_step_stack", std::to_string(b.organism_step_stack.bytes));
  // The organism step runs the control computation: its worst path is at least as deep.
  EXPECT_GE(b.organism_step_stack.bytes, b.control_step_stack.bytes);
}

// The analyser on a small program whose frames are read back from GCC's own .su files.
class CallGraphCheck : public FirmwareTargets {
 protected:
  // Compiles `source` (with the call graph) and `library` (without: its functions must be read
  // from the disassembly, as libm's are) for the Cortex-M4 with stack usage, links them (entry
  // `entry`, nothing else) and returns the call graph; `su` receives function -> frame, from
  // both files' .su.
  CallGraph compile(const std::string& source, const std::string& entry,
                    std::map<std::string, long>* su, const std::string& library = "") {
    const fs::path dir = suite().root / ("callgraph_" + entry + std::to_string(counter_++));
    fs::create_directories(dir);
    std::vector<std::string> objects;
    for (const std::string name : {"program", "library"}) {
      const std::string& text = name == std::string("program") ? source : library;
      if (text.empty()) continue;
      std::ofstream(dir / (name + std::string(".c"))) << text;
      std::vector<std::string> args = {
          suite().toolchain.gcc, "-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard",
          "-mfpu=fpv4-sp-d16", "-O1", "-fno-inline", "-fstack-usage", "-c",
          (dir / (name + std::string(".c"))).string(), "-o",
          (dir / (name + std::string(".o"))).string()};
      if (name == std::string("program")) args.push_back("-fcallgraph-info=su");
      const ToolRun c = run(args);
      if (c.exit_code != 0) throw std::runtime_error(describe(args, c));
      objects.push_back((dir / (name + std::string(".o"))).string());
      std::istringstream lines(read_text(dir / (name + std::string(".su"))));
      std::string line;
      while (std::getline(lines, line)) {   // "program.c:3:5:name\t<bytes>\tstatic"
        const size_t tab = line.find('\t'), colon = line.rfind(':', tab);
        (*su)[line.substr(colon + 1, tab - colon - 1)] = std::stol(line.substr(tab + 1));
      }
    }
    std::vector<std::string> link_args = {suite().toolchain.gcc, "-mcpu=cortex-m4", "-mthumb",
                                          "-nostartfiles", "-nostdlib", "-Wl,-e," + entry};
    link_args.insert(link_args.end(), objects.begin(), objects.end());
    link_args.insert(link_args.end(), {"-o", (dir / "program.elf").string()});
    const ToolRun l = run(link_args);
    if (l.exit_code != 0) throw std::runtime_error(describe(link_args, l));
    return CallGraph::load(suite().toolchain, {(dir / "program.ci").string()},
                           (dir / "program.elf").string());
  }

 private:
  int counter_ = 0;
};

TEST_F(CallGraphCheck, RecursionIsDetected) {
  std::map<std::string, long> su;
  const CallGraph graph = compile(
      "int odd(int n);\n"
      "int even(int n) { return n == 0 ? 1 : odd(n - 1); }\n"
      "int odd(int n) { return n == 0 ? 0 : even(n - 1); }\n"
      "int start(void) { volatile int n = 7; return even(n); }\n",
      "start", &su);
  const StackReport report = graph.worst_stack("start");
  EXPECT_FALSE(report.bounded);
  ASSERT_FALSE(report.cycle.empty());
  EXPECT_NE(std::find(report.cycle.begin(), report.cycle.end(), "even"), report.cycle.end());
  EXPECT_NE(std::find(report.cycle.begin(), report.cycle.end(), "odd"), report.cycle.end());
}

TEST_F(CallGraphCheck, ChainDepthIsTheSumOfItsFrames) {
  std::map<std::string, long> su;
  const CallGraph graph = compile(
      "int leaf(int n) { volatile int buffer[32]; buffer[n & 31] = n; return buffer[3]; }\n"
      "int small(int n) { return n + 1; }\n"
      "int middle(int n) { volatile int local[4]; local[0] = leaf(n); return local[0] + "
      "small(n); }\n"
      "int start(void) { volatile int n = 7; return middle(n) + small(n); }\n",
      "start", &su);
  const StackReport report = graph.worst_stack("start");
  EXPECT_TRUE(report.bounded) << path_text(report);
  EXPECT_TRUE(report.cycle.empty());
  ASSERT_TRUE(su.count("start") && su.count("middle") && su.count("leaf"));
  EXPECT_EQ(report.bytes, su["start"] + su["middle"] + su["leaf"]);
  EXPECT_EQ(report.path, (std::vector<std::string>{"start", "middle", "leaf"}));
}

// Functions without a .ci (library code): frames from the disassembly equal GCC's .su, and their
// calls are followed.
TEST_F(CallGraphCheck, LibraryFramesFromTheDisassemblyMatchStackUsage) {
  std::map<std::string, long> su;
  const CallGraph graph = compile(
      "int outer(int n);\n"
      "int start(void) { volatile int n = 7; volatile int local[6]; local[1] = outer(n);\n"
      "  return local[1]; }\n",
      "start", &su,
      "int inner(int n) { volatile int buffer[40]; buffer[n & 31] = n; return buffer[5]; }\n"
      "int outer(int n) { volatile int scratch[3]; scratch[n & 1] = n;\n"
      "  return inner(n) + scratch[0]; }\n");
  const StackReport report = graph.worst_stack("start");
  EXPECT_TRUE(report.bounded) << path_text(report);
  ASSERT_TRUE(su.count("start") && su.count("outer") && su.count("inner"));
  EXPECT_EQ(report.path, (std::vector<std::string>{"start", "outer", "inner"}));
  EXPECT_EQ(report.frames, (std::vector<long>{su["start"], su["outer"], su["inner"]}));
  EXPECT_EQ(report.sources, (std::vector<std::string>{"ci", "disassembly", "disassembly"}));
  EXPECT_EQ(report.bytes, su["start"] + su["outer"] + su["inner"]);
}

TEST_F(CallGraphCheck, DynamicFrameIsUnbounded) {
  std::map<std::string, long> su;
  const CallGraph graph = compile(
      "int start(void) { volatile int n = 7; volatile char buffer[n]; buffer[0] = 1;\n"
      "  return buffer[0]; }\n",
      "start", &su);
  EXPECT_FALSE(graph.worst_stack("start").bounded);
}

TEST_F(CallGraphCheck, IndirectCallIsUnbounded) {
  std::map<std::string, long> su;
  const CallGraph graph = compile(
      "typedef int (*Function)(int);\n"
      "int twice(int n) { return 2 * n; }\n"
      "Function volatile chosen = twice;\n"
      "int start(void) { return chosen(3); }\n",
      "start", &su);
  const StackReport report = graph.worst_stack("start");
  EXPECT_FALSE(report.bounded);
  EXPECT_TRUE(report.cycle.empty());
}

// ---- Allocation -------------------------------------------------------------------------

TEST_F(FirmwareTargets, ImageReferencesNoAllocation) {
  const std::vector<std::string> found = allocation_symbols(suite().toolchain,
                                                            suite().build.firmware_elf);
  std::string list;
  for (const std::string& s : found) list += s + " ";
  EXPECT_TRUE(found.empty()) << "allocation symbols in the firmware image: " << list;
}

// The same checker on images that do allocate (C malloc/free; C++ new/delete) must say so.
TEST_F(FirmwareTargets, AllocationCheckCatchesMallocAndNew) {
  const fs::path dir = suite().root / "allocating";
  fs::create_directories(dir);
  // Through volatile pointers, so the compiler cannot elide the allocation. The C++ program
  // brings its own operator new and delete (on malloc), so that, like the firmware images, it
  // links with the C driver and needs no libstdc++ for newlib.
  std::ofstream(dir / "c.c") << "#include <stdlib.h>\n"
                                "char* volatile kept;\n"
                                "int main(void) { kept = malloc(16); free(kept); return 0; }\n";
  std::ofstream(dir / "cpp.cpp")
      << "#include <stdlib.h>\n"
         "void* operator new(decltype(sizeof 0) size) { return malloc(size); }\n"
         "void operator delete(void* p) noexcept { free(p); }\n"
         "void operator delete(void* p, decltype(sizeof 0)) noexcept { free(p); }\n"
         "int* volatile kept;\n"
         "int main() { kept = new int(3); delete kept; return 0; }\n";
  struct Case {
    std::string source;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {{"c.c", {"free", "malloc"}},
                                   {"cpp.cpp", {"_ZdlPvj", "_Znwj", "malloc"}}};
  for (const Case& c : cases) {
    const std::string elf = (dir / (c.source + ".elf")).string();
    const std::vector<std::string> argv = {
        suite().toolchain.gcc, "-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard",
        "-mfpu=fpv4-sp-d16", "-Os", "-fno-exceptions", "-fno-rtti", "--specs=nano.specs",
        "--specs=nosys.specs", (dir / c.source).string(), "-o", elf};
    const ToolRun r = run(argv);
    ASSERT_EQ(r.exit_code, 0) << describe(argv, r);
    const std::vector<std::string> found = allocation_symbols(suite().toolchain, elf);
    for (const std::string& name : c.expected) {
      EXPECT_NE(std::find(found.begin(), found.end(), name), found.end())
          << name << " not found in " << c.source;
    }
  }
}

// ---- Freestanding discipline ------------------------------------------------------------

// The folder's sources (not the board's: those are target code), .c and .cpp, sorted.
std::vector<fs::path> sources_of(const fs::path& folder, const std::string& extension) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    const fs::path relative = fs::relative(entry.path(), folder);
    if (!entry.is_regular_file() || *relative.begin() == "targets" ||
        entry.path().extension() != extension) {
      continue;
    }
    files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// -I for every folder directory that holds headers; blackfin: MBGEN_BLACKFIN_DSP, as the
// folder's CMakeLists defines it, so the control headers use dsp/'s prototypes.
std::vector<std::string> include_flags(const fs::path& folder, bool blackfin) {
  std::vector<std::string> flags;
  for (const char* dir : {"model", "control", "numeric", "src", "host", "dsp"}) {
    if (fs::is_directory(folder / dir)) flags.push_back("-I" + (folder / dir).string());
  }
  if (blackfin) flags.push_back("-DMBGEN_BLACKFIN_DSP");
  return flags;
}

// Compiles each file with `base` + includes; returns the failures' messages.
std::string compile_each(const std::vector<fs::path>& files, std::vector<std::string> base,
                         const fs::path& folder, bool blackfin) {
  const std::vector<std::string> includes = include_flags(folder, blackfin);
  base.insert(base.end(), includes.begin(), includes.end());
  std::string failures;
  for (const fs::path& file : files) {
    std::vector<std::string> argv = base;
    argv.insert(argv.end(), {"-c", file.string(), "-o", "/dev/null"});
    const ToolRun r = run(argv);
    if (r.exit_code != 0) failures += describe(argv, r) + "\n";
  }
  return failures;
}

class Freestanding : public FirmwareTargets,
                     public ::testing::WithParamInterface<std::string> {
 protected:
  fs::path folder() const {
    return GetParam() == "blackfin" ? suite().blackfin : suite().portable;
  }
  bool blackfin() const { return GetParam() == "blackfin"; }
};

const std::vector<std::string> kStrictC = {"-std=c99", "-Wall", "-Wextra", "-Werror",
                                           "-pedantic"};
const std::vector<std::string> kStrictCxx = {"-std=c++11", "-fno-exceptions", "-fno-rtti",
                                             "-Wall", "-Wextra", "-Werror", "-pedantic"};

TEST_P(Freestanding, EveryCFileIsStrictC99OnHostAndArm) {
  const std::vector<fs::path> c_files = sources_of(folder(), ".c");
  ASSERT_FALSE(c_files.empty());
  std::vector<std::string> host = {"gcc"};
  host.insert(host.end(), kStrictC.begin(), kStrictC.end());
  EXPECT_EQ(compile_each(c_files, host, folder(), blackfin()), "");
  std::vector<std::string> arm = {suite().toolchain.gcc, "-mcpu=cortex-m4", "-mthumb",
                                  "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16"};
  arm.insert(arm.end(), kStrictC.begin(), kStrictC.end());
  EXPECT_EQ(compile_each(c_files, arm, folder(), blackfin()), "");
}

TEST_P(Freestanding, EveryFileCompilesAsStrictCxx11WithoutExceptionsOrRtti) {
  std::vector<std::string> cxx = {"g++"};
  cxx.insert(cxx.end(), kStrictCxx.begin(), kStrictCxx.end());
  const std::vector<fs::path> cpp_files = sources_of(folder(), ".cpp");
  ASSERT_FALSE(cpp_files.empty());
  EXPECT_EQ(compile_each(cpp_files, cxx, folder(), blackfin()), "");
  // The .c files too, as a firmware project that compiles everything as C++ would.
  std::vector<std::string> c_as_cxx = cxx;
  c_as_cxx.insert(c_as_cxx.begin() + 1, {"-x", "c++"});
  EXPECT_EQ(compile_each(sources_of(folder(), ".c"), c_as_cxx, folder(), blackfin()), "");
}

INSTANTIATE_TEST_SUITE_P(Targets, Freestanding, ::testing::Values("portable", "blackfin"));

TEST_F(FirmwareTargets, BoardSourcesAreStrictC99ForArm) {
  const fs::path board = suite().portable / "targets" / "cortex-m4";
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(board)) {
    if (entry.path().extension() == ".c") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<std::string> arm = {suite().toolchain.gcc, "-mcpu=cortex-m4", "-mthumb",
                                  "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-I" + board.string(),
                                  "-I" + suite().replay_input.string(),
                                  "-DMBGEN_PREFIX=quadruped",
                                  "-DMBGEN_MODEL_HEADER=\"quadruped_dynamics.h\""};
  arm.insert(arm.end(), kStrictC.begin(), kStrictC.end());
  EXPECT_EQ(compile_each(files, arm, suite().portable, false), "");
}

// ---- On the emulated target -------------------------------------------------------------

// The same replay source, on QEMU's Cortex-M4 and built for the host, from the same recorded
// measurements. The two differ by rounding only: newlib's and glibc's sinf/cosf (both within
// about an ulp, not identical) and the compilers' instruction choice; through the computed
// torque law and the EKF that stays at a few float ulps of the torques. The bound, 1e-4 of the
// joint's peak torque over the run, is ~800 float ulps (2^-23 = 1.2e-7): far above rounding,
// far below any real difference (a wrong gain, sample or state is percent-level).
TEST_F(FirmwareTargets, ReplayOnQemuMatchesHostBuild) {
  const std::vector<std::vector<double>> target = replay_on_qemu(suite().build);
  // The host build lives in the shared cache too: one process at a time.
  FileLock lock(suite().cache.string() + ".lock");
  const std::vector<std::vector<double>> host = replay_on_host(
      suite().portable.string(), (suite().cache / "build-host-replay").string(),
      suite().replay_input.string());
  ASSERT_EQ(target.size(), static_cast<size_t>(kReplaySteps));
  ASSERT_EQ(host.size(), target.size());
  std::vector<double> peak(kDof, 0.0);
  for (const auto& row : host) {
    ASSERT_EQ(row.size(), static_cast<size_t>(kDof));
    for (int i = 0; i < kDof; ++i) peak[i] = std::max(peak[i], std::fabs(row[i]));
  }
  double worst = 0;
  for (size_t k = 0; k < host.size(); ++k) {
    ASSERT_EQ(target[k].size(), static_cast<size_t>(kDof));
    for (int i = 0; i < kDof; ++i) {
      ASSERT_GT(peak[i], 0.0) << "joint " << i << " never got a torque";
      const double relative = std::fabs(target[k][i] - host[k][i]) / peak[i];
      worst = std::max(worst, relative);
      EXPECT_LE(relative, 1e-4) << "sample " << k << " joint " << i << ": target "
                                << target[k][i] << ", host " << host[k][i];
    }
  }
  RecordProperty("worst_relative_difference", fmt::format("{:.3g}", worst));
  std::printf("replay of %zu samples: worst |target - host| / peak torque = %.3g\n",
              host.size(), worst);
}

// ---- The numeric fallback (mbgen_numeric.h) ---------------------------------------------

// The host runtime's results at numeric_check.c's state, in scalar S (the tree runtime's own
// float or double instantiation, built from the same joint table), by result name.
template <typename S>
std::map<std::string, std::vector<double>> host_numeric_results(
    const mbgen::ResolvedModel& model) {
  using Tree = mbgen::tree::NumericTree<S, mbgen::kNumericCapacity>;
  auto tree = std::make_unique<Tree>();
  const std::vector<mbgen::tree::JointSpec> specs = mbgen::tree_joint_specs(model);
  const double gravity[3] = {model.gravity.x(), model.gravity.y(), model.gravity.z()};
  EXPECT_EQ(tree->build(specs.data(), static_cast<int>(specs.size()), gravity).error,
            mbgen::tree::kOk);
  const int n = static_cast<int>(specs.size());
  std::vector<S> q(n), qd(n), qdd(n), tau(n), v(n), A(n * n), B(n * n);
  for (int i = 0; i < n; ++i) {   // numeric_check.c's state, exact in both scalars
    q[i] = static_cast<S>(((7 * i + 3) % 17 - 8) / 8.0);
    qd[i] = static_cast<S>(((5 * i + 1) % 13 - 6) / 4.0);
    qdd[i] = static_cast<S>(((11 * i + 2) % 19 - 9) / 8.0);
    tau[i] = static_cast<S>(((3 * i + 5) % 11 - 5) / 2.0);
  }
  std::map<std::string, std::vector<double>> r;
  auto keep = [&r](const char* name, const std::vector<S>& x) {
    r[name] = std::vector<double>(x.begin(), x.end());
  };
  tree->mass_matrix(q.data(), A.data());
  keep("mass_matrix", A);
  tree->bias(q.data(), qd.data(), v.data());
  keep("bias", v);
  tree->inverse_dynamics(q.data(), qd.data(), qdd.data(), v.data());
  keep("inverse_dynamics", v);
  tree->forward_dynamics(q.data(), qd.data(), tau.data(), v.data());
  keep("forward_dynamics", v);
  tree->coriolis(q.data(), qd.data(), A.data());
  keep("coriolis", A);
  tree->inverse_dynamics_derivatives(q.data(), qd.data(), qdd.data(), A.data(), B.data());
  keep("dtau_dq", A);
  keep("dtau_dqd", B);
  return r;
}

// Every result of the target within `tolerance` of the host's, relative to its largest entry.
void expect_numeric_results_agree(const std::map<std::string, std::vector<double>>& target,
                                  const std::map<std::string, std::vector<double>>& host,
                                  double tolerance) {
  ASSERT_EQ(target.size(), host.size());
  for (const auto& [name, expected] : host) {
    const auto found = target.find(name);
    ASSERT_NE(found, target.end()) << name;
    ASSERT_EQ(found->second.size(), expected.size()) << name;
    double scale = 0, worst = 0;
    for (double x : expected) scale = std::max(scale, std::fabs(x));
    for (size_t k = 0; k < expected.size(); ++k)
      worst = std::max(worst, std::fabs(found->second[k] - expected[k]));
    EXPECT_LE(worst, tolerance * std::max(scale, 1e-30)) << name << ": worst " << worst
                                                         << " of scale " << scale;
    std::printf("numeric fallback %s: worst |target - host| / max |host| = %.3g\n",
                name.c_str(), scale > 0 ? worst / scale : worst);
  }
}

// The folder's numeric fallback, cross compiled in float, on QEMU against the host runtime's
// float instantiation of the same headers at the same state: rounding apart (instruction
// choice, fused multiply-adds), they agree to 1e-5 of each result's largest entry.
TEST_F(FirmwareTargets, NumericFallbackOnQemuMatchesTheHostRuntime) {
  const auto target = numeric_check_on_qemu(suite().toolchain, suite().build.numeric_check_elf);
  const mbgen::ResolvedModel model = mbgen::load_model_file(kTopology);
  expect_numeric_results_agree(target, host_numeric_results<float>(model), 1e-5);
}

// The fallback's sources alone (firmware::numeric_fallback_files) with the board's start-up and
// numeric_check.c, compiled as the folder's toolchain file compiles them, on QEMU, for every
// example and two random trees (generic axes, prismatic joints), in double and in float: every
// result within 1e-12 (double) or 1e-5 (float) of the host runtime's in the same scalar,
// relative to the result's largest entry, and no allocation in the image.
class NumericFallbackOnTarget : public FirmwareTargets {
 protected:
  std::map<std::string, std::vector<double>> run_on_target(const mbgen::ResolvedModel& model,
                                                           mbgen::generator::Scalar scalar,
                                                           const std::string& label) {
    const fs::path dir = suite().root / ("numeric_" + label);
    mbgen::firmware::FirmwareOptions options;
    options.scalar = scalar;
    options.command_line = "test_firmware_targets";
    auto write = [&dir](const std::string& path, const std::string& text) {
      fs::create_directories((dir / path).parent_path());
      std::ofstream(dir / path, std::ios::binary) << text;
    };
    for (const auto& f : mbgen::firmware::numeric_fallback_files(model, options))
      write(f.path, f.text);
    for (const auto& [path, text] : mbgen::firmware::embedded_board_files()) write(path, text);
    const fs::path board = dir / "targets" / "cortex-m4";
    const std::vector<std::string> cpu = {"-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16",
                                          "-mfloat-abi=hard", "-mthumb"};
    std::vector<std::string> objects;
    auto compile = [&](const std::string& compiler, const fs::path& source,
                       std::vector<std::string> flags) {
      std::vector<std::string> argv = {compiler};
      argv.insert(argv.end(), cpu.begin(), cpu.end());
      argv.insert(argv.end(), flags.begin(), flags.end());
      const std::string object = (dir / (source.stem().string() + ".o")).string();
      argv.insert(argv.end(), {"-Os", "-ffunction-sections", "-fdata-sections",
                               "-I" + (dir / "numeric").string(), "-I" + (dir / "src").string(),
                               "-I" + board.string(), "-c", source.string(), "-o", object});
      const ToolRun r = run(argv);
      if (r.exit_code != 0) throw std::runtime_error(describe(argv, r));
      objects.push_back(object);
    };
    compile(suite().toolchain.gxx, dir / "src" / "mbgen_numeric.cpp",
            {"-std=c++11", "-fno-exceptions", "-fno-rtti", "-fno-threadsafe-statics"});
    for (const char* c : {"numeric_check.c", "startup.c", "semihosting.c", "sh_format.c"})
      compile(suite().toolchain.gcc, board / c, {"-std=c99"});
    std::vector<std::string> link = {suite().toolchain.gcc};
    link.insert(link.end(), cpu.begin(), cpu.end());
    link.insert(link.end(), {"--specs=nano.specs", "-nostartfiles", "-Wl,--gc-sections",
                             "-T" + (board / "mps2_an386.ld").string()});
    link.insert(link.end(), objects.begin(), objects.end());
    const std::string elf = (dir / "numeric_check.elf").string();
    link.insert(link.end(), {"-lm", "-o", elf});
    const ToolRun l = run(link);
    if (l.exit_code != 0) throw std::runtime_error(describe(link, l));
    const std::vector<std::string> allocations = allocation_symbols(suite().toolchain, elf);
    EXPECT_TRUE(allocations.empty()) << label << ": " << allocations.front();
    return numeric_check_on_qemu(suite().toolchain, elf);
  }
};

TEST_F(NumericFallbackOnTarget, ExamplesAndRandomTreesMatchTheHostRuntime) {
  std::vector<std::pair<std::string, mbgen::ResolvedModel>> models;
  for (const char* name : {"pendulum2", "snake5", "quadruped"})
    models.emplace_back(name, mbgen::load_model_file(std::string(MBGEN_SOURCE_DIR) +
                                                     "/examples/topologies/" + name + ".json"));
  for (int dof : {7, 16}) {
    mbgen::testing::RandomTreeOptions options;
    options.dof = dof;
    models.emplace_back("tree" + std::to_string(dof),
                        mbgen::testing::random_tree(9100u + static_cast<unsigned>(dof), options));
  }
  for (const auto& [label, model] : models) {
    SCOPED_TRACE(label);
    std::printf("%s, double:\n", label.c_str());
    expect_numeric_results_agree(run_on_target(model, mbgen::generator::Scalar::Double,
                                               label + "_double"),
                                 host_numeric_results<double>(model), 1e-12);
    std::printf("%s, float:\n", label.c_str());
    expect_numeric_results_agree(run_on_target(model, mbgen::generator::Scalar::Float,
                                               label + "_float"),
                                 host_numeric_results<float>(model), 1e-5);
  }
}

// The fallback's entry points in the cross-built image: no allocation, no recursion, a bounded
// stack that fits the board beside the image's data.
TEST_F(FirmwareTargets, NumericFallbackStackIsBoundedAndItNeverAllocates) {
  const CortexM4Build& b = suite().build;
  EXPECT_TRUE(b.numeric_allocations.empty()) << b.numeric_allocations.front();
  ASSERT_EQ(b.numeric_stacks.size(), 7u);
  for (const StackReport& report : b.numeric_stacks) {
    EXPECT_TRUE(report.cycle.empty()) << report.root << path_text(report);
    EXPECT_TRUE(report.bounded) << report.root << path_text(report);
    EXPECT_GT(report.bytes, 0) << report.root;
    EXPECT_LT(report.bytes + b.sizes.data + b.sizes.bss, 4L << 20) << report.root;
    std::printf("worst stack from %s: %ld bytes\n", report.root.c_str(), report.bytes);
  }
}

// The deliverable runs its control loop forever (no semihosting): the run must be stopped by
// the timeout, promptly, and say so.
TEST_F(FirmwareTargets, QemuRunOfAnEndlessImageIsStoppedByItsTimeout) {
  const auto start = std::chrono::steady_clock::now();
  const QemuRun run = run_on_qemu(suite().toolchain, suite().build.firmware_elf, 2);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(run.timed_out);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_LT(seconds, 15.0);
}

TEST_F(FirmwareTargets, ProfileOnQemuCountsEveryFunction) {
  const CortexM4Profile profile = profile_on_qemu(suite().build);
  // Calibration: a loop of another shape, counted with the calibrated rate, within 5 %.
  ASSERT_GT(profile.ticks_per_1000_instructions, 0);
  ASSERT_GT(profile.check_known, 0);
  EXPECT_NEAR(static_cast<double>(profile.check_measured), profile.check_known,
              0.05 * profile.check_known);
  for (const char* name : {"mass_matrix", "bias", "coriolis", "inverse_dynamics_derivatives",
                           "forward_dynamics", "ekf_predict", "ekf_correct", "control_step"}) {
    ASSERT_TRUE(profile.instructions.count(name)) << name;
    EXPECT_GT(profile.instructions.at(name), 0) << name;
    RecordProperty(name, std::to_string(profile.instructions.at(name)));
    std::printf("%-30s %10ld instructions\n", name, profile.instructions.at(name));
  }
  // The control step does an EKF prediction and correction and more (M, C, N and the law).
  EXPECT_GT(profile.instructions.at("control_step"),
            profile.instructions.at("ekf_predict") + profile.instructions.at("ekf_correct"));
  // The stack it really used (painted) is within the static worst case.
  EXPECT_GT(profile.control_step_stack_bytes, 0);
  EXPECT_LE(profile.control_step_stack_bytes, suite().build.control_step_stack.bytes);
  std::printf("control step stack: %ld bytes used on QEMU, %ld bytes static worst case\n",
              profile.control_step_stack_bytes, suite().build.control_step_stack.bytes);
}

}  // namespace

// ---- Missing tools ------------------------------------------------------------------------

// PATH replaced for the duration of a test.
class ScopedPath {
 public:
  explicit ScopedPath(const std::string& path) {
    const char* old = std::getenv("PATH");
    had_ = old != nullptr;
    if (had_) old_ = old;
    setenv("PATH", path.c_str(), 1);
  }
  ~ScopedPath() {
    if (had_) {
      setenv("PATH", old_.c_str(), 1);
    } else {
      unsetenv("PATH");
    }
  }

 private:
  bool had_ = false;
  std::string old_;
};

TEST(ArmToolchainSearch, MissingToolsNameTheirDebianPackages) {
  char pattern[] = "/tmp/mbgen_path_XXXXXX";
  ASSERT_NE(mkdtemp(pattern), nullptr);
  const fs::path dir = pattern;
  {
    ScopedPath path(dir.string());
    try {
      find_arm_toolchain();
      ADD_FAILURE() << "found a toolchain in an empty PATH";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("gcc-arm-none-eabi"), std::string::npos) << e.what();
    }
  }
  // The cross tools without QEMU: found, and require_qemu names qemu-system-arm.
  bool linked = true;
  for (const char* tool : {"arm-none-eabi-gcc", "arm-none-eabi-g++", "arm-none-eabi-size",
                           "arm-none-eabi-objdump", "arm-none-eabi-nm"}) {
    const std::string real = "/usr/bin/" + std::string(tool);
    std::error_code error;
    if (fs::exists(real)) fs::create_symlink(real, dir / tool, error);
    linked = linked && fs::exists(real) && !error;
  }
  if (linked) {
    ScopedPath path(dir.string());
    const ArmToolchain toolchain = find_arm_toolchain();
    EXPECT_TRUE(toolchain.qemu.empty());
    try {
      require_qemu(toolchain);
      ADD_FAILURE() << "require_qemu accepted a missing QEMU";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("qemu-system-arm"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}
