// Running programs from tests (the mbgen binary, a built firmware's host program, compilers):
// stdin from /dev/null, stdout and stderr captured, the exit code; and the temporary folders and
// file helpers that go with it.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace mbgen::testing {

struct RunResult {
  int code = -1;        // exit code; 128 + signal number if the process was killed
  std::string out, err;
  long max_rss_kb = 0;        // peak resident memory
  double cpu_seconds = 0.0;   // user + system time
};

struct RunOptions {
  std::filesystem::path cwd;                                   // empty: the test's own
  std::vector<std::pair<std::string, std::string>> set_env;    // NAME, value
  std::vector<std::string> unset_env;                          // NAME
};

/// Runs args[0] (a path, or a name searched in PATH) with args[1..] through generator::run_tool.
/// Throws std::runtime_error if it cannot be started or runs for an hour.
RunResult run_program(const std::vector<std::string>& args, const RunOptions& options = {});

/// "exit code N", then stdout and stderr: for test failure messages.
std::string describe(const RunResult& result);

std::string read_text(const std::filesystem::path& path);
void write_text(const std::filesystem::path& path, const std::string& text);

/// A fresh folder below $TMPDIR (or /tmp), removed with everything in it when destroyed.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace mbgen::testing
