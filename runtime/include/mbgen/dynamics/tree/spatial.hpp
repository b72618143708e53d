// The small spatial algebra of the tree algorithms (docs/dynamics.md, "The recursive engine"):
// 3-vectors, symmetric and general 3x3 matrices, motion and force vectors, rigid-body inertias.
// Plain structs and inline functions on any floating-point Scalar; C++11, freestanding (no heap,
// no exceptions, no library beyond <math.h>), so that the host and the firmware compile the same
// source.
//
// A motion m = (w, v) is an angular velocity w and the linear velocity v of the body point at
// the frame's origin; a force f = (n, f) is a moment n about the origin and a force f
// (Featherstone 2008, ch. 2, in 3-vector form). Rotations about a coordinate axis are given by
// their cosine and sine, so that the joint transforms of aligned axes cost a few products.
#ifndef MBGEN_DYNAMICS_TREE_SPATIAL_HPP
#define MBGEN_DYNAMICS_TREE_SPATIAL_HPP

#include <math.h>

// The small functions of the hot loops are forced inline: a call per 3-vector operation, or a
// struct returned through memory, costs more than the arithmetic.
#if defined(__GNUC__)
#define MBGEN_TREE_INLINE inline __attribute__((always_inline))
#else
#define MBGEN_TREE_INLINE inline
#endif

namespace mbgen {
namespace tree {

MBGEN_TREE_INLINE float square_root(float x) { return sqrtf(x); }
MBGEN_TREE_INLINE double square_root(double x) { return sqrt(x); }
MBGEN_TREE_INLINE float magnitude(float x) { return fabsf(x); }
MBGEN_TREE_INLINE double magnitude(double x) { return fabs(x); }

// sin and cos of every joint angle are a tenth of an RNEA; the library's calls cannot be
// inlined or vectorised, so the runtime has its own, within an ulp or two of them: Cody-Waite
// reduction x = j pi/2 + r, |r| <= pi/4, with pi/2 split into parts whose products with j are
// exact, then the Taylor series of sin r and cos r up to the first term below half an ulp.
// Angles beyond the exact range of the reduction go to the library.
const double kSinCosLimit = 1e6;   // |x| below: the reduction is exact (|j| < 2^20)
const float kSinCosLimitFloat = 4000.0f;   // (|j| < 2^12)

/// sin and cos of |x| < kSinCosLimit without a branch, so that loops over joints vectorise.
MBGEN_TREE_INLINE void sin_cos_reduced(double x, double* s, double* c) {
  x = magnitude(x) < kSinCosLimit ? x : 0.0;   // keeps the int conversion defined (NaN too)
  // j = round(x 2 / pi): adding and subtracting 1.5 2^52 rounds to an integer, branch-free.
  const double jd = (x * 0.63661977236758138 + 6755399441055744.0) - 6755399441055744.0;
  const int j = static_cast<int>(jd);
  const double r = ((x - jd * 1.570796325802803) - jd * 9.9209357916352214e-10) -
                   jd * 5.1701829817941051e-19;   // 30 + 30 + 53 bits of pi/2
  const double r2 = r * r;
  const double sr =
      r + r * r2 * (-0.16666666666666666 + r2 * (0.0083333333333333332 +
      r2 * (-0.00019841269841269841 + r2 * (2.7557319223985893e-06 +
      r2 * (-2.505210838544172e-08 + r2 * (1.6059043836821613e-10 +
      r2 * (-7.6471637318198164e-13 + r2 * 2.8114572543455206e-15)))))));
  const double cr =
      1.0 + r2 * (-0.5 + r2 * (0.041666666666666664 + r2 * (-0.0013888888888888889 +
      r2 * (2.4801587301587302e-05 + r2 * (-2.7557319223985888e-07 +
      r2 * (2.08767569878681e-09 + r2 * (-1.1470745597729725e-11 +
      r2 * (4.7794773323873853e-14 + r2 * -1.5619206968586225e-16))))))));
  // Quadrant j mod 4: (sin, cos) = (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr).
  const bool swap = (j & 1) != 0;
  const double s0 = swap ? cr : sr, c0 = swap ? sr : cr;
  *s = (j & 2) != 0 ? -s0 : s0;
  *c = ((j + 1) & 2) != 0 ? -c0 : c0;
}

MBGEN_TREE_INLINE void sin_cos_reduced(float x, float* s, float* c) {
  x = magnitude(x) < kSinCosLimitFloat ? x : 0.0f;
  const float jf = (x * 0.636619772f + 12582912.0f) - 12582912.0f;   // 1.5 2^23
  const int j = static_cast<int>(jf);
  const float r = ((x - jf * 1.5703125f) - jf * 0.000483751297f) - jf * 7.54978995e-08f;
  const float r2 = r * r;
  const float sr = r + r * r2 * (-0.166666667f + r2 * (0.00833333333f +
                   r2 * (-0.000198412698f + r2 * 2.75573192e-06f)));
  const float cr = 1.0f + r2 * (-0.5f + r2 * (0.0416666667f + r2 * (-0.00138888889f +
                   r2 * (2.48015873e-05f + r2 * -2.75573192e-07f))));
  const bool swap = (j & 1) != 0;
  const float s0 = swap ? cr : sr, c0 = swap ? sr : cr;
  *s = (j & 2) != 0 ? -s0 : s0;
  *c = ((j + 1) & 2) != 0 ? -c0 : c0;
}

MBGEN_TREE_INLINE bool sin_cos_in_range(double x) { return magnitude(x) < kSinCosLimit; }
MBGEN_TREE_INLINE bool sin_cos_in_range(float x) { return magnitude(x) < kSinCosLimitFloat; }
MBGEN_TREE_INLINE void sin_cos_library(double x, double* s, double* c) {
  *s = sin(x);
  *c = cos(x);
}
MBGEN_TREE_INLINE void sin_cos_library(float x, float* s, float* c) {
  *s = sinf(x);
  *c = cosf(x);
}

/// sin and cos of any x (NaN gives NaN).
template <typename S>
MBGEN_TREE_INLINE void sin_cos(S x, S* s, S* c) {
  if (sin_cos_in_range(x)) {
    sin_cos_reduced(x, s, c);
  } else {
    sin_cos_library(x, s, c);
  }
}

template <typename S>
struct Vec3 {
  S x, y, z;
};

template <typename S>
MBGEN_TREE_INLINE Vec3<S> vec3(S x, S y, S z) {
  Vec3<S> r = {x, y, z};
  return r;
}
template <typename S>
MBGEN_TREE_INLINE Vec3<S> zero3() {
  return vec3<S>(S(0), S(0), S(0));
}
template <typename S>
MBGEN_TREE_INLINE Vec3<S> operator+(const Vec3<S>& a, const Vec3<S>& b) {
  return vec3(a.x + b.x, a.y + b.y, a.z + b.z);
}
template <typename S>
MBGEN_TREE_INLINE Vec3<S> operator-(const Vec3<S>& a, const Vec3<S>& b) {
  return vec3(a.x - b.x, a.y - b.y, a.z - b.z);
}
template <typename S>
MBGEN_TREE_INLINE Vec3<S> operator-(const Vec3<S>& a) {
  return vec3(-a.x, -a.y, -a.z);
}
template <typename S>
MBGEN_TREE_INLINE Vec3<S> operator*(S k, const Vec3<S>& a) {
  return vec3(k * a.x, k * a.y, k * a.z);
}
template <typename S>
MBGEN_TREE_INLINE Vec3<S>& operator+=(Vec3<S>& a, const Vec3<S>& b) {
  a.x += b.x;
  a.y += b.y;
  a.z += b.z;
  return a;
}
template <typename S>
MBGEN_TREE_INLINE Vec3<S>& operator-=(Vec3<S>& a, const Vec3<S>& b) {
  a.x -= b.x;
  a.y -= b.y;
  a.z -= b.z;
  return a;
}
template <typename S>
MBGEN_TREE_INLINE S dot(const Vec3<S>& a, const Vec3<S>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename S>
MBGEN_TREE_INLINE Vec3<S> cross(const Vec3<S>& a, const Vec3<S>& b) {
  return vec3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
/// Component k (0, 1, 2) of a.
template <typename S>
MBGEN_TREE_INLINE S component(const Vec3<S>& a, int k) {
  return k == 0 ? a.x : k == 1 ? a.y : a.z;
}
template <typename S>
MBGEN_TREE_INLINE S& component(Vec3<S>& a, int k) {
  return k == 0 ? a.x : k == 1 ? a.y : a.z;
}

/// A symmetric 3x3 matrix by its six distinct entries.
template <typename S>
struct Sym3 {
  S xx, yy, zz, xy, xz, yz;
};

template <typename S>
MBGEN_TREE_INLINE Vec3<S> operator*(const Sym3<S>& I, const Vec3<S>& w) {
  return vec3(I.xx * w.x + I.xy * w.y + I.xz * w.z, I.xy * w.x + I.yy * w.y + I.yz * w.z,
              I.xz * w.x + I.yz * w.y + I.zz * w.z);
}
template <typename S>
MBGEN_TREE_INLINE Sym3<S>& operator+=(Sym3<S>& a, const Sym3<S>& b) {
  a.xx += b.xx;
  a.yy += b.yy;
  a.zz += b.zz;
  a.xy += b.xy;
  a.xz += b.xz;
  a.yz += b.yz;
  return a;
}

/// A 3x3 matrix, row-major.
template <typename S>
struct Mat3 {
  S m[3][3];
};

template <typename S>
MBGEN_TREE_INLINE Mat3<S> identity3() {
  Mat3<S> r = {{{S(1), S(0), S(0)}, {S(0), S(1), S(0)}, {S(0), S(0), S(1)}}};
  return r;
}
template <typename S>
MBGEN_TREE_INLINE Vec3<S> operator*(const Mat3<S>& R, const Vec3<S>& a) {
  return vec3(R.m[0][0] * a.x + R.m[0][1] * a.y + R.m[0][2] * a.z,
              R.m[1][0] * a.x + R.m[1][1] * a.y + R.m[1][2] * a.z,
              R.m[2][0] * a.x + R.m[2][1] * a.y + R.m[2][2] * a.z);
}
/// R^T a.
template <typename S>
MBGEN_TREE_INLINE Vec3<S> transpose_times(const Mat3<S>& R, const Vec3<S>& a) {
  return vec3(R.m[0][0] * a.x + R.m[1][0] * a.y + R.m[2][0] * a.z,
              R.m[0][1] * a.x + R.m[1][1] * a.y + R.m[2][1] * a.z,
              R.m[0][2] * a.x + R.m[1][2] * a.y + R.m[2][2] * a.z);
}
template <typename S>
MBGEN_TREE_INLINE Mat3<S> operator*(const Mat3<S>& A, const Mat3<S>& B) {
  Mat3<S> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.m[i][j] = A.m[i][0] * B.m[0][j] + A.m[i][1] * B.m[1][j] + A.m[i][2] * B.m[2][j];
  return r;
}
/// Column j of R.
template <typename S>
MBGEN_TREE_INLINE Vec3<S> column(const Mat3<S>& R, int j) {
  return vec3(R.m[0][j], R.m[1][j], R.m[2][j]);
}
/// R S R^T for a symmetric S.
template <typename S>
MBGEN_TREE_INLINE Sym3<S> rotate(const Mat3<S>& R, const Sym3<S>& I) {
  Vec3<S> RI[3];   // rows of R I
  for (int i = 0; i < 3; ++i) {
    const Vec3<S> row = vec3(R.m[i][0], R.m[i][1], R.m[i][2]);
    RI[i] = I * row;   // (R I)_i. = I R_i. since I is symmetric
  }
  const Vec3<S> r0 = vec3(R.m[0][0], R.m[0][1], R.m[0][2]);
  const Vec3<S> r1 = vec3(R.m[1][0], R.m[1][1], R.m[1][2]);
  const Vec3<S> r2 = vec3(R.m[2][0], R.m[2][1], R.m[2][2]);
  Sym3<S> r;
  r.xx = dot(RI[0], r0);
  r.yy = dot(RI[1], r1);
  r.zz = dot(RI[2], r2);
  r.xy = dot(RI[0], r1);
  r.xz = dot(RI[0], r2);
  r.yz = dot(RI[1], r2);
  return r;
}

// ---- Rotations about coordinate axis k by the angle with cosine c and sine s. ----------------

/// Rot_k a.
template <typename S>
MBGEN_TREE_INLINE Vec3<S> rotate_about(int k, S c, S s, const Vec3<S>& a) {
  if (k == 0) return vec3(a.x, c * a.y - s * a.z, s * a.y + c * a.z);
  if (k == 1) return vec3(c * a.x + s * a.z, a.y, c * a.z - s * a.x);
  return vec3(c * a.x - s * a.y, s * a.x + c * a.y, a.z);
}
/// Rot_k^T a.
template <typename S>
MBGEN_TREE_INLINE Vec3<S> unrotate_about(int k, S c, S s, const Vec3<S>& a) {
  return rotate_about(k, c, -s, a);
}
/// R <- R Rot_K in place: the columns of R other than K rotated into each other.
template <int K, typename S>
MBGEN_TREE_INLINE void rotate_columns(Mat3<S>& R, S c, S s) {
  const int i = (K + 1) % 3, j = (K + 2) % 3;   // Rot_K maps e_i to c e_i + s e_j
  for (int row = 0; row < 3; ++row) {
    const S a = R.m[row][i], b = R.m[row][j];
    R.m[row][i] = c * a + s * b;
    R.m[row][j] = c * b - s * a;
  }
}

/// R Rot_k: the columns of R other than k rotated into each other.
template <typename S>
MBGEN_TREE_INLINE Mat3<S> times_rotation_about(const Mat3<S>& R, int k, S c, S s) {
  const int i = (k + 1) % 3, j = (k + 2) % 3;   // Rot_k maps e_i to c e_i + s e_j
  Mat3<S> r = R;
  for (int row = 0; row < 3; ++row) {
    r.m[row][i] = c * R.m[row][i] + s * R.m[row][j];
    r.m[row][j] = c * R.m[row][j] - s * R.m[row][i];
  }
  return r;
}

// ---- Motions and forces. -------------------------------------------------------------------

template <typename S>
struct Motion {
  Vec3<S> w, v;   // angular velocity; linear velocity of the point at the origin
};
template <typename S>
struct Force {
  Vec3<S> n, f;   // moment about the origin; force
};

template <typename S>
MBGEN_TREE_INLINE Motion<S> motion(const Vec3<S>& w, const Vec3<S>& v) {
  Motion<S> m = {w, v};
  return m;
}
template <typename S>
MBGEN_TREE_INLINE Force<S> force(const Vec3<S>& n, const Vec3<S>& f) {
  Force<S> r = {n, f};
  return r;
}
template <typename S>
MBGEN_TREE_INLINE Motion<S> zero_motion() {
  return motion(zero3<S>(), zero3<S>());
}
template <typename S>
MBGEN_TREE_INLINE Force<S> zero_force() {
  return force(zero3<S>(), zero3<S>());
}
template <typename S>
MBGEN_TREE_INLINE Motion<S> operator+(const Motion<S>& a, const Motion<S>& b) {
  return motion(a.w + b.w, a.v + b.v);
}
template <typename S>
MBGEN_TREE_INLINE Motion<S> operator-(const Motion<S>& a, const Motion<S>& b) {
  return motion(a.w - b.w, a.v - b.v);
}
template <typename S>
MBGEN_TREE_INLINE Motion<S> operator*(S k, const Motion<S>& a) {
  return motion(k * a.w, k * a.v);
}
template <typename S>
MBGEN_TREE_INLINE Force<S> operator+(const Force<S>& a, const Force<S>& b) {
  return force(a.n + b.n, a.f + b.f);
}
template <typename S>
MBGEN_TREE_INLINE Force<S> operator-(const Force<S>& a, const Force<S>& b) {
  return force(a.n - b.n, a.f - b.f);
}
template <typename S>
MBGEN_TREE_INLINE Force<S> operator*(S k, const Force<S>& a) {
  return force(k * a.n, k * a.f);
}
template <typename S>
MBGEN_TREE_INLINE Force<S>& operator+=(Force<S>& a, const Force<S>& b) {
  a.n += b.n;
  a.f += b.f;
  return a;
}
/// The power pairing m . f.
template <typename S>
MBGEN_TREE_INLINE S dot(const Motion<S>& m, const Force<S>& f) {
  return dot(m.w, f.n) + dot(m.v, f.f);
}
/// a x b (the Lie bracket: the rate of change of b carried along by a).
template <typename S>
MBGEN_TREE_INLINE Motion<S> cross(const Motion<S>& a, const Motion<S>& b) {
  return motion(cross(a.w, b.w), cross(a.w, b.v) + cross(a.v, b.w));
}
/// a x* f: the rate of change of a force f carried along by the motion a.
template <typename S>
MBGEN_TREE_INLINE Force<S> cross(const Motion<S>& a, const Force<S>& f) {
  return force(cross(a.w, f.n) + cross(a.v, f.f), cross(a.w, f.f));
}

// ---- Rigid-body inertias. ------------------------------------------------------------------

/// A body's inertia in its own frame: mass, centre of mass, rotational inertia about the centre
/// of mass. The recursive Newton-Euler algorithm uses this form (the cheapest force law).
template <typename S>
struct BodyInertia {
  S m;
  Vec3<S> c;
  Sym3<S> Ic;
};

/// A spatial inertia about a frame's origin: mass m, first moment h = m c, rotational inertia I
/// about the origin. Closed under addition (composite bodies) and, with m = 0, also the form of
/// its own time derivative.
template <typename S>
struct Inertia {
  S m;
  Vec3<S> h;
  Sym3<S> I;
};

template <typename S>
MBGEN_TREE_INLINE Inertia<S> zero_inertia() {
  Inertia<S> r = {S(0), zero3<S>(), {S(0), S(0), S(0), S(0), S(0), S(0)}};
  return r;
}
template <typename S>
MBGEN_TREE_INLINE Inertia<S>& operator+=(Inertia<S>& a, const Inertia<S>& b) {
  a.m += b.m;
  a.h += b.h;
  a.I += b.I;
  return a;
}
/// Y m = (I w + h x v, m v - h x w).
template <typename S>
MBGEN_TREE_INLINE Force<S> operator*(const Inertia<S>& Y, const Motion<S>& a) {
  return force(Y.I * a.w + cross(Y.h, a.v), Y.m * a.v - cross(Y.h, a.w));
}
/// I_c + m (|c|^2 1 - c c^T) with h = m c: the inertia about the origin of a body of mass m,
/// first moment h and inertia Ic about its centre of mass c.
template <typename S>
MBGEN_TREE_INLINE Sym3<S> about_origin(const Sym3<S>& Ic, const Vec3<S>& c, const Vec3<S>& h) {
  const S hc = dot(h, c);
  Sym3<S> r;
  r.xx = Ic.xx + hc - h.x * c.x;
  r.yy = Ic.yy + hc - h.y * c.y;
  r.zz = Ic.zz + hc - h.z * c.z;
  r.xy = Ic.xy - h.x * c.y;
  r.xz = Ic.xz - h.x * c.z;
  r.yz = Ic.yz - h.y * c.z;
  return r;
}

/// dY/dt for an inertia Y about a fixed origin carried along by the body's motion v = (w, u):
/// v x* Y - Y v x, itself of inertia form with mass 0 (docs/dynamics.md): h' = m u + w x h,
/// I' = [w x] I - I [w x] + 2 (u . h) 1 - u h^T - h u^T.
template <typename S>
MBGEN_TREE_INLINE Inertia<S> inertia_rate(const Inertia<S>& Y, const Motion<S>& v) {
  const Vec3<S>& w = v.w;
  const Vec3<S>& u = v.v;
  const Vec3<S> wx = cross(w, vec3(Y.I.xx, Y.I.xy, Y.I.xz));   // columns of [w x] I
  const Vec3<S> wy = cross(w, vec3(Y.I.xy, Y.I.yy, Y.I.yz));
  const Vec3<S> wz = cross(w, vec3(Y.I.xz, Y.I.yz, Y.I.zz));
  const S uh2 = S(2) * dot(u, Y.h);
  Inertia<S> r;
  r.m = S(0);
  r.h = Y.m * u + cross(w, Y.h);
  r.I.xx = S(2) * wx.x + uh2 - S(2) * u.x * Y.h.x;
  r.I.yy = S(2) * wy.y + uh2 - S(2) * u.y * Y.h.y;
  r.I.zz = S(2) * wz.z + uh2 - S(2) * u.z * Y.h.z;
  r.I.xy = wy.x + wx.y - u.x * Y.h.y - u.y * Y.h.x;
  r.I.xz = wz.x + wx.z - u.x * Y.h.z - u.z * Y.h.x;
  r.I.yz = wz.y + wy.z - u.y * Y.h.z - u.z * Y.h.y;
  return r;
}

/// The force I a + v x* I v of a body moving with v and accelerating with a, from its
/// centre-of-mass form: F = m (a_v + a_w x c + v_w x (v_v + v_w x c)), N = Ic a_w +
/// v_w x Ic v_w + c x F.
template <typename S>
MBGEN_TREE_INLINE Force<S> body_force(const BodyInertia<S>& I, const Motion<S>& v, const Motion<S>& a) {
  const Vec3<S> v_com = v.v + cross(v.w, I.c);
  const Vec3<S> f = I.m * (a.v + cross(a.w, I.c) + cross(v.w, v_com));
  const Vec3<S> n = I.Ic * a.w + cross(v.w, I.Ic * v.w) + cross(I.c, f);
  return force(n, f);
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_SPATIAL_HPP
