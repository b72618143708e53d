// Reading topology files and resolved-model files, writing the resolved model.
//
// Every refusal is an InputError whose messages each name the file and the JSON path of the
// offending value, e.g. `snake.json: modules[3].parent_dock: module "m2" has no dock "top"; its
// docks are front, rear, left, right`. Commands exit with code 2 on it.
#pragma once

#include "mbgen/topology/resolved_model.hpp"

#include <nlohmann/json_fwd.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace mbgen {

class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<std::string> messages);
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
};

/// The bounds of what the readers accept (docs/topology.md, "Limits"): a model file is a
/// regular file of at most kMaxModelFileBytes, without NUL bytes, nested at most kMaxJsonDepth
/// deep. Anything beyond is refused with a message before parsing, in bounded time and memory.
constexpr long long kMaxModelFileBytes = 16LL * 1024 * 1024;
constexpr int kMaxJsonDepth = 64;
/// The largest organism a topology file may describe, and the most joints of a resolved model.
constexpr std::size_t kMaxModules = 1024;
constexpr std::size_t kMaxJoints = 1024;
/// The largest magnitude of any number in a model file (SI units: 1000 km, 10^6 kg, 10^6 N m):
/// far beyond any module, and small enough that every product the dynamics form of such
/// numbers (m r^2 summed over kMaxJoints bodies) stays finite, so that a file `check` accepts
/// is one every command can evaluate.
constexpr double kMaxMagnitude = 1e6;

/// Reads a topology file or a resolved-model file (recognised by its top-level `joints` array).
/// `path` is used for reading and, as given, in messages. Throws InputError.
ResolvedModel load_model_file(const std::string& path);

/// The text of a model file, within the bounds above. Throws InputError.
std::string read_model_file(const std::string& path);

/// Same, from text already in memory; `label` names the source in messages.
ResolvedModel load_model_text(const std::string& text, const std::string& label);

/// Parses model-file text as JSON within the bounds above (no NUL, depth, size; duplicate keys
/// and numbers beyond a double refused with their JSON path). Throws InputError.
nlohmann::json parse_model_json(const std::string& text, const std::string& label);

/// Resolves a parsed topology document (docs/topology.md).
ResolvedModel resolve_topology(const nlohmann::json& doc, const std::string& label);

/// Reads a parsed resolved-model document (docs/model-json.md).
ResolvedModel parse_resolved_model(const nlohmann::json& doc, const std::string& label);

/// The resolved model as JSON (docs/model-json.md). Members are unordered in nlohmann::json.
nlohmann::json to_json(const ResolvedModel& model);

/// The text of `mbgen describe --json`: the same JSON with its members in the order the format
/// lists them (name, gravity, base, joints; index, name, parent, type, axis, point, ...).
std::string to_json_text(const ResolvedModel& model, int indent = 2);

/// The JSON text of the built-in module library (backbone, scout), as shipped in runtime/modules.
const std::string& builtin_module_library_json();

}  // namespace mbgen
