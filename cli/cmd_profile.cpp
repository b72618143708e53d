// `mbgen profile FILE`: per emitted function, operation counts, host ns per call (generated
// against the numeric runtime) and cycles on the Blackfin BF561 and the Cortex-M4F, with the
// control rates they allow and a verdict against the goals (docs/profile.md).
#include "cli_common.hpp"

#include "mbgen/profile/profile.hpp"
#include "mbgen/topology/descriptor_io.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace mbgen::cli {

namespace {

struct ProfileCommandOptions {
  std::string path;
  bool json = false;
  int repeat = 11;
  double batch_ms = 20.0;
  std::string scalar = "float";
  double cortex_m4_mhz = 168.0, blackfin_mhz = 600.0;
  bool no_emulator = false, emulator = false;
  std::string controller = "computed-torque", estimator = "ekf";
  double control_dt = 1e-3, bandwidth = 20.0, damping = 1.0, noise = 0.0;
  std::string ekf_preset = "sensor";
  std::uint64_t seed = 1;
  std::string reconfigure_to;
};

int run_profile_command(const ProfileCommandOptions& o) {
  const ResolvedModel model = load_model(o.path);
  if (o.repeat < 1) throw UsageError("--repeat must be at least 1");
  if (!(o.batch_ms > 0.0)) throw UsageError("--batch-ms must be positive");
  if (!(o.cortex_m4_mhz > 0.0)) throw UsageError("--cortex-m4-mhz must be positive");
  if (!(o.blackfin_mhz > 0.0)) throw UsageError("--blackfin-mhz must be positive");
  if (!(o.control_dt > 0.0)) throw UsageError("--control-dt must be positive");
  if (o.emulator && o.no_emulator)
    throw UsageError("--emulator and --no-emulator exclude each other");
  profile::ProfileOptions p;
  p.scalar = o.scalar == "double" ? generator::Scalar::Double : generator::Scalar::Float;
  p.repeat = o.repeat;
  p.batch_seconds = o.batch_ms * 1e-3;
  p.cortex_m4_mhz = o.cortex_m4_mhz;
  p.blackfin_mhz = o.blackfin_mhz;
  p.emulator = o.emulator      ? profile::EmulatorUse::Required
               : o.no_emulator ? profile::EmulatorUse::Off
                               : profile::EmulatorUse::Auto;
  p.controller = parse_strategy("--controller", o.controller);
  p.estimator = parse_estimator("--estimator", o.estimator);
  p.control_dt = o.control_dt;
  p.bandwidth = o.bandwidth;
  p.damping = o.damping;
  if (!(o.noise >= 0.0)) throw UsageError("--noise is a variance: it must be >= 0");
  p.noise_variance = o.noise;
  p.ekf_preset = *sim::parse_ekf_preset(o.ekf_preset);
  p.seed = o.seed;
  if (!o.reconfigure_to.empty()) {
    // A missing or invalid file, or one without a descriptor, names itself (exit 2).
    load_model(o.reconfigure_to);
    encode_descriptor_file(o.path);
    encode_descriptor_file(o.reconfigure_to);
    p.topology_file = o.path;
    p.reconfigure_to = o.reconfigure_to;
  }
  profile::Profile profile;
  try {
    profile = profile::run_profile(model, file_label(o.path), p);
  } catch (const std::invalid_argument& e) {
    throw UsageError(fmt::format("{}: {}", file_label(o.path), e.what()));
  } catch (const profile::EmulatorUnavailable& e) {
    throw UsageError(fmt::format("--emulator: {}", e.what()));
  }
  std::cerr << profile.feasibility_warning;
  std::cout << (o.json ? profile::profile_json(profile) : profile::profile_text(profile));
  return kExitOk;
}

}  // namespace

void add_profile_command(CLI::App& root, Commands& commands) {
  auto o = std::make_shared<ProfileCommandOptions>();
  CLI::App* app = root.add_subcommand(
      "profile", "Operation counts, host time and Blackfin / Cortex-M4F cycles per emitted "
                 "function, and whether the control step fits its rate");
  add_model_file_argument(*app, o->path);
  app->add_flag("--json", o->json, "Print one JSON object instead of the table");
  app->add_option("--repeat", o->repeat, "Timed batches per host measurement (the median is "
                                         "reported)")
      ->capture_default_str();
  app->add_option("--batch-ms", o->batch_ms, "Length of one timed batch (ms)")
      ->capture_default_str();
  app->add_option("--scalar", o->scalar, "The targets' scalar (cost tables, QEMU build)")
      ->check(CLI::IsMember({"float", "double"}))
      ->capture_default_str();
  app->add_option("--cortex-m4-mhz", o->cortex_m4_mhz, "Cortex-M4F clock (STM32F4-class: 168)")
      ->capture_default_str();
  app->add_option("--blackfin-mhz", o->blackfin_mhz, "Blackfin BF561 clock")
      ->capture_default_str();
  app->add_flag("--no-emulator", o->no_emulator,
                "Cortex-M4F cycles from the cost table, without building and running the QEMU "
                "profile image");
  app->add_flag("--emulator", o->emulator,
                "Require the QEMU profile (exit 2 if the ARM toolchain or QEMU is missing)");
  app->add_option("--controller", o->controller, "The control law of the control step")
      ->check(CLI::IsMember(strategy_names()))
      ->capture_default_str();
  app->add_option("--estimator", o->estimator, "The control step's estimator")
      ->check(CLI::IsMember(estimator_names()))
      ->capture_default_str();
  app->add_option("--control-dt", o->control_dt, "Sample time (s): the EKF's prediction step")
      ->capture_default_str();
  app->add_option("--bandwidth", o->bandwidth, "Default gains' bandwidth (rad/s)")
      ->capture_default_str();
  app->add_option("--damping", o->damping, "Default gains' damping")->capture_default_str();
  app->add_option("--noise", o->noise, "The hinge sensors' noise variance (rad^2): the EKF's R")
      ->capture_default_str();
  app->add_option("--ekf-preset", o->ekf_preset, "The EKF's covariances: sensor or original")
      ->check(CLI::IsMember({"sensor", "original"}))
      ->capture_default_str();
  app->add_option("--seed", o->seed, "Seed of the profiled state")->capture_default_str();
  app->add_option("--reconfigure-to", o->reconfigure_to,
                  "Also profile, on QEMU, a reconfiguration to this topology: the cycles from "
                  "its descriptor's arrival to the first control step with its numeric model, "
                  "by stage, and bad descriptors refused");
  app->footer("Blackfin cycles: the Blackfin target's operation counts times the emulated "
              "float cost table; Cortex-M4F cycles: QEMU instruction counts when "
              "arm-none-eabi-gcc and qemu-system-arm are installed, else the FPU cost table. "
              "Goals: 1 kHz on the Cortex-M4F, 100 Hz on the Blackfin. See docs/profile.md.");
  commands.push_back({app, [o] { return run_profile_command(*o); }});
}

}  // namespace mbgen::cli
