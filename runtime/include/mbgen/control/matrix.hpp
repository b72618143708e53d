// A minimal fixed-capacity matrix layer for the controllers and the estimator, written so that
// the same headers compile into the host runtime and into the firmware: C++11, no heap, no
// exceptions, no STL, only <math.h>.
//
// Matrix<T, MaxRows, MaxCols> holds up to MaxRows x MaxCols entries inline and carries its
// run-time size (rows() <= MaxRows, cols() <= MaxCols). Entries are stored row-major and
// contiguous with stride cols(), so data() is exactly the row-major array that the model
// interface (mbgen::NumericModel, generated models) reads and writes. A vector is a matrix with
// one column. Operations are free functions whose output must not alias an input; sizes are the
// caller's responsibility (they are fixed once at initialisation and checked there).
//
// Compiled with MBGEN_BLACKFIN_DSP defined, the dense products, transposes and scaled sums go
// through the Blackfin DSP run-time library (matrix.h, vector.h; float: the f names, double: the
// unsuffixed ones), as the Blackfin firmware runs them; on the host they link against mbgen's
// implementation in targets/blackfin/dsp. The choice is part of the inline namespace, so both builds can
// live in one program (the tests compare them).
//
// The estimator's big products have structurally sparse left operands (F = [0 I; * *], its
// exponential, I - K H; and a tree's branches that meet only at a fixed base do not couple at
// all), and their results are symmetric covariances. multiply_sparse, multiply_transposed_upper
// and add_transposed_product_upper exploit both in either build: they skip the left operand's
// zero entries (a zero costs one comparison instead of a multiply-add, which on a Blackfin's
// emulated float is ~130 cycles) and compute only an upper triangle. Skipping an exact zero
// changes no sum (x + 0 * y == x for finite y).
#pragma once

#include <math.h>

#if defined(MBGEN_BLACKFIN_DSP)
#include <matrix.h>
#include <vector.h>
#define MBGEN_CONTROL_BACKEND blackfin_dsp
#else
#define MBGEN_CONTROL_BACKEND portable
#endif

namespace mbgen {
namespace control {
inline namespace MBGEN_CONTROL_BACKEND {

inline float math_sqrt(float x) { return sqrtf(x); }
inline double math_sqrt(double x) { return sqrt(x); }
template <typename T> inline T math_abs(T x) { return x < T(0) ? -x : x; }

template <typename T, int MaxRows, int MaxCols = 1>
class Matrix {
 public:
  typedef T Scalar;
  static const int kMaxRows = MaxRows;
  static const int kMaxCols = MaxCols;

  Matrix() : rows_(0), cols_(0) {}
  Matrix(int rows, int cols) : rows_(0), cols_(0) { resize(rows, cols); }

  /// Sets the size and zeroes every entry. Returns false (and leaves the matrix empty) if the
  /// size exceeds the capacity.
  bool resize(int rows, int cols) {
    if (rows < 0 || cols < 0 || rows > MaxRows || cols > MaxCols) {
      rows_ = cols_ = 0;
      return false;
    }
    rows_ = rows;
    cols_ = cols;
    set_zero();
    return true;
  }
  void set_zero() {
    for (int i = 0; i < rows_ * cols_; ++i) data_[i] = T(0);
  }
  void set_identity() {
    set_zero();
    for (int i = 0; i < rows_ && i < cols_; ++i) (*this)(i, i) = T(1);
  }
  /// Copies rows() * cols() entries from a row-major array.
  void assign(const T* values) {
    for (int i = 0; i < rows_ * cols_; ++i) data_[i] = values[i];
  }

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int size() const { return rows_ * cols_; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator()(int i, int j) { return data_[i * cols_ + j]; }
  const T& operator()(int i, int j) const { return data_[i * cols_ + j]; }
  T& operator[](int i) { return data_[i]; }
  const T& operator[](int i) const { return data_[i]; }

 private:
  int rows_, cols_;
  T data_[MaxRows * MaxCols];
};

/// C = A B, skipping A's zero entries (both builds: see the header comment).
namespace detail {
// Bit k set where row r of M has a nonzero in column k (columns beyond 64 are not tracked:
// such a row reports every bit, so nothing is skipped for it).
template <typename M>
unsigned long long nonzero_mask(const M& m, int r) {
  if (m.cols() > 64) return ~0ULL;
  unsigned long long mask = 0, bit = 1;
  const typename M::Scalar* row = &m(r, 0);
  for (int k = 0; k < m.cols(); ++k, bit <<= 1)
    if (!(row[k] == 0)) mask |= bit;
  return mask;
}
}  // namespace detail

// The inner loops run over row pointers: a small core's compiler (-Os) then keeps them to a
// load, a fused multiply-add and a store instead of recomputing i * cols + j. A row of B that
// is at least a quarter zero is walked by the list of its nonzero columns (the quadruped's P
// and A are half zero: its front and rear halves never couple), a fuller row by the plain loop
// (an indexed multiply-add costs a Cortex-M4F two instructions more).
template <typename MA, typename MB, typename MC>
void multiply_sparse(const MA& A, const MB& B, MC& C) {
  typedef typename MB::Scalar TB;
  C.resize(A.rows(), B.cols());
  const int cols = B.cols();
  short index[MB::kMaxRows * MB::kMaxCols];
  int count[MB::kMaxRows];
  for (int k = 0; k < B.rows(); ++k) {
    const TB* b = &B(k, 0);
    short* list = index + k * cols;
    int n = 0;
    for (int j = 0; j < cols; ++j)
      if (!(b[j] == 0)) list[n++] = static_cast<short>(j);
    count[k] = n;
  }
  for (int i = 0; i < A.rows(); ++i) {
    typename MC::Scalar* c = &C(i, 0);
    for (int k = 0; k < A.cols(); ++k) {
      const typename MA::Scalar a = A(i, k);
      if (a == 0) continue;
      const TB* b = &B(k, 0);
      if (4 * count[k] > 3 * cols) {   // mostly full: the plain loop is the cheaper walk
        for (int j = 0; j < cols; ++j) c[j] += a * b[j];
      } else {
        const short* list = index + k * cols;
        for (int t = 0; t < count[k]; ++t) c[list[t]] += a * b[list[t]];
      }
    }
  }
}

/// C = A B^T where the caller knows C to be symmetric, e.g. A P A^T = A (A P)^T for symmetric P:
/// only the upper triangle is computed (from A's nonzero entries); the lower one is left zero
/// until mirror_upper. An entry whose rows share no nonzero column is zero without a product.
template <typename MA, typename MB, typename MC>
void multiply_transposed_upper(const MA& A, const MB& B, MC& C) {
  typedef typename MA::Scalar T;
  C.resize(A.rows(), B.rows());
  unsigned long long b_mask[MB::kMaxRows];
  for (int j = 0; j < B.rows(); ++j) b_mask[j] = detail::nonzero_mask(B, j);
  // Row i of A is gathered once into its nonzero entries; each C(i, j) is then their dot
  // product with row j of B, summed in the order of k as a dense product would.
  int index[MA::kMaxCols];
  T value[MA::kMaxCols];
  for (int i = 0; i < A.rows(); ++i) {
    const T* a = &A(i, 0);
    int count = 0;
    unsigned long long a_mask = A.cols() > 64 ? ~0ULL : 0, bit = 1;
    for (int k = 0; k < A.cols(); ++k, bit <<= 1)
      if (!(a[k] == 0)) {
        index[count] = k;
        value[count] = a[k];
        ++count;
        a_mask |= bit;
      }
    typename MC::Scalar* c = &C(i, 0);
    for (int j = i; j < B.rows(); ++j) {
      if ((a_mask & b_mask[j]) == 0) continue;   // stays the zero resize() wrote
      const typename MB::Scalar* b = &B(j, 0);
      T sum = 0;
      for (int t = 0; t < count; ++t) sum += value[t] * b[index[t]];
      c[j] = sum;
    }
  }
}

/// The upper triangle of C += A^T B, where the caller knows A^T B to be symmetric (K R K^T with
/// A = K^T and B = R K^T), from A's nonzero entries.
template <typename MC, typename MA, typename MB>
void add_transposed_product_upper(MC& C, const MA& A, const MB& B) {
  const int cols = B.cols();
  short list[MB::kMaxCols];   // row k of B's nonzero columns, as in multiply_sparse
  for (int k = 0; k < A.rows(); ++k) {
    const typename MB::Scalar* b = &B(k, 0);
    int count = 0;
    for (int j = 0; j < cols; ++j)
      if (!(b[j] == 0)) list[count++] = static_cast<short>(j);
    int first = 0;   // the list is ascending: entries left of the diagonal are skipped once
    for (int i = 0; i < A.cols(); ++i) {
      while (first < count && list[first] < i) ++first;
      const typename MA::Scalar a = A(k, i);
      if (a == 0) continue;
      typename MC::Scalar* c = &C(i, 0);
      for (int t = first; t < count; ++t) c[list[t]] += a * b[list[t]];
    }
  }
}

/// Copies the upper triangle of a square matrix into its lower one.
template <typename MA>
void mirror_upper(MA& A) {
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < i; ++j) A(i, j) = A(j, i);
}

/// Copies the upper triangle of a row-major w x w array into its lower one.
template <typename T>
void mirror_upper(T* A, int w) {
  for (int i = 1; i < w; ++i) {
    T* row = A + i * w;
    for (int j = 0; j < i; ++j) row[j] = A[j * w + i];
  }
}

/// a . b over n entries, by four partial sums: a small core's compiler (-Os) does not unroll,
/// and one loop branch per four multiply-adds is what lets the FPU's arithmetic dominate.
template <typename T>
T dot(const T* a, const T* b, int n) {
  T s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i] * b[i];
    s1 += a[i + 1] * b[i + 1];
    s2 += a[i + 2] * b[i + 2];
    s3 += a[i + 3] * b[i + 3];
  }
  for (; i < n; ++i) s0 += a[i] * b[i];
  return (s0 + s1) + (s2 + s3);
}

/// The four dot products of a0, a1 with b0, b1 over n entries, s = {a0.b0, a0.b1, a1.b0,
/// a1.b1}: four loads feed four multiply-adds, where one product at a time loads twice as much.
/// Four entries per pass, written out (a small core's compiler does not unroll), in the order
/// of the plain loop.
template <typename T>
void dot_2x2(const T* a0, const T* a1, const T* b0, const T* b1, int n, T* s) {
  T s00 = 0, s01 = 0, s10 = 0, s11 = 0;
  for (int quads = n / 4; quads > 0; --quads) {
    s00 += a0[0] * b0[0];
    s01 += a0[0] * b1[0];
    s10 += a1[0] * b0[0];
    s11 += a1[0] * b1[0];
    s00 += a0[1] * b0[1];
    s01 += a0[1] * b1[1];
    s10 += a1[1] * b0[1];
    s11 += a1[1] * b1[1];
    s00 += a0[2] * b0[2];
    s01 += a0[2] * b1[2];
    s10 += a1[2] * b0[2];
    s11 += a1[2] * b1[2];
    s00 += a0[3] * b0[3];
    s01 += a0[3] * b1[3];
    s10 += a1[3] * b0[3];
    s11 += a1[3] * b1[3];
    a0 += 4;
    a1 += 4;
    b0 += 4;
    b1 += 4;
  }
  for (int k = 0; k < n % 4; ++k) {
    s00 += a0[k] * b0[k];
    s01 += a0[k] * b1[k];
    s10 += a1[k] * b0[k];
    s11 += a1[k] * b1[k];
  }
  s[0] = s00;
  s[1] = s01;
  s[2] = s10;
  s[3] = s11;
}

/// The upper triangle of the w x w row-major P minus g u^T + h v^T (the caller knows the
/// difference to be symmetric: two of the EKF's scalar updates at once), two rows at a time so
/// that they share the loads of u and v.
template <typename T>
void rank2_downdate_upper(T* P, int w, const T* u, const T* g, const T* v, const T* h) {
  int a = 0;
  for (; a + 2 <= w; a += 2) {
    T* p0 = P + a * w;
    T* p1 = p0 + w;
    const T g0 = g[a], h0 = h[a], g1 = g[a + 1], h1 = h[a + 1];
    p0[a] -= g0 * u[a] + h0 * v[a];
    for (int b = a + 1; b < w; ++b) {
      const T ub = u[b], vb = v[b];
      p0[b] -= g0 * ub + h0 * vb;
      p1[b] -= g1 * ub + h1 * vb;
    }
  }
  if (a < w) P[a * w + a] -= g[a] * u[a] + h[a] * v[a];
}

/// The upper triangle of P minus g u^T (one scalar update), two rows at a time.
template <typename T>
void rank1_downdate_upper(T* P, int w, const T* u, const T* g) {
  int a = 0;
  for (; a + 2 <= w; a += 2) {
    T* p0 = P + a * w;
    T* p1 = p0 + w;
    const T g0 = g[a], g1 = g[a + 1];
    p0[a] -= g0 * u[a];
    for (int b = a + 1; b < w; ++b) {
      const T ub = u[b];
      p0[b] -= g0 * ub;
      p1[b] -= g1 * ub;
    }
  }
  if (a < w) P[a * w + a] -= g[a] * u[a];
}

#if defined(MBGEN_BLACKFIN_DSP)
namespace dsp {
inline void mat_mul(const float* x, int rx, int cx, const float* y, int cy, float* p) {
  matmmltf(x, rx, cx, y, cy, p);
}
inline void mat_mul(const double* x, int rx, int cx, const double* y, int cy, double* p) {
  matmmlt(x, rx, cx, y, cy, p);
}
inline void transpose(const float* m, int r, int c, float* t) { transpmf(m, r, c, t); }
inline void transpose(const double* m, int r, int c, double* t) { transpm(m, r, c, t); }
inline void scale(const float* v, float s, float* out, int n) { vecsmltf(v, s, out, n); }
inline void scale(const double* v, double s, double* out, int n) { vecsmlt(v, s, out, n); }
inline void add(const float* x, const float* y, float* sum, int n) { vecvaddf(x, y, sum, n); }
inline void add(const double* x, const double* y, double* sum, int n) { vecvadd(x, y, sum, n); }
}  // namespace dsp

/// C = A B.
template <typename MA, typename MB, typename MC>
void multiply(const MA& A, const MB& B, MC& C) {
  C.resize(A.rows(), B.cols());
  dsp::mat_mul(A.data(), A.rows(), A.cols(), B.data(), B.cols(), C.data());
}

/// C = A B^T (B transposed into a stack buffer: matmmlt takes no transposed operand).
template <typename MA, typename MB, typename MC>
void multiply_transposed(const MA& A, const MB& B, MC& C) {
  typename MB::Scalar Bt[MB::kMaxRows * MB::kMaxCols];
  dsp::transpose(B.data(), B.rows(), B.cols(), Bt);
  C.resize(A.rows(), B.rows());
  dsp::mat_mul(A.data(), A.rows(), A.cols(), Bt, B.rows(), C.data());
}

/// y = A x for row-major A of size rows x cols and raw arrays (x and y must not alias).
template <typename T>
void multiply_vector(const T* A, int rows, int cols, const T* x, T* y) {
  dsp::mat_mul(A, rows, cols, x, 1, y);
}

/// Y = G P for row-major G (rows x w) and a symmetric, whole w x w P: the library's product.
template <typename T>
void multiply_by_symmetric(const T* G, int rows, int w, const T* P, T* Y) {
  dsp::mat_mul(G, rows, w, P, w, Y);
}

/// A += s B (same sizes).
template <typename MA, typename MB>
void add_scaled(MA& A, typename MA::Scalar s, const MB& B) {
  typename MB::Scalar sB[MB::kMaxRows * MB::kMaxCols];
  dsp::scale(B.data(), s, sB, B.size());
  dsp::add(A.data(), sB, A.data(), A.size());   // the library allows the output to be an input
}
#else
/// C = A B.
template <typename MA, typename MB, typename MC>
void multiply(const MA& A, const MB& B, MC& C) {
  multiply_sparse(A, B, C);
}

/// C = A B^T.
template <typename MA, typename MB, typename MC>
void multiply_transposed(const MA& A, const MB& B, MC& C) {
  C.resize(A.rows(), B.rows());
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < B.rows(); ++j) {
      typename MA::Scalar s = 0;
      for (int k = 0; k < A.cols(); ++k) s += A(i, k) * B(j, k);
      C(i, j) = s;
    }
}

/// Y = G P for row-major G (rows x w) and a symmetric, whole w x w P: entry (i, j) is the dot
/// product of row i of G with row j of P (= column j), both contiguous; two rows of each at a
/// time (dot_2x2).
template <typename T>
void multiply_by_symmetric(const T* G, int rows, int w, const T* P, T* Y) {
  int i = 0;
  for (; i + 2 <= rows; i += 2) {
    const T* g = G + i * w;
    T* y = Y + i * w;
    int j = 0;
    for (; j + 2 <= w; j += 2) {
      T s[4];
      dot_2x2(g, g + w, P + j * w, P + (j + 1) * w, w, s);
      y[j] = s[0];
      y[j + 1] = s[1];
      y[w + j] = s[2];
      y[w + j + 1] = s[3];
    }
    for (; j < w; ++j) {
      y[j] = dot(g, P + j * w, w);
      y[w + j] = dot(g + w, P + j * w, w);
    }
  }
  for (; i < rows; ++i)
    for (int j = 0; j < w; ++j) Y[i * w + j] = dot(G + i * w, P + j * w, w);
}

/// y = A x for row-major A of size rows x cols and raw arrays (x and y must not alias).
template <typename T>
void multiply_vector(const T* A, int rows, int cols, const T* x, T* y) {
  for (int i = 0; i < rows; ++i) {
    T s = 0;
    for (int j = 0; j < cols; ++j) s += A[i * cols + j] * x[j];
    y[i] = s;
  }
}

/// A += s B (same sizes).
template <typename MA, typename MB>
void add_scaled(MA& A, typename MA::Scalar s, const MB& B) {
  for (int i = 0; i < A.size(); ++i) A[i] += s * B[i];
}

#endif  // MBGEN_BLACKFIN_DSP

/// A = (A + A^T) / 2: covariances are kept exactly symmetric against rounding.
template <typename MA>
void symmetrize(MA& A) {
  for (int i = 0; i < A.rows(); ++i)
    for (int j = i + 1; j < A.cols(); ++j) {
      const typename MA::Scalar s = (A(i, j) + A(j, i)) * typename MA::Scalar(0.5);   // exact
      A(i, j) = s;
      A(j, i) = s;
    }
}

/// In-place Cholesky factorisation A = L L^T of a symmetric positive definite row-major n x n
/// array: L is left in the lower triangle (the upper triangle is not read). Returns false if a
/// pivot is not positive.
template <typename T>
bool cholesky_factor(T* A, int n) {
  for (int j = 0; j < n; ++j) {
    T d = A[j * n + j];
    for (int k = 0; k < j; ++k) d -= A[j * n + k] * A[j * n + k];
    if (!(d > T(0))) return false;
    d = math_sqrt(d);
    A[j * n + j] = d;
    const T inverse = T(1) / d;   // one divide per column (see cholesky_reciprocal_diagonal)
    const T* row_j = A + j * n;
    for (int i = j + 1; i < n; ++i) {
      T* row_i = A + i * n;
      T s = row_i[j];
      for (int k = 0; k < j; ++k) s -= row_i[k] * row_j[k];
      row_i[j] = s * inverse;
    }
  }
  return true;
}

/// The reciprocals of L's diagonal, for solving with one factor many times: a divide costs 14
/// cycles on a Cortex-M4F and about 250 in a Blackfin's float emulation, a multiply 1 and 70.
template <typename T>
void cholesky_reciprocal_diagonal(const T* L, int n, T* inverse_diagonal) {
  for (int i = 0; i < n; ++i) inverse_diagonal[i] = T(1) / L[i * n + i];
}

/// Solves L L^T x = b in place with the reciprocals of L's diagonal (multiplies, no divides).
template <typename T>
void cholesky_solve(const T* L, const T* inverse_diagonal, int n, T* b) {
  for (int i = 0; i < n; ++i) {
    const T* row = L + i * n;
    T s = b[i];
    for (int k = 0; k < i; ++k) s -= row[k] * b[k];
    b[i] = s * inverse_diagonal[i];
  }
  for (int i = n - 1; i >= 0; --i) {
    T s = b[i];
    for (int k = i + 1; k < n; ++k) s -= L[k * n + i] * b[k];
    b[i] = s * inverse_diagonal[i];
  }
}

/// Solves L L^T x = b in place (b becomes x), L from cholesky_factor.
template <typename T>
void cholesky_solve(const T* L, int n, T* b) {
  for (int i = 0; i < n; ++i) {
    T s = b[i];
    for (int k = 0; k < i; ++k) s -= L[i * n + k] * b[k];
    b[i] = s / L[i * n + i];
  }
  for (int i = n - 1; i >= 0; --i) {
    T s = b[i];
    for (int k = i + 1; k < n; ++k) s -= L[k * n + i] * b[k];
    b[i] = s / L[i * n + i];
  }
}

}  // inline namespace MBGEN_CONTROL_BACKEND
}  // namespace control
}  // namespace mbgen
