// The noise-aware default bandwidth (docs/control.md, "The noise-aware bandwidth"): the largest
// closed-loop bandwidth, up to a ceiling, at which the torque noise that the sensors' noise
// drives through the EKF and the gains stays within a fraction of each joint's effort margin.
// One rule for the host's set-up (sim::controller_setup) and for a module that re-derives its
// gains after a reconfiguration. C++11, freestanding: no heap, no exceptions, bounded loops.
#pragma once

#include "mbgen/control/ekf_covariances.hpp"
#include "mbgen/control/strategies.hpp"

#include <math.h>

namespace mbgen {
namespace control {

/// The rule: kNoiseSigmas predicted standard deviations of a joint's torque noise may take at
/// most kNoiseMarginShare of its effort margin (effort limit minus the trajectory's required
/// torque); the other half is left to the feedback that corrects errors and disturbances.
/// Chosen by measurement (docs/control.md): the peak of 4000 samples of the noise is about
/// 3.5 to 4 sigma.
const double kNoiseSigmas = 4.0;
const double kNoiseMarginShare = 0.5;
/// The search's floor, as a fraction of the ceiling: below it the loop would be slower than
/// the trajectories it is asked to follow; where even the floor breaks the rule, the floor.
const double kNoiseBandwidthFloorRatio = 0.25;

namespace noise_detail {

const int kMaxLoopStates = 5;   // e, e', e^, e'^ and PID's integral

// C = A B (m x m, row-major).
inline void multiply(const double* A, const double* B, int m, double* C) {
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      double s = 0.0;
      for (int k = 0; k < m; ++k) s += A[i * m + k] * B[k * m + j];
      C[i * m + j] = s;
    }
}

// C = A B A^T (m x m, row-major); `work` holds m x m.
inline void congruence(const double* A, const double* B, int m, double* work, double* C) {
  multiply(A, B, m, work);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      double s = 0.0;
      for (int k = 0; k < m; ++k) s += work[i * m + k] * A[j * m + k];
      C[i * m + j] = s;
    }
}

inline double max_abs(const double* A, int count) {
  double m = 0.0;
  for (int i = 0; i < count; ++i) m = fabs(A[i]) > m ? fabs(A[i]) : m;
  return m;
}

inline bool all_finite(const double* A, int count) {
  for (int i = 0; i < count; ++i)
    if (!(fabs(A[i]) <= 1e300)) return false;
  return true;
}

// 2 x 2 inverse; false if singular.
inline bool invert2(const double* A, double* inverse) {
  const double det = A[0] * A[3] - A[1] * A[2];
  if (!(fabs(det) > 0.0)) return false;
  inverse[0] = A[3] / det;
  inverse[1] = -A[1] / det;
  inverse[2] = -A[2] / det;
  inverse[3] = A[0] / det;
  return true;
}

}  // namespace noise_detail

/// The steady-state solution S of S = Phi S Phi^T + W (m x m, m <= 5, row-major) by doubling
/// (S += Phi_k S Phi_k^T, Phi_k+1 = Phi_k^2: after k passes the first 2^k terms of the series
/// sum Phi^j W Phi^jT). False if the loop is unstable (the series diverges) or m is too large.
inline bool discrete_lyapunov(const double* Phi, const double* W, int m, double* S) {
  using namespace noise_detail;
  if (m < 1 || m > kMaxLoopStates) return false;
  const int count = m * m;
  double A[kMaxLoopStates * kMaxLoopStates], next[kMaxLoopStates * kMaxLoopStates],
      work[kMaxLoopStates * kMaxLoopStates];
  for (int i = 0; i < count; ++i) {
    A[i] = Phi[i];
    S[i] = W[i];
  }
  for (int pass = 0; pass < 64; ++pass) {   // 2^64 terms: any spectral radius below 1 - 1e-18
    congruence(A, S, m, work, next);
    for (int i = 0; i < count; ++i) S[i] += next[i];
    multiply(A, A, m, next);
    for (int i = 0; i < count; ++i) A[i] = next[i];
    if (!all_finite(S, count) || !all_finite(A, count)) return false;
    if (max_abs(A, count) < 1e-12) return true;   // the rest adds < 1e-24 relative
  }
  return false;
}

/// The EKF's steady-state gain K (2 entries: angle, velocity) for one joint whose model is the
/// double integrator at sample time h, with process noise Q (2 x 2, row-major) and sensor
/// variance r > 0: the prior covariance X of the filter's Riccati equation
/// X = A X A^T - A X H^T (H X H^T + r)^-1 H X A^T + Q, A = [1 h; 0 1], H = [1 0], by the
/// structure-preserving doubling algorithm (quadratic convergence), then K = X H^T / (X_00 + r).
/// False if it does not converge.
inline bool steady_state_kalman_gain(const double* Q, double r, double h, double* K) {
  using namespace noise_detail;
  if (!(r > 0.0) || !(h > 0.0)) return false;
  // The dual of the control DARE: A_0 = A^T, G_0 = H^T r^-1 H, H_0 = Q.
  double A[4] = {1.0, 0.0, h, 1.0}, G[4] = {1.0 / r, 0.0, 0.0, 0.0};
  double X[4] = {Q[0], 0.5 * (Q[1] + Q[2]), 0.5 * (Q[1] + Q[2]), Q[3]};
  for (int pass = 0; pass < 64; ++pass) {
    double W[4] = {1.0 + G[0] * X[0] + G[1] * X[2], G[0] * X[1] + G[1] * X[3],
                   G[2] * X[0] + G[3] * X[2], 1.0 + G[2] * X[1] + G[3] * X[3]};
    double Wi[4], AWi[4], An[4], Gn[4], Xn[4], t[4], At[4] = {A[0], A[2], A[1], A[3]};
    if (!invert2(W, Wi)) return false;
    multiply(A, Wi, 2, AWi);
    multiply(AWi, A, 2, An);                  // A W^-1 A
    multiply(AWi, G, 2, t);                   // G + A W^-1 G A^T
    multiply(t, At, 2, Gn);
    multiply(X, Wi, 2, t);                    // X + A^T X W^-1 A
    multiply(t, A, 2, Xn);
    multiply(At, Xn, 2, t);
    double change = 0.0;
    for (int i = 0; i < 4; ++i) {
      Gn[i] += G[i];
      change = fabs(t[i]) > change ? fabs(t[i]) : change;
      Xn[i] = X[i] + t[i];
      A[i] = An[i];
      G[i] = Gn[i];
      X[i] = Xn[i];
    }
    if (!all_finite(X, 4)) return false;
    if (change <= 1e-15 * max_abs(X, 4)) {
      K[0] = X[0] / (X[0] + r);
      K[1] = X[2] / (X[0] + r);
      return true;
    }
  }
  return false;
}

/// One joint's loop gains in acceleration units: u = -kp e^ - kd e'^ - ki int(e^) dt.
struct LoopGains {
  double kp, kd, ki;
};

/// The steady state of one joint's loop under the sensor noise: the plant a double
/// integrator (computed torque makes it one exactly; PD, PD + gravity, augmented PD and PID,
/// whose default gains are scaled by M(q_s), make it one at the operating point), the EKF's
/// prediction with the applied u and its correction with
/// gain K, the law on the estimate, all at sample time h; the noise of variance r.
struct LoopNoise {
  double sigma_u;       // the commanded acceleration's standard deviation (rad/s^2)
  double sigma_angle;   // the true angle's (the tracking error's noise, rad)
  double sigma_angle_estimate;   // the estimate's error e^ - e (rad)
  double var_estimate;           // Var(e^) (rad^2): what N(q^) sees
  double cov_u_estimate;         // Cov(u, e^)
};

/// The loop's state s = [e, e', e^, e'^ (, z)] (e the true error q - q_d, e^ the estimate's,
/// z PID's integral of e^ before this sample's update): s_k+1 = Phi s_k + G v_k+1, from
///   u_k = -kp e^_k - kd e'^_k - ki (z_k + h e^_k),  x_k+1 = A x_k + B u_k,
///   x^_k+1 = (I - K H)(A x^_k + B u_k) + K (H x_k+1 + v_k+1),  z_k+1 = z_k + h e^_k,
/// with A = [1 h; 0 1], B = [h^2/2; h] (the input held over the sample). Solves the steady-state
/// covariance (discrete_lyapunov); false if the loop is unstable.
inline bool loop_noise(const LoopGains& g, const double* K, double h, double r, LoopNoise* out) {
  const bool pid = g.ki != 0.0;
  const int m = pid ? 5 : 4;
  const double b0 = 0.5 * h * h, b1 = h;
  // The law as a row over s: u = L s.
  double L[5] = {0.0, 0.0, -g.kp - g.ki * h, -g.kd, -g.ki};
  double Phi[25] = {0}, W[25] = {0}, S[25];
  // Plant: e+ = e + h e' + b0 u, e'+ = e' + b1 u.
  Phi[0 * m + 0] = 1.0;
  Phi[0 * m + 1] = h;
  Phi[1 * m + 1] = 1.0;
  // Estimate: x^+ = K H A x + (I - K H) A x^ + B u (the (I - KH) B u + K H B u terms add to B u).
  const double IKH[4] = {1.0 - K[0], 0.0, -K[1], 1.0};
  const double A[4] = {1.0, h, 0.0, 1.0};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      Phi[(2 + i) * m + j] = K[i] * A[j];             // K H A: H A = first row of A
      Phi[(2 + i) * m + 2 + j] = IKH[i * 2] * A[j] + IKH[i * 2 + 1] * A[2 + j];
    }
  if (pid) {
    Phi[4 * m + 2] = h;
    Phi[4 * m + 4] = 1.0;
  }
  const double B[5] = {b0, b1, b0, b1, 0.0};
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) Phi[i * m + j] += B[i] * L[j];
  const double Gv[5] = {0.0, 0.0, K[0], K[1], 0.0};
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) W[i * m + j] = Gv[i] * Gv[j] * r;
  if (!discrete_lyapunov(Phi, W, m, S)) return false;
  double var_u = 0.0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) var_u += L[i] * S[i * m + j] * L[j];
  out->sigma_u = sqrt(var_u > 0.0 ? var_u : 0.0);
  out->sigma_angle = sqrt(S[0]);
  const double var_est = S[2 * m + 2] - 2.0 * S[2 * m + 0] + S[0];
  out->sigma_angle_estimate = sqrt(var_est > 0.0 ? var_est : 0.0);
  out->var_estimate = S[2 * m + 2];
  out->cov_u_estimate = 0.0;
  for (int j = 0; j < m; ++j) out->cov_u_estimate += L[j] * S[j * m + 2];
  return true;
}

/// What the rule needs to know about the organism and its sensors.
struct NoiseBandwidthInput {
  StrategyKind strategy;
  double damping;           // the default gains' damping ratio z
  double noise_variance;    // the sensors' (rad^2); the filter's R is preset_entries' sensor
  double h;                 // sample time (s)
  double ekf_bandwidth;     // the filter's bandwidth if given (rad/s), else 0: ratio x w
  int n;
  const double* M;          // M(q_s), n x n row-major: the torque is M u for every covered law
  // dN/dq at q_s (n x n row-major) for the laws that add N(q^) (law_adds_gravity), else null.
  const double* gravity_stiffness;
  const double* margin;     // per joint effort - required torque (N m); <= 0 or inf: free
};

/// The laws whose torque adds the gravity N(q^) at the estimate (computed torque, PD + gravity,
/// augmented PD): the estimate's noise reaches the torque through dN/dq too.
inline bool law_adds_gravity(StrategyKind kind) {
  return kind == kComputedTorque || kind == kPdGravity || kind == kAugmentedPd;
}

/// Joint i's torque noise (N m): tau = M u + N(q^) linearised, the joints' loops independent and
/// alike, so Var(tau_i) = sum_j M_ij^2 Var(u) + 2 M_ij G_ij Cov(u, e^) + G_ij^2 Var(e^)
/// (G = dN/dq; sigma_u ||row i of M|| without gravity).
inline double torque_noise(const NoiseBandwidthInput& in, const LoopNoise& noise, int i) {
  double var = 0.0;
  for (int j = 0; j < in.n; ++j) {
    const double m = in.M[i * in.n + j];
    const double g = in.gravity_stiffness ? in.gravity_stiffness[i * in.n + j] : 0.0;
    var += m * m * noise.sigma_u * noise.sigma_u + 2.0 * m * g * noise.cov_u_estimate +
           g * g * noise.var_estimate;
  }
  return sqrt(var > 0.0 ? var : 0.0);
}

/// Whether the rule covers a law: those whose loop is loop_noise's (computed torque, PD,
/// PD + gravity, augmented PD, PID with default_gains). Local stabilization's gains come from
/// an LQR design over the coupled linearisation, not from one loop per joint: not covered.
inline bool noise_bandwidth_covers(StrategyKind kind) {
  return kind == kComputedTorque || kind == kPd || kind == kPdGravity || kind == kAugmentedPd ||
         kind == kPid;
}

/// The commanded acceleration's noise at bandwidth w (loop_noise with the sensor preset's Q and
/// R at the filter's bandwidth and default_gains' per-joint gains). False if the loop is
/// unstable or the filter's Riccati equation does not converge.
inline bool predicted_loop_noise(const NoiseBandwidthInput& in, double w, LoopNoise* out) {
  const PresetEntries e =
      preset_entries(false, in.noise_variance, ekf_bandwidth(in.ekf_bandwidth, w), in.h);
  const double Q[4] = {e.angle, 0.0, 0.0, e.velocity};
  double K[2];
  if (!steady_state_kalman_gain(Q, e.sensor, in.h, K)) return false;
  LoopGains g;
  acceleration_gains(in.strategy, w, in.damping, &g.kp, &g.kd, &g.ki);
  return loop_noise(g, K, in.h, in.noise_variance, out);
}

/// How far bandwidth w is from breaking the rule: the largest over the joints with a margin of
/// kNoiseSigmas sigma_tau_i / (kNoiseMarginShare margin_i) (at most 1 keeps the rule); a huge
/// value where the loop is unstable.
inline double noise_margin_use(const NoiseBandwidthInput& in, double w) {
  LoopNoise noise;
  if (!predicted_loop_noise(in, w, &noise)) return 1e300;
  double worst = 0.0;
  for (int i = 0; i < in.n; ++i) {
    if (!(in.margin[i] > 0.0) || !(in.margin[i] < 1e300)) continue;
    const double use =
        kNoiseSigmas * torque_noise(in, noise, i) / (kNoiseMarginShare * in.margin[i]);
    worst = use > worst ? use : worst;
  }
  return worst;
}

/// The noise-aware bandwidth (rad/s): `ceiling` if it keeps the rule (and always without
/// noise), else the largest w in [kNoiseBandwidthFloorRatio ceiling, ceiling] that does, to
/// 0.5 % of the ceiling (bisection: the noise grows with w), else the floor.
inline double noise_aware_bandwidth(const NoiseBandwidthInput& in, double ceiling) {
  if (!(in.noise_variance > 0.0) || !noise_bandwidth_covers(in.strategy)) return ceiling;
  if (noise_margin_use(in, ceiling) <= 1.0) return ceiling;
  double low = kNoiseBandwidthFloorRatio * ceiling, high = ceiling;
  if (noise_margin_use(in, low) > 1.0) return low;
  while (high - low > 0.005 * ceiling) {   // at most 8 passes
    const double mid = 0.5 * (low + high);
    if (noise_margin_use(in, mid) <= 1.0)
      low = mid;
    else
      high = mid;
  }
  return low;
}

}  // namespace control
}  // namespace mbgen
