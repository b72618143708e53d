// `mbgen profile FILE --reconfigure-to OTHER.json` (docs/profile.md, "Reconfiguration"): the
// descriptors and design numbers of reconfigure_input.h, the reconfiguration images' runs on
// QEMU, and the report's section.
#include "profile_reconfiguration.hpp"

#include "mbgen/targets/instruction_mix.hpp"
#include "mbgen/topology/descriptor_io.hpp"
#include "mbgen/topology/model_io.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <regex>

namespace mbgen::profile {

namespace {

namespace fs = std::filesystem;

std::string file_name(const std::string& path) { return fs::path(path).filename().string(); }

// A chain of `modules` backbone modules, the base first; its descriptor carries any count.
std::vector<std::uint8_t> chain_descriptor(int modules) {
  nlohmann::json doc = {{"name", fmt::format("chain{}", modules)},
                        {"gravity", {0.0, 0.0, -9.81}},
                        {"base", {{"module", "m0"}, {"position", {0.0, 0.0, 0.05}},
                                  {"rpy", {0.0, 0.0, 0.0}}}}};
  nlohmann::json list = nlohmann::json::array();
  list.push_back({{"id", "m0"}, {"type", "backbone"}});
  for (int i = 1; i < modules; ++i)
    list.push_back({{"id", fmt::format("m{}", i)}, {"type", "backbone"},
                    {"parent", fmt::format("m{}", i - 1)}, {"parent_dock", "front"},
                    {"dock", "rear"}});
  doc["modules"] = list;
  const std::string label = fmt::format("chain of {} modules", modules);
  return encode_descriptor(doc, resolve_topology(doc, label), label);
}

std::vector<double> entries(const Eigen::VectorXd& x) {
  return std::vector<double>(x.data(), x.data() + x.size());
}

// The folder's generated model: its wrapper header and class (model/<prefix>_model.hpp).
void find_generated_model(const firmware::FirmwareSources& folder, targets::ReconfigureInput& in) {
  static const std::regex class_re(R"(\nclass (\w+) \{)");
  for (const firmware::FirmwareFile& f : folder.files) {
    std::smatch m;
    if (f.path == "model/" + folder.prefix + "_model.hpp" &&
        std::regex_search(f.text, m, class_re)) {
      in.model_wrapper = f.path.substr(6);
      in.model_class = m[1];
      return;
    }
  }
  throw std::logic_error("the firmware folder has no generated model wrapper");
}

MeasuredCall measured(const std::string& name, const targets::CortexM4Profile& counts,
                      const targets::CortexM4Mix& mix) {
  const auto count = counts.instructions.find(name);
  const auto weighed = mix.functions.find(name);
  if (count == counts.instructions.end() || weighed == mix.functions.end() || count->second <= 0)
    throw std::runtime_error("reconfigure.elf measured no " + name);
  MeasuredCall c;
  c.name = name;
  c.instructions = count->second;
  c.cycles = weighed->second.cycles;
  c.cycles_low = weighed->second.cycles_low;
  c.cycles_high = weighed->second.cycles_high;
  return c;
}

std::string num(double v) { return fmt::format("{:.0f}", v); }

std::string call_json(const MeasuredCall& c) {
  return fmt::format("{{\"instructions\": {}, \"cycles\": {}, \"cycles_range\": [{}, {}]}}",
                     c.instructions, num(c.cycles), num(c.cycles_low), num(c.cycles_high));
}

}  // namespace

void check_reconfiguration_options(const ProfileOptions& o) {
  if (o.estimator != control::kEkfEstimator || o.ekf_preset != sim::EkfPreset::Sensor)
    throw std::invalid_argument("--reconfigure-to profiles the firmware's design after an "
                                "event, which runs the EKF with the sensor preset");
  if (o.scalar != Scalar::Float)
    throw std::invalid_argument("--reconfigure-to runs the Cortex-M4F's float build only");
  if (o.emulator == EmulatorUse::Off)
    throw std::invalid_argument("--reconfigure-to is measured on QEMU: not with --no-emulator");
}

targets::ReconfigureInput reconfigure_input(const ResolvedModel& model,
                                            const firmware::FirmwareSources& folder,
                                            const ProfileOptions& o) {
  targets::ReconfigureInput in;
  find_generated_model(folder, in);
  const ResolvedModel other = load_model_file(o.reconfigure_to);
  in.old_descriptor = encode_descriptor_file(o.topology_file);
  in.new_descriptor = encode_descriptor_file(o.reconfigure_to);
  in.max_dof = std::max(model.nv(), other.nv());
  in.max_modules = static_cast<int>(std::max(model.modules.size(), other.modules.size()));
  in.too_many_modules = chain_descriptor(in.max_modules + 1);
  if (in.max_dof + 1 <= in.max_modules) in.too_many_joints = chain_descriptor(in.max_dof + 1);
  const sim::Scenario before = profile_scenario(model, o, control::kEkfEstimator);
  const sim::Scenario after = profile_scenario(other, o, control::kEkfEstimator);
  in.strategy = static_cast<int>(o.controller);
  in.sample_time = o.control_dt;
  in.bandwidth = o.bandwidth;
  in.damping = o.damping;
  // The host set-up's filter bandwidth for the sensor preset (control/ekf_covariances.hpp); the
  // board applies the variance floor itself.
  in.ekf_bandwidth = control::ekf_bandwidth(before.ekf_bandwidth, o.bandwidth);
  in.sensor_variance = o.noise_variance;
  in.old_operating_point = entries(before.trajectory->operating_point());
  in.new_operating_point = entries(after.trajectory->operating_point());
  return in;
}

ReconfigurationProfile measure_reconfiguration(const targets::CortexM4Build& build,
                                               const std::string& work_dir,
                                               const ProfileOptions& o) {
  ReconfigurationProfile r;
  r.from = file_name(o.topology_file);
  r.to = file_name(o.reconfigure_to);
  r.clock_mhz = o.cortex_m4_mhz;
  const targets::CortexM4Profile counts =
      targets::profile_image_on_qemu(build.toolchain, build.reconfigure_elf);
  const targets::CortexM4Mix mix =
      targets::instruction_mix_on_qemu(build.toolchain, build.reconfigure_elf, work_dir);
  for (const char* stage : {"decode", "resolve", "match_joints", "build_model", "gain_design",
                            "reconfigure", "first_step"})
    r.stages.push_back(measured(stage, counts, mix));
  r.event = measured("event_total", counts, mix);
  r.step_generated = measured("control_step_generated", counts, mix);
  r.step_numeric = measured("control_step_numeric", counts, mix);
  r.step_new_numeric = measured("control_step_new_numeric", counts, mix);
  r.event_ms = r.event.cycles / (o.cortex_m4_mhz * 1e3);
  r.fits = r.event_ms < r.budget_ms;
  const ResolvedModel before = load_model_file(o.topology_file);
  const ResolvedModel after = load_model_file(o.reconfigure_to);
  r.dof_before = before.nv();
  r.dof_after = after.nv();
  r.cases = targets::robustness_on_qemu(build.toolchain, build.reconfigure_robustness_elf);
  for (const targets::RobustnessCase& c : r.cases) {
    r.refused += c.error != 0;
    r.torque_unchanged += c.torque_unchanged;
  }
  return r;
}

std::string reconfiguration_json(const ReconfigurationProfile& r) {
  std::string s = fmt::format(
      "{{\"from\": {}, \"to\": {}, \"model\": \"{}\", \"dof_before\": {}, "
      "\"dof_after\": {}, \"source\": \"qemu\", \"clock_mhz\": {:g},\n  \"stages\": {{",
      nlohmann::json(r.from).dump(), nlohmann::json(r.to).dump(), r.model, r.dof_before, r.dof_after,
      r.clock_mhz);
  for (std::size_t i = 0; i < r.stages.size(); ++i)
    s += fmt::format("{}\"{}\": {}", i ? ", " : "", r.stages[i].name, call_json(r.stages[i]));
  s += fmt::format("}},\n  \"event\": {}, \"event_ms\": {:.4f}, \"budget_ms\": {:g}, "
                   "\"fits\": {},\n", call_json(r.event), r.event_ms, r.budget_ms,
                   r.fits ? "true" : "false");
  s += fmt::format("  \"control_step\": {{\"generated\": {}, \"numeric\": {}, \"new_numeric\": {}, "
                   "\"new_generated\": null}},\n", call_json(r.step_generated),
                   call_json(r.step_numeric), call_json(r.step_new_numeric));
  s += fmt::format("  \"robustness\": {{\"cases\": {}, \"refused\": {}, \"torque_unchanged\": {}, "
                   "\"errors\": [", r.cases.size(), r.refused, r.torque_unchanged);
  for (std::size_t i = 0; i < r.cases.size(); ++i)
    s += fmt::format("{}[\"{}\", {}, {}, {}]", i ? ", " : "", r.cases[i].kind, r.cases[i].index,
                     r.cases[i].error, r.cases[i].torque_unchanged ? "true" : "false");
  return s + "]}}";
}

std::string reconfiguration_text(const ReconfigurationProfile& r) {
  auto ms = [&](double cycles) { return cycles / (r.clock_mhz * 1e3); };
  std::string s = fmt::format(
      "\nReconfiguration {} ({} joints) -> {} ({} joints, {} model) on the Cortex-M4F at "
      "{:g} MHz\n(QEMU: instructions by -icount, cycles weighted by the Cortex-M4 manual):\n",
      r.from, r.dof_before, r.to, r.dof_after, r.model, r.clock_mhz);
  s += fmt::format("{:<26} {:>12} {:>12} {:>10}\n", "stage", "instructions", "cycles", "ms");
  for (const MeasuredCall& c : r.stages)
    s += fmt::format("{:<26} {:>12} {:>12.0f} {:>10.4f}\n", c.name, c.instructions, c.cycles,
                     ms(c.cycles));
  s += fmt::format("{:<26} {:>12} {:>12.0f} {:>10.4f}\n", "event to first new step",
                   r.event.instructions, r.event.cycles, r.event_ms);
  s += fmt::format("Verdict: {} the {:g} ms budget ({:.0f} % of it; cycles {:.0f} .. {:.0f} by "
                   "the manual's ranges).\n", r.fits ? "within" : "NOT within", r.budget_ms,
                   100.0 * r.event_ms / r.budget_ms, r.event.cycles_low, r.event.cycles_high);
  s += fmt::format("Control step cycles: {} generated {:.0f}, {} numeric fallback {:.0f}, {} "
                   "numeric {:.0f}.\n", r.from, r.step_generated.cycles, r.from,
                   r.step_numeric.cycles, r.to, r.step_new_numeric.cycles);
  s += fmt::format("Bad descriptors: {} cases, {} refused with an error code, {} with the "
                   "controller's torque unchanged.\n", r.cases.size(), r.refused,
                   r.torque_unchanged);
  return s;
}

}  // namespace mbgen::profile
