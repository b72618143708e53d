// The contract of the model-file readers on any input, shared by the fuzz targets (fuzz/) and
// the regression test of their findings: the readers either refuse the text with an InputError
// (exit 2 in the tool) or accept it, and a file they accept is one every command can use: it
// writes back as the resolved model, reads back to the same model, and its dynamics at a state
// are finite numbers (docs/fuzzing.md).
#pragma once

#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/topology/model_io.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace mbgen::testing {

/// "" if `model` keeps the contract, else what it breaks.
inline std::string usable_model_problem(const ResolvedModel& model) {
  const std::string text = to_json_text(model);
  const ResolvedModel again = load_model_text(text, "written.json");
  if (to_json_text(again) != text) return "the written resolved model reads back differently";
  if (model.nv() == 0) return "";
  const NumericModel numeric(model);
  const std::size_t n = static_cast<std::size_t>(model.nv());
  std::vector<double> q(n, 0.1), qd(n, 0.2), M(n * n), b(n);
  numeric.mass_matrix(q.data(), M.data());
  numeric.bias(q.data(), qd.data(), b.data());
  for (double v : M)
    if (!std::isfinite(v)) return "a mass-matrix entry is not finite";
  for (double v : b)
    if (!std::isfinite(v)) return "a bias entry is not finite";
  return "";
}

/// Runs `reader` (resolve_topology or parse_resolved_model) on `text`: "" if it refuses with an
/// InputError or accepts a usable model, else what went wrong. Other exceptions propagate.
template <typename Reader>
std::string reader_contract_problem(const std::string& text, Reader reader) {
  try {
    return usable_model_problem(reader(parse_model_json(text, "input.json"), "input.json"));
  } catch (const InputError&) {
    return "";
  }
}

}  // namespace mbgen::testing
