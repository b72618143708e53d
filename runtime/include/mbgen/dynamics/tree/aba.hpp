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
inline Sym3<S> rotated_about(S c, S s, const Sym3<S>& A) {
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
inline Mat3<S> rotated_about(S c, S s, const Mat3<S>& B) {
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
inline Mat3<S> rotated(const Mat3<S>& E, const Mat3<S>& B) {
  Mat3<S> Et;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) Et.m[row][col] = E.m[col][row];
  return E * B * Et;
}

// [p x] M for a general M (column by column).
template <typename S>
inline Mat3<S> skew_times(const Vec3<S>& p, const Mat3<S>& M) {
  Mat3<S> r;
  for (int col = 0; col < 3; ++col) {
    const Vec3<S> x = cross(p, column(M, col));
    r.m[0][col] = x.x;
    r.m[1][col] = x.y;
    r.m[2][col] = x.z;
  }
  return r;
}

template <typename S>
inline Mat3<S> full(const Sym3<S>& A) {
  const Mat3<S> r = {{{A.xx, A.xy, A.xz}, {A.xy, A.yy, A.yz}, {A.xz, A.yz, A.zz}}};
  return r;
}

// An articulated inertia [[A, B], [B^T, Cm]] acting on motions (w, v).
template <typename S>
struct Articulated {
  Sym3<S> A;
  Mat3<S> B;
  Sym3<S> Cm;
};

template <typename S>
inline Force<S> operator*(const Articulated<S>& I, const Motion<S>& m) {
  return force(I.A * m.w + I.B * m.v, transpose_times(I.B, m.w) + I.Cm * m.v);
}

// The same inertia in B_parent's coordinates: rotated by the joint (and E_i), then shifted by
// the offset p of B_i's origin, with P = [p x]: A - B P + P B^T - P Cm P, B + P Cm, Cm.
template <typename S, int C>
Articulated<S> to_parent(const Model<S, C>& model, const Workspace<S, C>& ws, int i,
                         Articulated<S> I) {
  if (model.revolute[i]) {
    const S c = ws.cos_q[i], s = ws.sin_q[i];
    switch (model.axis[i]) {
      case 0: I.A = rotated_about<0>(c, s, I.A); I.B = rotated_about<0>(c, s, I.B);
              I.Cm = rotated_about<0>(c, s, I.Cm); break;
      case 1: I.A = rotated_about<1>(c, s, I.A); I.B = rotated_about<1>(c, s, I.B);
              I.Cm = rotated_about<1>(c, s, I.Cm); break;
      default: I.A = rotated_about<2>(c, s, I.A); I.B = rotated_about<2>(c, s, I.B);
               I.Cm = rotated_about<2>(c, s, I.Cm); break;
    }
  }
  if (model.rotated[i]) {
    I.A = rotate(model.E[i], I.A);
    I.B = rotated(model.E[i], I.B);
    I.Cm = rotate(model.E[i], I.Cm);
  }
  const Vec3<S>& p = ws.offset[i];
  const Mat3<S> PC = skew_times(p, full(I.Cm));
  Mat3<S> BT;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) BT.m[row][col] = I.B.m[col][row];
  const Mat3<S> PBt = skew_times(p, BT);          // P B^T; -B P = (P B^T)^T
  Mat3<S> PCt;                                   // (P Cm)^T = -Cm P
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) PCt.m[row][col] = PC.m[col][row];
  const Mat3<S> PCP = skew_times(p, PCt);        // -P Cm P
  Articulated<S> r;
  r.A.xx = I.A.xx + S(2) * PBt.m[0][0] + PCP.m[0][0];
  r.A.yy = I.A.yy + S(2) * PBt.m[1][1] + PCP.m[1][1];
  r.A.zz = I.A.zz + S(2) * PBt.m[2][2] + PCP.m[2][2];
  r.A.xy = I.A.xy + PBt.m[0][1] + PBt.m[1][0] + PCP.m[0][1];
  r.A.xz = I.A.xz + PBt.m[0][2] + PBt.m[2][0] + PCP.m[0][2];
  r.A.yz = I.A.yz + PBt.m[1][2] + PBt.m[2][1] + PCP.m[1][2];
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) r.B.m[row][col] = I.B.m[row][col] + PC.m[row][col];
  r.Cm = I.Cm;
  return r;
}

template <typename S>
inline void add(Articulated<S>& a, const Articulated<S>& b) {
  a.A += b.A;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) a.B.m[row][col] += b.B.m[row][col];
  a.Cm += b.Cm;
}

// A rigid body's inertia as an articulated one.
template <typename S>
inline Articulated<S> articulated(const BodyInertia<S>& b) {
  const Vec3<S> h = b.m * b.c;
  Articulated<S> r;
  r.A = about_origin(b.Ic, b.c, h);
  const Mat3<S> H = {{{S(0), -h.z, h.y}, {h.z, S(0), -h.x}, {-h.y, h.x, S(0)}}};
  r.B = H;
  const Sym3<S> m = {b.m, b.m, b.m, S(0), S(0), S(0)};
  r.Cm = m;
  return r;
}

template <typename S, int C>
inline Articulated<S> load(const Workspace<S, C>& ws, int i) {
  Articulated<S> r = {ws.IA_A[i], ws.IA_B[i], ws.IA_C[i]};
  return r;
}
template <typename S, int C>
inline void store(Workspace<S, C>& ws, int i, const Articulated<S>& I) {
  ws.IA_A[i] = I.A;
  ws.IA_B[i] = I.B;
  ws.IA_C[i] = I.Cm;
}

// Pass 2, one body: its joint's projections, then what it hands its parent.
template <typename S, int C>
void aba_backward_step(const Model<S, C>& model, Workspace<S, C>& ws, int i, const S* tau) {
  Articulated<S> I = load(ws, i);
  const Force<S> U = I * joint_motion(model, i, S(1));
  const S D = joint_force(model, i, U);
  const S D_inv = S(1) / D;
  const S u = tau[i] - joint_force(model, i, ws.pA[i]);
  ws.U[i] = U;
  ws.D_inv[i] = D_inv;
  ws.u[i] = u;
  const int p = model.parent[i];
  if (p < 0) return;
  // Ia = IA - U U^T / D, pa = pA + Ia c + U u / D.
  const Vec3<S> n = D_inv * U.n, f = D_inv * U.f;
  I.A.xx -= n.x * U.n.x;  I.A.yy -= n.y * U.n.y;  I.A.zz -= n.z * U.n.z;
  I.A.xy -= n.x * U.n.y;  I.A.xz -= n.x * U.n.z;  I.A.yz -= n.y * U.n.z;
  I.Cm.xx -= f.x * U.f.x;  I.Cm.yy -= f.y * U.f.y;  I.Cm.zz -= f.z * U.f.z;
  I.Cm.xy -= f.x * U.f.y;  I.Cm.xz -= f.x * U.f.z;  I.Cm.yz -= f.y * U.f.z;
  const S Un[3] = {U.n.x, U.n.y, U.n.z}, fv[3] = {f.x, f.y, f.z};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) I.B.m[row][col] -= Un[row] * fv[col];
  const Force<S> pa = ws.pA[i] + I * ws.c[i] + (u * D_inv) * U;
  Articulated<S> parent = load(ws, p);
  add(parent, to_parent(model, ws, i, I));
  store(ws, p, parent);
  ws.pA[p] += to_parent(model, ws, i, pa);
}

}  // namespace detail

/// q'' = M^-1 (tau - C q' - N) by the articulated-body algorithm.
template <typename S, int C>
void forward_dynamics_aba(const Model<S, C>& model, Workspace<S, C>& ws, const S* q,
                          const S* qd, const S* tau, S* qdd) {
  joint_transforms(model, ws, q);
  for (int i = 0; i < model.n; ++i) {   // velocities, bias forces, rigid inertias
    const int p = model.parent[i];
    const Motion<S> joint = joint_motion(model, i, qd[i]);
    const Motion<S> v = p < 0 ? joint : to_child(model, ws, i, ws.v[p]) + joint;
    ws.v[i] = v;
    ws.c[i] = cross(v, joint);
    ws.pA[i] = body_force(model.body[i], v, zero_motion<S>());
    detail::store(ws, i, detail::articulated(model.body[i]));
  }
  for (int i = model.n - 1; i >= 0; --i) detail::aba_backward_step(model, ws, i, tau);
  const Motion<S> base = detail::base_acceleration(model, true);
  for (int i = 0; i < model.n; ++i) {   // accelerations
    const int p = model.parent[i];
    Motion<S> a = to_child(model, ws, i, p < 0 ? base : ws.a[p]) + ws.c[i];
    qdd[i] = (ws.u[i] - dot(a, ws.U[i])) * ws.D_inv[i];
    ws.a[i] = a + joint_motion(model, i, qdd[i]);
  }
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_ABA_HPP
