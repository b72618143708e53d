// The example outputs of docs/cli.md and docs/analyze.md are the tool's real output: every fenced
// block that follows a line `<!-- output of: mbgen ARGS ; mbgen ARGS ... -->` must equal what
// those commands print (stdout, then stderr, each command in turn), run from the project's root.
// A block of JSON (eval's output) is compared as JSON: the same keys, strings and shapes, and
// numbers that agree to 1e-12 relative to their size, since their 17th digit depends on the
// compiler's rounding (a Release and a sanitized -O1 build differ there).
#include "support/process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using mbgen::testing::RunOptions;
using mbgen::testing::RunResult;
using mbgen::testing::run_program;

struct Example {
  std::vector<std::vector<std::string>> commands;   // each without the leading "mbgen"
  std::string shown;                                 // the block's text
  int line = 0;
};

std::vector<std::string> words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::vector<Example> examples_of(const std::string& markdown) {
  const std::string marker = "<!-- output of:";
  std::vector<Example> examples;
  std::istringstream in(markdown);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.rfind(marker, 0) != 0) continue;
    Example e;
    e.line = number;
    std::string list = line.substr(marker.size(), line.rfind("-->") - marker.size());
    for (std::size_t start = 0; start <= list.size();) {
      const std::size_t end = std::min(list.find(';', start), list.size());
      std::vector<std::string> command = words(list.substr(start, end - start));
      if (!command.empty() && command.front() == "mbgen") command.erase(command.begin());
      if (!command.empty()) e.commands.push_back(command);
      start = end + 1;
    }
    std::getline(in, line);   // the opening fence
    ++number;
    while (std::getline(in, line) && line.rfind("```", 0) != 0) {
      ++number;
      e.shown += line + "\n";
    }
    examples.push_back(e);
  }
  return examples;
}

// Whether two JSON values are the same up to the last digits of their numbers.
bool same_json(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::abs(x - y) <= 1e-12 * std::max({1.0, std::abs(x), std::abs(y)});
  }
  if (a.type() != b.type() || a.size() != b.size()) return false;
  if (a.is_array())
    return std::equal(a.begin(), a.end(), b.begin(), [](const auto& p, const auto& q) {
      return same_json(p, q);
    });
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it)
      if (!b.contains(it.key()) || !same_json(it.value(), b.at(it.key()))) return false;
    return true;
  }
  return a == b;
}

// What a command printed is what the block shows: the same text, or for JSON the same document.
bool shows(const std::string& shown, const std::string& printed) {
  if (shown == printed) return true;
  const auto a = nlohmann::json::parse(shown, nullptr, false);
  const auto b = nlohmann::json::parse(printed, nullptr, false);
  return !a.is_discarded() && !b.is_discarded() && same_json(a, b);
}

// Runs every example of the page (docs/NAME) and compares what it prints with the block.
void expect_examples_true(const std::string& page, std::size_t at_least) {
  const fs::path root(MBGEN_SOURCE_DIR);
  const std::vector<Example> examples =
      examples_of(mbgen::testing::read_text(root / "docs" / page));
  ASSERT_GE(examples.size(), at_least);
  RunOptions options;
  options.cwd = root;
  for (const Example& e : examples) {
    std::string printed;
    for (const std::vector<std::string>& args : e.commands) {
      std::vector<std::string> argv = {MBGEN_EXE};
      argv.insert(argv.end(), args.begin(), args.end());
      const RunResult r = run_program(argv, options);
      printed += r.out + r.err;
    }
    EXPECT_TRUE(shows(e.shown, printed))
        << "docs/" << page << ":" << e.line << ": the block shows other output than its commands "
        << "print; paste what they print:\n" << printed << "\nnot\n" << e.shown;
  }
}

TEST(CliDocs, ExampleOutputsAreWhatTheToolPrints) { expect_examples_true("cli.md", 6); }

TEST(CliDocs, AnalyzeExampleIsWhatTheToolPrints) { expect_examples_true("analyze.md", 1); }

}  // namespace
