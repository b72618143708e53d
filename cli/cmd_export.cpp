// `mbgen export FILE --format mjcf|urdf [-o OUT]`: the organism for MuJoCo or any URDF tool
// (docs/export.md).
#include "cli_common.hpp"

#include "mbgen/export/mjcf.hpp"
#include "mbgen/export/urdf.hpp"
#include "mbgen/support/output_files.hpp"
#include "mbgen/topology/model_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>

namespace mbgen::cli {

namespace {

struct ExportSettings {
  std::string path, format, output;
  exporter::ExportOptions options;
};

int run_export(const ExportSettings& s) {
  const ResolvedModel model = load_model(s.path);
  if (!(s.options.friction >= 0.0) || !std::isfinite(s.options.friction))
    throw UsageError("--friction must be a finite number >= 0");
  std::string text;
  try {
    text = s.format == "mjcf" ? exporter::mjcf_text(model, s.options)
                              : exporter::urdf_text(model, s.options);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (s.output.empty() || s.output == "-") {
    std::cout << text;
  } else {
    write_file_atomically(s.output, text);
  }
  return kExitOk;
}

}  // namespace

void add_export_command(CLI::App& root, Commands& commands) {
  auto s = std::make_shared<ExportSettings>();
  CLI::App* app = root.add_subcommand(
      "export", "Write the organism as MuJoCo's MJCF or as URDF (bodies, boxes, inertias, joints "
                "with limits, motors)");
  add_model_file_argument(*app, s->path);
  app->add_option("--format", s->format, "mjcf (MuJoCo) or urdf")
      ->required()
      ->check(CLI::IsMember({"mjcf", "urdf"}));
  app->add_option("-o,--output", s->output, "Write to this file (default: standard output)")
      ->check(non_empty_path())
      ->type_name("FILE");
  app->add_flag("--floating-base", s->options.floating_base,
                "Let the base float (a free joint) instead of fixing it to the world");
  app->add_flag("--ground", s->options.ground,
                "Add a ground plane through the origin, normal against gravity (MJCF only)");
  app->add_option("--friction", s->options.friction,
                  "Sliding friction coefficient of every contact (MJCF)")
      ->capture_default_str();
  app->add_flag("--wheels", s->options.wheels,
                "Passive wheels under the modules that touch the ground plane at q = 0");
  app->footer("Body frames are parallel to the world at q = 0 with their origins on their "
              "joints' axes; names are the module ids (the joint names of a resolved-model "
              "file). With --floating-base and no module fixed to the world (an unlocked base), "
              "the base module's joint to the world becomes the free joint. See "
              "docs/export.md.");
  commands.push_back({app, [s] { return run_export(*s); }});
}

}  // namespace mbgen::cli
