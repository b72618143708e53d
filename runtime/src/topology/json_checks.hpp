// Checked reading of JSON values for the topology and resolved-model readers: every refusal is
// collected as "label: path: message" so that one run reports every independent mistake.
// Private to runtime/src/topology.
#pragma once

#include "mbgen/topology/model_io.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace mbgen::json_checks {

using Json = nlohmann::json;

// A vector shorter than this is "zero" (an axis, a dock normal or up).
constexpr double kZeroLength = 1e-12;
// Relative tolerance of the inertia checks (symmetry, PSD, triangle inequality).
constexpr double kInertiaTolerance = 1e-9;

/// Collects refusals; each message is one line "label: path: text" (or "label: text").
class Diagnostics {
 public:
  explicit Diagnostics(std::string label) : label_(std::move(label)) {}
  void error(const std::string& path, const std::string& text);
  bool ok() const { return messages_.empty(); }
  std::size_t count() const { return messages_.size(); }
  const std::string& label() const { return label_; }
  /// Throws InputError with every message collected so far, if any.
  void throw_if_any() const;

 private:
  std::string label_;
  std::vector<std::string> messages_;
};

/// A name as is when it is plain printable ASCII without . [ ] , " \\ or space, else quoted.
std::string name_text(const std::string& name);
/// "a.b" (or "b" at the top level) and "a[3]"; an unusual key is quoted: a."my key".
std::string key_path(const std::string& path, const std::string& key);
std::string index_path(const std::string& path, std::size_t index);

/// A string in double quotes with JSON escapes, so a message always stays on one line.
std::string quote(const std::string& text);
/// "a string", "an array", ... for "expected X, got Y".
std::string kind_of(const Json& value);
/// The value itself when short (a number, a quoted string), else its kind.
std::string show(const Json& value);
/// A number as the shortest text that reads back to the same double.
std::string show(double value);
std::string show(const Eigen::Vector3d& v);
/// "a, b, c", each through name_text.
std::string join(const std::vector<std::string>& words, const std::string& separator = ", ");
/// ` (did you mean "x"?)` for a close candidate (edit distance <= 2), else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

/// Refuses every key of `object` not in `allowed`; `what` names the object ("a module").
void check_keys(const Json& object, const std::string& path,
                const std::vector<std::string>& allowed, const std::string& what,
                Diagnostics& diag);

/// True if `object` (an object) has `key`.
bool has(const Json& object, const std::string& key);

// Readers: each returns nullopt after reporting why the value cannot be used.
std::optional<double> read_number(const Json& value, const std::string& path, Diagnostics& diag);
std::optional<long long> read_integer(const Json& value, const std::string& path,
                                      Diagnostics& diag);
std::optional<std::string> read_string(const Json& value, const std::string& path,
                                       Diagnostics& diag);
std::optional<bool> read_bool(const Json& value, const std::string& path, Diagnostics& diag);
std::optional<Eigen::Vector3d> read_vector3(const Json& value, const std::string& path,
                                            Diagnostics& diag);
/// A non-zero direction, returned normalised (kept as written when already unit to rounding).
std::optional<Eigen::Vector3d> read_direction(const Json& value, const std::string& path,
                                              const std::string& what, Diagnostics& diag);
/// [lo, hi] with lo <= hi.
std::optional<std::array<double, 2>> read_interval(const Json& value, const std::string& path,
                                                   Diagnostics& diag);
/// A 3x3 array of numbers (rows).
std::optional<Eigen::Matrix3d> read_matrix3(const Json& value, const std::string& path,
                                            Diagnostics& diag);
/// A number >= 0 (mass, effort, box size), `unit` for the message.
std::optional<double> read_nonnegative(const Json& value, const std::string& path,
                                       const std::string& unit, Diagnostics& diag);

/// Checks an inertia tensor about the centre of mass: symmetric, positive semi-definite, and
/// its principal moments satisfy the triangle inequality. Returns it unchanged.
std::optional<Eigen::Matrix3d> check_inertia(const Eigen::Matrix3d& inertia,
                                             const std::string& path, Diagnostics& diag);

/// Checks `limits` (software) inside `mechanical` when both are given.
void check_limits_inside(const std::array<double, 2>& limits,
                         const std::array<double, 2>& mechanical, const std::string& path,
                         Diagnostics& diag);

/// The members a joint has in a module type and in a resolved model alike.
struct JointFields {
  JointType type = JointType::Revolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::optional<std::array<double, 2>> limits;
  std::optional<std::array<double, 2>> mechanical_limits;
  std::optional<double> effort;
};

/// Reads type, axis, point, limits, mechanical_limits and effort where `value` (a joint object
/// at `path`) has them. A revolute joint without a point is refused; a missing type or axis is
/// left to the caller, whose formats word that differently.
void read_joint_fields(const Json& value, const std::string& path, JointFields& joint,
                       Diagnostics& diag);

/// The longest name or id a model file may give (bytes).
constexpr std::size_t kMaxNameLength = 64;

/// A name or an id: a non-empty string of at most kMaxNameLength bytes without control
/// characters (names become file names, identifiers, CSV columns and one-line messages).
std::optional<std::string> read_name(const Json& value, const std::string& path,
                                     Diagnostics& diag);

/// The file's stem ("snake" for "dir/snake.json"), the default model name.
std::string stem_of(const std::string& label);

/// The members a topology file and a resolved model share at the top: `name` (default: the
/// file's stem; must not be empty) and `gravity`, read into `model` where `doc` has them.
void read_name_and_gravity(const Json& doc, const std::string& label, ResolvedModel& model,
                           Diagnostics& diag);

/// Refuses a document whose `key` array ("modules" of a topology, "joints" of a resolved model)
/// has more than `limit` entries, before anything is resolved: the readers' work grows faster
/// than linearly with the size, and no organism comes near the limit (docs/topology.md, Limits).
void check_model_size(const Json& doc, const char* key, std::size_t limit,
                      const std::string& label);

}  // namespace mbgen::json_checks
