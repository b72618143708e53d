// `mbgen firmware FILE`: the firmware folder for a topology (docs/firmware.md): model,
// controller, HAL, host build and README, for the controller scenario the options give.
#include "cli_common.hpp"
#include "scenario_options.hpp"

#include "mbgen/firmware/firmware.hpp"
#include "mbgen/simulation/feasibility.hpp"
#include "mbgen/topology/descriptor_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

namespace mbgen::cli {

namespace {

namespace fs = std::filesystem;

struct FirmwareSettings {
  std::string path, output_dir, scalar = "float", target = "portable";
  std::vector<std::string> also;   // the registry's other topologies
  ScenarioOptions scenario;
  double noise = 0.0;
  CLI::App* app = nullptr;
  bool quiet = false;
};

// The regenerate line of the banners, from the parsed options (in a fixed order), so that
// equivalent invocations give byte-identical files.
std::string canonical_command(const FirmwareSettings& s) {
  std::string command = fmt::format("mbgen firmware {} -o {}", s.path, s.output_dir);
  if (s.scalar != "float") command += " --scalar " + s.scalar;
  if (s.target != "portable") command += " --target " + s.target;
  for (const char* name : {"--controller", "--estimator", "--trajectory", "--amplitude",
                           "--frequency", "--phase", "--control-dt", "--bandwidth", "--damping",
                           "--kp", "--kd", "--ki", "--noise", "--ekf-preset", "--ekf-bandwidth",
                           "--ekf-q", "--ekf-r"}) {
    const CLI::Option* option = s.app->get_option(name);
    if (option->count() > 0) command += fmt::format(" {} {}", name, option->as<std::string>());
  }
  for (const char* name : {"--no-anti-windup", "--no-limits", "--no-effort-limits"})
    if (s.app->get_option(name)->count() > 0) command += std::string(" ") + name;
  for (const std::string& file : s.also) command += " --also " + file;
  return command;
}

// The canonical hash of a topology file (docs/descriptor.md); 0 for a file without a
// descriptor (a resolved-model file, a type that is not built in) unless `required`, when the
// encoder's error (naming the file) is thrown.
std::uint64_t hash_of(const std::string& path, const ResolvedModel& model, bool required,
                      std::vector<std::uint8_t>* descriptor = nullptr) {
  if (model.modules.empty() && !required) return 0;
  try {
    std::vector<std::uint8_t> bytes = encode_descriptor_file(path);
    const std::uint64_t hash = topology_hash(bytes);
    if (descriptor) *descriptor = std::move(bytes);
    return hash;
  } catch (const InputError&) {
    if (required) throw;
    return 0;
  }
}

// --also: each file's model and hash; the main file then needs a hash too (the registry
// switches back to it).
void add_registry(const FirmwareSettings& settings, const ResolvedModel& model,
                  firmware::FirmwareOptions& options) {
  options.hash = hash_of(settings.path, model, !settings.also.empty(), &options.descriptor);
  for (const std::string& file : settings.also) {
    firmware::RegisteredTopology t;
    t.model = load_model(file);
    t.hash = hash_of(file, t.model, true);
    options.also.push_back(std::move(t));
  }
}

int run_firmware(FirmwareSettings settings) {
  const ResolvedModel model = load_model(settings.path);
  if (settings.output_dir.empty())
    settings.output_dir = (fs::path("firmware") / generator::c_identifier(model.name)).string();
  const ScenarioOptions& so = settings.scenario;
  firmware::FirmwareOptions options;
  options.scalar = settings.scalar == "double" ? generator::Scalar::Double
                                               : generator::Scalar::Float;
  options.target = settings.target == "blackfin" ? generator::Target::Blackfin
                                                 : generator::Target::Portable;
  sim::Scenario& s = options.scenario;
  apply_controller_options(so, model, s);
  if (!(so.control_dt > 0.0) || !std::isfinite(so.control_dt))
    throw UsageError("--control-dt must be positive");
  s.control_dt = so.control_dt;
  s.dt = so.control_dt;   // the plant's step is the host build's option
  if (!(settings.noise >= 0.0) || !std::isfinite(settings.noise))
    throw UsageError("--noise is a variance: it must be >= 0");
  s.noise_variance = settings.noise;
  s.trajectory = make_trajectory(so, model);
  options.command_line = canonical_command(settings);
  add_registry(settings, model, options);

  // Everything in memory before the first byte is written.
  firmware::FirmwareSources sources;
  try {
    sources = firmware::generate_firmware(model, options);
  } catch (const sim::ScenarioError& e) {
    throw UsageError(e.what());
  }
  for (const std::string& path : firmware::write_firmware(sources, settings.output_dir))
    if (!settings.quiet) std::cout << path << '\n';
  std::cerr << sim::feasibility_warning(sim::check_feasibility(model, s), model);
  return kExitOk;
}

}  // namespace

void add_firmware_command(CLI::App& root, Commands& commands) {
  auto settings = std::make_shared<FirmwareSettings>();
  CLI::App* app = root.add_subcommand(
      "firmware", "Write a firmware folder: model, controller and EKF, HAL, host build, README");
  settings->app = app;
  add_model_file_argument(*app, settings->path);
  app->add_option("-o,--output", settings->output_dir,
                  "Folder to write (default: firmware/<model name>); other files in it are "
                  "left alone")
      ->check(non_empty_path())
      ->type_name("DIR");
  app->add_flag("-q,--quiet", settings->quiet, "Do not list the files written");
  app->add_option("--also", settings->also,
                  "Another topology file whose generated model the folder's registry holds "
                  "(repeatable; modules keep their ids across files): at a reconfiguration "
                  "to it the firmware runs its generated code")
      ->type_name("FILE")
      ->expected(1, -1);
  app->add_option("--scalar", settings->scalar, "Scalar type of the model and the controller")
      ->check(CLI::IsMember({"float", "double"}))
      ->capture_default_str();
  app->add_option("--target", settings->target,
                  "portable, or blackfin (matrix work through the Blackfin DSP library; on the "
                  "host through mbgen's implementation, copied into dsp/)")
      ->check(CLI::IsMember({"portable", "blackfin"}))
      ->capture_default_str();
  ScenarioDefaults defaults;
  defaults.controller_required = false;
  defaults.estimator = "ekf";
  defaults.control_dt_help = "Controller sample time (s): the firmware's rate";
  defaults.control_dt_shows_default = true;
  add_strategy_options(*app, settings->scenario, defaults);
  add_control_dt_option(*app, settings->scenario, defaults);
  app->add_option("--noise", settings->noise,
                  "Variance (rad^2) of the hinge sensors' noise: the EKF's R (sensor preset) and "
                  "the host build's default --noise")
      ->capture_default_str();
  add_gain_options(*app, settings->scenario);
  app->footer("The controller options are those of `mbgen simulate` (other defaults: "
              "computed-torque, ekf, 1 ms); the host build <prefix>_host takes the plant's "
              "(--duration, --dt, --noise, --seed, --disturbance, --csv; its --noise defaults to this one). Each file is written "
              "to a temporary name and renamed into place. See docs/firmware.md.");
  commands.push_back({app, [settings] { return run_firmware(*settings); }});
}

}  // namespace mbgen::cli
