// The bodies an export writes (docs/export.md): one per joint of the resolved model, carrying the
// boxes of the modules lumped into it, plus the base body of the modules fixed to the world.
// The MJCF and URDF writers and the MuJoCo plant all read this one layout, so that names,
// frames and the joint the free base replaces agree among them.
#pragma once

#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace mbgen::exporter {

struct ExportOptions {
  bool floating_base = false;   // the base body free (a free joint), not fixed to the world
  bool ground = false;          // a ground plane through the origin, normal against gravity
  double friction = 0.8;        // sliding friction of every contact (MJCF only)
  bool wheels = false;          // passive wheels under the modules that touch the ground
};

/// A passive pair of wheels on one axle under a module (docs/export.md#wheels), in the
/// module's own frame: the axle along the module's y axis, so the wheels roll along its x axis.
struct Wheels {
  int module = -1;               // index in ResolvedModel::modules
  std::string name;              // the axle's body and joint name
  double radius = 0.0, width = 0.0;
  double mass = 0.0;             // of each wheel (a uniform disc)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();   // of the axle, module frame
  double track = 0.0;            // distance between the two wheels' mid-planes
};

struct ExportBody {
  std::string name;              // unique, free of control characters (XML-escaped on writing)
  int joint = -1;                // the model joint it carries; -1: none (the base body)
  int parent = -1;               // index in ExportLayout::bodies; -1: the world
  // Frame origin, world at q = 0: the joint's point; for the base the world origin (fixed),
  // else the base module's centre (or the replaced joint's point).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  BodyInertia inertia;           // world axes at q = 0
  std::vector<int> modules;      // the modules whose boxes it carries
};

struct ExportLayout {
  std::string model_name;
  // Body 0 is the base: the modules fixed to the world (ResolvedModel::fixed_body), fixed to
  // the world, or free with a floating base. A floating base with no such modules makes the
  // single joint to the world the free joint instead: that joint is `replaced_joint`.
  std::vector<ExportBody> bodies;           // parents before children
  bool floating = false;
  int replaced_joint = -1;                  // a model joint that the free joint replaces
  std::vector<int> body_of_joint;           // per model joint: its body, -1 when replaced
  std::vector<std::string> joint_names;     // per model joint, unique ("" when replaced)
  std::vector<std::string> module_names;    // per module: the name of its box geom
  std::vector<Wheels> wheels;
  std::string ground_name;                  // the ground plane's geom, with options.ground
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();   // against gravity: the ground's normal
};

/// The layout of `model` under `options`. Throws std::invalid_argument when a floating base
/// has no body to float (no module fixed to the world and not exactly one joint to it).
ExportLayout export_layout(const ResolvedModel& model, const ExportOptions& options);

/// The lowest point of a module's box along `up`, world at q = 0.
double lowest_point(const ModuleInfo& module, const Eigen::Vector3d& up);

/// The mass distribution of an axle's two wheels (uniform discs), in the axle's frame (the
/// module's axes, origin at the axle's centre).
BodyInertia wheels_inertia(const Wheels& wheels);

}  // namespace mbgen::exporter
