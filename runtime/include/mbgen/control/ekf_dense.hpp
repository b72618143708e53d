// The estimator as first written: the same extended Kalman filter as control/ekf.hpp in
// dense 2n x 2n form, kept beside it so that `mbgen profile` measures both in one run and the
// tests hold the new one against it (docs/control.md). State x = [q; qd], y = q (H = [I 0]):
//
//   predict:  x- = RK4 of x' = f(x, u) over h (control/ekf.hpp's rk4_state_step), stage 1
//             from the control step's M, C, N
//             P- = A P A^T + W Q W^T,  A = sum_k (hF)^k / k!, k = 0..order (default 4)
//   correct:  S = H P- H^T + V R V^T,  K = P- H^T S^-1,  x = x- + K (y - H x-),
//             P = (I - K H) P- (I - K H)^T + K V R V^T K^T   (Joseph form, then symmetrised)
//
// F comes from the model's analytic state_jacobians; with order 4, A is exactly the Jacobian
// of the RK4 step for the system linearised at (x, u) (F frozen over the step), exp(hF) to
// O(h^5). The products skip structural zeros (control/matrix.hpp). Defaults as in the original
// experiments: Q = diag(0.1 per angle, 1e-4 per velocity), R = I, W = I, V = I, P0 = Q.
// C++11, no heap, no exceptions.
#pragma once

#include "mbgen/control/ekf.hpp"   // rk4_state_step
#include "mbgen/control/matrix.hpp"
#include "mbgen/control/model_interface.hpp"
#include "mbgen/control/strategies.hpp"

namespace mbgen {
namespace control {
inline namespace MBGEN_CONTROL_BACKEND {

template <typename T, int MaxDof>
class DenseEkf {
 public:
  typedef Matrix<T, 2 * MaxDof, 2 * MaxDof> StateMatrix;
  typedef Matrix<T, MaxDof, MaxDof> MeasurementMatrix;
  typedef Matrix<T, 2 * MaxDof> StateVector;

  DenseEkf() : n_(0), order_(4) {}

  /// Sizes the filter for n joints and sets the default covariances; x = 0, P = P0.
  bool init(int n) {
    if (n < 1 || n > MaxDof) return false;
    n_ = n;
    const int m = 2 * n;
    Q_.resize(m, m);
    W_.resize(m, m);
    W_.set_identity();
    for (int i = 0; i < n; ++i) {
      Q_(i, i) = T(0.1);
      Q_(n + i, n + i) = T(1e-4);
    }
    R_.resize(n, n);
    R_.set_identity();
    V_.resize(n, n);
    V_.set_identity();
    P0_ = Q_;
    F_.resize(m, m);
    A_.resize(m, m);
    IKH_.resize(m, m);
    dfdu_.resize(m, n);
    update_noise();
    x_.resize(m, 1);
    P_ = P0_;
    return true;
  }

  // Covariances, row-major: Q, W, P0 are 2n x 2n; R, V are n x n. Setters copy the array.
  void set_process_noise(const T* Q) { Q_.assign(Q); update_noise(); }
  void set_process_noise_input(const T* W) { W_.assign(W); update_noise(); }
  void set_measurement_noise(const T* R) { R_.assign(R); update_noise(); }
  void set_measurement_noise_input(const T* V) { V_.assign(V); update_noise(); }
  void set_initial_covariance(const T* P0) { P0_.assign(P0); }
  /// The order of the series for A = exp(hF) (1 to 4; 4 by default), for measuring what the
  /// order changes.
  void set_series_order(int order) { order_ = order < 1 ? 1 : order > 4 ? 4 : order; }

  /// x = [q; qd], P = P0.
  void reset(const T* q, const T* qd) {
    for (int i = 0; i < n_; ++i) {
      x_[i] = q[i];
      x_[n_ + i] = qd[i];
    }
    P_ = P0_;
  }

  /// The prediction over h from the current estimate with input tau. `d` holds M, C and N at
  /// the current estimate (the control step computed them): RK4's first stage reuses them.
  template <typename Model>
  void predict(const Model& model, const T* tau, const DynamicsTerms<T, MaxDof>& d, T h) {
    const int n = n_;
    // F = df/dx at (x, tau), then A = I + hF + ... + (hF)^order / order! by Horner: with
    // order 4 the Jacobian of this RK4 step with F frozen over the step.
    model.state_jacobians(x_.data(), x_.data() + n, tau, F_.data(), dfdu_.data());
    A_.set_identity();
    add_scaled(A_, h / order_, F_);
    for (int k = order_ - 1; k >= 1; --k) {
      multiply_sparse(F_, A_, T1_);   // T1 = F A; F's top half is [0 I]
      A_.set_identity();
      add_scaled(A_, h / k, T1_);
    }
    // RK4; stage 1's qdd = M^-1 (tau - C qd - N) with the shared terms, by Cholesky.
    T qdd[MaxDof] = {};
    {
      T L[MaxDof * MaxDof] = {};
      for (int i = 0; i < n * n; ++i) L[i] = d.M[i];
      for (int i = 0; i < n; ++i) {
        T s = tau[i] - d.N[i];
        for (int j = 0; j < n; ++j) s -= d.C(i, j) * x_[n + j];
        qdd[i] = s;
      }
      if (cholesky_factor(L, n)) {
        cholesky_solve(L, n, qdd);
      } else {
        model.forward_dynamics(x_.data(), x_.data() + n, tau, qdd);
      }
    }
    rk4_state_step<T, MaxDof>(model, tau, h, n, qdd, x_.data());

    // P- = A P A^T + W Q W^T, as A (A P)^T (P is symmetric): both products skip A's zeros,
    // the second computes the upper triangle only.
    multiply_sparse(A_, P_, T1_);
    multiply_transposed_upper(A_, T1_, P_);
    mirror_upper(P_);
    add_scaled(P_, T(1), WQW_);
    symmetrize(P_);
  }

  /// The correction with a measurement y of the n joint angles. Returns false (and leaves the
  /// prediction) if the innovation covariance is not positive definite.
  bool correct(const T* y) {
    const int n = n_, m = 2 * n_;
    // S = P-[0:n, 0:n] + V R V^T, factorised.
    T S[MaxDof * MaxDof] = {};
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) S[i * n + j] = P_(i, j) + VRV_(i, j);
    if (!cholesky_factor(S, n)) return false;
    T inverse_diagonal[MaxDof] = {};
    cholesky_reciprocal_diagonal(S, n, inverse_diagonal);
    // K^T = S^-1 H P- = S^-1 P-[0:n, :] (S symmetric), one column of K^T at a time.
    Kt_.resize(n, m);
    for (int c = 0; c < m; ++c) {
      T col[MaxDof] = {};
      for (int i = 0; i < n; ++i) col[i] = P_(i, c);
      cholesky_solve(S, inverse_diagonal, n, col);
      for (int i = 0; i < n; ++i) Kt_(i, c) = col[i];
    }
    T innovation[MaxDof] = {};
    for (int i = 0; i < n; ++i) innovation[i] = y[i] - x_[i];
    for (int r = 0; r < m; ++r) {
      T s = 0;
      for (int i = 0; i < n; ++i) s += Kt_(i, r) * innovation[i];
      x_[r] += s;
    }
    // Joseph form: P = (I - K H) P- (I - K H)^T + K (V R V^T) K^T, the first term as
    // (I - K H) ((I - K H) P-)^T, the second as K^T' (VRV K^T) (VRV is symmetric): upper
    // triangles from the left operands' nonzero entries, then mirrored.
    IKH_.set_identity();
    for (int r = 0; r < m; ++r)
      for (int i = 0; i < n; ++i) IKH_(r, i) -= Kt_(i, r);
    multiply_sparse(IKH_, P_, T1_);
    multiply_transposed_upper(IKH_, T1_, P_);
    multiply_sparse(VRV_, Kt_, RKt_);   // n x m
    add_transposed_product_upper(P_, Kt_, RKt_);
    mirror_upper(P_);
    return true;
  }

  int dof() const { return n_; }
  const T* state() const { return x_.data(); }       // [q; qd]
  const T* q() const { return x_.data(); }
  const T* qd() const { return x_.data() + n_; }
  const StateMatrix& covariance() const { return P_; }
  T covariance(int i, int j) const { return P_(i, j); }
  /// The discrete-time Jacobian A of the last prediction.
  const StateMatrix& transition() const { return A_; }

 private:
  void update_noise() {
    // W Q W^T and V R V^T change only when a covariance is set: computed here, not per step.
    multiply(W_, Q_, T1_);
    multiply_transposed(T1_, W_, WQW_);
    MeasurementMatrix VR;
    multiply(V_, R_, VR);
    multiply_transposed(VR, V_, VRV_);
  }

  int n_, order_;
  StateVector x_;
  StateMatrix P_, P0_, Q_, W_, WQW_;
  MeasurementMatrix R_, V_, VRV_;
  StateMatrix F_, A_, IKH_, T1_;
  Matrix<T, 2 * MaxDof, MaxDof> dfdu_;
  Matrix<T, MaxDof, 2 * MaxDof> Kt_, RKt_;
};

}  // inline namespace MBGEN_CONTROL_BACKEND
}  // namespace control
}  // namespace mbgen
