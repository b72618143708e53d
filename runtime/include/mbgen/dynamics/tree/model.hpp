// The numeric model of a kinematic tree, built once from joint specifications (joint_spec.hpp)
// and never changed: parents, joint frames, body inertias, gravity, and the tree's sparsity.
// Templated on the scalar and on a compile-time capacity (the most joints it holds); C++11,
// freestanding, no heap. docs/dynamics.md ("Frames") says how the frames are chosen.
//
// Every body i has a frame B_i with its origin on the joint axis. At q = 0 its axes are those of
// the parent's frame, unless the joint axis is not a coordinate axis there; then they are turned
// by a constant rotation E_i so that it becomes the z axis. The pose of B_i in B_parent is then
// (E_i Rot_k(s_i q_i), r_i) for a revolute joint about axis k with sign s_i, and
// (E_i, r_i + E_i s_i e_k q_i) for a prismatic one. Module axes are coordinate axes of their
// parent, so for them E_i = 1 and the transforms cost a few products.
#ifndef MBGEN_DYNAMICS_TREE_MODEL_HPP
#define MBGEN_DYNAMICS_TREE_MODEL_HPP

#include "mbgen/dynamics/tree/joint_spec.hpp"
#include "mbgen/dynamics/tree/spatial.hpp"

namespace mbgen {
namespace tree {

template <typename S, int Capacity>
struct Model {
  static const int kCapacity = Capacity;

  int n;                          // joints (= degrees of freedom)
  int parent[Capacity];           // -1 for the world; parent[i] < i
  int depth[Capacity];            // 0 for a joint on the world
  bool revolute[Capacity];
  int axis[Capacity];             // k: the joint axis is sign * e_k in B_i
  S sign[Capacity];               // +1 or -1
  bool rotated[Capacity];         // E_i != 1
  Mat3<S> E[Capacity];            // B_i's axes at q = 0 in B_parent's (identity unless rotated)
  Vec3<S> r[Capacity];            // B_i's origin in B_parent at q = 0
  BodyInertia<S> body[Capacity];  // the body's inertia in B_i
  // The rotational inertia about the centre of mass split along its principal axes (detail::
  // split_inertia): I_c = least 1 + u u^T + w w^T with u, w = spread[i][0], [1], so that its world
  // form R I_c R^T = least 1 + (R u)(R u)^T + (R w)(R w)^T costs two rotated vectors.
  S least[Capacity];              // the least principal moment
  Vec3<S> spread[Capacity][2];    // sqrt(d_k - least) p_k for the two other principal axes p_k
  bool diagonal[Capacity];        // I_c diagonal (module bodies): spread[i][k] is along e_axis
  int spread_axis[Capacity][2];   // the coordinate axis of spread[i][k] when diagonal
  Inertia<S> spatial[Capacity];   // the same about B_i's origin (m, m c, I_c + m (c^2 1 - c c^T))
  Vec3<S> gravity;                // world
  // The point the world-frame sweeps take moments about: the first joint's point, so that the
  // inertias they sum stay those of a body near its base (about the world origin a tall mount
  // would make large terms that cancel, which float cannot afford).
  Vec3<S> origin;
  double lower[Capacity], upper[Capacity], effort[Capacity];   // as given
  // Tree sparsity: M_ij != 0 only if one of i, j is an ancestor of the other. Row i's pairs
  // are packed from row_offset[i]: entry t (0 <= t <= depth[i]) belongs to the ancestor t
  // levels up (t = 0: i itself), whose index is ancestor[row_offset[i] + t]. The mass matrix's
  // factor (ltdl.hpp) is stored the same way.
  static const int kPacked = Capacity * (Capacity + 1) / 2;
  int row_offset[Capacity];
  int ancestor[kPacked];
  int packed_size;
  bool chain;                     // parent[i] == i - 1 for all i: M has no structural zeros
};

namespace detail {

inline bool finite(double x) { return x == x && x - x == 0.0; }

inline bool all_finite(const double* x, int count) {
  for (int i = 0; i < count; ++i)
    if (!finite(x[i])) return false;
  return true;
}

// Principal minors of the symmetric matrix (xx, yy, zz, xy, xz, yz) all above -tol * scale^k.
inline bool positive_semidefinite(const double* I) {
  double scale = 0.0;
  for (int i = 0; i < 6; ++i) scale = magnitude(I[i]) > scale ? magnitude(I[i]) : scale;
  const double tol = 1e-9;
  const double xx = I[0], yy = I[1], zz = I[2], xy = I[3], xz = I[4], yz = I[5];
  const double s2 = scale * scale, s3 = s2 * scale;
  if (xx < -tol * scale || yy < -tol * scale || zz < -tol * scale) return false;
  if (xx * yy - xy * xy < -tol * s2 || xx * zz - xz * xz < -tol * s2 ||
      yy * zz - yz * yz < -tol * s2)
    return false;
  const double det = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) +
                     xz * (xy * yz - yy * xz);
  return det >= -tol * s3;
}

// An inertia about the centre of mass is physical when it is positive semi-definite and its
// second-moment matrix tr(I)/2 - I is too (the triangle inequality of the principal moments).
inline bool physical_inertia(const double* I) {
  if (!positive_semidefinite(I)) return false;
  const double half_trace = 0.5 * (I[0] + I[1] + I[2]);
  const double second_moment[6] = {half_trace - I[0], half_trace - I[1], half_trace - I[2],
                                   -I[3], -I[4], -I[5]};
  return positive_semidefinite(second_moment);
}

inline BuildStatus status(BuildError error, int joint) {
  BuildStatus s = {error, joint};
  return s;
}

inline BuildStatus check_spec(const JointSpec& j, int index) {
  if (j.parent < -1 || j.parent >= index) return status(kParentNotBefore, index);
  if (j.type != kRevolute && j.type != kPrismatic) return status(kUnknownJointType, index);
  if (!all_finite(j.axis, 3) || !all_finite(j.point, 3) || !finite(j.mass) ||
      !all_finite(j.com, 3) || !all_finite(j.inertia, 6) || j.lower != j.lower ||
      j.upper != j.upper || j.effort != j.effort)
    return status(kNotFinite, index);
  if (j.axis[0] == 0.0 && j.axis[1] == 0.0 && j.axis[2] == 0.0) return status(kZeroAxis, index);
  if (j.mass < 0.0) return status(kNegativeMass, index);
  if (!physical_inertia(j.inertia)) return status(kInertiaNotPhysical, index);
  if (j.lower > j.upper) return status(kLimitsReversed, index);
  return status(kOk, -1);
}

// A rotation whose third column is the unit vector u.
inline Mat3<double> frame_with_z(const Vec3<double>& u) {
  const Vec3<double> helper =
      magnitude(u.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
  Vec3<double> x = helper - dot(helper, u) * u;
  x = (1.0 / square_root(dot(x, x))) * x;
  const Vec3<double> y = cross(u, x);
  Mat3<double> E = {{{x.x, y.x, u.x}, {x.y, y.y, u.y}, {x.z, y.z, u.z}}};
  return E;
}

// Which coordinate axis u (unit) is, and its sign; -1 if none. Components below 1e-12 count as
// zero, so axes computed by rotating through multiples of 90 degrees are recognised.
inline int coordinate_axis(const Vec3<double>& u, double* sign) {
  const double tol = 1e-12;
  const double a[3] = {u.x, u.y, u.z};
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    if (magnitude(a[i]) < tol && magnitude(a[j]) < tol) {
      *sign = a[k] > 0.0 ? 1.0 : -1.0;
      return k;
    }
  }
  return -1;
}

// I = P diag(d) P^T, the columns of P the eigenvectors, by cyclic Jacobi rotations (Golub & Van
// Loan 2013, 8.5): each zeroes one off-diagonal entry; a 3x3 matrix converges in a few sweeps.
inline void symmetric_eigen(const Sym3<double>& I, double d[3], Mat3<double>& P) {
  double a[3][3] = {{I.xx, I.xy, I.xz}, {I.xy, I.yy, I.yz}, {I.xz, I.yz, I.zz}};
  P = identity3<double>();
  for (int sweep = 0; sweep < 32; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double all = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2] + 2.0 * off;
    if (off <= 1e-40 * all) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0.0 ? 1.0 : -1.0) /
                         (magnitude(theta) + square_root(theta * theta + 1.0));
        const double c = 1.0 / square_root(t * t + 1.0), s = t * c;
        for (int k = 0; k < 3; ++k) {   // A <- A J, P <- P J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
          const double pkp = P.m[k][p], pkq = P.m[k][q];
          P.m[k][p] = c * pkp - s * pkq;
          P.m[k][q] = s * pkp + c * pkq;
        }
        for (int k = 0; k < 3; ++k) {   // A <- J^T A
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
      }
    }
  }
  for (int k = 0; k < 3; ++k) d[k] = a[k][k];
}

template <typename S>
inline Vec3<S> to_scalar(const Vec3<double>& a);

// Model::least, spread and spread_axis of joint i from I_c in B_i: with d_m the least of the
// principal moments d_k, I_c = d_m 1 + sum over k != m of (d_k - d_m) p_k p_k^T.
template <typename S, int C>
void split_inertia(const Sym3<double>& Ic, int i, Model<S, C>& model) {
  double d[3];
  Mat3<double> P;
  symmetric_eigen(Ic, d, P);
  const int m = d[0] <= d[1] && d[0] <= d[2] ? 0 : d[1] <= d[2] ? 1 : 2;
  model.least[i] = S(d[m]);
  for (int j = 0; j < 2; ++j) {
    const int k = (m + 1 + j) % 3;
    const double excess = d[k] - d[m];
    model.spread[i][j] = to_scalar<S>(square_root(excess > 0.0 ? excess : 0.0) * column(P, k));
    model.spread_axis[i][j] = k;   // P = 1 when I_c is diagonal
  }
  model.diagonal[i] = Ic.xy == 0.0 && Ic.xz == 0.0 && Ic.yz == 0.0;
}

template <typename S>
inline Vec3<S> to_scalar(const Vec3<double>& a) {
  return vec3(S(a.x), S(a.y), S(a.z));
}

template <typename S>
inline Mat3<S> to_scalar(const Mat3<double>& A) {
  Mat3<S> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = S(A.m[i][j]);
  return r;
}

}  // namespace detail

/// Builds `model` from `count` joint specifications in parent-before-child order and the
/// gravity vector (world, m/s^2). On an error `model` is left unusable and the status names the
/// first offending joint. The frames are chosen in double whatever S, then rounded once.
template <typename S, int Capacity>
BuildStatus build_model(const JointSpec* joints, int count, const double gravity[3],
                        Model<S, Capacity>& model) {
  using detail::status;
  model.n = 0;
  if (count < 0) return status(kNegativeJointCount, -1);
  if (count > Capacity) return status(kTooManyJoints, -1);
  if (!detail::all_finite(gravity, 3)) return status(kNotFinite, -1);
  // World pose of each body frame at q = 0, in double.
  Mat3<double> Q[Capacity];
  Vec3<double> origin[Capacity];
  model.chain = true;
  model.packed_size = 0;
  for (int i = 0; i < count; ++i) {
    const JointSpec& j = joints[i];
    const BuildStatus checked = detail::check_spec(j, i);
    if (checked.error != kOk) return checked;
    const int p = j.parent;
    const Mat3<double> Qp = p < 0 ? identity3<double>() : Q[p];
    const Vec3<double> op = p < 0 ? zero3<double>() : origin[p];
    Vec3<double> a = vec3(j.axis[0], j.axis[1], j.axis[2]);
    a = (1.0 / square_root(dot(a, a))) * a;
    // Normalised again: a rotation that is off by rounding must not scale the next frame, or
    // the error would double at every level of a chain.
    Vec3<double> a_parent = transpose_times(Qp, a);
    a_parent = (1.0 / square_root(dot(a_parent, a_parent))) * a_parent;
    double sign = 1.0;
    const int k = detail::coordinate_axis(a_parent, &sign);
    const Mat3<double> E = k >= 0 ? identity3<double>() : detail::frame_with_z(a_parent);
    Q[i] = Qp * E;
    origin[i] = vec3(j.point[0], j.point[1], j.point[2]);
    model.parent[i] = p;
    model.depth[i] = p < 0 ? 0 : model.depth[p] + 1;
    model.revolute[i] = j.type == kRevolute;
    model.axis[i] = k >= 0 ? k : 2;
    model.sign[i] = S(sign);
    model.rotated[i] = k < 0;
    model.E[i] = detail::to_scalar<S>(E);
    model.r[i] = detail::to_scalar<S>(transpose_times(Qp, origin[i] - op));
    // The body in B_i: centre of mass and inertia turned into B_i's axes.
    const Vec3<double> com = vec3(j.com[0], j.com[1], j.com[2]);
    const Sym3<double> I_world = {j.inertia[0], j.inertia[1], j.inertia[2],
                                  j.inertia[3], j.inertia[4], j.inertia[5]};
    Mat3<double> Qt;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) Qt.m[row][col] = Q[i].m[col][row];
    const Sym3<double> I_body = rotate(Qt, I_world);
    model.body[i].m = S(j.mass);
    model.body[i].c = detail::to_scalar<S>(transpose_times(Q[i], com - origin[i]));
    const Sym3<S> Ic = {S(I_body.xx), S(I_body.yy), S(I_body.zz),
                        S(I_body.xy), S(I_body.xz), S(I_body.yz)};
    model.body[i].Ic = Ic;
    detail::split_inertia(I_body, i, model);
    const Vec3<S>& c = model.body[i].c;
    model.spatial[i].m = model.body[i].m;
    model.spatial[i].h = model.body[i].m * c;
    model.spatial[i].I = about_origin(Ic, c, model.spatial[i].h);
    model.lower[i] = j.lower;
    model.upper[i] = j.upper;
    model.effort[i] = j.effort;
    model.row_offset[i] = model.packed_size;
    for (int a = i; a >= 0; a = model.parent[a]) model.ancestor[model.packed_size++] = a;
    if (p != i - 1) model.chain = false;
  }
  model.gravity = vec3(S(gravity[0]), S(gravity[1]), S(gravity[2]));
  model.origin = count > 0 ? detail::to_scalar<S>(origin[0]) : zero3<S>();
  model.n = count;
  return status(kOk, -1);
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_MODEL_HPP
