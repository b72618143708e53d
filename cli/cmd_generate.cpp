// `mbgen generate FILE`: derive the closed-form dynamics of one topology and write the C99
// sources (and the C++ wrapper) into a folder. `mbgen FILE` alone does the same with defaults.
#include "cli_common.hpp"

#include "mbgen/generator/emit.hpp"

#include "mbgen/support/output_files.hpp"
#include "mbgen/topology/model_io.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace mbgen::cli {

namespace fs = std::filesystem;

namespace {

// The regenerate line in every file's banner: built from the parsed options rather than the raw
// command line, so equivalent invocations give byte-identical files.
std::string canonical_command(const GenerateSettings& s) {
  std::string command = fmt::format("mbgen generate {} -o {}", s.file, s.output_dir);
  if (s.target != "portable") command += " --target " + s.target;
  if (s.scalar != "double") command += " --scalar " + s.scalar;
  if (s.symbolic_params) command += " --symbolic-params";
  return command;
}

}  // namespace

std::string default_output_dir(const ResolvedModel& model) {
  return (fs::path("generated") / generator::c_identifier(model.name)).string();
}

int run_generate(GenerateSettings settings) {
  const ResolvedModel model = load_model(settings.file);
  if (settings.output_dir.empty()) settings.output_dir = default_output_dir(model);

  generator::GenerateOptions options;
  if (settings.scalar == "float") options.scalar = generator::Scalar::Float;
  else if (settings.scalar != "double") throw UsageError("--scalar must be double or float");
  if (settings.target == "blackfin") options.target = generator::Target::Blackfin;
  else if (settings.target != "portable") throw UsageError("--target must be portable or blackfin");
  options.symbolic_parameters = settings.symbolic_params;
  options.command_line = canonical_command(settings);
  const bool interactive = isatty(fileno(stderr));
  const auto begin = std::chrono::steady_clock::now();
  bool shown = false;
  if (!settings.quiet) {
    // Progress only for derivations slow enough to wonder about (half a second and more).
    options.progress = [interactive, begin, &shown](const std::string& stage, double fraction) {
      if (std::chrono::steady_clock::now() - begin < std::chrono::milliseconds(500)) return;
      shown = true;
      const std::string line = fmt::format("mbgen: {:>3.0f}% {}", 100.0 * fraction, stage);
      if (interactive) std::cerr << '\r' << fmt::format("{:<60}", line) << std::flush;
      else std::cerr << line << '\n';
    };
  }

  const auto start = std::chrono::steady_clock::now();
  const generator::GeneratedCode code = generator::generate(model, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (shown && interactive) std::cerr << '\n';

  // Everything is in memory before the first byte is written, and written all or nothing.
  OutputTransaction output;
  for (const generator::GeneratedFile& file : code.files)
    output.stage_text((fs::path(settings.output_dir) / file.name).string(), file.text);
  output.commit();

  if (settings.stats) {
    std::cout << fmt::format("{}: {} degrees of freedom, target {}, scalar {}, generated in {:.3f} s\n\n",
                             file_label(settings.file), model.nv(), settings.target,
                             settings.scalar, seconds);
    std::cout << fmt::format("{:<30} {:>9} {:>9} {:>6} {:>8} {:>5} {:>11} {:>8} {:>9}\n",
                             "function", "add", "mul", "div", "sin/cos", "sqrt", "temporaries",
                             "inlined", "time [s]");
    for (const generator::FunctionReport& f : code.functions)
      std::cout << fmt::format("{:<30} {:>9} {:>9} {:>6} {:>8} {:>5} {:>11} {:>8} {:>9.3f}\n",
                               f.name, f.ops.add, f.ops.mul, f.ops.div, f.ops.trig, f.ops.sqrt,
                               f.temporaries, f.inlined, f.seconds);
    std::cout << '\n';
  }
  for (const generator::GeneratedFile& file : code.files)
    std::cout << (fs::path(settings.output_dir) / file.name).string() << '\n';
  return kExitOk;
}

void add_generate_command(CLI::App& root, Commands& commands) {
  auto settings = std::make_shared<GenerateSettings>();
  CLI::App* app = root.add_subcommand(
      "generate", "Derive the closed-form dynamics of a topology and write C99 sources");
  add_model_file_argument(*app, settings->file);
  app->add_option("-o,--output", settings->output_dir,
                  "Folder for the sources (default: generated/<model name>)")
      ->check(non_empty_path())
      ->type_name("DIR");
  app->add_option("--target", settings->target,
                  "portable: plain arithmetic; blackfin: vector and matrix work through the "
                  "Analog Devices Blackfin DSP library (vector.h, matrix.h)")
      ->check(CLI::IsMember({"portable", "blackfin"}))
      ->default_str("portable");
  app->add_option("--scalar", settings->scalar, "Scalar type of the emitted code")
      ->check(CLI::IsMember({"double", "float"}))
      ->default_str("double");
  app->add_flag("--symbolic-params", settings->symbolic_params,
                "Keep the inertial parameters (10 per body) as a run-time input instead of "
                "numbers baked into the code");
  app->add_flag("--stats", settings->stats,
                "Print, per function, the operation counts, the temporaries declared and those "
                "inlined into their single use, and the time of its derivation");
  app->add_flag("-q,--quiet", settings->quiet, "No progress on stderr");
  app->footer("Writes <prefix>_dynamics.h, <prefix>_dynamics.c and <prefix>_model.hpp, each to a "
              "temporary name renamed into place. See docs/generator.md.");
  commands.push_back({app, [settings] { return run_generate(*settings); }});
}

}  // namespace mbgen::cli
