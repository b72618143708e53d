// The articulated-body algorithm (Featherstone 2008, table 7.1) in each body's own frame: q'' in
// O(n), the forward dynamics of deep trees, where the factorisation of M costs O(n d^2). The
// articulated inertias are kept as three 3x3 blocks and carried to the parent by the joint's
// rotation about its coordinate axis and its translation (docs/dynamics.md). Fills ws.v, ws.c,
// ws.pA, ws.IA_*, ws.U, ws.D_inv, ws.u, ws.a. C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_ABA_HPP
#define MBGEN_DYNAMICS_TREE_ABA_HPP

#include "mbgen/dynamics/tree/kinematics.hpp"
#include "mbgen/dynamics/tree/rnea.hpp"

namespace mbgen {
namespace tree {

namespace detail {

// Rot_K A Rot_K^T for a symmetric A: the planar rotation of the (i, j) = (K+1, K+2) plane.
template <int K, typename S>
MBGEN_TREE_INLINE Sym3<S> rotated_about(S c, S s, const Sym3<S>& A) {
  S m[3][3] = {{A.xx, A.xy, A.xz}, {A.xy, A.yy, A.yz}, {A.xz, A.yz, A.zz}};
  const int i = (K + 1) % 3, j = (K + 2) % 3;
  const S ii = m[i][i], jj = m[j][j], ij = m[i][j], ik = m[i][K], jk = m[j][K];
  const S cc = c * c, ss = s * s, cs = c * s;
  m[i][i] = cc * ii - S(2) * cs * ij + ss * jj;
  m[j][j] = ss * ii + S(2) * cs * ij + cc * jj;
  m[i][j] = m[j][i] = cs * (ii - jj) + (cc - ss) * ij;
  m[i][K] = m[K][i] = c * ik - s * jk;
  m[j][K] = m[K][j] = s * ik + c * jk;
  const Sym3<S> r = {m[0][0], m[1][1], m[2][2], m[0][1], m[0][2], m[1][2]};
  return r;
}

// Rot_K B Rot_K^T for a general B.
template <int K, typename S>
MBGEN_TREE_INLINE Mat3<S> rotated_about(S c, S s, const Mat3<S>& B) {
  const int i = (K + 1) % 3, j = (K + 2) % 3;
  Mat3<S> r = B;
  for (int col = 0; col < 3; ++col) {   // rows: Rot B
    r.m[i][col] = c * B.m[i][col] - s * B.m[j][col];
    r.m[j][col] = s * B.m[i][col] + c * B.m[j][col];
  }
  for (int row = 0; row < 3; ++row) {   // columns: (Rot B) Rot^T
    const S x = r.m[row][i], y = r.m[row][j];
    r.m[row][i] = c * x - s * y;
    r.m[row][j] = s * x + c * y;
  }
  return r;
}

template <typename S>
MBGEN_TREE_INLINE Mat3<S> transposed(const Mat3<S>& M);

template <typename S>
MBGEN_TREE_INLINE Mat3<S> rotated(const Mat3<S>& E, const Mat3<S>& B) {
  return E * B * transposed(E);
}

template <typename S>
MBGEN_TREE_INLINE Mat3<S> transposed(const Mat3<S>& M) {
  Mat3<S> r;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) r.m[row][col] = M.m[col][row];
  return r;
}

// Adds the articulated inertia [[A, B], [B^T, Cm]] of body i, in B_i's coordinates, to its
// parent's in B_parent's: rotated by the joint (and E_i), then shifted by the offset p of B_i's
// origin. With P = [p x] the shift is B + P Cm, A + P B^T - (B + P Cm) P, Cm (Featherstone
// 2008, 2.21); entry (a, b) of P X^T is (p x row_b(X))_a. A, B, Cm are overwritten.
template <int K, typename S, int C>
MBGEN_TREE_INLINE void add_to_parent(const Model<S, C>& model, Workspace<S, C>& ws, int i,
                                     int parent) {
  Sym3<S>& A = ws.IA_A[i];
  Mat3<S>& B = ws.IA_B[i];
  Sym3<S>& Cm = ws.IA_C[i];
  if (model.revolute[i]) {
    const S c = ws.cos_q[i], s = ws.sin_q[i];
    A = rotated_about<K>(c, s, A);
    B = rotated_about<K>(c, s, B);
    Cm = rotated_about<K>(c, s, Cm);
  }
  if (model.rotated[i]) {
    A = rotate(model.E[i], A);
    B = rotated(model.E[i], B);
    Cm = rotate(model.E[i], Cm);
  }
  const Vec3<S>& p = ws.offset[i];
  const Vec3<S> Cx = vec3(Cm.xx, Cm.xy, Cm.xz), Cy = vec3(Cm.xy, Cm.yy, Cm.yz),
                Cz = vec3(Cm.xz, Cm.yz, Cm.zz);
  const Vec3<S> PCx = cross(p, Cx), PCy = cross(p, Cy), PCz = cross(p, Cz);   // columns of P Cm
  Vec3<S> row[3], row_p[3];
  Mat3<S>& Bp = ws.IA_B[parent];
  for (int a = 0; a < 3; ++a) {
    row[a] = vec3(B.m[a][0], B.m[a][1], B.m[a][2]);
    const Vec3<S> shifted = row[a] + vec3(component(PCx, a), component(PCy, a), component(PCz, a));
    Bp.m[a][0] += shifted.x;
    Bp.m[a][1] += shifted.y;
    Bp.m[a][2] += shifted.z;
    row_p[a] = shifted;
  }
  const Vec3<S> u0 = cross(p, row[0]), u1 = cross(p, row[1]), u2 = cross(p, row[2]);
  const Vec3<S> w0 = cross(p, row_p[0]), w1 = cross(p, row_p[1]), w2 = cross(p, row_p[2]);
  Sym3<S>& Ap = ws.IA_A[parent];
  Ap.xx += A.xx + u0.x + w0.x;
  Ap.yy += A.yy + u1.y + w1.y;
  Ap.zz += A.zz + u2.z + w2.z;
  Ap.xy += A.xy + u1.x + w0.y;
  Ap.xz += A.xz + u2.x + w0.z;
  Ap.yz += A.yz + u2.y + w1.z;
  ws.IA_C[parent] += Cm;
}

// A rigid body's inertia as an articulated one: [[I, [h x]], [-[h x], m 1]].
template <typename S, int C>
MBGEN_TREE_INLINE void store_rigid(Workspace<S, C>& ws, int i, const Inertia<S>& Y) {
  const Vec3<S>& h = Y.h;
  ws.IA_A[i] = Y.I;
  const Mat3<S> H = {{{S(0), -h.z, h.y}, {h.z, S(0), -h.x}, {-h.y, h.x, S(0)}}};
  ws.IA_B[i] = H;
  const Sym3<S> m = {Y.m, Y.m, Y.m, S(0), S(0), S(0)};
  ws.IA_C[i] = m;
}

// U = IA S for S = s e_K: the K-th column of the (w, v) block the joint moves.
template <int K, typename S, int C>
MBGEN_TREE_INLINE Force<S> joint_column(const Model<S, C>& model, const Workspace<S, C>& ws,
                                        int i) {
  const S sg = model.sign[i];
  const Sym3<S>& A = ws.IA_A[i];
  const Mat3<S>& B = ws.IA_B[i];
  const Sym3<S>& Cm = ws.IA_C[i];
  const Vec3<S> Acol = K == 0 ? vec3(A.xx, A.xy, A.xz)
                       : K == 1 ? vec3(A.xy, A.yy, A.yz) : vec3(A.xz, A.yz, A.zz);
  const Vec3<S> Ccol = K == 0 ? vec3(Cm.xx, Cm.xy, Cm.xz)
                       : K == 1 ? vec3(Cm.xy, Cm.yy, Cm.yz) : vec3(Cm.xz, Cm.yz, Cm.zz);
  if (model.revolute[i]) return force(sg * Acol, sg * vec3(B.m[K][0], B.m[K][1], B.m[K][2]));
  return force(sg * vec3(B.m[0][K], B.m[1][K], B.m[2][K]), sg * Ccol);
}

// Ia = IA - U U^T / D in place, with n = U.n / D and f = U.f / D.
template <typename S, int C>
MBGEN_TREE_INLINE void subtract_projection(Workspace<S, C>& ws, int i, const Force<S>& U,
                                           S D_inv) {
  Sym3<S>& A = ws.IA_A[i];
  Mat3<S>& B = ws.IA_B[i];
  Sym3<S>& Cm = ws.IA_C[i];
  const Vec3<S> n = D_inv * U.n, f = D_inv * U.f;
  A.xx -= n.x * U.n.x;  A.yy -= n.y * U.n.y;  A.zz -= n.z * U.n.z;
  A.xy -= n.x * U.n.y;  A.xz -= n.x * U.n.z;  A.yz -= n.y * U.n.z;
  Cm.xx -= f.x * U.f.x;  Cm.yy -= f.y * U.f.y;  Cm.zz -= f.z * U.f.z;
  Cm.xy -= f.x * U.f.y;  Cm.xz -= f.x * U.f.z;  Cm.yz -= f.y * U.f.z;
  const S Un[3] = {U.n.x, U.n.y, U.n.z}, fv[3] = {f.x, f.y, f.z};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) B.m[row][col] -= Un[row] * fv[col];
}

// [[A, B], [B^T, Cm]] m.
template <typename S, int C>
MBGEN_TREE_INLINE Force<S> articulated_times(const Workspace<S, C>& ws, int i,
                                             const Motion<S>& m) {
  const Mat3<S>& B = ws.IA_B[i];
  return force(ws.IA_A[i] * m.w + B * m.v, transpose_times(B, m.w) + ws.IA_C[i] * m.v);
}

// Pass 1: velocities, velocity-product accelerations, bias forces, rigid inertias.
struct AbaVelocityStep {
  template <int K, typename S, int C>
  static void run(const Model<S, C>& model, Workspace<S, C>& ws, const S* const& qd,
                  const int& i) {
    const int p = model.parent[i];
    Motion<S> v = p < 0 ? zero_motion<S>() : to_child<K>(model, ws, i, ws.v[p]);
    v = plus_joint<K>(model, i, v, qd[i]);
    ws.v[i] = v;
    ws.c[i] = cross_joint<K>(model, i, v, qd[i]);
    ws.pA[i] = body_force(model.body[i], v, zero_motion<S>());
    store_rigid(ws, i, model.spatial[i]);
  }
};

// Pass 2, one body: its joint's projections, then what it hands its parent.
struct AbaInertiaStep {
  template <int K, typename S, int C>
  static void run(const Model<S, C>& model, Workspace<S, C>& ws, const S* const& tau,
                  const int& i) {
    const Force<S> U = joint_column<K>(model, ws, i);
    const S D_inv = S(1) / joint_force<K>(model, i, U);
    const S u = tau[i] - joint_force<K>(model, i, ws.pA[i]);
    ws.U[i] = U;
    ws.D_inv[i] = D_inv;
    ws.u[i] = u;
    const int p = model.parent[i];
    if (p < 0) return;
    subtract_projection(ws, i, U, D_inv);
    const Force<S> pa = ws.pA[i] + articulated_times(ws, i, ws.c[i]) + (u * D_inv) * U;
    ws.pA[p] += tree::to_parent<K>(model, ws, i, pa);
    add_to_parent<K>(model, ws, i, p);
  }
};

// Pass 3: accelerations from the base out.
struct AbaAccelerationStep {
  template <int K, typename S, int C>
  static void run(const Model<S, C>& model, Workspace<S, C>& ws, const Motion<S>& base,
                  S* const& qdd, const int& i) {
    const int p = model.parent[i];
    const Motion<S> a = to_child<K>(model, ws, i, p < 0 ? base : ws.a[p]) + ws.c[i];
    qdd[i] = (ws.u[i] - dot(a, ws.U[i])) * ws.D_inv[i];
    ws.a[i] = plus_joint<K>(model, i, a, qdd[i]);
  }
};

}  // namespace detail

/// q'' = M^-1 (tau - C q' - N) by the articulated-body algorithm.
template <typename S, int C>
void forward_dynamics_aba(const Model<S, C>& model, Workspace<S, C>& ws, const S* q,
                          const S* qd, const S* tau, S* qdd) {
  joint_transforms(model, ws, q);
  for (int i = 0; i < model.n; ++i)
    by_axis<detail::AbaVelocityStep>(model.axis[i], model, ws, qd, i);
  for (int i = model.n - 1; i >= 0; --i)
    by_axis<detail::AbaInertiaStep>(model.axis[i], model, ws, tau, i);
  const Motion<S> base = detail::base_acceleration(model, true);
  for (int i = 0; i < model.n; ++i)
    by_axis<detail::AbaAccelerationStep>(model.axis[i], model, ws, base, qdd, i);
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_ABA_HPP
