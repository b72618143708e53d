// Hostile input (docs/topology.md "Limits", docs/cli.md "Refusals"): every class of bad input is
// refused with a message naming the file and where in it, exit code 2, in bounded time and
// memory, and nothing of it reaches emitted code or is left half written.
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/generator/emit.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/model_contract.hpp"
#include "support/process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using mbgen::InputError;
using mbgen::testing::RunResult;
using mbgen::testing::TempDir;
using mbgen::testing::describe;
using mbgen::testing::run_program;
using mbgen::testing::write_text;
using nlohmann::json;

const std::string kPendulum = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/pendulum2.json";

/// The messages of the InputError that loading `text` throws ("" if it loads).
std::string refusal(const std::string& text, const std::string& label = "t.json") {
  try {
    mbgen::load_model_text(text, label);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

json snake(int n) {
  json doc = {{"name", "snake"}, {"base", {{"module", "m0"}}}, {"modules", json::array()}};
  for (int i = 0; i < n; ++i) {
    json m = {{"id", "m" + std::to_string(i)}, {"type", "backbone"}};
    if (i > 0) {
      m["parent"] = "m" + std::to_string(i - 1);
      m["parent_dock"] = "front";
    }
    doc["modules"].push_back(m);
  }
  return doc;
}

// `mbgen check` on a file: exit 2, one line on stderr that starts with the path, nothing on
// stdout.
void expect_check_refuses(const fs::path& file, const std::string& words) {
  const RunResult r = run_program({MBGEN_EXE, "check", file.string()});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(r.out.empty()) << describe(r);
  EXPECT_EQ(r.err.rfind(file.string() + ": ", 0), 0u) << describe(r);
  EXPECT_NE(r.err.find(words), std::string::npos) << describe(r);
}

// ---- Bounded readers. ------------------------------------------------------------------------

TEST(BoundedReader, DeepNestingIsRefusedBeforeParsingInBoundedTimeAndMemory) {
  TempDir dir("deep");
  const fs::path file = dir / "deep.json";
  write_text(file, std::string(100000, '['));
  const RunResult r = run_program({MBGEN_EXE, "check", file.string()});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("line 1, column 65: nested deeper than 64 levels"), std::string::npos)
      << describe(r);
  EXPECT_LT(r.max_rss_kb, 100 * 1024) << "peak memory " << r.max_rss_kb << " KB";
  EXPECT_LT(r.cpu_seconds, 1.0);
}

TEST(BoundedReader, NestingAtTheLimitIsStillJustJson) {
  // 64 levels are read (and refused for what they are, not for their depth).
  const std::string text = std::string(64, '[') + std::string(64, ']');
  EXPECT_NE(refusal(text).find("expected a JSON object at the top level"), std::string::npos);
  EXPECT_NE(refusal("[" + text + "]").find("nested deeper than 64"), std::string::npos);
}

TEST(BoundedReader, BracketsInsideStringsDoNotCount) {
  json doc = snake(2);
  doc["name"] = std::string(30, '[') + "\"\\" + std::string(30, '{');
  doc["modules"][1]["id"] = std::string(60, ']');
  doc["modules"][1].erase("parent");
  doc["modules"][1]["parent"] = "m0";
  EXPECT_EQ(refusal(doc.dump()), "");
}

TEST(BoundedReader, ANulByteIsRefusedWithItsPosition) {
  const std::string text = snake(2).dump() + std::string(1, '\0') + "{\"garbage\": 1}";
  EXPECT_NE(refusal(text).find("t.json: line 1, column " + std::to_string(snake(2).dump().size() + 1) +
                               ": a NUL byte"),
            std::string::npos)
      << refusal(text);
}

TEST(BoundedReader, OnlyRegularFilesAreRead) {
  expect_check_refuses("/dev/zero", "not a regular file");
}

TEST(BoundedReader, AFileBeyondTheSizeLimitIsRefusedUnread) {
  TempDir dir("big");
  const fs::path file = dir / "big.json";
  write_text(file, "{");
  fs::resize_file(file, static_cast<std::uintmax_t>(mbgen::kMaxModelFileBytes) + 1);
  expect_check_refuses(file, "more than the limit of 16777216 bytes");
}

TEST(BoundedReader, TooManyModulesOrJointsAreRefusedAtTheirArray) {
  EXPECT_NE(refusal(snake(1025).dump()).find("t.json: modules: 1025 entries, more than the limit "
                                             "of 1024"),
            std::string::npos);
  EXPECT_EQ(refusal(snake(40).dump()), "");
  json resolved = {{"joints", json::array()}};
  for (int i = 0; i < 1025; ++i) resolved["joints"].push_back(json::object());
  EXPECT_NE(refusal(resolved.dump()).find("t.json: joints: 1025 entries"), std::string::npos);
}

// ---- Overflow: a file that check accepts is one every command can use. ----------------------

TEST(Overflow, HugeVectorsAreRefusedAtTheirPath) {
  json doc = snake(2);
  doc["module_types"]["big"] = {{"base", "backbone"}};
  for (const char* path : {"/base/position", "/base/rpy"}) {
    json d = doc;
    d[json::json_pointer(path)] = {1e200, 1e200, 1e200};
    EXPECT_NE(refusal(d.dump()).find("is beyond the largest magnitude a model file may hold"),
              std::string::npos)
        << path << ": " << refusal(d.dump());
  }
}

TEST(Overflow, HugeMassAxisNormalAndInertiaAreRefusedByCheck) {
  TempDir dir("overflow");
  const std::vector<std::pair<std::string, json>> cases = {
      {"axis", {{"joint", {{"axis", {1e200, 1e200, 1e200}}}}}},
      {"normal", {{"docks", {{"front", {{"normal", {1e200, 0, 0}}}}}}}},
      {"mass", {{"mass", 1e308}}},
      {"inertia", {{"inertia", {{"box", {1e200, 1, 1}}}}}},
  };
  for (const auto& [name, patch] : cases) {
    json doc = snake(3);
    doc["module_types"] = {{"backbone", patch}};
    const fs::path file = dir / (name + ".json");
    write_text(file, doc.dump());
    expect_check_refuses(file, "module_types.backbone.");
  }
}

TEST(Overflow, LargestAcceptedNumbersStillGiveFiniteDynamics) {
  // Every number at the magnitude limit: the model must evaluate to finite numbers.
  json doc = snake(3);
  doc["module_types"] = {{"backbone", {{"mass", 1e6}, {"inertia", {{"box", {1e6, 1e6, 1e6}}}}}}};
  doc["base"]["position"] = {1e6, -1e6, 1e6};
  const mbgen::ResolvedModel model = mbgen::load_model_text(doc.dump(), "t.json");
  const mbgen::NumericModel numeric(model);
  std::vector<double> q(3, 0.3), qd(3, 1e3), M(9), b(3);
  numeric.mass_matrix(q.data(), M.data());
  numeric.bias(q.data(), qd.data(), b.data());
  for (double v : M) EXPECT_TRUE(std::isfinite(v));
  for (double v : b) EXPECT_TRUE(std::isfinite(v));
}

// ---- Names: one line, bounded, usable as file names. --------------------------------------------

TEST(Names, TooLongOrMultiLineNamesAndIdsAreRefusedAtCheck) {
  json doc = snake(2);
  doc["name"] = std::string(250, 'n');
  EXPECT_NE(refusal(doc.dump()).find("t.json: name: 250 bytes long, more than the limit of 64"),
            std::string::npos)
      << refusal(doc.dump());
  doc = snake(2);
  doc["modules"][1]["id"] = "m1\nproject(evil)";
  doc["modules"][1].erase("parent");
  EXPECT_NE(refusal(doc.dump()).find("modules[1].id: contains a control character"),
            std::string::npos)
      << refusal(doc.dump());
  const std::string resolved =
      R"({"joints": [{"index": 0, "name": "a\tb", "parent": -1, "type": "revolute",
          "axis": [0, 0, 1], "point": [0, 0, 0], "body": {"mass": 1, "com": [0, 0, 0],
          "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}]})";
  EXPECT_NE(refusal(resolved).find("joints[0].name: contains a control character"),
            std::string::npos)
      << refusal(resolved);
}

TEST(Names, AFileNameThatCannotBeTheModelNameIsRefused) {
  const std::string label = std::string(100, 'x') + ".json";
  json doc = snake(2);
  doc.erase("name");
  EXPECT_NE(refusal(doc.dump(), label).find(label + ": name: missing, and the file's name"),
            std::string::npos)
      << refusal(doc.dump(), label);
}

// ---- All or nothing: a failure at any file leaves the output folder as it was. ------------------

/// Every file below `dir` with its content, for comparing a folder before and after.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string key = fs::relative(entry.path(), dir).string();
    files[key] = entry.is_directory() ? "<folder>" : mbgen::testing::read_text(entry.path());
  }
  return files;
}

/// Runs `args` (which write below `out`) once to learn the files written, then once per file
/// with that file's target made a folder (the commit fails there): each failing run must leave
/// `out` exactly as it was, with a user's own file in it untouched.
void expect_all_or_nothing(const std::vector<std::string>& args, const fs::path& out) {
  const RunResult first = run_program(args);
  ASSERT_EQ(first.code, 0) << describe(first);
  std::vector<fs::path> written;
  for (const auto& entry : fs::recursive_directory_iterator(out))
    if (entry.is_regular_file()) written.push_back(entry.path());
  ASSERT_GE(written.size(), 3u);
  for (std::size_t k = 0; k < written.size(); k += std::max<std::size_t>(1, written.size() / 6)) {
    fs::remove_all(out);
    fs::create_directories(out);
    write_text(out / "mine.txt", "the user's own file");
    fs::create_directories(written[k] / "blocker");   // the target is now a non-empty folder
    const auto before = snapshot(out);
    const RunResult r = run_program(args);
    EXPECT_NE(r.code, 0) << describe(r);
    EXPECT_NE(r.err.find(written[k].string()), std::string::npos) << describe(r);
    EXPECT_EQ(r.err.find(".mbgen-"), std::string::npos) << "names a temporary: " << describe(r);
    EXPECT_EQ(snapshot(out), before) << "after a failure at " << written[k];
  }
}

TEST(AllOrNothing, GenerateLeavesTheFolderAsItWas) {
  TempDir dir("generate");
  expect_all_or_nothing({MBGEN_EXE, "generate", kPendulum, "-o", (dir / "out").string(),
                         "--quiet"},
                        dir / "out");
}

TEST(AllOrNothing, FirmwareLeavesTheFolderAsItWas) {
  TempDir dir("firmware");
  expect_all_or_nothing({MBGEN_EXE, "firmware", kPendulum, "-o", (dir / "out").string()},
                        dir / "out");
}

TEST(AllOrNothing, SimulateKeepsNoCsvWhenThePlotFails) {
  TempDir dir("simulate");
  write_text(dir / "afile", "not a folder");
  write_text(dir / "old.csv", "the previous run");
  const RunResult r = run_program({MBGEN_EXE, "simulate", kPendulum, "--controller", "pd",
                                   "--duration", "0.01", "--csv", (dir / "old.csv").string(),
                                   "--plot", (dir / "afile" / "a.png").string()});
  EXPECT_NE(r.code, 0) << describe(r);
  EXPECT_NE(r.err.find((dir / "afile" / "a.png").string()), std::string::npos) << describe(r);
  EXPECT_EQ(r.err.find(".mbgen-"), std::string::npos) << "names a temporary: " << describe(r);
  EXPECT_EQ(mbgen::testing::read_text(dir / "old.csv"), "the previous run");
  EXPECT_EQ(snapshot(dir.path()).size(), 2u) << "a temporary was left behind";
}

// ---- Injection: text from an input never reaches emitted code unescaped. -------------------

// A name and ids that would close a C comment, start a trigraph, open a CMake bracket comment
// or Markdown markup, in a folder whose name holds "*/", a line break and a CMake command. The
// trigraph is split across two literals so that this source holds none (-Wtrigraphs).
constexpr const char* kEvilName = "x*/int mbgen_injected_name;/*?" "?/<b>`";
constexpr const char* kEvilId = "m*/int mbgen_injected_id;//\\";

fs::path write_evil_topology(const fs::path& dir) {
  json doc = json::parse(mbgen::testing::read_text(kPendulum));
  doc["name"] = kEvilName;
  const std::string base = doc["base"]["module"];
  for (json& m : doc["modules"]) {
    if (m["id"] == base) m["id"] = kEvilId;
    if (m.contains("parent") && m["parent"] == base) m["parent"] = kEvilId;
  }
  doc["base"]["module"] = kEvilId;
  const fs::path folder = dir / "evil*\nfile(WRITE ${CMAKE_SOURCE_DIR}/../PWNED x)\n#";
  fs::create_directories(folder);
  write_text(folder / "t.json", doc.dump(2));
  return folder / "t.json";
}

/// `source` with its comments removed (by the compiler itself) and its string literals blanked:
/// what is left is code, where no input text may appear.
std::string code_of(const fs::path& source) {
  const bool cpp = source.extension() == ".hpp" || source.extension() == ".cpp";
  const RunResult r = run_program({"cc", "-fpreprocessed", "-E", "-P", "-x", cpp ? "c++" : "c",
                                   source.string()});
  EXPECT_EQ(r.code, 0) << describe(r);
  return std::regex_replace(r.out, std::regex(R"("(\\.|[^"\\\n])*")"), "\"\"");
}

TEST(Injection, NamesIdsAndPathsReachNoEmittedFileUnescaped) {
  TempDir dir("inject");
  const fs::path topology = write_evil_topology(dir.path());
  const fs::path out = dir / "fw";
  const RunResult r = run_program({MBGEN_EXE, "firmware", topology.string(), "-o", out.string(),
                                   "--quiet"});
  ASSERT_EQ(r.code, 0) << describe(r);
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    if (!entry.is_regular_file()) continue;
    const fs::path& file = entry.path();
    const std::string ext = file.extension().string();
    const std::string text = mbgen::testing::read_text(file);
    if (ext == ".c" || ext == ".h" || ext == ".hpp" || ext == ".cpp") {
      const std::string code = code_of(file);
      // The ';' cannot survive c_identifier: a match is the input's text itself, as code.
      for (const char* raw : {"injected_name;", "injected_id;"})
        EXPECT_EQ(code.find(raw), std::string::npos) << raw << " is code in " << file;
    }
    if (ext == ".md") {   // code spans show their text literally; prose must not
      const std::string prose = std::regex_replace(text, std::regex("(`+)[^`]*?\\1"), "");
      EXPECT_EQ(prose.find("<b>"), std::string::npos) << "markup from the name in " << file;
    }
    // The folder's line break must not start a line of its own anywhere (a CMake command).
    EXPECT_EQ(text.find("\nfile(WRITE"), std::string::npos) << file;
    ++files;
  }
  EXPECT_GE(files, 10);
}

TEST(Injection, TheEmittedCCompilesPedanticWithNoNewSymbol) {
  TempDir dir("inject-c");
  const fs::path topology = write_evil_topology(dir.path());
  const fs::path out = dir / "gen";
  const RunResult g = run_program({MBGEN_EXE, "generate", topology.string(), "-o", out.string(),
                                   "--quiet"});
  ASSERT_EQ(g.code, 0) << describe(g);
  for (const auto& entry : fs::directory_iterator(out)) {
    if (entry.path().extension() != ".c") continue;
    const fs::path object = dir / "model.o";
    const RunResult cc = run_program({"cc", "-std=c99", "-Wall", "-Wextra", "-Werror",
                                      "-pedantic", "-c", entry.path().string(), "-o",
                                      object.string()});
    ASSERT_EQ(cc.code, 0) << describe(cc);
    // Every symbol the object defines is one of the model's functions, named by its prefix.
    const RunResult nm = run_program({"nm", "--defined-only", "-j", object.string()});
    ASSERT_EQ(nm.code, 0) << describe(nm);
    const std::string prefix = mbgen::generator::c_identifier(kEvilName) + "_";
    std::istringstream symbols(nm.out);
    for (std::string symbol; std::getline(symbols, symbol);)
      EXPECT_EQ(symbol.rfind(prefix, 0), 0u) << "a symbol not of the model: " << symbol;
  }
}

TEST(Injection, ConfiguringTheFirmwareFolderRunsNothingFromTheInput) {
  TempDir dir("inject-cmake");
  const fs::path topology = write_evil_topology(dir.path());
  const fs::path out = dir / "fw";
  ASSERT_EQ(run_program({MBGEN_EXE, "firmware", topology.string(), "-o", out.string(),
                         "--quiet"}).code, 0);
  const RunResult configure = run_program({"cmake", "-S", out.string(), "-B",
                                           (dir / "build").string()});
  EXPECT_EQ(configure.code, 0) << describe(configure);
  EXPECT_FALSE(fs::exists(dir / "PWNED"));
  EXPECT_FALSE(fs::exists(out / ".." / "PWNED"));
}

TEST(Injection, IdentifiersOfDifferentNamesDiffer) {
  using mbgen::generator::c_identifier;
  EXPECT_EQ(c_identifier("snake5"), "snake5");
  EXPECT_NE(c_identifier("a-b"), c_identifier("a.b"));
  EXPECT_NE(c_identifier("\xc3\xa9"), c_identifier("\xc3\xa8"));   // two all-unicode names
  for (const char* name : {"\xc3\xa9", "_X", "5x", "a--b", "__"}) {
    const std::string id = c_identifier(name);
    EXPECT_FALSE(id.empty() || id[0] == '_' || (id[0] >= '0' && id[0] <= '9')) << id;
    EXPECT_EQ(id.find("__"), std::string::npos) << id;
  }
}

// ---- What the fuzzers found stays found. -------------------------------------------------------

TEST(HostileInput, FuzzRegressionsAreRefusedOrUsable) {
  const fs::path dir = fs::path(MBGEN_TEST_DATA) / "fuzz";
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string text = mbgen::testing::read_text(entry.path());
    EXPECT_EQ(mbgen::testing::reader_contract_problem(text, mbgen::resolve_topology), "")
        << entry.path();
    EXPECT_EQ(mbgen::testing::reader_contract_problem(text, mbgen::parse_resolved_model), "")
        << entry.path();
    ++files;
  }
  EXPECT_GE(files, 3);   // the seed corpora at least
}

}  // namespace
