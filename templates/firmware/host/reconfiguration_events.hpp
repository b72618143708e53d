// The host build's reconfigurations (--reconfigure T:FILE.bin, docs/firmware.md): each event's
// descriptor, read and resolved on the host for the plant, and the plant's side of the switch
// as `mbgen simulate` makes it (docs/reconfiguration.md): persisting joints keep q and qd, a
// docking module's joint arrives at rest at 0, an undocked subtree is dropped
// (control::carry_plant_state); then RK4 of the new shape's numeric model (the tree runtime in
// double, the very headers `mbgen simulate`'s numeric plant instantiates) within the new
// shape's limits (control::joint_limits). Included by main.cpp only.
#ifndef MBGEN_HOST_RECONFIGURATION_EVENTS_HPP
#define MBGEN_HOST_RECONFIGURATION_EVENTS_HPP

#include "mbgen_config.hpp"
#include "mbgen_firmware.h"
#include "mbgen_module_library.hpp"
#include "mbgen_plant.h"
#include "mbgen/control/reshape.hpp"
#include "mbgen/control/shape_design.hpp"
#include "mbgen/dynamics/tree/numeric_tree.hpp"
#include "mbgen/plant/joint_limits.hpp"
#include "mbgen/topology/descriptor_resolve.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace host {

const int kMaxDof = MBGEN_FW_MAX_DOF;
typedef mbgen::descriptor::Descriptor<MBGEN_FW_MAX_MODULES> Descriptor;
typedef mbgen::descriptor::JointTable<MBGEN_FW_MAX_DOF> JointTable;
typedef mbgen::tree::NumericTree<double, MBGEN_FW_MAX_DOF> Tree;

/// One --reconfigure: when, the descriptor's bytes, and the shape they resolve to.
struct Event {
  double t = 0.0;
  long sample = 0;                      // the first controller sample at or after t
  std::string path;
  std::vector<unsigned char> bytes;
  std::vector<mbgen::tree::JointSpec> joints;
  std::vector<std::string> ids;         // each joint's module id
  double gravity[3] = {0.0, 0.0, 0.0};
};

/// Reads and resolves FILE.bin for event `e` as the firmware will (the module library of the
/// folder, its capacities); empty, or why it cannot be.
inline std::string read_event(Event& e) {
  std::FILE* file = std::fopen(e.path.c_str(), "rb");
  if (!file) return "cannot read " + e.path;
  unsigned char chunk[4096];
  std::size_t got;
  while ((got = std::fread(chunk, 1, sizeof chunk, file)) > 0 && e.bytes.size() < (1u << 24))
    e.bytes.insert(e.bytes.end(), chunk, chunk + got);
  std::fclose(file);
  std::unique_ptr<Descriptor> d(new Descriptor());
  std::unique_ptr<JointTable> table(new JointTable());
  std::unique_ptr<mbgen::descriptor::ResolveWorkspace<MBGEN_FW_MAX_MODULES> > ws(
      new mbgen::descriptor::ResolveWorkspace<MBGEN_FW_MAX_MODULES>());
  const mbgen::descriptor::ModuleLibrary& library = mbgen_module_library::kLibrary;
  mbgen::descriptor::Status s = mbgen::descriptor::decode_descriptor(
      e.bytes.data(), static_cast<uint32_t>(e.bytes.size()), library, *d);
  if (s.error == mbgen::descriptor::kOk)
    s = mbgen::descriptor::resolve_descriptor(*d, library, *ws, *table);
  if (s.error != mbgen::descriptor::kOk)
    return e.path + ": " + mbgen::descriptor::error_text(s.error) + " (descriptor error " +
           std::to_string(static_cast<int>(s.error)) + ")";
  e.joints.assign(table->joints, table->joints + table->nv);
  for (int j = 0; j < table->nv; ++j) e.ids.push_back(d->modules[table->module_of_joint[j]].id);
  for (int k = 0; k < 3; ++k) e.gravity[k] = table->gravity[k];
  return "";
}

/// The plant: the folder's own shape (RK4 of the generated double model) until the first
/// event, then the numeric model of each event's shape.
struct Plant {
  int n = MBGEN_FW_DOF;
  double q[kMaxDof] = {}, qd[kMaxDof] = {};
  double lower[kMaxDof] = {}, upper[kMaxDof] = {};
  std::vector<std::string> ids;
  bool generated = true;
  std::unique_ptr<Tree> tree;

  Plant() : tree(new Tree()) {
    for (int j = 0; j < MBGEN_FW_DOF; ++j) {
      lower[j] = mbgen_config::kLower[j];
      upper[j] = mbgen_config::kUpper[j];
      ids.push_back(mbgen_config::kJointNames[j]);
    }
  }
  void forward_dynamics(const double* q_, const double* qd_, const double* tau,
                        double* qdd) const {
    if (generated) mbgen_plant_forward_dynamics(q_, qd_, tau, qdd);
    else tree->forward_dynamics(q_, qd_, tau, qdd);
  }
  /// The switch to event e's shape; false if its model cannot be built.
  bool switch_to(const Event& e) {
    const int n_new = static_cast<int>(e.joints.size());
    std::vector<const char*> before, after;
    for (const std::string& id : ids) before.push_back(id.c_str());
    for (const std::string& id : e.ids) after.push_back(id.c_str());
    int previous[kMaxDof];
    mbgen::control::previous_joint_indices(before.data(), n, after.data(), n_new, previous);
    double q_new[kMaxDof], qd_new[kMaxDof];
    mbgen::control::carry_plant_state(previous, n_new, q, qd, q_new, qd_new);
    if (tree->build(e.joints.data(), n_new, e.gravity).error != mbgen::tree::kOk) return false;
    generated = false;
    n = n_new;
    ids = e.ids;
    for (int j = 0; j < n; ++j) {
      double effort;
      mbgen::control::joint_limits(e.joints[static_cast<std::size_t>(j)], mbgen_config::kDesign,
                                   lower[j], upper[j], effort);
      q[j] = q_new[j];
      qd[j] = qd_new[j];
    }
    mbgen::plant::apply_joint_limits(n, lower, upper, q, qd);
    return true;
  }
};

}  // namespace host

#endif  // MBGEN_HOST_RECONFIGURATION_EVENTS_HPP
