// generated/ is never stale. generated/regenerate.txt lists the command that writes each folder
// (the refresh-generated target runs the same list): every command is rerun here and must give
// the checked-in files byte for byte, each file's banner must record that command, and every
// folder of generated/ and every example topology must have its line.
// Refresh with: cmake --build build --target refresh-generated
#include "mbgen/support/process.hpp"
#include "support/process.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kSource = MBGEN_SOURCE_DIR;

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Command {
  std::string line;     // "mbgen generate FILE -o generated/NAME ..."
  std::string input;    // FILE
  std::string folder;   // NAME
};

// The lines of generated/regenerate.txt that are commands (the others are comments).
std::vector<Command> regenerate_commands() {
  std::vector<Command> commands;
  std::istringstream lines(read(kSource / "generated" / "regenerate.txt"));
  const std::regex command("mbgen generate (\\S+) -o generated/(\\S+)( .*)?");
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::smatch match;
    EXPECT_TRUE(std::regex_match(line, match, command)) << "regenerate.txt: " << line;
    if (!match.empty()) commands.push_back({line, match[1].str(), match[2].str()});
  }
  return commands;
}

TEST(GeneratedFolderTest, EveryFolderAndEveryExampleTopologyHasItsCommand) {
  const std::vector<Command> commands = regenerate_commands();
  std::set<std::string> listed, inputs;
  for (const Command& c : commands) {
    EXPECT_TRUE(listed.insert(c.folder).second) << "generated/" << c.folder << " listed twice";
    inputs.insert(c.input);
  }
  std::set<std::string> folders;
  for (const auto& entry : fs::directory_iterator(kSource / "generated"))
    if (entry.is_directory()) folders.insert(entry.path().filename().string());
  EXPECT_EQ(folders, listed) << "generated/ and generated/regenerate.txt disagree";
  for (const auto& entry : fs::directory_iterator(kSource / "examples" / "topologies")) {
    if (entry.path().extension() != ".json") continue;
    const std::string file = "examples/topologies/" + entry.path().filename().string();
    EXPECT_TRUE(inputs.count(file)) << file << " has no line in generated/regenerate.txt";
  }
}

TEST(GeneratedFolderTest, RegeneratingEveryFolderGivesIdenticalFiles) {
  // Regenerate in a scratch tree that sees the same examples/ under the same relative paths,
  // so the recorded command (and so each banner) is reproduced exactly.
  const fs::path scratch = fs::temp_directory_path() / ("mbgen-golden-" + std::to_string(getpid()));
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  fs::create_directory_symlink(kSource / "examples", scratch / "examples");
  const std::vector<Command> commands = regenerate_commands();
  ASSERT_GE(commands.size(), 3u);
  for (const Command& c : commands) {
    std::vector<std::string> argv = {MBGEN_EXE};
    for (const std::string& word : mbgen::split_words(c.line.substr(6))) argv.push_back(word);
    argv.push_back("--quiet");
    const mbgen::testing::RunResult r = mbgen::testing::run_program(argv, {scratch, {}, {}});
    ASSERT_EQ(r.code, 0) << c.line << "\n" << mbgen::testing::describe(r);
    const fs::path folder = kSource / "generated" / c.folder;
    const fs::path fresh = scratch / "generated" / c.folder;
    std::set<std::string> expected, produced;
    for (const auto& f : fs::directory_iterator(folder)) expected.insert(f.path().filename());
    for (const auto& f : fs::directory_iterator(fresh)) produced.insert(f.path().filename());
    EXPECT_EQ(expected, produced) << folder;
    for (const std::string& name : expected) {
      const std::string text = read(folder / name);
      EXPECT_TRUE(text == read(fresh / name))
          << "generated/" << c.folder << "/" << name
          << " is stale; run the refresh-generated target";
      EXPECT_NE(text.find("Regenerate: " + c.line + "\n"), std::string::npos)
          << "generated/" << c.folder << "/" << name << " does not record: " << c.line;
    }
  }
  fs::remove_all(scratch);
}

}  // namespace
