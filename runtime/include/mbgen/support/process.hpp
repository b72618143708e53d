// Running external programs (compilers, cmake, QEMU, gnuplot, the firmware's host build): output
// captured, a timeout that kills the whole process group, an adjusted environment, no shell.
// mbgen runs every external program through run_tool: the plots, the compile-and-load of
// generated code, the Cortex-M4 build and runs, and the tests.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace mbgen {

/// One run of an external program.
struct ToolRun {
  int exit_code = -1;       // 128 + signal number if it was killed
  bool timed_out = false;
  std::string out, err;
  long max_rss_kb = 0;        // the program's peak resident memory (getrusage)
  double cpu_seconds = 0.0;   // its user + system time
};

/// Changes to the environment the program sees (the rest is inherited).
struct ToolEnvironment {
  std::vector<std::pair<std::string, std::string>> set;   // NAME, value
  std::vector<std::string> unset;                          // NAME
};

/// Runs argv (argv[0] searched on PATH) in `cwd` (empty: here), stdin from /dev/null, output
/// captured; its process group is killed after `timeout_seconds`. Throws if it cannot start.
ToolRun run_tool(const std::vector<std::string>& argv, const std::string& cwd,
                 int timeout_seconds, const ToolEnvironment& environment = {});

/// The path of `name` on PATH (an empty entry is the current folder), "" if no executable
/// file of that name is there.
std::string find_program(const std::string& name);

/// `text` split at blanks: a command given in one string, such as $CC = "ccache gcc".
std::vector<std::string> split_words(const std::string& text);

/// The whole content of a file ("" if it cannot be read).
std::string read_text_file(const std::string& path);

/// Creates an empty file named <dir>/<stem>_XXXXXX and returns its path; the caller removes it.
std::string scratch_file(const std::string& dir, const std::string& stem);

}  // namespace mbgen
