#include "process.hpp"

#include "mbgen/support/process.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace mbgen::testing {

namespace fs = std::filesystem;

// Longer than any test's program may take: a hang fails the test instead of stalling ctest.
constexpr int kTimeoutSeconds = 3600;

std::string read_text(const fs::path& path) { return mbgen::read_text_file(path.string()); }

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TempDir::TempDir(const std::string& tag) {
  const char* base = std::getenv("TMPDIR");
  std::string pattern = fmt::format("{}/mbgen_{}_XXXXXX", base && *base ? base : "/tmp", tag);
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

RunResult run_program(const std::vector<std::string>& args, const RunOptions& options) {
  mbgen::ToolEnvironment environment;
  environment.set = options.set_env;
  environment.unset = options.unset_env;
  const mbgen::ToolRun run =
      mbgen::run_tool(args, options.cwd.string(), kTimeoutSeconds, environment);
  if (run.timed_out)
    throw std::runtime_error(fmt::format("{} did not finish in {} s", args.at(0), kTimeoutSeconds));
  RunResult r;
  r.code = run.exit_code;
  r.out = run.out;
  r.err = run.err;
  r.max_rss_kb = run.max_rss_kb;
  r.cpu_seconds = run.cpu_seconds;
  return r;
}

std::string describe(const RunResult& r) {
  return fmt::format("exit code {}\n--- stdout ---\n{}--- stderr ---\n{}", r.code, r.out, r.err);
}

}  // namespace mbgen::testing
