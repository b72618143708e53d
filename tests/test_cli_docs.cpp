// The example outputs of docs/cli.md and docs/analyze.md are the tool's real output: every fenced
// block that follows a line `<!-- output of: mbgen ARGS ; mbgen ARGS ... -->` must equal what
// those commands print (stdout, then stderr, each command in turn), run from the project's root.
#include "support/process.hpp"

#include <gtest/gtest.h>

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
    EXPECT_EQ(printed, e.shown) << "docs/" << page << ":" << e.line << ": the block shows other "
                                << "output than its commands print; paste what they print";
  }
}

TEST(CliDocs, ExampleOutputsAreWhatTheToolPrints) { expect_examples_true("cli.md", 3); }

TEST(CliDocs, AnalyzeExampleIsWhatTheToolPrints) { expect_examples_true("analyze.md", 1); }

}  // namespace
