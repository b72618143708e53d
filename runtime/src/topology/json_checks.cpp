#include "json_checks.hpp"

#include "mbgen/support/edit_distance.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

namespace mbgen::json_checks {

void Diagnostics::error(const std::string& path, const std::string& text) {
  if (path.empty())
    messages_.push_back(label_ + ": " + text);
  else
    messages_.push_back(label_ + ": " + path + ": " + text);
}

void Diagnostics::throw_if_any() const {
  if (!messages_.empty()) throw InputError(messages_);
}

std::string name_text(const std::string& name) {
  bool plain = !name.empty();
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    plain = plain && u > 0x20 && u < 0x7f && std::string(".[],\"\\").find(c) == std::string::npos;
  }
  return plain ? name : quote(name);
}

std::string key_path(const std::string& path, const std::string& key) {
  return path.empty() ? name_text(key) : path + "." + name_text(key);
}

std::string index_path(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

std::string quote(const std::string& text) {
  // dump() escapes control characters; `replace` keeps invalid UTF-8 from throwing.
  return Json(text).dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string kind_of(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::object: return "an object";
    case Json::value_t::array: return "an array";
    case Json::value_t::string: return "a string";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "a number";
    default: return "a binary value";
  }
}

std::string show(double value) { return fmt::format("{}", value); }

std::string show(const Eigen::Vector3d& v) {
  return "[" + show(v.x()) + ", " + show(v.y()) + ", " + show(v.z()) + "]";
}

std::string show(const Json& value) {
  if (value.is_string()) {
    const std::string& s = value.get_ref<const std::string&>();
    if (s.size() <= 40) return "the string " + quote(s);
    return "a string";
  }
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number()) return show(value.get<double>());
  if (value.is_null()) return "null";
  if (value.is_array()) return "an array of " + std::to_string(value.size()) + " elements";
  return kind_of(value);
}

std::string join(const std::vector<std::string>& words, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i > 0) out += separator;
    out += name_text(words[i]);
  }
  return out;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::size_t best = 3;
  const std::string* match = nullptr;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best && d < std::max<std::size_t>(c.size(), 2)) {
      best = d;
      match = &c;
    }
  }
  return match ? " (did you mean " + quote(*match) + "?)" : "";
}

bool has(const Json& object, const std::string& key) {
  return object.is_object() && object.find(key) != object.end();
}

void check_keys(const Json& object, const std::string& path,
                const std::vector<std::string>& allowed, const std::string& what,
                Diagnostics& diag) {
  if (!object.is_object()) return;
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) != allowed.end()) continue;
    diag.error(key_path(path, it.key()), "unknown key" + did_you_mean(it.key(), allowed) +
                                             "; " + what + " takes " + join(allowed));
  }
}

std::optional<double> read_number(const Json& value, const std::string& path,
                                  Diagnostics& diag) {
  if (!value.is_number()) {
    diag.error(path, "expected a number, got " + show(value));
    return std::nullopt;
  }
  const double x = value.get<double>();
  if (!std::isfinite(x)) {
    diag.error(path, "not a finite number (" + show(x) + ")");
    return std::nullopt;
  }
  if (std::abs(x) > kMaxMagnitude) {
    diag.error(path, fmt::format("{} is beyond the largest magnitude a model file may hold, "
                                 "{:g} (SI units; products of such numbers must stay finite)",
                                 show(x), kMaxMagnitude));
    return std::nullopt;
  }
  return x;
}

std::optional<long long> read_integer(const Json& value, const std::string& path,
                                      Diagnostics& diag) {
  if (value.is_number_integer() && !value.is_number_unsigned())
    return value.get<long long>();
  if (value.is_number_unsigned()) {
    const auto u = value.get<unsigned long long>();
    if (u <= static_cast<unsigned long long>(std::numeric_limits<long long>::max()))
      return static_cast<long long>(u);
  }
  diag.error(path, "expected an integer, got " + show(value));
  return std::nullopt;
}

std::optional<std::string> read_string(const Json& value, const std::string& path,
                                       Diagnostics& diag) {
  if (!value.is_string()) {
    diag.error(path, "expected a string, got " + show(value));
    return std::nullopt;
  }
  return value.get<std::string>();
}

std::optional<bool> read_bool(const Json& value, const std::string& path, Diagnostics& diag) {
  if (!value.is_boolean()) {
    diag.error(path, "expected true or false, got " + show(value));
    return std::nullopt;
  }
  return value.get<bool>();
}

std::optional<Eigen::Vector3d> read_vector3(const Json& value, const std::string& path,
                                            Diagnostics& diag) {
  if (!value.is_array() || value.size() != 3) {
    diag.error(path, "expected an array of 3 numbers, got " + show(value));
    return std::nullopt;
  }
  Eigen::Vector3d v;
  bool good = true;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto x = read_number(value[i], index_path(path, i), diag);
    if (x)
      v[static_cast<Eigen::Index>(i)] = *x;
    else
      good = false;
  }
  if (!good) return std::nullopt;
  return v;
}

std::optional<Eigen::Vector3d> read_direction(const Json& value, const std::string& path,
                                              const std::string& what, Diagnostics& diag) {
  const auto v = read_vector3(value, path, diag);
  if (!v) return std::nullopt;
  const double n = v->norm();
  if (!(n >= kZeroLength)) {
    diag.error(path, what + " must not be zero, got " + show(*v));
    return std::nullopt;
  }
  // Keep a vector that is already unit to rounding exactly as written, so that writing a
  // resolved model and reading it back gives the same numbers.
  if (std::abs(v->squaredNorm() - 1.0) <= 4.0 * std::numeric_limits<double>::epsilon())
    return *v;
  return Eigen::Vector3d(*v / n);
}

std::optional<std::array<double, 2>> read_interval(const Json& value, const std::string& path,
                                                   Diagnostics& diag) {
  if (!value.is_array() || value.size() != 2) {
    diag.error(path, "expected [lo, hi] (an array of 2 numbers), got " + show(value));
    return std::nullopt;
  }
  const auto lo = read_number(value[0], index_path(path, 0), diag);
  const auto hi = read_number(value[1], index_path(path, 1), diag);
  if (!lo || !hi) return std::nullopt;
  if (*lo > *hi) {
    diag.error(path, "lower limit " + show(*lo) + " is above upper limit " + show(*hi) +
                         " (lo > hi)");
    return std::nullopt;
  }
  return std::array<double, 2>{*lo, *hi};
}

std::optional<Eigen::Matrix3d> read_matrix3(const Json& value, const std::string& path,
                                            Diagnostics& diag) {
  bool shape = value.is_array() && value.size() == 3;
  for (std::size_t i = 0; shape && i < 3; ++i)
    shape = value[i].is_array() && value[i].size() == 3;
  if (!shape) {
    diag.error(path, "expected a 3x3 array of numbers (3 rows of 3), got " + show(value));
    return std::nullopt;
  }
  Eigen::Matrix3d m;
  bool good = true;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      const auto x = read_number(value[i][j], index_path(index_path(path, i), j), diag);
      if (x)
        m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = *x;
      else
        good = false;
    }
  }
  if (!good) return std::nullopt;
  return m;
}

std::optional<double> read_nonnegative(const Json& value, const std::string& path,
                                       const std::string& unit, Diagnostics& diag) {
  const auto x = read_number(value, path, diag);
  if (!x) return std::nullopt;
  if (*x < 0.0) {
    diag.error(path, "must not be negative, got " + show(*x) + " " + unit);
    return std::nullopt;
  }
  return x;
}

std::optional<Eigen::Matrix3d> check_inertia(const Eigen::Matrix3d& inertia,
                                             const std::string& path, Diagnostics& diag) {
  const double tol = kInertiaTolerance * inertia.cwiseAbs().maxCoeff();
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      if (std::abs(inertia(i, j) - inertia(j, i)) > tol) {
        diag.error(path, fmt::format("inertia is not symmetric: [{}][{}] is {} but [{}][{}] "
                                     "is {}",
                                     i, j, inertia(i, j), j, i, inertia(j, i)));
        return std::nullopt;
      }
    }
  }
  const Eigen::Matrix3d sym = 0.5 * (inertia + inertia.transpose());
  const Eigen::Vector3d moments =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sym, Eigen::EigenvaluesOnly).eigenvalues();
  const std::string shown =
      fmt::format("{:.6g}, {:.6g}, {:.6g}", moments[0], moments[1], moments[2]);
  if (moments[0] < -tol) {
    diag.error(path, "inertia is not positive semi-definite: its principal moments are " +
                         shown);
    return std::nullopt;
  }
  if (moments[0] + moments[1] < moments[2] - tol) {
    diag.error(path, "inertia breaks the triangle inequality: its principal moments " + shown +
                         " must satisfy I1 + I2 >= I3 (no rigid body has them)");
    return std::nullopt;
  }
  // Kept as written (not symmetrised) so that a resolved model reads back bit for bit.
  return inertia;
}

void check_limits_inside(const std::array<double, 2>& limits,
                         const std::array<double, 2>& mechanical, const std::string& path,
                         Diagnostics& diag) {
  if (limits[0] < mechanical[0] || limits[1] > mechanical[1]) {
    diag.error(path, fmt::format("software limits [{}, {}] reach beyond the mechanical limits "
                                 "[{}, {}]; widen mechanical_limits too if the hardware "
                                 "allows it",
                                 limits[0], limits[1], mechanical[0], mechanical[1]));
  }
}

std::string stem_of(const std::string& label) {
  std::string stem = std::filesystem::path(label).stem().string();
  return stem.empty() ? std::string("model") : stem;
}

std::optional<std::string> read_name(const Json& value, const std::string& path,
                                     Diagnostics& diag) {
  const auto name = read_string(value, path, diag);
  if (!name) return std::nullopt;
  if (name->empty()) {
    diag.error(path, "must not be empty");
    return std::nullopt;
  }
  if (name->size() > kMaxNameLength) {
    diag.error(path, fmt::format("{} bytes long, more than the limit of {} (names become file "
                                 "names and identifiers)", name->size(), kMaxNameLength));
    return std::nullopt;
  }
  for (const char c : *name) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      diag.error(path, "contains a control character (" + quote(*name) +
                           "); names are one line of text");
      return std::nullopt;
    }
  }
  return name;
}

void read_name_and_gravity(const Json& doc, const std::string& label, ResolvedModel& model,
                           Diagnostics& diag) {
  if (has(doc, "name")) {
    if (const auto name = read_name(doc["name"], "name", diag)) model.name = *name;
  } else {
    // The default, the file's stem, must make a name as well.
    Diagnostics stem_check(label);
    if (const auto name = read_name(Json(stem_of(label)), "name", stem_check))
      model.name = *name;
    else
      diag.error("name", "missing, and the file's name cannot stand in for it (" +
                             quote(stem_of(label)) + "); give a \"name\"");
  }
  if (has(doc, "gravity")) {
    if (const auto g = read_vector3(doc["gravity"], "gravity", diag)) model.gravity = *g;
  }
}

void read_joint_fields(const Json& value, const std::string& path, JointFields& joint,
                       Diagnostics& diag) {
  bool revolute = true;
  if (has(value, "type")) {
    if (const auto type = read_string(value["type"], key_path(path, "type"), diag)) {
      if (*type == "revolute") {
        joint.type = JointType::Revolute;
      } else if (*type == "prismatic") {
        joint.type = JointType::Prismatic;
        revolute = false;
      } else {
        diag.error(key_path(path, "type"),
                   "unknown joint type " + quote(*type) +
                       did_you_mean(*type, {"revolute", "prismatic"}) +
                       "; a joint is \"revolute\" or \"prismatic\"");
      }
    }
  }
  if (has(value, "axis")) {
    if (const auto axis =
            read_direction(value["axis"], key_path(path, "axis"), "the joint axis", diag))
      joint.axis = *axis;
  }
  if (has(value, "point")) {
    if (const auto p = read_vector3(value["point"], key_path(path, "point"), diag))
      joint.point = *p;
  } else if (revolute) {
    diag.error(key_path(path, "point"), "missing; a point on the axis of a revolute joint");
  }
  if (has(value, "limits"))
    joint.limits = read_interval(value["limits"], key_path(path, "limits"), diag);
  if (has(value, "mechanical_limits"))
    joint.mechanical_limits =
        read_interval(value["mechanical_limits"], key_path(path, "mechanical_limits"), diag);
  if (joint.limits && joint.mechanical_limits)
    check_limits_inside(*joint.limits, *joint.mechanical_limits, key_path(path, "limits"), diag);
  if (has(value, "effort"))
    joint.effort = read_nonnegative(value["effort"], key_path(path, "effort"),
                                    revolute ? "N m" : "N", diag);
}

void check_model_size(const Json& doc, const char* key, std::size_t limit,
                      const std::string& label) {
  if (!doc.is_object()) return;
  const auto it = doc.find(key);
  if (it == doc.end() || !it->is_array() || it->size() <= limit) return;
  throw InputError({fmt::format("{}: {}: {} entries, more than the limit of {}", label, key,
                                it->size(), limit)});
}

}  // namespace mbgen::json_checks
