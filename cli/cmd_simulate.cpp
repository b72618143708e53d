// `mbgen simulate FILE --controller ..`: closed-loop simulation of a controller (and estimator)
// on the numeric plant or MuJoCo; the metrics as a table or JSON, the samples as CSV, gnuplot
// figures.
#include "cli_common.hpp"
#include "scenario_options.hpp"

#include "mbgen/generator/compiled_model.hpp"
#include "mbgen/simulation/controller_registry.hpp"
#include "mbgen/simulation/simulation.hpp"
#include "mbgen/support/output_files.hpp"
#ifdef MBGEN_WITH_MUJOCO
#include "mbgen/plant/mujoco_plant.hpp"
#include "mbgen/plant/views.hpp"
#endif

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

namespace mbgen::cli {

namespace {

struct SimulateOptions {
  std::string path;
  ScenarioOptions scenario;
  double duration = 2.0, dt = 1e-3;
  std::vector<std::string> disturbances;
  double noise = 0.0;
  std::uint64_t seed = 1;
  std::string csv, plot;
  bool json = false;
  std::string model = "numeric", target = "portable";
  CLI::Option* target_option = nullptr;
  std::string plant = "numeric", integrator = "rk4";
  bool floating_base = false, ground = false, wheels = false;
  double friction = 0.8;
  CLI::Option* friction_option = nullptr;
  std::vector<std::string> reconfigure, also;
};

// The plant of the options: empty for the numeric one (the simulator's default). Throws
// UsageError for physics options without --plant mujoco, or a build without MuJoCo.
std::shared_ptr<sim::Plant> make_plant(const SimulateOptions& o, const ResolvedModel& model) {
  const bool physics_options = o.floating_base || o.ground || o.wheels ||
                               o.friction_option->count() > 0 || o.integrator != "rk4";
  if (o.plant == "numeric") {
    if (physics_options) {
      throw UsageError("--floating-base, --ground, --friction, --wheels and --integrator "
                       "describe a physics plant: add --plant mujoco");
    }
    return nullptr;
  }
#ifdef MBGEN_WITH_MUJOCO
  if (!(o.friction >= 0.0) || !std::isfinite(o.friction))
    throw UsageError("--friction must be a finite number >= 0");
  if (o.wheels && !o.ground) throw UsageError("--wheels need the ground: add --ground");
  plant::MujocoPlantOptions options;
  options.model.floating_base = o.floating_base;
  options.model.ground = o.ground;
  options.model.friction = o.friction;
  options.model.wheels = o.wheels;
  options.integrator = o.integrator == "euler"      ? plant::Integrator::Euler
                       : o.integrator == "implicit" ? plant::Integrator::Implicit
                                                    : plant::Integrator::Rk4;
  try {
    return std::make_shared<plant::MujocoPlant>(model, options);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
#else
  (void)model;
  throw UsageError("this mbgen was built without MuJoCo (Debian: libmujoco-dev), so "
                   "--plant mujoco is not available");
#endif
}

// The pictures of a MuJoCo run beside the --plot PNG (docs/plant.md): top view, and a side
// view for legged organisms, staged with the run's other outputs.
void render_plant_views(const sim::Scenario& s, const ResolvedModel& model,
                        const std::string& plot, const std::string& title,
                        OutputTransaction& output) {
#ifdef MBGEN_WITH_MUJOCO
  if (const auto* mujoco = dynamic_cast<const plant::MujocoPlant*>(s.plant.get()))
    plant::render_views(*mujoco, plot, title, !sim::find_legs(model).empty(), output);
#else
  (void)s, (void)model, (void)plot, (void)title, (void)output;
#endif
}

// The CSV, the plot and the plant's pictures all or nothing: all are staged, gnuplot draws from
// the staged CSV (or from a scratch copy when only the plot is asked for), and only then are
// they put in place.
void write_outputs(const SimulateOptions& o, const sim::SimulationResult& result,
                   const sim::Scenario& s, const ResolvedModel& model, const std::string& title) {
  if (o.csv.empty() && o.plot.empty()) return;
  const std::string csv = sim::csv_text(result);
  OutputTransaction scratch;   // never committed: gone when it goes out of scope
  OutputTransaction output;
  if (o.plot.empty()) {
    output.stage_text(o.csv, csv);
    output.commit();
    return;
  }
  const std::string plot_input = o.csv.empty() ? scratch.stage_text(o.plot + ".csv", csv)
                                               : output.stage_text(o.csv, csv);
  const std::string png = output.stage_path(o.plot);
  try {
    sim::render_plot(result, plot_input, png, title);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(output.with_target_names(e.what()));
  }
  render_plant_views(s, model, o.plot, title, output);
  output.commit();
}

// --reconfigure T:FILE, each: the time and the topology, checked against the one before it
// (docs/reconfiguration.md). Throws UsageError naming the argument, InputError for a bad file.
std::vector<sim::ReconfigurationEvent> parse_reconfigurations(const SimulateOptions& o,
                                                             const ResolvedModel& model) {
  std::vector<sim::ReconfigurationEvent> events;
  const ResolvedModel* previous = &model;
  for (const std::string& text : o.reconfigure) {
    const auto colon = text.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
      throw UsageError(fmt::format("--reconfigure: \"{}\" is not T:FILE (e.g. 1.0:snake6.json)",
                                   text));
    const std::string file = text.substr(colon + 1);
    sim::ReconfigurationEvent event;
    event.t = parse_vector("--reconfigure (time)", text.substr(0, colon), 1)(0);
    if (!(event.t > 0.0) || !(event.t < o.duration))
      throw UsageError(fmt::format("--reconfigure {}: the time must lie within the run "
                                   "(0 < T < --duration {})", text, o.duration));
    if (!events.empty() && !(event.t > events.back().t))
      throw UsageError(fmt::format("--reconfigure {}: events must come in time order", text));
    event.model = std::make_shared<const ResolvedModel>(load_model(file));
    if (event.model->nv() < 1 || event.model->nv() > sim::kMaxDof)
      throw UsageError(fmt::format("--reconfigure {}: {} has {} joints; the simulator's "
                                   "controller holds 1 to {}", text, file, event.model->nv(),
                                   sim::kMaxDof));
    const std::string problem = sim::reconfiguration_problem(*previous, *event.model);
    if (!problem.empty())
      throw UsageError(fmt::format("--reconfigure {}: {} cannot follow {}: {}", text, file,
                                   previous->name, problem));
    previous = event.model.get();
    events.push_back(event);
  }
  return events;
}

// With --model generated the run stands for a firmware built for FILE and every --also: a
// topology among them gets its generated model, compiled and loaded once per run (FILE's is
// `compiled`, the run's first controller model), any other the numeric runtime.
sim::ControllerModelSource controller_models(
    const SimulateOptions& o, const ResolvedModel& model,
    const std::shared_ptr<const generator::CompiledModel>& compiled,
    const generator::GenerateOptions& generate) {
  std::vector<std::shared_ptr<const ResolvedModel>> known;
  known.push_back(std::make_shared<const ResolvedModel>(model));
  for (const std::string& file : o.also)
    known.push_back(std::make_shared<const ResolvedModel>(load_model(file)));
  return sim::registry_controller_models(
      std::move(known), [compiled, generate](const ResolvedModel& entry, int index) {
        std::shared_ptr<const generator::CompiledModel> built =
            index == 0 ? compiled : generator::CompiledModel::build(entry, generate);
        sim::ControllerModelChoice choice;
        choice.model = control::ModelRef<double>(*built);
        choice.kind = "generated";
        choice.owner = built;
        return choice;
      });
}

void refuse_reconfiguration_options(const SimulateOptions& o) {
  if (!o.also.empty() && o.model != "generated")
    throw UsageError("--also names the topologies a firmware has generated code for: it applies "
                     "to --model generated only");
  if (!o.also.empty() && o.reconfigure.empty())
    throw UsageError("--also applies with --reconfigure only");
  if (!o.reconfigure.empty() && o.plant != "numeric")
    throw UsageError("--reconfigure needs the numeric plant: the MuJoCo plant cannot change the "
                     "organism during a run (docs/reconfiguration.md)");
}

template <typename ControllerModel>
sim::SimulationResult run_scenario(const ResolvedModel& model, const ControllerModel& controller,
                                   const sim::Scenario& scenario) {
  try {
    return sim::simulate(model, controller, scenario);
  } catch (const sim::ScenarioError& e) {
    throw UsageError(e.what());
  }
}

int run_simulate(const SimulateOptions& o) {
  const ResolvedModel model = load_model(o.path);
  const ScenarioOptions& so = o.scenario;
  if (o.target_option->count() > 0 && o.model != "generated")
    throw UsageError("--target applies to --model generated only");
  sim::Scenario s;
  apply_controller_options(so, model, s);
  if (!(o.duration > 0.0)) throw UsageError("--duration must be positive");
  if (!(o.dt > 0.0)) throw UsageError("--dt must be positive");
  s.duration = o.duration;
  s.dt = o.dt;
  s.control_dt = so.control_dt_option->count() > 0 ? so.control_dt : o.dt;
  if (!(s.control_dt > 0.0)) throw UsageError("--control-dt must be positive");
  if (!(o.noise >= 0.0)) throw UsageError("--noise is a variance: it must be >= 0");
  s.noise_variance = o.noise;
  s.seed = o.seed;
  for (const std::string& text : o.disturbances)
    s.disturbances.push_back(parse_disturbance(text, model));
  s.trajectory = make_trajectory(so, model);
  refuse_reconfiguration_options(o);
  s.plant = make_plant(o, model);
  // The ground carries the organism: loads the fixed-base model lacks (docs/control.md, "Loads
  // the model lacks"). A floating base alone, in free fall, adds none.
  s.unmodelled_loads = o.ground;
  s.reconfigurations = parse_reconfigurations(o, model);

#ifdef MBGEN_WITH_MUJOCO
  // A joint the free base replaced is passive: held where it starts, no gains (docs/plant.md).
  if (const auto* mujoco = dynamic_cast<const plant::MujocoPlant*>(s.plant.get())) {
    if (const int j = mujoco->passive_joint(); j >= 0) {
      s.trajectory = plant::hold_joint(s.trajectory, j);
      plant::leave_joint_uncontrolled(model, NumericModel(model), j, s);
    }
  }
#endif
  sim::SimulationResult result;
  std::string model_label = "numeric";
  if (o.model == "generated") {
    generator::GenerateOptions generate;
    generate.target = o.target == "blackfin" ? generator::Target::Blackfin
                                             : generator::Target::Portable;
    const std::shared_ptr<const generator::CompiledModel> compiled =
        generator::CompiledModel::build(model, generate);
    s.controller_models = controller_models(o, model, compiled, generate);
    result = run_scenario(model, *compiled, s);
    model_label = std::string("generated (") + generator::target_name(generate.target) + ")";
  } else {
    const NumericModel numeric(model);
    result = run_scenario(model, numeric, s);
  }
  const sim::Metrics metrics = sim::compute_metrics(result, s);
  std::cerr << sim::feasibility_warning(result.feasibility, model);

  const std::string title = fmt::format("{}: {}, estimator {}, {} trajectory", model.name,
                                        so.controller, so.estimator, so.trajectory);
  write_outputs(o, result, s, model, title);
  const std::string name = model.name.empty() ? file_label(o.path) : model.name;
  if (o.json) {
    std::cout << sim::json_summary(metrics, s, result, name);
  } else {
    std::cout << sim::metrics_table(metrics, s, result, name + ", controller model " + model_label);
  }
  return kExitOk;
}

}  // namespace

void add_simulate_command(CLI::App& root, Commands& commands) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* app = root.add_subcommand(
      "simulate", "Closed-loop simulation of a controller (and the EKF) on the numeric plant or "
                  "MuJoCo");
  add_model_file_argument(*app, o->path);
  ScenarioDefaults defaults;
  defaults.control_dt_help =
      "Controller sample time (s), an integer multiple of --dt; default: --dt";
  add_strategy_options(*app, o->scenario, defaults);
  app->add_option("--duration", o->duration, "Simulated time (s)")->capture_default_str();
  app->add_option("--dt", o->dt, "Plant integration step (RK4, s)")->capture_default_str();
  add_control_dt_option(*app, o->scenario, defaults);
  app->add_option("--disturbance", o->disturbances,
                  "State disturbance t:joint:rad added to the joint's position at time t "
                  "(joint: index or name); repeatable")
      ->type_name("T:JOINT:RAD")
      ->expected(1, -1);
  app->add_option("--noise", o->noise, "Variance (rad^2) of the Gaussian noise on the measured "
                                       "angles")
      ->capture_default_str();
  app->add_option("--seed", o->seed, "Seed of the noise")
      ->check(whole_number())
      ->capture_default_str();
  app->add_option("--csv", o->csv, "Write every controller sample to this CSV file")
      ->check(non_empty_path())
      ->type_name("FILE");
  app->add_option("--plot", o->plot, "Draw desired against actual, the errors and the "
                                     "disturbances into this PNG (needs gnuplot); with --plant "
                                     "mujoco also FILE_top.png and, for legged organisms, "
                                     "FILE_side.png")
      ->check(non_empty_path())
      ->type_name("FILE");
  app->add_flag("--json", o->json, "Print the metrics as JSON instead of a table");
  add_gain_options(*app, o->scenario);
  app->add_option("--model", o->model, "The controller's model: numeric (the runtime) or "
                                       "generated (generated code, compiled and loaded)")
      ->check(CLI::IsMember({"numeric", "generated"}))
      ->capture_default_str();
  o->target_option =
      app->add_option("--target", o->target, "The generated code's target with --model generated")
      ->check(CLI::IsMember({"portable", "blackfin"}))
      ->capture_default_str();
  app->add_option("--reconfigure", o->reconfigure,
                  "At time T the organism becomes the topology of FILE (modules keep their ids: "
                  "it docks or undocks modules); the plant, the controller and the trajectory "
                  "switch (docs/reconfiguration.md); repeatable, in time order")
      ->type_name("T:FILE")
      ->expected(1, -1);
  app->add_option("--also", o->also,
                  "With --model generated and --reconfigure: a topology the firmware also has "
                  "generated code for; a reconfiguration to it runs its generated model, to any "
                  "other topology the numeric runtime; repeatable")
      ->type_name("FILE")
      ->expected(1, -1);
  app->add_option("--plant", o->plant, "numeric (the runtime by RK4: fixed base, no ground) or "
                                       "mujoco (MuJoCo on the organism's MJCF, docs/plant.md)")
      ->check(CLI::IsMember({"numeric", "mujoco"}))
      ->capture_default_str();
  app->add_flag("--floating-base", o->floating_base,
                "MuJoCo: let the base float (a free joint) instead of fixing it to the world");
  app->add_flag("--ground", o->ground, "MuJoCo: a ground plane under the organism; the default "
                                      "gains and EKF Q then take the load rule (docs/control.md)");
  o->friction_option = app->add_option("--friction", o->friction,
                                       "MuJoCo: sliding friction coefficient of the contacts")
                           ->capture_default_str();
  app->add_flag("--wheels", o->wheels,
                "MuJoCo: passive wheels under the modules that touch the ground");
  app->add_option("--integrator", o->integrator, "MuJoCo's integrator: rk4, euler (semi-implicit) "
                                                 "or implicit")
      ->check(CLI::IsMember({"rk4", "euler", "implicit"}))
      ->capture_default_str();
  app->footer("The plant is the numeric runtime integrated by RK4, or MuJoCo (--plant mujoco). "
              "Defaults: software joint "
              "limits from the model (+-45 deg where it has none), effort limits from the model, "
              "gains from --bandwidth and --damping at the trajectory's operating point. The "
              "CSV and JSON formats are those of docs/control.md; the same --seed gives the "
              "same CSV byte for byte.");
  commands.push_back({app, [o] { return run_simulate(*o); }});
}

}  // namespace mbgen::cli
