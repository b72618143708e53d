// The resolved model: the kinematic tree a topology file turns into, everything in world
// coordinates at the home configuration q = 0 (docs/model-json.md). It is the contract between
// the topology front end, the dynamics engines (numeric, Chen-Yang, generated) and outside tools.
#pragma once

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace mbgen {

enum class JointType { Revolute, Prismatic };

const char* to_string(JointType type);

/// The rigid body that one joint moves, lumped (the module and every locked module rigidly
/// attached below it), in world axes at q = 0.
struct BodyInertia {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // centre of mass, world, m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      // about the com, world axes, kg m^2
};

struct ResolvedJoint {
  int index = 0;                 // position in q
  std::string name;              // the module id for topologies
  int parent = -1;               // index of the parent joint, -1 for the world
  JointType type = JointType::Revolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();    // unit, world at q = 0
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // a point on the axis, world at q = 0
  std::optional<std::array<double, 2>> limits;        // software position limits (rad or m)
  // mbgen extensions of the resolved-model format (optional, ignored by tools that do not know
  // them): the mechanical range and the actuator's effort limit (N m or N).
  std::optional<std::array<double, 2>> mechanical_limits;
  std::optional<double> effort;
  BodyInertia body;
};

/// What the describe table shows about each module of a topology (not part of the JSON format).
struct ModuleInfo {
  std::string id;
  std::string type;
  std::string parent;            // empty for the base
  std::string parent_dock;       // dock of the parent it mates with (empty for the base)
  std::string dock;              // its own mating dock (empty for the base)
  double rotation_deg = 0.0;
  bool locked = false;
  int joint = -1;                // index in q, -1 when locked
  int body_joint = -1;           // joint whose lumped body holds this module, -1 for the world
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();  // T_world<-module at q = 0
  double mass = 0.0;
  // The type's mass distribution and outer box in the module's own frame, for exports and the
  // physics plant: com, inertia about the com, and the box (edge lengths, centred on the
  // module's origin; zero when the type has none, docs/topology.md).
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

struct ResolvedModel {
  std::string name;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  std::vector<ResolvedJoint> joints;
  std::vector<ModuleInfo> modules;   // empty when the model was read from a resolved-model file
  // The modules fixed to the world (locked, no unlocked ancestor), lumped like a joint's body;
  // mass 0 when there are none. Not part of the fixed-base dynamics; the free body of a
  // floating-base export. Only from topologies (a resolved-model file does not carry it).
  BodyInertia fixed_body;

  int nv() const { return static_cast<int>(joints.size()); }
  double total_mass() const;         // of all moving bodies (locked-to-world parts excluded)
};

}  // namespace mbgen
