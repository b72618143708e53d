// The numeric fallback (mbgen_numeric.h): one tree::NumericTree of MBGEN_NUMERIC_CAPACITY
// joints in static storage, built from the joint table of mbgen_numeric_joints.hpp or from a
// topology descriptor (docs/descriptor.md) with the module library of mbgen_module_library.hpp.
// C++11, no heap, no exceptions, no RTTI, no recursion, no stdio.
#include "mbgen_numeric.h"

#include "mbgen_numeric_tree.hpp"
#include "mbgen/topology/descriptor_hash.hpp"
#include "mbgen/topology/descriptor_resolve.hpp"
#include "mbgen_module_library.hpp"
#include "mbgen_numeric_joints.hpp"

namespace {

typedef mbgen_numeric::Tree Tree;
typedef mbgen::descriptor::Descriptor<MBGEN_NUMERIC_MAX_MODULES> Descriptor;
typedef mbgen::descriptor::JointTable<MBGEN_NUMERIC_CAPACITY> JointTable;

Tree g_tree;   // no constructor runs: static storage is zeroed, and nv() is 0 until built
bool g_built = false;

// A descriptor's scratch space, and the module ids of the model in use.
Descriptor g_descriptor;
mbgen::descriptor::ResolveWorkspace<MBGEN_NUMERIC_MAX_MODULES> g_workspace;
JointTable g_table;
char g_joint_module[MBGEN_NUMERIC_CAPACITY][mbgen::descriptor::kMaxIdBytes + 1];

void set_joint_modules_from_folder_table() {
  for (int j = 0; j < MBGEN_NUMERIC_CAPACITY; ++j) g_joint_module[j][0] = '\0';
  for (int j = 0; j < MBGEN_NUMERIC_DOF && j < MBGEN_NUMERIC_CAPACITY; ++j) {
    const char* id = mbgen_numeric_joints::kJointModules[j];
    int k = 0;
    for (; id[k] != '\0' && k < mbgen::descriptor::kMaxIdBytes; ++k) g_joint_module[j][k] = id[k];
    g_joint_module[j][k] = '\0';
  }
}

const Tree& tree() {
  if (!g_built) mbgen_numeric_init();
  return g_tree;
}

}  // namespace

extern "C" {

int mbgen_numeric_init(void) {
  const mbgen::tree::BuildStatus status = g_tree.build(
      mbgen_numeric_joints::kJoints, MBGEN_NUMERIC_DOF, mbgen_numeric_joints::kGravity);
  g_built = status.error == mbgen::tree::kOk;
  if (g_built) set_joint_modules_from_folder_table();
  return static_cast<int>(status.error);
}

int mbgen_numeric_build_from_descriptor(const unsigned char* bytes, unsigned size) {
  const mbgen::descriptor::ModuleLibrary& library = mbgen_module_library::kLibrary;
  mbgen::descriptor::Status s =
      mbgen::descriptor::decode_descriptor(bytes, size, library, g_descriptor);
  if (s.error == mbgen::descriptor::kOk)
    s = mbgen::descriptor::resolve_descriptor(g_descriptor, library, g_workspace, g_table);
  if (s.error != mbgen::descriptor::kOk) return static_cast<int>(s.error);
  // resolve_descriptor has checked every joint as build_model does, and the joints fit the
  // capacity: this build cannot fail, so the old model is replaced only by a good one.
  const mbgen::tree::BuildStatus built = g_tree.build(g_table.joints, g_table.nv, g_table.gravity);
  g_built = built.error == mbgen::tree::kOk;
  if (!g_built) return static_cast<int>(mbgen::descriptor::kBadJoint);
  for (int j = 0; j < MBGEN_NUMERIC_CAPACITY; ++j) {
    const char* id = j < g_table.nv ? g_descriptor.modules[g_table.module_of_joint[j]].id : "";
    int k = 0;
    for (; id[k] != '\0'; ++k) g_joint_module[j][k] = id[k];
    g_joint_module[j][k] = '\0';
  }
  return 0;
}

int mbgen_numeric_descriptor_hash(const unsigned char* bytes, unsigned size,
                                  unsigned long long* hash) {
  const mbgen::descriptor::Status s = mbgen::descriptor::decode_descriptor(
      bytes, size, mbgen_module_library::kLibrary, g_descriptor);
  if (s.error != mbgen::descriptor::kOk) return static_cast<int>(s.error);
  *hash = mbgen::descriptor::topology_hash(g_descriptor);
  return 0;
}

int mbgen_numeric_dof(void) { return tree().nv(); }

const char* mbgen_numeric_joint_module(int joint) {
  if (joint < 0 || joint >= tree().nv()) return 0;
  return g_joint_module[joint];
}

void mbgen_numeric_mass_matrix(const mbgen_numeric_scalar* q, mbgen_numeric_scalar* M) {
  tree().mass_matrix(q, M);
}

void mbgen_numeric_bias(const mbgen_numeric_scalar* q, const mbgen_numeric_scalar* qd,
                        mbgen_numeric_scalar* b) {
  tree().bias(q, qd, b);
}

void mbgen_numeric_coriolis(const mbgen_numeric_scalar* q, const mbgen_numeric_scalar* qd,
                            mbgen_numeric_scalar* C) {
  tree().coriolis(q, qd, C);
}

void mbgen_numeric_inverse_dynamics(const mbgen_numeric_scalar* q,
                                    const mbgen_numeric_scalar* qd,
                                    const mbgen_numeric_scalar* qdd, mbgen_numeric_scalar* tau) {
  tree().inverse_dynamics(q, qd, qdd, tau);
}

void mbgen_numeric_inverse_dynamics_derivatives(const mbgen_numeric_scalar* q,
                                                const mbgen_numeric_scalar* qd,
                                                const mbgen_numeric_scalar* qdd,
                                                mbgen_numeric_scalar* dtau_dq,
                                                mbgen_numeric_scalar* dtau_dqd) {
  tree().inverse_dynamics_derivatives(q, qd, qdd, dtau_dq, dtau_dqd);
}

void mbgen_numeric_forward_dynamics(const mbgen_numeric_scalar* q,
                                    const mbgen_numeric_scalar* qd,
                                    const mbgen_numeric_scalar* tau, mbgen_numeric_scalar* qdd) {
  tree().forward_dynamics(q, qd, tau, qdd);
}

}  // extern "C"
