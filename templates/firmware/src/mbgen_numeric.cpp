// The numeric fallback (mbgen_numeric.h): one tree::NumericTree at the folder's number of
// joints in static storage, built from the joint table of mbgen_numeric_joints.hpp. C++11, no
// heap, no exceptions, no RTTI, no recursion, no stdio.
#include "mbgen_numeric.h"

#include "mbgen/dynamics/tree/numeric_tree.hpp"
#include "mbgen_numeric_joints.hpp"

namespace {

typedef mbgen::tree::NumericTree<mbgen_numeric_scalar, MBGEN_NUMERIC_DOF> Tree;

Tree g_tree;   // no constructor runs: static storage is zeroed, and nv() is 0 until built
bool g_built = false;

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
  return static_cast<int>(status.error);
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
