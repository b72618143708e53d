// `mbgen`: the command-line tool. Each command lives in its own cmd_*.cpp; this file parses the
// command line, runs the chosen command and turns every failure into a message and an exit code.
#include "cli_common.hpp"

#include "mbgen/support/edit_distance.hpp"
#include "mbgen/topology/model_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <iostream>

namespace mbgen::cli {
}

namespace {

using namespace mbgen::cli;

// Runs one command body, reporting its failures: 2 for bad input, 1 for anything else.
template <typename Body>
int report_failures(const std::string& command, Body&& body) {
  try {
    return body();
  } catch (const mbgen::InputError& e) {
    std::cout.flush();
    for (const std::string& message : e.messages()) std::cerr << message << '\n';
    return kExitBadInput;
  } catch (const UsageError& e) {
    std::cerr << fmt::format("mbgen {}: {}\n", command, e.what());
    return kExitBadInput;
  } catch (const NonFiniteResult& e) {
    std::cerr << fmt::format("mbgen {}: {}\n", command, e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << fmt::format("mbgen {}: error: {}\n", command, e.what());
    return kExitFailure;
  } catch (...) {
    std::cerr << fmt::format("mbgen {}: error: unknown exception\n", command);
    return kExitFailure;
  }
}

constexpr const char* kExitCodes =
    "Exit codes: 0 ok, 2 bad input or usage, 1 any other failure. See docs/cli.md.";

// The root's footer explains the main job; a command without its own footer gets the exit
// codes (set after the commands exist, so that they do not inherit the root's).
void add_footers(CLI::App& app, Commands& commands) {
  app.footer(std::string("`mbgen FILE [OPTIONS]` is `mbgen firmware FILE [OPTIONS]`: the "
                         "firmware folder for the topology, into firmware/<model name>. Run "
                         "`mbgen help COMMAND` or `mbgen COMMAND --help` for a command's "
                         "options. ") + kExitCodes);
  for (Command& command : commands) {
    const std::string own = command.app->get_footer();
    command.app->footer(own.empty() ? kExitCodes : own + " " + kExitCodes);
  }
}

const Command* find_command(const Commands& commands, const std::string& name) {
  for (const Command& c : commands)
    if (c.app->check_name(name)) return &c;
  return nullptr;
}

// A first word that is no file but is close to a command's name is a typo, not the main job's
// FILE: say so (exit 2) rather than "no such file".
int refuse_mistyped_command(const Commands& commands, const std::string& word) {
  std::error_code ignored;
  if (word.size() > 32 || std::filesystem::exists(word, ignored)) return 0;
  for (const Command& c : commands) {
    if (mbgen::edit_distance(word, c.app->get_name()) <= 2) {
      std::cerr << fmt::format("mbgen: unknown command \"{}\": did you mean \"{}\"? (`mbgen "
                               "FILE` needs an existing file)\n",
                               word, c.app->get_name());
      return kExitBadInput;
    }
  }
  return 0;
}

// `mbgen help [COMMAND]`: the same text as `--help`.
int run_help(const CLI::App& app, const Commands& commands,
             const std::vector<std::string>& args) {
  if (args.size() == 1) {
    std::cout << app.help();
    return kExitOk;
  }
  const Command* command = args.size() == 2 ? find_command(commands, args[1]) : nullptr;
  if (!command) {
    std::string names;
    for (const Command& c : commands) names += (names.empty() ? "" : ", ") + c.app->get_name();
    std::cerr << "mbgen help: give at most one command, one of " << names << '\n';
    return kExitBadInput;
  }
  std::cout << command->app->help();
  return kExitOk;
}

int run(int argc, char** argv) {
  CLI::App app("mbgen: rigid-body dynamics of modular self-reconfigurable robots (SYMBRION "
               "Backbone and Scout cubes) from their topology files.",
               "mbgen");
  app.set_version_flag("--version", std::string("mbgen ") + MBGEN_VERSION,
                       "Print the version and exit");
  app.require_subcommand(0, 1);

  Commands commands;
  add_check_command(app, commands);
  add_describe_command(app, commands);
  add_eval_command(app, commands);
  add_export_command(app, commands);
  add_generate_command(app, commands);
  add_simulate_command(app, commands);
  add_firmware_command(app, commands);
  add_profile_command(app, commands);
  add_analyze_command(app, commands);

  add_footers(app, commands);

  std::vector<std::string> args = join_negative_values(std::vector<std::string>(argv + 1,
                                                                                argv + argc));
  if (args.empty()) {
    std::cout << app.help();
    return kExitOk;
  }
  if (args.front() == "help") return run_help(app, commands, args);
  // The main job: a file where a command would be means the firmware command.
  const Command* named = find_command(commands, args.front());
  if (!named && !args.front().empty() && args.front()[0] != '-') {
    if (const int refused = refuse_mistyped_command(commands, args.front())) return refused;
    args.insert(args.begin(), "firmware");
  }
  std::reverse(args.begin(), args.end());  // CLI11 consumes the vector from its back
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    // Help and version are "errors" with exit code 0; every other one is bad usage, reported
    // in the one format of every other message: "mbgen COMMAND: what".
    if (e.get_exit_code() == 0) return app.exit(e);
    const Command* command = nullptr;
    for (const Command& c : commands)
      if (c.app->parsed()) command = &c;
    const std::string name = command ? " " + command->app->get_name() : std::string();
    std::cerr << fmt::format("mbgen{}: {}\nRun `mbgen help{}` for the options.\n", name,
                             e.what(), name);
    return kExitBadInput;
  }

  for (const Command& command : commands) {
    if (command.app->parsed()) return report_failures(command.app->get_name(), command.run);
  }
  std::cout << app.help();
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "mbgen: error: " << e.what() << '\n';
  } catch (...) {
    std::cerr << "mbgen: error: unknown exception\n";
  }
  return kExitFailure;
}
