// The extended Kalman filter of the original study, written for the module's processor: state
// x = [q; qd] (2n), input tau, measurement y = q (hinge-angle sensors only, H = [I 0]).
//
//   predict:  x- = RK4 of x' = f(x, u) over the sample time h (the model's forward dynamics)
//             P- = A P A^T + Q,  A = I + hF,  F = df/dx = [0 I; G],  G = [dqdd/dq  dqdd/dqd]
//   correct:  one scalar update per joint i (R diagonal): s = P_ii + r_i, g = P e_i / s,
//             x += g (y_i - x_i), P -= g (P e_i)^T
//
// Why this form (docs/control.md, "The estimator"):
// - A = I + hF is the first-order discretisation; exp(hF) differs by O(h^2), and at the
//   control rates of the modules the estimates agree with the fourth-order series of the dense
//   filter (control/ekf_dense.hpp) to well below the noise (measured in tests/test_control.cpp).
// - With F's top half [0 I], A P A^T = P + h (FP + (FP)^T) + h^2 F P F^T needs one product
//   Y = G P (n x 2n) and G P G^T (one triangle): about 5 n^3 multiply-adds instead of the dense
//   16 n^3 and more of the fourth-order series.
// - P is symmetric and its upper triangle is what is kept: every update writes only that, and
//   the lower one is filled from it once per step, for the product G P's contiguous rows.
// - Sequential scalar updates give exactly the batch Kalman update when R is diagonal, with one
//   divide per joint: no inverse and no Cholesky factorisation of S.
// - Joints in different components (subtrees that meet only at the fixed base) never couple
//   through the dynamics, so F is block diagonal over them and so is P (Q, P0 and R must not
//   couple them either): each component is filtered on its own, in its own block.
//
// Defaults (init): the original experiments' Q = diag(0.1 per angle, 1e-4 per velocity),
// R = I, P0 = Q, one component. The simulator and the firmware set their own (docs/control.md).
// C++11, no heap, no exceptions: the host and the firmware compile this one source.
#pragma once

#include "mbgen/control/matrix.hpp"
#include "mbgen/control/model_interface.hpp"
#include "mbgen/control/strategies.hpp"

namespace mbgen {
namespace control {
inline namespace MBGEN_CONTROL_BACKEND {

/// x (2n: [q; qd]) advanced by one RK4 step of x' = f(x, tau) over h, given qdd at x (the
/// first stage's acceleration); stages 2 to 4 call the model's forward dynamics.
template <typename T, int MaxDof, typename Model>
void rk4_state_step(const Model& model, const T* tau, T h, int n, const T* qdd, T* x) {
  const int m = 2 * n;
  T k[4][2 * MaxDof] = {};
  T xs[2 * MaxDof] = {};
  for (int i = 0; i < n; ++i) {
    k[0][i] = x[n + i];
    k[0][n + i] = qdd[i];
  }
  const T kStage[3] = {T(0.5), T(0.5), T(1)};
  for (int s = 1; s < 4; ++s) {
    for (int i = 0; i < m; ++i) xs[i] = x[i] + kStage[s - 1] * h * k[s - 1][i];
    for (int i = 0; i < n; ++i) k[s][i] = xs[n + i];
    model.forward_dynamics(xs, xs + n, tau, k[s] + n);
  }
  const T h6 = h / 6;
  for (int i = 0; i < m; ++i) x[i] += h6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
}

template <typename T, int MaxDof>
class Ekf {
 public:
  static const int kMaxState = 2 * MaxDof;

  Ekf() : n_(0), components_(0) {}

  /// Sizes the filter for n joints, all in one component, with the original defaults; x = 0,
  /// P = P0. Returns false if n is out of range.
  bool init(int n) {
    if (n < 1 || n > MaxDof) return false;
    n_ = n;
    int component[MaxDof];
    for (int i = 0; i < n; ++i) component[i] = 0;
    set_coupling(component);
    for (int i = 0; i < kMaxState; ++i) x_[i] = T(0);
    return true;
  }

  /// Which joints can couple: joint i belongs to component[i] (0 .. n-1); joints of different
  /// components never do (branches that meet only at the fixed base). Lays the blocks out
  /// anew and restores the default Q, R and P0, so it comes before the covariance setters.
  /// Returns false (and changes nothing) for an id out of range.
  bool set_coupling(const int* component) {
    const int n = n_;
    for (int i = 0; i < n; ++i)
      if (component[i] < 0 || component[i] >= n) return false;
    components_ = 0;
    int count = 0, offset = 0;
    for (int id = 0; id < n; ++id) {   // components in the order of their ids, joints ascending
      const int start = count;
      for (int i = 0; i < n; ++i) {
        if (component[i] != id) continue;
        component_of_[i] = components_;
        local_[i] = count - start;
        joints_[count++] = i;
      }
      if (count == start) continue;
      start_[components_] = start;
      size_[components_] = count - start;
      for (int j = start; j < count; ++j) {
        state_index_[start + j] = joints_[j];
        state_index_[count + j] = n + joints_[j];
      }
      offset_[components_] = offset;
      offset += 4 * (count - start) * (count - start);
      ++components_;
    }
    for (int i = 0; i < offset; ++i) Q_[i] = T(0);
    for (int c = 0; c < components_; ++c) {
      const int k = size_[c];
      for (int i = 0; i < k; ++i) {
        block(Q_, c, i, i) = T(0.1);
        block(Q_, c, k + i, k + i) = T(1e-4);
      }
    }
    for (int i = 0; i < offset; ++i) P0_[i] = P_[i] = Q_[i];
    for (int i = 0; i < n; ++i) r_[i] = T(1);
    return true;
  }

  // Covariances, row-major over x = [q; qd]: Q and P0 are 2n x 2n and symmetric (the upper
  // triangle is read), R is n x n and must be diagonal. A setter returns false, and changes
  // nothing, if its matrix couples two components or R is not diagonal.
  bool set_process_noise(const T* Q) { return scatter(Q, Q_); }
  bool set_initial_covariance(const T* P0) { return scatter(P0, P0_); }
  bool set_measurement_noise(const T* R) {
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j)
        if (i != j && !(R[i * n_ + j] == 0)) return false;
    for (int i = 0; i < n_; ++i) r_[i] = R[i * n_ + i];
    return true;
  }

  /// Whether reconfigure() takes these arguments (it changes nothing otherwise).
  bool accepts(int n, const int* previous_index, const int* component, const T* Q, const T* P0,
               const T* R) const {
    if (n < 1 || n > MaxDof) return false;
    for (int i = 0; i < n; ++i)
      if (component[i] < 0 || component[i] >= n || previous_index[i] < -1 ||
          previous_index[i] >= n_)
        return false;
    return !couples(Q, n, component) && !couples(P0, n, component) && diagonal(R, n);
  }

  /// A reconfiguration (docs/reconfiguration.md): the filter for n joints, joint i the former
  /// joint previous_index[i] or new (-1), in the components `component` (as set_coupling), with
  /// the covariances Q, P0 (2n x 2n) and R (n x n, diagonal) of the new topology. A persisting
  /// joint keeps its estimate and its entries of P, cross terms with every other persisting
  /// joint of its new component included; a new joint starts at [y_i; 0] with its entries of P0.
  /// Returns false, and changes nothing, for a size, index or component out of range or a
  /// covariance the new components cannot hold.
  bool reconfigure(int n, const int* previous_index, const int* component, const T* Q,
                   const T* P0, const T* R, const T* y) {
    if (!accepts(n, previous_index, component, Q, P0, R)) return false;
    // The old entries of every persisting pair, laid out over the new x, in F_ (scratch until
    // the next prediction fills it).
    const int m = 2 * n;
    int from[kMaxState];
    for (int a = 0; a < m; ++a) {
      const int p = previous_index[a % n];
      from[a] = p < 0 ? -1 : (a < n ? p : n_ + p);
    }
    T x[kMaxState];
    for (int a = 0; a < m; ++a) {
      x[a] = from[a] >= 0 ? x_[from[a]] : (a < n ? y[a] : T(0));
      for (int b = 0; b < m; ++b)
        F_[a * m + b] = from[a] >= 0 && from[b] >= 0 ? covariance(from[a], from[b]) : T(0);
    }
    n_ = n;
    set_coupling(component);
    set_process_noise(Q);
    set_initial_covariance(P0);
    set_measurement_noise(R);
    for (int a = 0; a < m; ++a) x_[a] = x[a];
    for (int c = 0; c < components_; ++c) {
      const int w = 2 * size_[c];
      for (int a = 0; a < w; ++a)
        for (int b = 0; b < w; ++b) {
          const int i = state_index(c, a), j = state_index(c, b);
          block(P_, c, a, b) = from[i] >= 0 && from[j] >= 0 ? F_[i * m + j] : block(P0_, c, a, b);
        }
    }
    return true;
  }

  /// x = [q; qd], P = P0.
  void reset(const T* q, const T* qd) {
    for (int i = 0; i < n_; ++i) {
      x_[i] = q[i];
      x_[n_ + i] = qd[i];
    }
    const int used = offset_[components_ - 1] + 4 * size_[components_ - 1] *
                                                     size_[components_ - 1];
    for (int i = 0; i < used; ++i) P_[i] = P0_[i];
  }

  /// The prediction over h from the current estimate with input tau. `d` holds M, C and N at
  /// the current estimate (the control step computed them): RK4's first stage reuses them.
  template <typename Model>
  void predict(const Model& model, const T* tau, const DynamicsTerms<T, MaxDof>& /* d */,
               T h) {
    // F at (x, tau) before x moves on: the Jacobian of the step is taken where it starts.
    model.state_jacobians(x_, x_ + n_, tau, F_, dfdu_);
    // RK4's first stage from the model's forward dynamics: on a small core the generated
    // function costs less than a Cholesky factorisation of the whole M in loops.
    T qdd[MaxDof];
    model.forward_dynamics(x_, x_ + n_, tau, qdd);
    rk4_state_step<T, MaxDof>(model, tau, h, n_, qdd, x_);
    for (int c = 0; c < components_; ++c) predict_covariance(c, h);
  }

  /// The correction with a measurement y of the n joint angles, one scalar update per joint.
  /// Returns false if an innovation variance was not positive (that joint's update skipped).
  bool correct(const T* y) {
    bool ok = true;
    for (int c = 0; c < components_; ++c) ok = correct_component(c, y) && ok;
    return ok;
  }

  int dof() const { return n_; }
  const T* state() const { return x_; }       // [q; qd]
  const T* q() const { return x_; }
  const T* qd() const { return x_ + n_; }
  int components() const { return components_; }
  /// Entry (i, j) of P over x = [q; qd] (zero between components).
  T covariance(int i, int j) const {
    const int c = component_of_[i % n_];
    if (component_of_[j % n_] != c) return T(0);
    const int k = size_[c];
    const int a = local_[i % n_] + (i >= n_ ? k : 0), b = local_[j % n_] + (j >= n_ ? k : 0);
    return a <= b ? P_[offset_[c] + a * 2 * k + b] : P_[offset_[c] + b * 2 * k + a];
  }

 private:
  T& block(T* storage, int c, int a, int b) {
    return storage[offset_[c] + a * 2 * size_[c] + b];
  }
  // Local index a (0 .. 2k) of component c as an index of x.
  int state_index(int c, int a) const {
    const int k = size_[c];
    return a < k ? joints_[start_[c] + a] : n_ + joints_[start_[c] + a - k];
  }

  // Whether a 2n x 2n matrix (upper triangle) couples joints of different components.
  static bool couples(const T* full, int n, const int* component) {
    const int m = 2 * n;
    for (int i = 0; i < m; ++i)
      for (int j = i; j < m; ++j)
        if (component[i % n] != component[j % n] && !(full[i * m + j] == 0)) return true;
    return false;
  }
  static bool diagonal(const T* R, int n) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j && !(R[i * n + j] == 0)) return false;
    return true;
  }

  // The blocks of a 2n x 2n matrix (upper triangle), if it does not couple components.
  bool scatter(const T* full, T* storage) {
    const int m = 2 * n_;
    for (int i = 0; i < m; ++i)
      for (int j = i; j < m; ++j)
        if (component_of_[i % n_] != component_of_[j % n_] && !(full[i * m + j] == 0))
          return false;
    for (int c = 0; c < components_; ++c) {
      const int w = 2 * size_[c];
      for (int a = 0; a < w; ++a)
        for (int b = a; b < w; ++b) {
          const int i = state_index(c, a), j = state_index(c, b);
          const T v = i <= j ? full[i * m + j] : full[j * m + i];
          block(storage, c, a, b) = v;
          block(storage, c, b, a) = v;
        }
    }
    return true;
  }

  // P- = A P A^T + Q on component c's block, with A = I + hF, F = [0 I; G]:
  //   P- = P + h (F P + (F P)^T) + h^2 F P F^T + Q,  F P = [P_v; Y],  Y = G P,
  // so that, with k joints and (a, b) in the upper triangle,
  //   qq: P_ab + h (P_{a,k+b} + P_{b,k+a}) + h^2 P_{k+a,k+b}
  //   qv: P_{a,k+b} + h (P_{k+a,k+b} + Y_{b,a}) + h^2 Y_{b,k+a}
  //   vv: P_{k+a,k+b} + h (Y_{a,k+b} + Y_{b,k+a}) + h^2 Y_a . G_b
  // each entry written in place after the entries it reads (qq, then qv, then vv).
  void predict_covariance(int c, T h) {
    const int k = size_[c], w = 2 * k;
    T* P = P_ + offset_[c];
    const T* Q = Q_ + offset_[c];
    const T* G = jacobian_rows(c);
    mirror_upper(P, w);   // the products below read whole rows of P
    multiply_by_symmetric(G, k, w, P, Y_);
    vv_products(G, k, w);
    const T h2 = h * h;
    for (int a = 0; a < k; ++a) {
      T* pa = P + a * w;
      const T* qa = Q + a * w;
      const T* pva = P + (k + a) * w;
      for (int b = a; b < k; ++b)
        pa[b] += h * (pa[k + b] + P[b * w + k + a]) + h2 * pva[k + b] + qa[b];
    }
    for (int a = 0; a < k; ++a) {
      T* pa = P + a * w;
      const T* qa = Q + a * w;
      const T* pva = P + (k + a) * w;
      for (int b = 0; b < k; ++b) {
        const T* yb = Y_ + b * w;
        pa[k + b] += h * (pva[k + b] + yb[a]) + h2 * yb[k + a] + qa[k + b];
      }
    }
    for (int a = 0; a < k; ++a) {
      T* pva = P + (k + a) * w;
      const T* qva = Q + (k + a) * w;
      const T* ya = Y_ + a * w;
      const T* da = D_ + a * k;
      for (int b = a; b < k; ++b)
        pva[k + b] += h * (ya[k + b] + Y_[b * w + k + a]) + h2 * da[b] + qva[k + b];
    }
  }

  // G: component c's rows of dqdd/dq and dqdd/dqd (F's bottom half), its own columns only; F's
  // rows themselves when the component is every joint.
  const T* jacobian_rows(int c) {
    const int k = size_[c], w = 2 * k, m = 2 * n_;
    if (k == n_) return F_ + n_ * m;
    const int* joints = joints_ + start_[c];
    for (int i = 0; i < k; ++i) {
      const T* row = F_ + (n_ + joints[i]) * m;
      T* g = G_ + i * w;
      for (int j = 0; j < k; ++j) {
        g[j] = row[joints[j]];
        g[k + j] = row[n_ + joints[j]];
      }
    }
    return G_;
  }

  // D = Y G^T (k x k), the upper triangle: two rows of each at a time.
  void vv_products(const T* G, int k, int w) {
    if (k > MaxDof) return;   // never (set_coupling): tells the compiler D_ is large enough
    int a = 0;
    for (; a + 2 <= k; a += 2) {
      const T* y = Y_ + a * w;
      int b = a;
      for (; b + 2 <= k; b += 2) {
        T s[4];
        dot_2x2(y, y + w, G + b * w, G + (b + 1) * w, w, s);
        D_[a * k + b] = s[0];
        D_[a * k + b + 1] = s[1];
        D_[(a + 1) * k + b] = s[2];   // (a + 1, a) when b == a: below the diagonal, unused
        D_[(a + 1) * k + b + 1] = s[3];
      }
      for (; b < k; ++b) {
        D_[a * k + b] = dot(y, G + b * w, w);
        D_[(a + 1) * k + b] = dot(y + w, G + b * w, w);
      }
    }
    for (; a < k; ++a)
      for (int b = a; b < k; ++b) D_[a * k + b] = dot(Y_ + a * w, G + b * w, w);
  }

  // Column i of component c's P from its upper triangle.
  void column(const T* P, int w, int i, T* col) const {
    for (int a = 0; a < i; ++a) col[a] = P[a * w + i];
    for (int a = i; a < w; ++a) col[a] = P[i * w + a];
  }

  // The k scalar updates of component c, two at a time: after the update with joint i
  // (P' = P - c c^T / s, s = c_i + r_i, c = P e_i), joint j's column is d' = d - c c_j / s,
  // so both together are the one rank-2 update P - c c^T / s - d' d'^T / s', which reads and
  // writes P once (upper triangle).
  bool correct_component(int c, const T* y) {
    const int k = size_[c], w = 2 * k;
    T* P = P_ + offset_[c];
    const int* index = state_index_ + 2 * start_[c];   // local -> index in x
    bool ok = true;
    T u[2 * MaxDof], v[2 * MaxDof], gu[2 * MaxDof], gv[2 * MaxDof];
    for (int i = 0; i < k; i += 2) {
      const bool pair = i + 1 < k;
      column(P, w, i, u);
      T su = u[i] + r_[index[i]];
      if (!(su > T(0))) {   // skip this joint's update
        ok = false;
        for (int a = 0; a < w; ++a) u[a] = gu[a] = T(0);
        su = T(1);
      }
      const T iu = T(1) / su;
      const T nu = y[index[i]] - x_[index[i]];
      T nv = T(0), iv = T(0);
      if (pair) {
        column(P, w, i + 1, v);
        const T f = u[i + 1] * iu;
        for (int a = 0; a < w; ++a) v[a] -= u[a] * f;
        const T sv = v[i + 1] + r_[index[i + 1]];
        if (sv > T(0)) {
          iv = T(1) / sv;
          nv = y[index[i + 1]] - (x_[index[i + 1]] + f * nu);
        } else {
          ok = false;
        }
      }
      for (int a = 0; a < w; ++a) {
        gu[a] = u[a] * iu;
        gv[a] = pair ? v[a] * iv : T(0);
        x_[index[a]] += gu[a] * nu + gv[a] * nv;
      }
      if (pair) {
        rank2_downdate_upper(P, w, u, gu, v, gv);
      } else {
        rank1_downdate_upper(P, w, u, gu);
      }
    }
    return ok;
  }

  int n_, components_;
  // Component c: joints joints_[start_[c] .. start_[c] + size_[c]) ascending, its blocks at
  // offset_[c] in P_, Q_, P0_ (2k x 2k row-major over [q_J; qd_J], whole and symmetric).
  int start_[MaxDof], size_[MaxDof], offset_[MaxDof];
  int joints_[MaxDof], component_of_[MaxDof], local_[MaxDof];
  int state_index_[2 * MaxDof];   // at 2 start_[c]: component c's local index -> index in x
  T x_[kMaxState];
  T P_[kMaxState * kMaxState], Q_[kMaxState * kMaxState], P0_[kMaxState * kMaxState];
  T r_[MaxDof];
  // Scratch of the prediction: the model's Jacobians, then G, Y and G P G^T of one component.
  T F_[kMaxState * kMaxState], dfdu_[kMaxState * MaxDof];
  T G_[MaxDof * kMaxState], Y_[MaxDof * kMaxState], D_[MaxDof * MaxDof];
};

}  // inline namespace MBGEN_CONTROL_BACKEND
}  // namespace control
}  // namespace mbgen
