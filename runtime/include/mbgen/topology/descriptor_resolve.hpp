// A decoded descriptor (descriptor.hpp) and the module library -> the numeric runtime's joint
// table (tree::JointSpec, world coordinates at q = 0), as the host resolver builds it from a
// topology file (runtime/src/topology/topology.cpp, docs/descriptor.md "Resolving"): module
// poses parents first, a joint per unlocked module in the order of the modules, locked modules
// lumped into their nearest moving ancestor. C++11, freestanding, no heap, no recursion.
#ifndef MBGEN_TOPOLOGY_DESCRIPTOR_RESOLVE_HPP
#define MBGEN_TOPOLOGY_DESCRIPTOR_RESOLVE_HPP

#include "mbgen/dynamics/tree/joint_spec.hpp"
#include "mbgen/dynamics/tree/model.hpp"
#include "mbgen/dynamics/tree/spatial.hpp"
#include "mbgen/topology/descriptor.hpp"

namespace mbgen {
namespace descriptor {

/// The resolved joint table: joints[0, nv) in the order of q, the module of each joint (its
/// id is descriptor.modules[module_of_joint[j]].id), gravity.
template <int MaxJoints>
struct JointTable {
  static const int kCapacity = MaxJoints;
  int nv;
  tree::JointSpec joints[MaxJoints];
  int module_of_joint[MaxJoints];
  double gravity[3];
};

/// Scratch space of the resolver (module poses, bodies), kept out of the stack of a small
/// target: a caller may keep one in static storage.
template <int MaxModules>
struct ResolveWorkspace {
  tree::Mat3<double> R[MaxModules];   // T_world<-module at q = 0
  tree::Vec3<double> p[MaxModules];
  int body_of[MaxModules];            // joint whose body holds the module, -1 for the world
};

namespace detail {

typedef tree::Mat3<double> Mat;
typedef tree::Vec3<double> Vec;

inline Mat mat(const double* row_major) {
  Mat A;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A.m[i][j] = row_major[3 * i + j];
  return A;
}
inline Vec vec(const double* v) { return tree::vec3(v[0], v[1], v[2]); }
inline Mat zero_mat() {
  Mat Z;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Z.m[i][j] = 0.0;
  return Z;
}
inline Mat transpose(const Mat& A) {
  Mat T;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) T.m[i][j] = A.m[j][i];
  return T;
}
inline Mat rotation(int axis, double c, double s) {
  Mat R = tree::identity3<double>();
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  R.m[i][i] = c;
  R.m[i][j] = -s;
  R.m[j][i] = s;
  R.m[j][j] = c;
  return R;
}

// Entries below 1e-15 are rounding noise of quarter turns (as topology.cpp's snap).
inline void snap_rotation_noise(Mat& R) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (tree::magnitude(R.m[i][j]) < 1e-15) R.m[i][j] = 0.0;
}

// The base's orientation Rz(yaw) Ry(pitch) Rx(roll) (docs/topology.md).
inline Mat base_rotation(const double* rpy) {
  Mat R = rotation(2, cos(rpy[2]), sin(rpy[2])) * rotation(1, cos(rpy[1]), sin(rpy[1]));
  R = R * rotation(0, cos(rpy[0]), sin(rpy[0]));
  snap_rotation_noise(R);
  return R;
}

// The child's pose in its parent's frame: T_parent<-parentdock Rx(rotation) Rz(pi)
// inverse(T_child<-childdock) (docs/topology.md, "Docking").
inline void docking_motion(const DockSpec& parent_dock, int quarter_turns,
                           const DockSpec& own_dock, Mat& R, Vec& p) {
  static const double c[4] = {1, 0, -1, 0}, s[4] = {0, 1, 0, -1};
  const Mat half_turn_z = rotation(2, -1.0, 0.0);
  const Mat A = mat(parent_dock.frame);
  const Mat B = rotation(0, c[quarter_turns], s[quarter_turns]) * half_turn_z;
  const Mat Ct = transpose(mat(own_dock.frame));
  const Vec c_p = -1.0 * (Ct * vec(own_dock.position));
  // (A, a) (B, 0) = (A B, a); then (A B, a) (Ct, c_p) = (A B Ct, A B c_p + a).
  const Mat AB = A * B;
  R = AB * Ct;
  p = AB * c_p + vec(parent_dock.position);
}

template <int MaxModules>
inline void module_poses(const Descriptor<MaxModules>& d, const ModuleLibrary& library,
                         ResolveWorkspace<MaxModules>& ws) {
  ws.R[0] = base_rotation(d.base_rpy);
  ws.p[0] = vec(d.base_position);
  for (int i = 1; i < d.module_count; ++i) {
    const Module& m = d.modules[i];
    const ModuleTypeSpec& pt = library.types[d.modules[m.parent].type];
    Mat R;
    Vec p;
    docking_motion(pt.docks[m.parent_dock], m.rotation, library.types[m.type].docks[m.dock], R, p);
    ws.R[i] = ws.R[m.parent] * R;
    ws.p[i] = ws.R[m.parent] * p + ws.p[m.parent];
  }
}

// Two module centres closer than 1e-9 m coincide (as topology.cpp).
template <int MaxModules>
inline int first_overlap(const Descriptor<MaxModules>& d, const ResolveWorkspace<MaxModules>& ws) {
  for (int j = 1; j < d.module_count; ++j)
    for (int i = 0; i < j; ++i) {
      const Vec e = ws.p[i] - ws.p[j];
      if (tree::square_root(tree::dot(e, e)) < 1e-9) return j;
    }
  return -1;
}

// A joint per unlocked module, in module order; bodies start empty.
template <int MaxModules, int MaxJoints>
inline Status add_joints(const Descriptor<MaxModules>& d, const ModuleLibrary& library,
                         ResolveWorkspace<MaxModules>& ws, JointTable<MaxJoints>& out) {
  out.nv = 0;
  for (int i = 0; i < d.module_count; ++i) {
    const Module& m = d.modules[i];
    const int parent_body = m.parent < 0 ? -1 : ws.body_of[m.parent];
    if (m.locked) {
      ws.body_of[i] = parent_body;
      continue;
    }
    if (out.nv == MaxJoints) return status(kTooManyJoints, i);
    const ModuleTypeSpec& t = library.types[m.type];
    tree::JointSpec& j = out.joints[out.nv];
    j.parent = parent_body;
    j.type = t.joint_type;
    const Vec axis = ws.R[i] * vec(t.axis);
    const Vec point = ws.R[i] * vec(t.point) + ws.p[i];
    const double a[3] = {axis.x, axis.y, axis.z}, q[3] = {point.x, point.y, point.z};
    for (int k = 0; k < 3; ++k) {
      j.axis[k] = a[k];
      j.point[k] = q[k];
      j.com[k] = 0.0;
    }
    for (int k = 0; k < 6; ++k) j.inertia[k] = 0.0;
    j.mass = 0.0;
    j.lower = t.lower;
    j.upper = t.upper;
    j.effort = t.effort;
    out.module_of_joint[out.nv] = i;
    ws.body_of[i] = out.nv++;
  }
  return status(kOk, -1);
}

// R I R^T of a symmetric inertia (xx, yy, zz, xy, xz, yz), as a full matrix.
inline Mat rotated_inertia(const Mat& R, const double* I6) {
  Mat I;
  I.m[0][0] = I6[0]; I.m[1][1] = I6[1]; I.m[2][2] = I6[2];
  I.m[0][1] = I.m[1][0] = I6[3];
  I.m[0][2] = I.m[2][0] = I6[4];
  I.m[1][2] = I.m[2][1] = I6[5];
  return (R * I) * transpose(R);
}

// Lumping into each joint's body: mass, centre of mass, then the inertias moved to it by the
// parallel-axis theorem, symmetrised (as topology.cpp's lump_bodies). The world's body is
// not part of the fixed-base model and is skipped.
template <int MaxModules, int MaxJoints>
inline void lump_bodies(const Descriptor<MaxModules>& d, const ModuleLibrary& library,
                        const ResolveWorkspace<MaxModules>& ws, JointTable<MaxJoints>& out) {
  Vec first_moment[MaxJoints];
  for (int b = 0; b < out.nv; ++b) first_moment[b] = tree::zero3<double>();
  for (int i = 0; i < d.module_count; ++i) {
    const int b = ws.body_of[i];
    if (b < 0) continue;
    const ModuleTypeSpec& t = library.types[d.modules[i].type];
    out.joints[b].mass += t.mass;
    first_moment[b] += t.mass * (ws.R[i] * vec(t.com) + ws.p[i]);
  }
  for (int b = 0; b < out.nv; ++b) {
    tree::JointSpec& j = out.joints[b];
    const int own = out.module_of_joint[b];
    const ModuleTypeSpec& t = library.types[d.modules[own].type];
    // Massless: any point will do; take the joint module's own centre of mass.
    const Vec com = j.mass > 0.0 ? (1.0 / j.mass) * first_moment[b]
                                 : ws.R[own] * vec(t.com) + ws.p[own];
    j.com[0] = com.x;
    j.com[1] = com.y;
    j.com[2] = com.z;
  }
  Mat lumped[MaxJoints];
  for (int b = 0; b < out.nv; ++b) lumped[b] = zero_mat();
  for (int i = 0; i < d.module_count; ++i) {
    const int b = ws.body_of[i];
    if (b < 0) continue;
    const ModuleTypeSpec& t = library.types[d.modules[i].type];
    const Vec dv = (ws.R[i] * vec(t.com) + ws.p[i]) - vec(out.joints[b].com);
    const Mat Ir = rotated_inertia(ws.R[i], t.inertia);
    const double dd[3] = {dv.x, dv.y, dv.z}, d2 = tree::dot(dv, dv);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        lumped[b].m[r][c] += Ir.m[r][c] + t.mass * ((r == c ? d2 : 0.0) - dd[r] * dd[c]);
  }
  for (int b = 0; b < out.nv; ++b) {
    const Mat& I = lumped[b];
    double* o = out.joints[b].inertia;
    o[0] = I.m[0][0];
    o[1] = I.m[1][1];
    o[2] = I.m[2][2];
    o[3] = 0.5 * (I.m[0][1] + I.m[1][0]);
    o[4] = 0.5 * (I.m[0][2] + I.m[2][0]);
    o[5] = 0.5 * (I.m[1][2] + I.m[2][1]);
  }
}

}  // namespace detail

/// Resolves a decoded descriptor (decode_descriptor succeeded with the same library) into
/// `out`. Errors: kOverlap (module named), kTooManyJoints, kBadJoint (a joint the tree
/// runtime's build_model would refuse: then nothing can build from `out`).
template <int MaxModules, int MaxJoints>
Status resolve_descriptor(const Descriptor<MaxModules>& d, const ModuleLibrary& library,
                          ResolveWorkspace<MaxModules>& ws, JointTable<MaxJoints>& out) {
  out.nv = 0;
  if (d.module_count <= 0) return status(kNoModules, -1);
  detail::module_poses(d, library, ws);
  const int overlap = detail::first_overlap(d, ws);
  if (overlap >= 0) return status(kOverlap, overlap);
  const Status joints = detail::add_joints(d, library, ws, out);
  if (joints.error != kOk) {
    out.nv = 0;
    return joints;
  }
  detail::lump_bodies(d, library, ws, out);
  for (int k = 0; k < 3; ++k) out.gravity[k] = d.gravity[k];
  for (int j = 0; j < out.nv; ++j) {
    if (tree::detail::check_spec(out.joints[j], j).error != tree::kOk) {
      const int module = out.module_of_joint[j];
      out.nv = 0;
      return status(kBadJoint, module);
    }
  }
  return status(kOk, -1);
}

}  // namespace descriptor
}  // namespace mbgen

#endif  // MBGEN_TOPOLOGY_DESCRIPTOR_RESOLVE_HPP
