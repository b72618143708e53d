// The firmware folder (firmware.hpp): hand-written files from templates/firmware (those named
// *.in filled with fmt, the others verbatim), the generated model and plant, and the generated
// numbers of the scenario in mbgen_config.hpp.
#include "mbgen/firmware/firmware.hpp"

#include "mbgen/generator/templates.hpp"
#include "mbgen/dynamics/numeric_model.hpp"

#include "mbgen/support/output_files.hpp"
#include "mbgen/topology/model_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace mbgen::firmware {

namespace fs = std::filesystem;
using namespace mbgen::generator;

namespace {

const char* kStrategyNames[] = {"kOpenLoop", "kPd", "kPdGravity", "kAugmentedPd", "kPid",
                                "kComputedTorque", "kLocal"};

// A double with 17 significant digits (reads back to the same double); HUGE_VAL for infinity.
std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "HUGE_VAL" : "-HUGE_VAL";
  if (std::isnan(v)) throw sim::ScenarioError("a controller setting is not a number");
  if (v == 0.0) return std::signbit(v) ? "-0.0" : "0.0";
  return fmt::format("{:.17g}", v);
}

// A literal rounded by the compiler to Scalar; a value below float's range gets an explicit
// conversion (brace initialisation would call it narrowing).
std::string scalar_number(double v) {
  const std::string text = number(v);
  if (v != 0.0 && std::isfinite(v) && std::abs(v) < 1e-30) return "Scalar(" + text + ")";
  if (std::isinf(v)) return "Scalar(" + text + ")";
  return text;
}

// `static const <type> <name>[<size>] = {...};`, `per_line` numbers a line.
std::string array(const std::string& type, const std::string& name, const std::string& size,
                  const std::vector<double>& values, bool scalar, int per_line) {
  std::string s = fmt::format("static const {} {}[{}] = {{", type, name, size);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i % static_cast<std::size_t>(per_line) == 0) s += "\n   ";
    s += " " + (scalar ? scalar_number(values[i]) : number(values[i])) + ",";
  }
  return s + "\n};\n";
}

std::vector<double> row_major(const Eigen::MatrixXd& m) {
  std::vector<double> v;
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) v.push_back(m(r, c));
  return v;
}

std::vector<double> entries(const Eigen::VectorXd& x) {
  return std::vector<double>(x.data(), x.data() + x.size());
}

std::string c_string(const std::string& text) {
  std::string s = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') s += '\\';
    s += c;
  }
  return s + "\"";
}

int dock_number(const std::string& dock) {
  if (dock == "front") return 0;
  if (dock == "left") return 1;
  if (dock == "rear") return 2;
  if (dock == "right") return 3;
  return -1;
}

// The module table: index 0 is the base; a resolved-model file (no modules) gets one module per
// joint, named after it.
struct Module {
  std::string name, type;
  int joint = -1, parent = -1, parent_dock = -1, dock = -1;
  std::string parent_dock_name, dock_name;
};

std::vector<Module> module_table(const ResolvedModel& model) {
  std::vector<Module> table;
  if (model.modules.empty()) {
    for (const ResolvedJoint& j : model.joints) {
      Module m;
      m.name = j.name;
      m.type = to_string(j.type);
      m.joint = j.index;
      m.parent = j.parent;
      table.push_back(m);
    }
    return table;
  }
  std::vector<const ModuleInfo*> order;
  for (const ModuleInfo& info : model.modules)
    if (info.parent.empty()) order.push_back(&info);
  for (const ModuleInfo& info : model.modules)
    if (!info.parent.empty()) order.push_back(&info);
  for (const ModuleInfo* info : order) {
    Module m;
    m.name = info->id;
    m.type = info->type;
    m.joint = info->locked ? -1 : info->joint;
    for (std::size_t p = 0; p < order.size(); ++p)
      if (!info->parent.empty() && order[p]->id == info->parent) m.parent = static_cast<int>(p);
    m.parent_dock_name = info->parent_dock;
    m.dock_name = info->dock;
    m.parent_dock = info->parent.empty() ? -1 : dock_number(info->parent_dock);
    m.dock = info->parent.empty() ? -1 : dock_number(info->dock);
    table.push_back(m);
  }
  return table;
}

sim::TrajectoryTable trajectory_table(const sim::Scenario& scenario) {
  if (!scenario.trajectory) throw sim::ScenarioError("no trajectory");
  const auto table = scenario.trajectory->table();
  if (!table) {
    throw sim::ScenarioError("the " + scenario.trajectory->name() +
                             " trajectory has no table form for the firmware");
  }
  return *table;
}

std::string class_name(const GeneratedCode& code) {
  for (const GeneratedFile& f : code.files) {
    if (f.name != code.prefix + "_model.hpp") continue;
    const auto at = f.text.find("\nclass ");
    if (at == std::string::npos) break;
    const auto begin = at + 7, end = f.text.find(' ', begin);
    return f.text.substr(begin, end - begin);
  }
  throw std::logic_error("the generated model has no wrapper class");
}

std::string banner(const ResolvedModel& model, const FirmwareOptions& options) {
  return fmt::format("Generated by mbgen {} from topology \"{}\". Do not edit.\n   Regenerate: {}",
                     generator_version(), model.name, options.command_line);
}

// The banner's continuation lines ("\n   ...") in a #-comment and a //-comment.
std::string continued(const std::string& text, const std::string& marker) {
  std::string s;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text.compare(i, 4, "\n   ") == 0) {
      s += "\n" + marker;
      i += 3;
    } else {
      s += text[i];
    }
  }
  return s;
}
std::string hash_comment(const std::string& text) { return continued(text, "# "); }
std::string slash_comment(const std::string& text) { return continued(text, "// "); }

std::string md_number(double v) {
  if (std::isinf(v)) return v > 0 ? "none" : "-none";
  return fmt::format("{:.6g}", v);
}

// The numbers baked in, for the README.
std::string readme_numbers(const ResolvedModel& model, const sim::ControllerSetup& c) {
  std::string s = "| joint | module | lower [rad] | upper [rad] | effort [N m] | Kp_ii | Kd_ii | "
                  "Ki_ii |\n|---|---|---|---|---|---|---|---|\n";
  for (int i = 0; i < c.n; ++i) {
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", i,
                     model.joints[static_cast<std::size_t>(i)].name, md_number(c.lower(i)),
                     md_number(c.upper(i)), md_number(c.effort(i)), md_number(c.Kp(i, i)),
                     md_number(c.Kd(i, i)), md_number(c.Ki(i, i)));
  }
  return s;
}

std::string readme_modules(const std::vector<Module>& modules) {
  std::string s = "| index | module | type | joint | parent | parent dock | own dock |\n"
                  "|---|---|---|---|---|---|---|\n";
  for (std::size_t m = 0; m < modules.size(); ++m) {
    const Module& x = modules[m];
    auto dock = [](int number, const std::string& name) {
      if (name.empty()) return std::string("-");
      return fmt::format("{} ({})", name, number);
    };
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", m, x.name, x.type,
                     x.joint < 0 ? std::string("locked") : std::to_string(x.joint),
                     x.parent < 0 ? std::string("-") : std::to_string(x.parent),
                     dock(x.parent_dock, x.parent_dock_name), dock(x.dock, x.dock_name));
  }
  return s;
}

// The estimator's numbers: the plant's initial state (the first estimate), the sensors' noise
// variance, the filter's components and covariances (docs/control.md).
std::string ekf_config(const sim::ControllerSetup& c, const sim::Scenario& scenario) {
  std::string s = "\n// The plant's initial state, the controller's first estimate (rad, rad/s).\n";
  s += array("Scalar", "kInitialQ", "kDof", entries(c.q0), true, 4);
  s += array("Scalar", "kInitialQd", "kDof", entries(c.qd0), true, 4);
  s += fmt::format("// The hinge sensors' noise variance (rad^2): the EKF's R ({} preset) and the "
                   "host build's\n// default --noise.\nstatic const double kNoiseVariance = {};\n",
                   sim::to_string(scenario.ekf_preset), number(scenario.noise_variance));
  s += "// The EKF's components (joints of different ones never couple) and covariances,\n"
       "// row-major: Q, P0 2n x 2n; R n x n (diagonal).\n";
  s += "static const int kEkfComponent[kDof] = {";
  for (std::size_t i = 0; i < c.coupling.size(); ++i)
    s += (i ? ", " : "") + std::to_string(c.coupling[i]);
  s += "};\n";
  s += array("Scalar", "kEkfQ", "4 * kDof * kDof", row_major(c.Q), true, 4);
  s += array("Scalar", "kEkfP0", "4 * kDof * kDof", row_major(c.P0), true, 4);
  s += array("Scalar", "kEkfR", "kDof * kDof", row_major(c.R), true, 4);
  return s;
}

// mbgen_config.hpp's opening: the banner, what the file holds, the model's types.
std::string config_preamble(const ResolvedModel& model, const FirmwareOptions& options,
                            const std::string& model_class) {
  const std::string prefix = c_identifier(model.name);
  std::string s = "// " + slash_comment(banner(model, options)) + "\n";
  s += R"(// The numbers of the firmware: sizes, module table, sample time, strategy, gains, limits,
// EKF covariances and the desired trajectory's table, computed on the host by the same code as
// `mbgen simulate` (sim::controller_setup). Doubles are printed with 17 significant digits;
// arrays of Scalar let the compiler round them.
#ifndef MBGEN_CONFIG_HPP
#define MBGEN_CONFIG_HPP

#include <math.h>

#include ")" + prefix + R"(_model.hpp"
#include "mbgen/control/control.hpp"

namespace mbgen_config {

typedef mbgen_generated::)" + model_class + R"( Model;
typedef Model::Scalar Scalar;

)";
  return s;
}

// Sizes, sample time and the controller's kind.
std::string config_sizes_and_kinds(const sim::ControllerSetup& c, std::size_t modules,
                                   const FirmwareOptions& options) {
  std::string s = fmt::format("static const int kDof = {};\n", c.n);
  s += fmt::format("static const int kModules = {};\n", modules);
  s += fmt::format("static const double kSampleTime = {};   // s\n", number(c.h));
  s += fmt::format("static const mbgen::control::StrategyKind kStrategy = mbgen::control::{};"
                   "   // {}\n",
                   kStrategyNames[c.strategy], sim::to_string(options.scenario.controller));
  s += fmt::format("static const mbgen::control::EstimatorKind kEstimator = mbgen::control::{};\n",
                   c.estimator == control::kEkfEstimator ? "kEkfEstimator" : "kNoEstimator");
  s += fmt::format("static const bool kAntiWindup = {};\n\n", c.anti_windup ? "true" : "false");
  return s;
}

// The module table, and each joint's module and name.
std::string config_modules(const ResolvedModel& model, const std::vector<Module>& modules,
                           int n) {
  std::string s =
      R"(// Modules: index 0 is the base. joint -1: locked (no actuator); parent -1: the base;
// docks MBGEN_DOCK_FRONT 0, LEFT 1, REAR 2, RIGHT 3 (-1: the base, or a dock of another name).
struct ModuleEntry {
  const char* name;
  const char* type;
  int joint;
  int parent;
  int parent_dock;
  int dock;
};
)";
  s += "static const ModuleEntry kModuleTable[kModules] = {\n";
  for (const Module& m : modules) {
    s += fmt::format("    {{{}, {}, {}, {}, {}, {}}},\n", c_string(m.name), c_string(m.type),
                     m.joint, m.parent, m.parent_dock, m.dock);
  }
  s += "};\n";
  s += "static const int kJointModule[kDof] = {";
  for (int j = 0; j < n; ++j) {
    int index = -1;
    for (std::size_t m = 0; m < modules.size(); ++m)
      if (modules[m].joint == j) index = static_cast<int>(m);
    s += fmt::format("{}{}", j ? ", " : "", index);
  }
  s += "};\n";
  s += "static const char* const kJointNames[kDof] = {";
  for (int j = 0; j < n; ++j)
    s += (j ? ", " : "") + c_string(model.joints[static_cast<std::size_t>(j)].name);
  s += "};\n\n";
  return s;
}

// Limits and gains.
std::string config_numbers(const sim::ControllerSetup& c) {
  std::string s =
      "// Software position limits and actuator effort limits (HUGE_VAL: none), rad and N m.\n";
  s += array("double", "kLower", "kDof", entries(c.lower), false, 4);
  s += array("double", "kUpper", "kDof", entries(c.upper), false, 4);
  s += array("double", "kEffort", "kDof", entries(c.effort), false, 4);
  s += "\n// Gains, row-major: Kp, Kd, Ki n x n; local stabilization's K n x 2n and u_s.\n";
  s += array("Scalar", "kKp", "kDof * kDof", row_major(c.Kp), true, 4);
  s += array("Scalar", "kKd", "kDof * kDof", row_major(c.Kd), true, 4);
  s += array("Scalar", "kKi", "kDof * kDof", row_major(c.Ki), true, 4);
  s += array("Scalar", "kK", "kDof * 2 * kDof", row_major(c.K), true, 4);
  s += array("Scalar", "kUs", "kDof", entries(c.u_s), true, 4);
  return s;
}

// The desired trajectory's table (sim::TrajectoryTable).
std::string config_trajectory(const sim::TrajectoryTable& table, const std::string& name) {
  std::string s = fmt::format("\n// The desired trajectory ({}): per joint q = (t >= t_step ? "
                              "step : 0) + amplitude sin(omega t + phase).\n",
                              name);
  s += array("double", "kTrajectoryStep", "kDof", table.step, false, 4);
  s += array("double", "kTrajectoryAmplitude", "kDof", table.amplitude, false, 4);
  s += array("double", "kTrajectoryOmega", "kDof", table.omega, false, 4);
  s += array("double", "kTrajectoryPhase", "kDof", table.phase, false, 4);
  s += fmt::format("static const double kTrajectoryStepTime = {};   // s\n", number(table.t_step));
  s += fmt::format("// The plant starts at rest at 0 (a step), else on the trajectory at t = 0.\n"
                   "static const bool kTrajectoryStartsAtRest = {};\n",
                   table.start_at_rest ? "true" : "false");
  return s;
}

// host/mbgen_plant.h: which generated functions the host build's plant is.
std::string plant_header(const ResolvedModel& model, const FirmwareOptions& options,
                         const std::string& plant_prefix) {
  std::string upper_plant = plant_prefix;
  for (char& ch : upper_plant) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return fmt::format("/* {} */\n/* The host build's plant: the model generated in double. */\n"
                     "#ifndef MBGEN_PLANT_H\n#define MBGEN_PLANT_H\n\n"
                     "#include \"{}_dynamics.h\"\n\n"
                     "#define MBGEN_PLANT_DOF {}_DOF\n"
                     "#define mbgen_plant_forward_dynamics {}_forward_dynamics\n\n"
                     "#endif /* MBGEN_PLANT_H */\n",
                     banner(model, options), plant_prefix, upper_plant, plant_prefix);
}

// mbgen_firmware.cmake: what the folder's CMakeLists.txt needs to know about it.
std::string cmake_facts(const ResolvedModel& model, const FirmwareOptions& options) {
  return fmt::format("# {}\n# What the folder's CMakeLists.txt needs to know about it.\n"
                     "set(MBGEN_FW_PREFIX {})\nset(MBGEN_FW_TARGET {})\nset(MBGEN_FW_SCALAR {})\n",
                     hash_comment(banner(model, options)), c_identifier(model.name),
                     target_name(options.target), scalar_name(options.scalar));
}

// The hand-written files, the skeleton's and the board support's; *.in are filled with fmt.
std::vector<FirmwareFile> hand_written_files(const ResolvedModel& model,
                                             const FirmwareOptions& options) {
  const NumericModel numeric(model);
  const sim::ControllerSetup setup = sim::controller_setup(model, numeric, options.scenario);
  const std::vector<Module> modules = module_table(model);
  const double h = options.scenario.control_dt;
  std::map<std::string, std::string> hand_written = embedded_skeleton_files();
  hand_written.insert(embedded_board_files().begin(), embedded_board_files().end());
  std::vector<FirmwareFile> files;
  for (const auto& [name, text] : hand_written) {
    if (name.size() < 3 || name.compare(name.size() - 3, 3, ".in") != 0) {
      files.push_back({name, text});
      continue;
    }
    const std::string filled = fmt::format(
        fmt::runtime(text), fmt::arg("banner", banner(model, options)),
        fmt::arg("prefix", c_identifier(model.name)), fmt::arg("model", model.name),
        fmt::arg("dof", model.dof()), fmt::arg("modules", modules.size()),
        fmt::arg("scalar", scalar_name(options.scalar)),
        fmt::arg("target", target_name(options.target)),
        fmt::arg("controller", sim::to_string(options.scenario.controller)),
        fmt::arg("estimator", sim::to_string(options.scenario.estimator)),
        fmt::arg("trajectory", options.scenario.trajectory->name()),
        fmt::arg("sample_time", number(h)), fmt::arg("rate", fmt::format("{:g}", 1.0 / h)),
        fmt::arg("command", options.command_line),
        fmt::arg("numbers", readme_numbers(model, setup)),
        fmt::arg("module_table", readme_modules(modules)));
    files.push_back({name.substr(0, name.size() - 3), filled});
  }
  return files;
}

}  // namespace

std::string firmware_config(const ResolvedModel& model, const FirmwareOptions& options,
                            const std::string& model_class) {
  const NumericModel numeric(model);
  const sim::ControllerSetup c = sim::controller_setup(model, numeric, options.scenario);
  const sim::TrajectoryTable table = trajectory_table(options.scenario);
  const std::vector<Module> modules = module_table(model);
  return config_preamble(model, options, model_class) +
         config_sizes_and_kinds(c, modules.size(), options) +
         config_modules(model, modules, c.n) + config_numbers(c) +
         ekf_config(c, options.scenario) +
         config_trajectory(table, options.scenario.trajectory->name()) +
         "\n}  // namespace mbgen_config\n\n#endif  // MBGEN_CONFIG_HPP\n";
}

FirmwareSources generate_firmware(const ResolvedModel& model, const FirmwareOptions& options) {
  FirmwareSources out;
  out.prefix = c_identifier(model.name);
  if (model.dof() < 1) throw sim::ScenarioError("the model has no joints to control");
  if (options.scenario.trajectory && options.scenario.trajectory->dof() != model.dof())
    throw sim::ScenarioError("the trajectory has the wrong size");

  // The controller's model, as chosen; the plant in double, portable, prefix <prefix>_plant.
  GenerateOptions generate;
  generate.scalar = options.scalar;
  generate.target = options.target;
  generate.command_line = options.command_line;
  const GeneratedCode code = generator::generate(model, generate);
  ResolvedModel plant_model = model;
  plant_model.name = model.name + "_plant";
  GenerateOptions plant_options;
  plant_options.command_line = options.command_line;
  const GeneratedCode plant = generator::generate(plant_model, plant_options);
  const std::string model_class = class_name(code);

  auto add = [&out](const std::string& path, const std::string& text) {
    out.files.push_back({path, text});
  };
  for (const GeneratedFile& f : code.files) add("model/" + f.name, f.text);
  for (const GeneratedFile& f : plant.files)   // the C files; the host needs no wrapper
    if (f.name != plant.prefix + "_model.hpp") add("host/" + f.name, f.text);
  for (const auto& [name, text] : embedded_control_headers())
    add("control/mbgen/control/" + name, text);
  if (options.target == Target::Blackfin)
    for (const auto& [name, text] : embedded_dsp_files()) add("dsp/" + name, text);

  add("src/mbgen_config.hpp", firmware_config(model, options, model_class));
  add("host/mbgen_plant.h", plant_header(model, options, c_identifier(plant_model.name)));
  add("mbgen_firmware.cmake", cmake_facts(model, options));
  for (const FirmwareFile& f : hand_written_files(model, options)) out.files.push_back(f);
  std::sort(out.files.begin(), out.files.end(),
            [](const FirmwareFile& a, const FirmwareFile& b) { return a.path < b.path; });
  return out;
}

std::vector<std::string> write_firmware(const FirmwareSources& sources, const std::string& dir) {
  OutputTransaction output;
  for (const FirmwareFile& file : sources.files)
    output.stage_text((fs::path(dir) / file.path).string(), file.text);
  output.commit();
  return output.targets();
}

}  // namespace mbgen::firmware
