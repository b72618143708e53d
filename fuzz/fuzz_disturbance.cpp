// libFuzzer target: the parser of simulate's --disturbance T:JOINT:RAD (parse_disturbance) on a
// three-module pendulum whose joints are "upper" and "lower". It either returns a finite time
// and size on one of the model's joints or throws UsageError (exit 2 in the tool); anything
// else is a bug (docs/fuzzing.md).
#include "scenario_options.hpp"

#include "mbgen/topology/model_io.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

namespace {

const mbgen::ResolvedModel& pendulum() {
  static const mbgen::ResolvedModel model = mbgen::resolve_topology(nlohmann::json::parse(R"({
    "name": "pendulum2",
    "base": { "module": "mount" },
    "modules": [
      { "id": "mount", "type": "backbone", "locked": true },
      { "id": "upper", "type": "backbone", "parent": "mount", "parent_dock": "front", "dock": "rear" },
      { "id": "lower", "type": "backbone", "parent": "upper", "parent_dock": "front", "dock": "rear" }
    ]})"), "pendulum2.json");
  return model;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const mbgen::ResolvedModel& model = pendulum();
  try {
    const mbgen::sim::Disturbance d = mbgen::cli::parse_disturbance(
        std::string(reinterpret_cast<const char*>(data), size), model);
    if (d.joint < 0 || d.joint >= model.nv() || !std::isfinite(d.t) || !std::isfinite(d.delta))
      __builtin_trap();
  } catch (const mbgen::cli::UsageError&) {
    // A refusal with a message.
  }
  return 0;
}
