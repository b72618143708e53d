// The bodies, names and wheels that the MJCF and URDF writers share (layout.hpp).
#include "mbgen/export/layout.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <set>
#include <stdexcept>

namespace mbgen::exporter {

namespace {

// A name for an XML attribute and for tools that look bodies up by name: control characters
// (which XML 1.0 cannot carry) become '_', an empty name takes `fallback`, and a name already
// taken gets the first free suffix _2, _3, ...
class NameSet {
 public:
  std::string claim(const std::string& wanted, const std::string& fallback) {
    std::string name = wanted.empty() ? fallback : wanted;
    for (char& c : name) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u == 0x7f) c = '_';
    }
    std::string unique = name;
    for (int k = 2; taken_.count(unique) > 0; ++k) unique = name + "_" + std::to_string(k);
    taken_.insert(unique);
    return unique;
  }

 private:
  std::set<std::string> taken_;
};

Eigen::Vector3d up_of(const ResolvedModel& model) {
  return model.gravity.norm() > 0.0 ? Eigen::Vector3d(-model.gravity.normalized())
                                    : Eigen::Vector3d::UnitZ();
}

// The joint whose body becomes the free body when no module is fixed to the world.
int joint_to_replace(const ResolvedModel& model) {
  int root = -1, roots = 0;
  for (const ResolvedJoint& joint : model.joints) {
    if (joint.parent >= 0) continue;
    root = joint.index;
    ++roots;
  }
  if (roots != 1) {
    throw std::invalid_argument(
        "a floating base needs a body to float: modules fixed to the world (a locked base), or "
        "exactly one joint to the world, whose body then floats; " + model.name + " has " +
        std::to_string(roots) + " joints to the world and no mass fixed to it");
  }
  return root;
}

void add_wheels(const ResolvedModel& model, NameSet& names, ExportLayout& layout) {
  for (std::size_t i = 0; i < model.modules.size(); ++i) {
    const ModuleInfo& module = model.modules[i];
    if (module.size.minCoeff() <= 0.0 || lowest_point(module, layout.up) > 1e-3) continue;
    Wheels w;
    w.module = static_cast<int>(i);
    w.name = names.claim(layout.module_names[i] + "_wheels", "wheels");
    // Proportions of a small caster pair: it lifts the box by 5 % of its height.
    const Eigen::Vector3d& s = module.size;
    w.radius = 0.3 * s.z();
    w.width = 0.1 * s.y();
    w.track = s.y() - w.width;
    w.mass = 0.02 * module.mass;
    w.centre = Eigen::Vector3d(0.0, 0.0, -0.55 * s.z() + w.radius);
    layout.wheels.push_back(w);
  }
}

}  // namespace

double lowest_point(const ModuleInfo& module, const Eigen::Vector3d& up) {
  const Eigen::Matrix3d R = module.pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d centre = module.pose.topRightCorner<3, 1>();
  // The box's extent along `up` is the sum of its half edges projected on it.
  const Eigen::Vector3d local_up = R.transpose() * up;
  return centre.dot(up) - 0.5 * module.size.cwiseProduct(local_up.cwiseAbs()).sum();
}

BodyInertia wheels_inertia(const Wheels& w) {
  // Each disc: m r^2 / 2 about the axle (y), m (3 r^2 + w^2) / 12 across it, plus m (track/2)^2
  // across it for the offset along the axle.
  const double m = w.mass, r2 = w.radius * w.radius, offset2 = 0.25 * w.track * w.track;
  const double across = m * (3.0 * r2 + w.width * w.width) / 12.0 + m * offset2;
  BodyInertia b;
  b.mass = 2.0 * m;
  b.inertia = Eigen::Vector3d(2.0 * across, m * r2, 2.0 * across).asDiagonal();
  return b;
}

ExportLayout export_layout(const ResolvedModel& model, const ExportOptions& options) {
  ExportLayout layout;
  layout.model_name = model.name;
  layout.floating = options.floating_base;
  layout.up = up_of(model);
  const int n = model.nv();
  if (options.floating_base && !(model.fixed_body.mass > 0.0))
    layout.replaced_joint = joint_to_replace(model);

  NameSet names;
  const ModuleInfo* base_module = nullptr;
  for (const ModuleInfo& module : model.modules)
    if (module.parent.empty()) base_module = &module;
  layout.module_names.resize(model.modules.size());
  std::vector<std::string> joint_module(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < model.modules.size(); ++i) {
    layout.module_names[i] = names.claim(model.modules[i].id, "module" + std::to_string(i));
    if (model.modules[i].joint >= 0)
      joint_module[static_cast<std::size_t>(model.modules[i].joint)] = layout.module_names[i];
  }

  // Body 0, the base: named after the base module when it is part of it, else "world".
  ExportBody base;
  base.inertia = model.fixed_body;
  // Fixed, body 0 is the world itself (origin 0); floating, its frame sits at the base module.
  if (base_module && options.floating_base) base.origin = base_module->pose.topRightCorner<3, 1>();
  const bool base_module_fixed = base_module && base_module->body_joint < 0;
  layout.bodies.push_back(base);
  layout.body_of_joint.assign(static_cast<std::size_t>(n), -1);
  layout.joint_names.assign(static_cast<std::size_t>(n), "");
  for (const ResolvedJoint& joint : model.joints) {
    const auto j = static_cast<std::size_t>(joint.index);
    if (joint.index == layout.replaced_joint) {
      layout.body_of_joint[j] = 0;
      ExportBody& b = layout.bodies[0];
      b.inertia = joint.body;
      b.origin = joint.point;
      continue;
    }
    // Module names come first, so a joint named after its module takes that same name (MJCF
    // and URDF keep bodies and joints in separate namespaces).
    const std::string name = !joint_module[j].empty()
                                 ? joint_module[j]
                                 : names.claim(joint.name, "joint" + std::to_string(j));
    ExportBody body;
    body.name = name;
    body.joint = joint.index;
    body.parent =
        joint.parent < 0 ? 0 : layout.body_of_joint[static_cast<std::size_t>(joint.parent)];
    body.origin = joint.point;
    body.inertia = joint.body;
    layout.body_of_joint[j] = static_cast<int>(layout.bodies.size());
    layout.joint_names[j] = name;
    layout.bodies.push_back(body);
  }
  for (std::size_t i = 0; i < model.modules.size(); ++i) {
    const int joint = model.modules[i].body_joint;
    const int b = joint < 0 ? 0 : layout.body_of_joint[static_cast<std::size_t>(joint)];
    layout.bodies[static_cast<std::size_t>(b)].modules.push_back(static_cast<int>(i));
  }
  std::string& base_name = layout.bodies[0].name;
  if (layout.replaced_joint >= 0) {
    const auto j = static_cast<std::size_t>(layout.replaced_joint);
    base_name =
        !joint_module[j].empty() ? joint_module[j] : names.claim(model.joints[j].name, "base");
  } else if (base_module_fixed) {
    base_name = layout.module_names[static_cast<std::size_t>(base_module - model.modules.data())];
  } else {
    base_name = names.claim("world", "world");
  }
  if (options.wheels) add_wheels(model, names, layout);
  if (options.ground) layout.ground_name = names.claim("ground", "ground");
  return layout;
}

}  // namespace mbgen::exporter
