// Topology files (docs/topology.md) -> the resolved model: module
// types (built-in library merged with the file's own), docking, base pose, locked modules
// lumped into their nearest moving ancestor, everything in world coordinates at q = 0.
#include "builtin_types.hpp"
#include "json_checks.hpp"
#include "mbgen/topology/model_io.hpp"
#include "mbgen/dynamics/tree/joint_spec.hpp"
#include "mbgen/spatial/rigid_motion.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace mbgen {
namespace {

using namespace json_checks;

// Two module centres closer than this coincide (the modules would overlap).
constexpr double kCoincidentCentres = 1e-9;
// |cos| of the angle between a dock's normal and up above which they are not perpendicular.
constexpr double kPerpendicularCos = 1e-6;
// Rotation-matrix entries below this are rounding noise of quarter turns (cos(pi/2) = 6e-17).
constexpr double kRotationNoise = 1e-15;
// A docking rotation this close to a multiple of 90 degrees is that multiple.
constexpr double kQuarterTurnSlack = 1e-9;

constexpr double kPi = 3.14159265358979323846;

const char* const kBuiltinLabel = "built-in module library";

struct Dock {
  std::string name;
  Vector3 position = Vector3::Zero();
  Matrix3 frame = Matrix3::Identity();   // columns x = normal, y = up x normal, z = up
};

// A module type's joint, in the module's frame.
using JointSpec = JointFields;

struct ModuleType {
  std::string name;
  bool builtin = false;
  double mass = 0.0;
  Vector3 com = Vector3::Zero();
  Matrix3 inertia = Matrix3::Zero();
  Vector3 size = Vector3::Zero();   // the outer box (ModuleInfo::size)
  JointSpec joint;
  std::vector<Dock> docks;   // front, rear, left, right first, then the others by name

  const Dock* dock(const std::string& dock_name) const {
    for (const Dock& d : docks)
      if (d.name == dock_name) return &d;
    return nullptr;
  }
  std::vector<std::string> dock_names() const {
    std::vector<std::string> names;
    for (const Dock& d : docks) names.push_back(d.name);
    return names;
  }
  std::string dock_list() const {
    return docks.empty() ? std::string("it has no docks") : "its docks are " + join(dock_names());
  }
};

int dock_rank(const std::string& name) {
  static const char* const order[] = {"front", "rear", "left", "right"};
  for (int i = 0; i < 4; ++i)
    if (name == order[i]) return i;
  return 4;
}

void snap_rotation_noise(Matrix3& R) {
  for (int i = 0; i < 9; ++i)
    if (std::abs(R.data()[i]) < kRotationNoise) R.data()[i] = 0.0;
}

Matrix3 rot_x(double angle) {
  Matrix3 R;
  const double c = std::cos(angle), s = std::sin(angle);
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
Matrix3 rot_y(double angle) {
  Matrix3 R;
  const double c = std::cos(angle), s = std::sin(angle);
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
Matrix3 rot_z(double angle) {
  Matrix3 R;
  const double c = std::cos(angle), s = std::sin(angle);
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

/// Distance (in quarter turns) of `degrees` from the nearest multiple of 90, and that multiple
/// modulo 4.
std::pair<double, int> quarter_turns(double degrees) {
  const double turns = std::fmod(degrees, 360.0) / 90.0;   // in (-4, 4), fmod is exact
  const double nearest = std::round(turns);
  const int k = ((static_cast<int>(nearest) % 4) + 4) % 4;
  return {std::abs(turns - nearest) * 90.0, k};
}

/// R_x(degrees), exact for multiples of 90 degrees.
Matrix3 rot_x_degrees(double degrees) {
  const auto [off, k] = quarter_turns(degrees);
  if (off <= kQuarterTurnSlack) {
    static const double c[4] = {1, 0, -1, 0}, s[4] = {0, 1, 0, -1};
    Matrix3 R;
    R << 1, 0, 0, 0, c[k], -s[k], 0, s[k], c[k];
    return R;
  }
  Matrix3 R = rot_x(degrees * kPi / 180.0);
  snap_rotation_noise(R);
  return R;
}

RigidMotion inverse_motion(const RigidMotion& X) {
  return {X.R.transpose(), -X.R.transpose() * X.p};
}

std::optional<Matrix3> read_inertia(const Json& value, const std::string& path,
                                    std::optional<double> mass, Diagnostics& diag) {
  if (value.is_object()) {
    check_keys(value, path, {"box"}, "an inertia given as a uniform box", diag);
    if (!has(value, "box")) {
      diag.error(key_path(path, "box"), "missing; give the box size as \"box\": [sx, sy, sz] "
                                        "or the inertia as a 3x3 array");
      return std::nullopt;
    }
    const std::string box_path = key_path(path, "box");
    const auto size = read_vector3(value["box"], box_path, diag);
    if (!size) return std::nullopt;
    for (int i = 0; i < 3; ++i) {
      if ((*size)[i] < 0.0) {
        diag.error(index_path(box_path, static_cast<std::size_t>(i)),
                   "a box size must not be negative, got " + show((*size)[i]) + " m");
        return std::nullopt;
      }
    }
    if (!mass) return std::nullopt;   // already reported
    const Vector3 sq = size->cwiseProduct(*size);
    return Vector3(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()).asDiagonal() *
           (*mass / 12.0);
  }
  if (!value.is_array()) {
    diag.error(path, "expected a 3x3 array of numbers or {\"box\": [sx, sy, sz]}, got " +
                         show(value));
    return std::nullopt;
  }
  const auto m = read_matrix3(value, path, diag);
  if (!m) return std::nullopt;
  return check_inertia(*m, path, diag);
}

// The module's outer box, for geometry (exports, contact): the size of an inertia given as
// {"box": [sx, sy, sz]}; else the uniform box of the same mass whose moments are the inertia's
// diagonal, sx^2 = 6 (Iyy + Izz - Ixx) / m (docs/topology.md); none (zero) for a massless type.
Vector3 outer_box(const Json& inertia_value, const Matrix3& inertia, double mass) {
  if (inertia_value.is_object()) {
    const Json& box = inertia_value["box"];
    return Vector3(box[0].get<double>(), box[1].get<double>(), box[2].get<double>());
  }
  if (!(mass > 0.0)) return Vector3::Zero();
  const Vector3 d = inertia.diagonal();
  const Vector3 squares = 6.0 / mass * Vector3(d.y() + d.z() - d.x(), d.x() + d.z() - d.y(),
                                               d.x() + d.y() - d.z());
  return squares.cwiseMax(0.0).cwiseSqrt();
}

std::optional<JointSpec> read_joint(const Json& value, const std::string& path,
                                    Diagnostics& diag) {
  if (!value.is_object()) {
    diag.error(path, "expected an object (the module's joint), got " + show(value));
    return std::nullopt;
  }
  const std::size_t before = diag.count();
  check_keys(value, path, {"type", "axis", "point", "limits", "mechanical_limits", "effort"},
             "a joint", diag);
  JointSpec joint;
  if (!has(value, "type"))
    diag.error(key_path(path, "type"), "missing; \"revolute\" or \"prismatic\"");
  if (!has(value, "axis"))
    diag.error(key_path(path, "axis"), "missing; the joint axis in the module's frame");
  read_joint_fields(value, path, joint, diag);
  if (diag.count() != before) return std::nullopt;
  return joint;
}

std::optional<Dock> read_dock(const std::string& name, const Json& value,
                              const std::string& path, Diagnostics& diag) {
  if (!value.is_object()) {
    diag.error(path, "expected an object {\"position\", \"normal\", \"up\"} (a dock), got " +
                         show(value));
    return std::nullopt;
  }
  const std::size_t before = diag.count();
  check_keys(value, path, {"position", "normal", "up"}, "a dock", diag);
  // Plain values and flags rather than optionals (GCC warns falsely on optional<Vector3>).
  Vector3 position = Vector3::Zero(), normal = Vector3::UnitX(), up = Vector3::UnitZ();
  bool good = true;
  const auto need = [&](const char* key, const char* what) {
    if (has(value, key)) return true;
    diag.error(key_path(path, key), std::string("missing; ") + what);
    good = false;
    return false;
  };
  const auto take = [&good](const std::optional<Vector3>& v, Vector3& out) {
    if (v)
      out = *v;
    else
      good = false;
  };
  if (need("position", "the dock's centre in the module's frame"))
    take(read_vector3(value["position"], key_path(path, "position"), diag), position);
  bool directions = true;
  if (need("normal", "the dock's outward normal")) {
    const auto v = read_direction(value["normal"], key_path(path, "normal"), "the dock normal",
                                  diag);
    take(v, normal);
    directions = directions && v.has_value();
  } else {
    directions = false;
  }
  if (need("up", "the dock's up vector, perpendicular to the normal")) {
    const auto v = read_direction(value["up"], key_path(path, "up"), "the dock's up vector",
                                  diag);
    take(v, up);
    directions = directions && v.has_value();
  } else {
    directions = false;
  }
  if (directions) {
    const double c = normal.dot(up);
    if (std::abs(c) > kPerpendicularCos) {
      diag.error(key_path(path, "up"),
                 fmt::format("the up vector must be perpendicular to the normal {}, but they "
                             "are {:.4g} degrees apart",
                             show(normal), std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi));
    }
  }
  if (diag.count() != before || !good) return std::nullopt;
  Dock dock;
  dock.name = name;
  dock.position = position;
  const Vector3 z = (up - up.dot(normal) * normal).normalized();
  dock.frame.col(0) = normal;
  dock.frame.col(1) = z.cross(normal);
  dock.frame.col(2) = z;
  return dock;
}

std::optional<ModuleType> read_module_type(const std::string& name, const Json& value,
                                           const std::string& path, bool builtin,
                                           Diagnostics& diag) {
  if (!value.is_object()) {
    diag.error(path, "expected an object (a module type), got " + show(value));
    return std::nullopt;
  }
  const std::size_t before = diag.count();
  check_keys(value, path, {"mass", "com", "inertia", "joint", "docks"}, "a module type", diag);
  ModuleType type;
  type.name = name;
  type.builtin = builtin;
  std::optional<double> mass;
  if (!has(value, "mass"))
    diag.error(key_path(path, "mass"), "missing; the module's mass in kg");
  else
    mass = read_nonnegative(value["mass"], key_path(path, "mass"), "kg", diag);
  if (mass) type.mass = *mass;
  if (has(value, "com")) {
    if (const auto com = read_vector3(value["com"], key_path(path, "com"), diag)) type.com = *com;
  }
  if (!has(value, "inertia")) {
    diag.error(key_path(path, "inertia"),
               "missing; a 3x3 inertia about the centre of mass or {\"box\": [sx, sy, sz]}");
  } else if (const auto inertia =
                 read_inertia(value["inertia"], key_path(path, "inertia"), mass, diag)) {
    type.inertia = *inertia;
    type.size = outer_box(value["inertia"], *inertia, type.mass);
  }
  if (!has(value, "joint")) {
    diag.error(key_path(path, "joint"), "missing; every module type has one joint");
  } else if (const auto joint = read_joint(value["joint"], key_path(path, "joint"), diag)) {
    type.joint = *joint;
  }
  const std::string docks_path = key_path(path, "docks");
  if (!has(value, "docks")) {
    diag.error(docks_path, "missing; a map of dock name to {\"position\", \"normal\", \"up\"}");
  } else if (!value["docks"].is_object()) {
    diag.error(docks_path, "expected an object mapping dock names to docks, got " +
                               show(value["docks"]));
  } else {
    for (auto it = value["docks"].begin(); it != value["docks"].end(); ++it) {
      if (const auto dock = read_dock(it.key(), it.value(), key_path(docks_path, it.key()), diag))
        type.docks.push_back(*dock);
    }
    std::sort(type.docks.begin(), type.docks.end(), [](const Dock& a, const Dock& b) {
      const int ra = dock_rank(a.name), rb = dock_rank(b.name);
      return ra != rb ? ra < rb : a.name < b.name;
    });
  }
  if (diag.count() != before) return std::nullopt;
  return type;
}

/// Merges `patch` into `target`: objects key by key (recursively), anything else replaced.
void merge_into(Json& target, const Json& patch) {
  for (auto it = patch.begin(); it != patch.end(); ++it) {
    auto found = target.find(it.key());
    if (found != target.end() && found->is_object() && it->is_object())
      merge_into(*found, *it);
    else
      target[it.key()] = *it;
  }
}

struct Library {
  std::map<std::string, Json> definitions;
  std::map<std::string, ModuleType> types;
};

Library read_library() {
  Diagnostics diag(kBuiltinLabel);
  Library library;
  Json doc;
  try {
    doc = Json::parse(builtin_module_library_json());
  } catch (const Json::exception& e) {
    diag.error("", std::string("not valid JSON: ") + e.what());
    diag.throw_if_any();
  }
  check_keys(doc, "", {"module_types"}, "the module library", diag);
  if (!has(doc, "module_types") || !doc["module_types"].is_object()) {
    diag.error("module_types", "missing or not an object");
    diag.throw_if_any();
  }
  for (auto it = doc["module_types"].begin(); it != doc["module_types"].end(); ++it) {
    const std::string path = key_path("module_types", it.key());
    if (auto type = read_module_type(it.key(), it.value(), path, true, diag)) {
      library.definitions[it.key()] = it.value();
      library.types[it.key()] = *type;
    }
  }
  diag.throw_if_any();
  return library;
}

const Library& builtin_library() {
  static const Library library = read_library();
  return library;
}

struct ModuleEntry {
  bool usable = false;
  std::string id;
  std::string type_name;
  const ModuleType* type = nullptr;
  std::optional<std::string> parent_id;
  std::optional<std::string> parent_dock_key;
  std::optional<std::string> dock_key;
  std::optional<double> rotation_key;
  bool locked = false;
  int parent = -1;                 // index in modules
  std::string parent_dock;
  std::string dock;
  double rotation = 0.0;
};

std::string listed(const std::vector<std::string>& names) {
  constexpr std::size_t kMax = 12;
  if (names.size() <= kMax) return join(names);
  std::vector<std::string> head(names.begin(), names.begin() + kMax);
  return join(head) + ", ... (" + std::to_string(names.size()) + " in all)";
}

// ---- Resolving: the phases of resolve(), in order. -------------------------------------------

// The module types a file can use: the built-in library, then the file's additions and
// overrides. A type whose definition has errors is left out and remembered as broken, so that
// its users get no second error.
struct TypeTable {
  std::map<std::string, ModuleType> types;
  std::set<std::string> broken;
  std::vector<std::string> names;   // of `types`, sorted
};

// One entry of the file's "module_types": a new type, or fields that override a built-in one.
std::optional<ModuleType> read_file_type(const std::string& name, const Json& value,
                                         const Library& library, Diagnostics& diag) {
  const std::string path = key_path("module_types", name);
  const auto builtin = library.definitions.find(name);
  if (builtin == library.definitions.end())
    return read_module_type(name, value, path, false, diag);
  if (!value.is_object()) {
    diag.error(path, "expected an object (fields that override the built-in type " +
                         quote(name) + "), got " + show(value));
    return std::nullopt;
  }
  Json merged = builtin->second;
  merge_into(merged, value);
  return read_module_type(name, merged, path, true, diag);
}

TypeTable read_types(const Json& doc, Diagnostics& diag) {
  const Library& library = builtin_library();
  TypeTable table;
  table.types = library.types;
  if (has(doc, "module_types")) {
    const Json& defs = doc["module_types"];
    if (!defs.is_object()) {
      diag.error("module_types", "expected an object mapping type names to module types, got " +
                                     show(defs));
    } else {
      for (auto it = defs.begin(); it != defs.end(); ++it) {
        if (auto type = read_file_type(it.key(), *it, library, diag)) {
          table.types[it.key()] = *type;
        } else {
          table.types.erase(it.key());
          table.broken.insert(it.key());
        }
      }
    }
  }
  for (const auto& [name, type] : table.types) table.names.push_back(name);
  return table;
}

// The base: which module it is and its pose in the world.
struct Base {
  std::optional<std::string> id;
  Vector3 position = Vector3::Zero();
  Matrix3 rotation = Matrix3::Identity();
};

Base read_base(const Json& doc, Diagnostics& diag) {
  Base out;
  if (!has(doc, "base")) {
    diag.error("base", "missing; name the base module, e.g. \"base\": {\"module\": \"m0\"}");
    return out;
  }
  if (!doc["base"].is_object()) {
    diag.error("base", "expected an object {\"module\", \"position\", \"rpy\"}, got " +
                           show(doc["base"]));
    return out;
  }
  const Json& base = doc["base"];
  check_keys(base, "base", {"module", "position", "rpy"}, "the base", diag);
  if (!has(base, "module"))
    diag.error("base.module", "missing; the id of the base module");
  else
    out.id = read_string(base["module"], "base.module", diag);
  if (has(base, "position")) {
    if (const auto p = read_vector3(base["position"], "base.position", diag)) out.position = *p;
  }
  if (has(base, "rpy")) {
    if (const auto rpy = read_vector3(base["rpy"], "base.rpy", diag)) {
      out.rotation = rot_z(rpy->z()) * rot_y(rpy->y()) * rot_x(rpy->x());
      snap_rotation_noise(out.rotation);
    }
  }
  return out;
}

// The file's "modules", one entry each, and their ids.
struct ModuleList {
  std::vector<ModuleEntry> entries;
  std::map<std::string, int> index_of;   // id -> index in entries (the first with that id)
  std::vector<std::string> ids;          // in file order, each once
};

// modules[i].id: present, a non-empty string, unique.
void read_module_id(const Json& m, std::size_t i, ModuleList& list, Diagnostics& diag) {
  const std::string path = key_path(index_path("modules", i), "id");
  std::optional<std::string> id;
  if (!has(m, "id")) {
    diag.error(path, "missing; every module has a unique id");
  } else {
    id = read_name(m["id"], path, diag);
  }
  if (!id) return;
  list.entries[i].id = *id;
  const auto [it, inserted] = list.index_of.emplace(*id, static_cast<int>(i));
  if (!inserted) {
    diag.error(path, "duplicate id " + quote(*id) + " (modules[" + std::to_string(it->second) +
                         "] has it already)");
  } else {
    list.ids.push_back(*id);
  }
}

// First pass over modules[i]: its fields, each checked on its own.
void read_module(const Json& m, std::size_t i, ModuleList& list, Diagnostics& diag) {
  const std::string path = index_path("modules", i);
  ModuleEntry& e = list.entries[i];
  if (!m.is_object()) {
    diag.error(path, "expected an object (a module), got " + show(m));
    return;
  }
  const std::size_t before = diag.count();
  check_keys(m, path, {"id", "type", "parent", "parent_dock", "dock", "rotation", "locked"},
             "a module", diag);
  read_module_id(m, i, list, diag);
  if (!has(m, "type")) {
    diag.error(key_path(path, "type"), "missing; the module type, e.g. \"backbone\"");
  } else if (const auto t = read_string(m["type"], key_path(path, "type"), diag)) {
    e.type_name = *t;
  }
  if (has(m, "parent")) e.parent_id = read_string(m["parent"], key_path(path, "parent"), diag);
  if (has(m, "parent_dock"))
    e.parent_dock_key = read_string(m["parent_dock"], key_path(path, "parent_dock"), diag);
  if (has(m, "dock")) e.dock_key = read_string(m["dock"], key_path(path, "dock"), diag);
  if (has(m, "rotation"))
    e.rotation_key = read_number(m["rotation"], key_path(path, "rotation"), diag);
  if (has(m, "locked")) {
    if (const auto locked = read_bool(m["locked"], key_path(path, "locked"), diag))
      e.locked = *locked;
  }
  e.usable = diag.count() == before;
}

ModuleList read_modules(const Json& doc, Diagnostics& diag) {
  ModuleList list;
  if (!has(doc, "modules")) {
    diag.error("modules", "missing; the list of modules");
  } else if (!doc["modules"].is_array()) {
    diag.error("modules", "expected an array of modules, got " + show(doc["modules"]));
  } else if (doc["modules"].empty()) {
    diag.error("modules", "must list at least one module");
  } else {
    const Json& modules = doc["modules"];
    list.entries.resize(modules.size());
    for (std::size_t i = 0; i < modules.size(); ++i) read_module(modules[i], i, list, diag);
  }
  return list;
}

// Second pass, the module's type: known, or an error (unless its definition already had one).
void link_type(ModuleEntry& e, const std::string& path, const TypeTable& types,
               Diagnostics& diag) {
  const auto type = types.types.find(e.type_name);
  if (type != types.types.end()) {
    e.type = &type->second;
    return;
  }
  e.usable = false;
  if (types.broken.count(e.type_name) == 0) {
    diag.error(key_path(path, "type"), "unknown module type " + quote(e.type_name) +
                                           did_you_mean(e.type_name, types.names) +
                                           "; the known types are " + join(types.names));
  }
}

// The base module docks to nothing: no parent, no docking keys.
void check_base_module(ModuleEntry& e, const std::string& path, Diagnostics& diag) {
  const auto quoted_id = quote(e.id);
  if (e.parent_id) {
    diag.error(key_path(path, "parent"),
               "module " + quoted_id + " is the base (base.module), so it has no parent; "
               "the base's joint connects it to the world");
  }
  const std::pair<const char*, bool> docking[] = {
      {"parent_dock", e.parent_dock_key.has_value()},
      {"dock", e.dock_key.has_value()},
      {"rotation", e.rotation_key.has_value()}};
  for (const auto& [key, given] : docking) {
    if (given) {
      diag.error(key_path(path, key), std::string("the base module ") + quoted_id +
                                          " does not dock to a parent, so it takes no \"" +
                                          key + "\"");
    }
  }
  e.usable = e.usable && !e.parent_id;
}

// Any other module: its parent exists and comes before it. Sets e.parent; false if not.
bool link_parent(ModuleEntry& e, std::size_t i, const ModuleList& list, const Base& base,
                 bool base_known, Diagnostics& diag) {
  const std::string path = index_path("modules", i);
  const auto quoted_id = quote(e.id);
  if (!e.parent_id) {
    if (base_known) {
      diag.error(path, "module " + quoted_id + " has no parent, but the base is " +
                           quote(*base.id) + ": a second base; every module except the base "
                           "names a parent");
    }
    return false;
  }
  const auto parent = list.index_of.find(*e.parent_id);
  if (parent == list.index_of.end()) {
    diag.error(key_path(path, "parent"), "no module has id " + quote(*e.parent_id) +
                                             did_you_mean(*e.parent_id, list.ids));
    return false;
  }
  if (parent->second == static_cast<int>(i)) {
    diag.error(key_path(path, "parent"), "module " + quoted_id + " cannot be its own parent");
    return false;
  }
  if (parent->second > static_cast<int>(i)) {
    diag.error(key_path(path, "parent"),
               "module " + quote(*e.parent_id) + " is listed after " + quoted_id + " (it is " +
                   index_path("modules", static_cast<std::size_t>(parent->second)) +
                   "); a parent must come before its children in \"modules\"");
    return false;
  }
  e.parent = parent->second;
  return true;
}

// The docking: the parent's dock and the module's own exist, and the rotation suits the docks.
void check_docking(ModuleEntry& e, const std::string& path, const ModuleEntry& p,
                   Diagnostics& diag) {
  const ModuleType* parent_type = p.usable ? p.type : nullptr;
  const auto quoted_id = quote(e.id);
  const std::string quoted_parent = quote(p.id);
  if (!e.parent_dock_key) {
    diag.error(key_path(path, "parent_dock"),
               "missing; name the dock of " + quoted_parent + " that " + quoted_id +
                   " mates with" + (parent_type ? " (" + parent_type->dock_list() + ")" : ""));
    e.usable = false;
  } else {
    e.parent_dock = *e.parent_dock_key;
    if (parent_type && !parent_type->dock(e.parent_dock)) {
      diag.error(key_path(path, "parent_dock"),
                 "module " + quoted_parent + " has no dock " + quote(e.parent_dock) +
                     did_you_mean(e.parent_dock, parent_type->dock_names()) + "; " +
                     parent_type->dock_list());
      e.usable = false;
    }
  }
  e.dock = e.dock_key.value_or("rear");
  if (e.type && !e.type->dock(e.dock)) {
    diag.error(key_path(path, "dock"),
               "module " + quoted_id + " (type " + quote(e.type->name) + ") has no dock " +
                   quote(e.dock) +
                   (e.dock_key ? did_you_mean(e.dock, e.type->dock_names())
                               : std::string(" (the default mating dock)")) +
                   "; " + e.type->dock_list());
    e.usable = false;
  }
  e.rotation = e.rotation_key.value_or(0.0);
  const ModuleType* square = (e.type && e.type->builtin) ? e.type
                             : (parent_type && parent_type->builtin) ? parent_type : nullptr;
  if (square && quarter_turns(e.rotation).first > kQuarterTurnSlack) {
    diag.error(key_path(path, "rotation"),
               "the built-in module type " + quote(square->name) +
                   " docks only at multiples of 90 degrees (its docks are square), got " +
                   show(e.rotation));
    e.usable = false;
  }
}

// Who uses each dock of each module (dock name -> how), for the error that names the first.
using DockUsers = std::vector<std::map<std::string, std::string>>;

// Each dock mates once: with the module's own parent, or with one child.
void claim_docks(ModuleEntry& e, std::size_t i, const std::string& path, const ModuleEntry& p,
                 DockUsers& dock_users, Diagnostics& diag) {
  const ModuleType* parent_type = p.usable ? p.type : nullptr;
  const auto quoted_id = quote(e.id);
  const std::string quoted_parent = quote(p.id);
  if (parent_type && parent_type->dock(e.parent_dock)) {
    auto& users = dock_users[static_cast<std::size_t>(e.parent)];
    const auto used = users.find(e.parent_dock);
    if (used != users.end()) {
      diag.error(key_path(path, "parent_dock"),
                 "dock " + quote(e.parent_dock) + " of module " + quoted_parent +
                     " is already taken: " + used->second);
      e.usable = false;
    } else {
      users[e.parent_dock] = "module " + quoted_id + " (" + path + ") docks to it";
    }
  }
  if (e.type && e.type->dock(e.dock)) {
    dock_users[i][e.dock] = quoted_id + " mates with its own parent " + quoted_parent +
                            " through it";
  }
}

// Second pass over the modules: types, parents, docks. A module with an error, or whose parent
// has one, is unusable (and gets no further errors that would follow from the first).
void link_modules(ModuleList& list, const TypeTable& types, const Base& base, bool base_known,
                  Diagnostics& diag) {
  DockUsers dock_users(list.entries.size());
  for (std::size_t i = 0; i < list.entries.size(); ++i) {
    ModuleEntry& e = list.entries[i];
    if (!e.usable) continue;
    const std::string path = index_path("modules", i);
    link_type(e, path, types, diag);
    if (base.id && e.id == *base.id) {
      check_base_module(e, path, diag);
      continue;
    }
    if (!link_parent(e, i, list, base, base_known, diag)) {
      e.usable = false;
      continue;
    }
    const ModuleEntry& p = list.entries[static_cast<std::size_t>(e.parent)];
    check_docking(e, path, p, diag);
    claim_docks(e, i, path, p, dock_users, diag);
    if (!p.usable) e.usable = false;
  }
}

// Poses at q = 0, parents first: T_world<-childdock = T_world<-parentdock R_x(rot) R_z(pi)
// and T_world<-child = T_world<-childdock inverse(T_child<-childdock).
std::vector<RigidMotion> poses_at_zero(const std::vector<ModuleEntry>& entries,
                                       const Base& base) {
  std::vector<RigidMotion> pose(entries.size());
  const Matrix3 half_turn_z = Vector3(-1.0, -1.0, 1.0).asDiagonal();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ModuleEntry& e = entries[i];
    if (e.parent < 0) {
      pose[i] = {base.rotation, base.position};
      continue;
    }
    const ModuleEntry& p = entries[static_cast<std::size_t>(e.parent)];
    const Dock* parent_dock = p.type->dock(e.parent_dock);
    const Dock* own_dock = e.type->dock(e.dock);
    // The child's pose relative to its parent first, so that a straight chain steps by exactly
    // one edge (0.05 + 0.05) rather than accumulating the two half steps in world coordinates.
    const RigidMotion parent_child = RigidMotion{parent_dock->frame, parent_dock->position} *
                                     RigidMotion{rot_x_degrees(e.rotation) * half_turn_z,
                                                 Vector3::Zero()} *
                                     inverse_motion(RigidMotion{own_dock->frame,
                                                                own_dock->position});
    pose[i] = pose[static_cast<std::size_t>(e.parent)] * parent_child;
  }
  return pose;
}

// Two modules may not sit in the same place.
void check_overlaps(const std::vector<ModuleEntry>& entries,
                    const std::vector<RigidMotion>& pose, Diagnostics& diag) {
  for (std::size_t j = 1; j < entries.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if ((pose[i].p - pose[j].p).norm() < kCoincidentCentres) {
        diag.error(index_path("modules", j),
                   "module " + quote(entries[j].id) + " would overlap module " +
                       quote(entries[i].id) + " (" + index_path("modules", i) +
                       "): their centres coincide at q = 0, at " + show(pose[j].p));
        break;
      }
    }
  }
}

// Joints in the order of modules, skipping locked ones, and the model's module table. Returns
// the body (joint index, -1 for the fixed base body) that each module's mass goes to.
std::vector<int> add_joints(const std::vector<ModuleEntry>& entries,
                            const std::vector<RigidMotion>& pose, ResolvedModel& model) {
  const std::size_t n = entries.size();
  std::vector<int> body_of(n, -1);
  model.modules.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ModuleEntry& e = entries[i];
    const ModuleType& type = *e.type;
    const int parent_body = e.parent < 0 ? -1 : body_of[static_cast<std::size_t>(e.parent)];
    ModuleInfo& info = model.modules[i];
    info.id = e.id;
    info.type = e.type_name;
    if (e.parent >= 0) {
      info.parent = entries[static_cast<std::size_t>(e.parent)].id;
      info.parent_dock = e.parent_dock;
      info.dock = e.dock;
      info.rotation_deg = e.rotation;
    }
    info.locked = e.locked;
    info.pose = pose[i].matrix();
    info.mass = type.mass;
    info.com = type.com;
    info.inertia = type.inertia;
    info.size = type.size;
    if (e.locked) {
      body_of[i] = parent_body;
    } else {
      ResolvedJoint joint;
      joint.index = model.nv();
      joint.name = e.id;
      joint.parent = parent_body;
      joint.type = type.joint.type;
      joint.axis = pose[i].R * type.joint.axis;
      joint.point = pose[i].R * type.joint.point + pose[i].p;
      joint.limits = type.joint.limits;
      joint.mechanical_limits = type.joint.mechanical_limits;
      joint.effort = type.joint.effort;
      body_of[i] = joint.index;
      info.joint = joint.index;
      model.joints.push_back(joint);
    }
    info.body_joint = body_of[i];
  }
  return body_of;
}

// Lumping, for every joint's body and for the modules fixed to the world (ResolvedModel::
// fixed_body): total mass, centre of mass, then inertias moved to it (parallel-axis theorem).
void lump_bodies(const std::vector<ModuleEntry>& entries, const std::vector<RigidMotion>& pose,
                 const std::vector<int>& body_of, ResolvedModel& model) {
  const std::size_t n = entries.size();
  auto body = [&](int b) -> BodyInertia& {
    return b < 0 ? model.fixed_body : model.joints[static_cast<std::size_t>(b)].body;
  };
  std::vector<Vector3> first_moment(model.joints.size() + 1, Vector3::Zero());
  std::vector<Vector3> com_world(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ModuleType& type = *entries[i].type;
    com_world[i] = pose[i].R * type.com + pose[i].p;
    body(body_of[i]).mass += type.mass;
    first_moment[static_cast<std::size_t>(body_of[i] + 1)] += type.mass * com_world[i];
  }
  for (int b = -1; b < model.nv(); ++b) {
    BodyInertia& lumped = body(b);
    if (lumped.mass > 0.0) {
      lumped.com = first_moment[static_cast<std::size_t>(b + 1)] / lumped.mass;
    } else if (b >= 0) {
      // Massless: any point will do; take the joint module's own centre of mass.
      for (std::size_t i = 0; i < n; ++i)
        if (model.modules[i].joint == b) lumped.com = com_world[i];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const ModuleType& type = *entries[i].type;
    BodyInertia& lumped = body(body_of[i]);
    const Vector3 d = com_world[i] - lumped.com;
    lumped.inertia += pose[i].R * type.inertia * pose[i].R.transpose() +
                      type.mass * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose());
  }
  for (int b = -1; b < model.nv(); ++b) {
    const Matrix3 I = body(b).inertia;
    body(b).inertia = 0.5 * (I + I.transpose());
  }
}

// The phases in order: the top level, the module types, the base, the modules' fields, then
// their links (types, parents, docks); every error of these is reported together. Then the
// poses at q = 0 and the overlap check, and last the joints and the lumped bodies.
ResolvedModel resolve(const Json& doc, const std::string& label) {
  Diagnostics diag(label);
  if (!doc.is_object()) {
    diag.error("", "expected a JSON object at the top level, got " + kind_of(doc));
    diag.throw_if_any();
  }
  check_keys(doc, "", {"name", "gravity", "base", "modules", "module_types"},
             "a topology file", diag);

  ResolvedModel model;
  read_name_and_gravity(doc, label, model, diag);
  const TypeTable types = read_types(doc, diag);
  const Base base = read_base(doc, diag);
  ModuleList modules = read_modules(doc, diag);
  const bool base_known = base.id && modules.index_of.count(*base.id) > 0;
  if (base.id && !base_known && !modules.entries.empty()) {
    diag.error("base.module", "no module has id " + quote(*base.id) +
                                  did_you_mean(*base.id, modules.ids) + "; the modules are " +
                                  listed(modules.ids));
  }
  link_modules(modules, types, base, base_known, diag);
  diag.throw_if_any();

  const std::vector<RigidMotion> pose = poses_at_zero(modules.entries, base);
  check_overlaps(modules.entries, pose, diag);
  diag.throw_if_any();

  const std::vector<int> body_of = add_joints(modules.entries, pose, model);
  lump_bodies(modules.entries, pose, body_of, model);
  return model;
}

}  // namespace

ResolvedModel resolve_topology(const nlohmann::json& doc, const std::string& label) {
  check_model_size(doc, "modules", kMaxModules, label);
  try {
    return resolve(doc, label);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // Every refusal above is an InputError; anything else is a bug, reported, not a crash.
    throw InputError({label + ": internal error while resolving the topology: " + e.what()});
  }
}

namespace {

// One built-in type in the freestanding table's form: the module-frame numbers as parsed.
descriptor::ModuleTypeSpec type_spec(const ModuleType& type) {
  const double inf = std::numeric_limits<double>::infinity();
  descriptor::ModuleTypeSpec s{};
  s.mass = type.mass;
  const Matrix3& I = type.inertia;
  const double inertia[6] = {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)};
  for (int k = 0; k < 6; ++k) s.inertia[k] = inertia[k];
  for (int k = 0; k < 3; ++k) {
    s.com[k] = type.com[k];
    s.axis[k] = type.joint.axis[k];
    s.point[k] = type.joint.point[k];
  }
  s.joint_type = type.joint.type == JointType::Revolute ? tree::kRevolute : tree::kPrismatic;
  s.lower = type.joint.limits ? (*type.joint.limits)[0] : -inf;
  s.upper = type.joint.limits ? (*type.joint.limits)[1] : inf;
  s.effort = type.joint.effort ? *type.joint.effort : inf;
  if (type.docks.size() > static_cast<std::size_t>(descriptor::kMaxDocks))
    throw std::logic_error("built-in type " + type.name + " has more docks than kMaxDocks");
  s.dock_count = static_cast<int>(type.docks.size());
  for (int d = 0; d < s.dock_count; ++d) {
    const Dock& dock = type.docks[static_cast<std::size_t>(d)];
    for (int k = 0; k < 3; ++k) s.docks[d].position[k] = dock.position[k];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s.docks[d].frame[3 * r + c] = dock.frame(r, c);
  }
  return s;
}

}  // namespace

int quarter_turn_count(double degrees) { return quarter_turns(degrees).second; }

const std::vector<BuiltinTypeEntry>& builtin_type_entries() {
  static const std::vector<BuiltinTypeEntry> entries = [] {
    std::vector<BuiltinTypeEntry> out;
    for (const auto& [name, type] : builtin_library().types)   // a std::map: sorted by name
      out.push_back({name, type.dock_names(), type_spec(type)});
    for (BuiltinTypeEntry& e : out) e.spec.name = e.name.c_str();
    return out;
  }();
  return entries;
}

}  // namespace mbgen
