// The resolved-model JSON format (docs/model-json.md): reading it with full
// validation, and writing it.
#include "json_checks.hpp"
#include "mbgen/topology/model_io.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <fmt/format.h>

#include <map>

namespace mbgen {

const char* to_string(JointType type) {
  switch (type) {
    case JointType::Revolute: return "revolute";
    case JointType::Prismatic: return "prismatic";
  }
  return "unknown";
}

double ResolvedModel::total_mass() const {
  double mass = 0.0;
  for (const ResolvedJoint& joint : joints) mass += joint.body.mass;
  return mass;
}

namespace {

using namespace json_checks;

std::optional<BodyInertia> read_body(const Json& value, const std::string& path,
                                     Diagnostics& diag) {
  if (!value.is_object()) {
    diag.error(path, "expected an object {\"mass\", \"com\", \"inertia\"}, got " + show(value));
    return std::nullopt;
  }
  const std::size_t before = diag.count();
  check_keys(value, path, {"mass", "com", "inertia"}, "a body", diag);
  BodyInertia body;
  const char* const keys[] = {"mass", "com", "inertia"};
  for (const char* key : keys) {
    if (!has(value, key)) diag.error(key_path(path, key), "missing");
  }
  if (has(value, "mass")) {
    if (const auto m = read_nonnegative(value["mass"], key_path(path, "mass"), "kg", diag))
      body.mass = *m;
  }
  if (has(value, "com")) {
    if (const auto c = read_vector3(value["com"], key_path(path, "com"), diag)) body.com = *c;
  }
  if (has(value, "inertia")) {
    const std::string p = key_path(path, "inertia");
    if (const auto I = read_matrix3(value["inertia"], p, diag)) {
      if (const auto checked = check_inertia(*I, p, diag)) body.inertia = *checked;
    }
  }
  if (diag.count() != before) return std::nullopt;
  return body;
}

void read_joint(const Json& value, std::size_t i, ResolvedModel& model, Diagnostics& diag) {
  const std::string path = index_path("joints", i);
  if (!value.is_object()) {
    diag.error(path, "expected an object (a joint), got " + show(value));
    return;
  }
  check_keys(value, path,
             {"index", "name", "parent", "type", "axis", "point", "limits", "mechanical_limits",
              "effort", "body"},
             "a joint", diag);
  ResolvedJoint joint;
  joint.index = static_cast<int>(i);
  const char* const required[] = {"index", "name", "parent", "type", "axis", "body"};
  for (const char* key : required) {
    if (!has(value, key)) diag.error(key_path(path, key), "missing");
  }
  if (has(value, "index")) {
    if (const auto index = read_integer(value["index"], key_path(path, "index"), diag)) {
      if (*index != static_cast<long long>(i)) {
        diag.error(key_path(path, "index"),
                   fmt::format("is {}, but the joint is at position {} of \"joints\"; joints "
                               "are listed in the order of q, each index equal to its position",
                               *index, i));
      }
    }
  }
  if (has(value, "name")) {
    if (const auto name = read_name(value["name"], key_path(path, "name"), diag))
      joint.name = *name;
  }
  if (has(value, "parent")) {
    if (const auto parent = read_integer(value["parent"], key_path(path, "parent"), diag)) {
      if (*parent < -1 || *parent >= static_cast<long long>(i)) {
        diag.error(key_path(path, "parent"),
                   fmt::format("is {}, but a parent comes before its child: the parent of "
                               "joint {} must be -1 (the world) or an index in 0..{}",
                               *parent, i, static_cast<long long>(i) - 1));
      } else {
        joint.parent = static_cast<int>(*parent);
      }
    }
  }
  JointFields fields;
  read_joint_fields(value, path, fields, diag);
  joint.type = fields.type;
  joint.axis = fields.axis;
  joint.point = fields.point;
  joint.limits = fields.limits;
  joint.mechanical_limits = fields.mechanical_limits;
  joint.effort = fields.effort;
  if (has(value, "body")) {
    if (const auto body = read_body(value["body"], key_path(path, "body"), diag))
      joint.body = *body;
  }
  model.joints.push_back(joint);
}

// Joint names identify joints in messages, the CSV and emitted code: none empty, none twice
// (topologies refuse the same of their module ids).
void check_joint_names(const ResolvedModel& model, Diagnostics& diag) {
  std::map<std::string, std::size_t> first;
  for (std::size_t i = 0; i < model.joints.size(); ++i) {
    const std::string& name = model.joints[i].name;
    const std::string path = key_path(index_path("joints", i), "name");
    if (name.empty()) continue;   // refused by read_name already
    if (!first.emplace(name, i).second) {
      diag.error(path, "duplicate joint name " + quote(name) + " (joints[" +
                           std::to_string(first[name]) + "] has it); joint names are unique");
    }
  }
}

ResolvedModel read_resolved(const Json& doc, const std::string& label) {
  Diagnostics diag(label);
  if (!doc.is_object()) {
    diag.error("", "expected a JSON object at the top level, got " + kind_of(doc));
    diag.throw_if_any();
  }
  check_keys(doc, "", {"name", "gravity", "base", "joints"}, "a resolved model", diag);
  ResolvedModel model;
  read_name_and_gravity(doc, label, model, diag);
  if (has(doc, "base")) {
    const Json& base = doc["base"];
    if (!base.is_object()) {
      diag.error("base", "expected an object {\"floating\": false}, got " + show(base));
    } else {
      check_keys(base, "base", {"floating"}, "the base", diag);
      if (has(base, "floating")) {
        const auto floating = read_bool(base["floating"], "base.floating", diag);
        if (floating && *floating) {
          diag.error("base.floating",
                     "floating bases are not supported: mbgen models a base fixed to the "
                     "world (\"floating\": false)");
        }
      }
    }
  }
  if (!has(doc, "joints")) {
    diag.error("joints", "missing; the joints in the order of q");
  } else if (!doc["joints"].is_array()) {
    diag.error("joints", "expected an array of joints, got " + show(doc["joints"]));
  } else {
    const Json& joints = doc["joints"];
    for (std::size_t i = 0; i < joints.size(); ++i) read_joint(joints[i], i, model, diag);
    check_joint_names(model, diag);
  }
  diag.throw_if_any();
  return model;
}

/// A number for output: -0 printed as 0.
double clean(double x) { return x == 0.0 ? 0.0 : x; }

template <typename JsonT>
JsonT vector_json(const Eigen::Vector3d& v) {
  return JsonT::array({clean(v.x()), clean(v.y()), clean(v.z())});
}

}  // namespace

ResolvedModel parse_resolved_model(const nlohmann::json& doc, const std::string& label) {
  check_model_size(doc, "joints", kMaxJoints, label);
  try {
    return read_resolved(doc, label);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError({label + ": internal error while reading the resolved model: " + e.what()});
  }
}

// The resolved model in the format of docs/model-json.md, for either JSON type: ordered_json
// keeps the members in the order the format lists them.
template <typename Json>
Json resolved_model_json(const ResolvedModel& model) {
  Json joints = Json::array();
  for (const ResolvedJoint& joint : model.joints) {
    Json inertia = Json::array();
    for (int r = 0; r < 3; ++r)
      inertia.push_back(Json::array({clean(joint.body.inertia(r, 0)),
                                     clean(joint.body.inertia(r, 1)),
                                     clean(joint.body.inertia(r, 2))}));
    Json j = {{"index", joint.index},
              {"name", joint.name},
              {"parent", joint.parent},
              {"type", to_string(joint.type)},
              {"axis", vector_json<Json>(joint.axis)},
              {"point", vector_json<Json>(joint.point)}};
    if (joint.limits)
      j["limits"] = Json::array({clean((*joint.limits)[0]), clean((*joint.limits)[1])});
    if (joint.mechanical_limits)
      j["mechanical_limits"] = Json::array(
          {clean((*joint.mechanical_limits)[0]), clean((*joint.mechanical_limits)[1])});
    if (joint.effort) j["effort"] = clean(*joint.effort);
    j["body"] = {{"mass", clean(joint.body.mass)},
                 {"com", vector_json<Json>(joint.body.com)},
                 {"inertia", inertia}};
    joints.push_back(std::move(j));
  }
  return Json{{"name", model.name},
              {"gravity", vector_json<Json>(model.gravity)},
              {"base", {{"floating", false}}},
              {"joints", std::move(joints)}};
}

nlohmann::json to_json(const ResolvedModel& model) {
  return resolved_model_json<nlohmann::json>(model);
}

std::string to_json_text(const ResolvedModel& model, int indent) {
  return resolved_model_json<nlohmann::ordered_json>(model).dump(indent);
}

}  // namespace mbgen
