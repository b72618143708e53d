// The closed loop of a control law and its gains on the plant, linearised at the loop's
// equilibrium for a set point at the operating point (docs/analyze.md): what "closed-loop poles"
// means for each strategy of control/strategies.hpp. Host-side (Eigen).
#pragma once

#include "mbgen/control/strategies.hpp"
#include "mbgen/design/control_design.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <string>

namespace mbgen {

/// A law's gains as matrices (control::Gains): Kp, Kd, Ki n x n, K n x 2n (local).
struct FeedbackGains {
  Eigen::MatrixXd Kp, Kd, Ki, K;
};

/// The set point q_d = q_s, q_d' = q_d'' = 0 held by the law; the loop linearised there:
/// x' = A x with x = [q; q'] (2n), or for PID x = [q; q'; int e dt] (3n). Continuous time,
/// the true state fed back (no estimator, no sampling, no limits).
struct ClosedLoop {
  bool ok = false;
  std::string message;              // why not, when !ok
  Eigen::VectorXd equilibrium;      // q*: PD's is where Kp (q_s - q*) = N(q*), the others' q_s
  int newton_iterations = 0;        // PD: the steps that found q*
  Eigen::MatrixXd A;
  Eigen::VectorXcd poles;           // sorted_eigenvalues(A)
  /// Asymptotically stable: every pole's real part below -1e-9 max(1, ||A||) (the size of
  /// rounding in the eigenvalues); marginal: the largest within that of 0.
  bool stable() const { return ok && largest_real_part() < -tolerance(); }
  bool marginal() const { return ok && std::abs(largest_real_part()) <= tolerance(); }
  double largest_real_part() const { return poles.size() ? poles.real().maxCoeff() : -HUGE_VAL; }
  double tolerance() const { return 1e-9 * std::max(1.0, A.norm()); }
};

/// The loop's matrix from the plant's linearisation at the loop's equilibrium: A_plant +
/// B dtau/dx for the law's tau(x) (PID with the integral's row z' = q_s - q).
ClosedLoop closed_loop_from_linearization(const Linearization& at, control::StrategyKind kind,
                                          const FeedbackGains& gains);

/// PD's equilibrium for the set point q_s: Kp (q_s - q) = N(q), by Newton's method from q_s
/// with dN/dq = -M(q) dq''/dq at rest (the torque N(q) holds q, so d(M^-1)/dq drops out).
/// False if it does not converge in 50 steps.
template <typename Model>
bool pd_equilibrium(const Model& model, const Eigen::VectorXd& q_s, const Eigen::MatrixXd& Kp,
                    Eigen::VectorXd& q, int& iterations) {
  const int n = model.nv();
  q = q_s;
  for (iterations = 1; iterations <= 50; ++iterations) {
    const Linearization at = linearize_at_rest(model, q);
    const Eigen::VectorXd residual = Kp * (q_s - q) - at.u;
    const Eigen::MatrixXd jacobian = -Kp + at.M * at.A.bottomLeftCorner(n, n);
    const Eigen::VectorXd step = jacobian.fullPivLu().solve(residual);
    if (!step.allFinite()) return false;
    q -= step;
    if (step.norm() <= 1e-13 * (1.0 + q.norm())) return true;
  }
  return false;
}

/// The closed loop of `kind` with `gains` on `model` for the set point q_s.
template <typename Model>
ClosedLoop linearize_closed_loop(const Model& model, control::StrategyKind kind,
                                 const Eigen::VectorXd& q_s, const FeedbackGains& gains) {
  Eigen::VectorXd q = q_s;
  int iterations = 0;
  if (kind == control::kPd && !pd_equilibrium(model, q_s, gains.Kp, q, iterations)) {
    ClosedLoop failed;
    failed.message = "no equilibrium of the PD loop found near the operating point (Newton's "
                     "method on Kp (q_s - q) = N(q) did not converge)";
    return failed;
  }
  ClosedLoop c = closed_loop_from_linearization(linearize_at_rest(model, q), kind, gains);
  c.newton_iterations = iterations;
  return c;
}

}  // namespace mbgen
