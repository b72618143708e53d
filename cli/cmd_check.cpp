// `mbgen check FILE`: validate a topology or resolved-model file, print a one-line summary.
#include "cli_common.hpp"

#include "mbgen/dynamics/model.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace mbgen::cli {

int run_check(const std::string& path) {
  const ResolvedModel resolved = load_model(path);
  // Building the numeric model too means that a file check accepts is one eval can run on.
  build_model(resolved);

  std::string what;
  if (resolved.modules.empty()) {
    what = "resolved model";
  } else {
    what = count_noun(static_cast<long long>(resolved.modules.size()), "module", "modules");
  }
  std::cout << fmt::format("{}: ok: {}, {}, total mass {:.3f} kg\n", file_label(path), what,
                           count_noun(resolved.nv(), "degree of freedom", "degrees of freedom"),
                           resolved.total_mass());
  return kExitOk;
}

void add_check_command(CLI::App& root, Commands& commands) {
  auto path = std::make_shared<std::string>();
  CLI::App* app = root.add_subcommand(
      "check", "Validate a topology or resolved-model file and print a one-line summary");
  app->footer("Exit code 0 when the file is valid; otherwise every error is printed on stderr, "
              "one per line, and the exit code is 2.");
  add_model_file_argument(*app, *path);
  commands.push_back({app, [path] { return run_check(*path); }});
}

}  // namespace mbgen::cli
