// The linearised closed loop of each control law (closed_loop.hpp, docs/analyze.md).
#include "mbgen/design/closed_loop.hpp"

#include <Eigen/Dense>

namespace mbgen {

namespace {

// dtau/dx (n x 2n) of the law at the rest state `at` for the set point q_s, q_d' = q_d'' = 0,
// where e = q_s - q, e' = -q'. dN/dq = -M dq''/dq at rest; C(q, q') q' is quadratic in q', so
// its derivative vanishes at q' = 0, and so does every term multiplying e or e' (they are zero
// at the equilibrium of the laws that use them).
Eigen::MatrixXd law_jacobian(const Linearization& at, control::StrategyKind kind,
                             const FeedbackGains& g) {
  const int n = static_cast<int>(at.q.size());
  const Eigen::MatrixXd dN_dq = -at.M * at.A.bottomLeftCorner(n, n);
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, 2 * n);
  switch (kind) {
    case control::kOpenLoop:   // tau = N(q_s), constant
      break;
    case control::kPd:          // tau = Kp e + Kd e'
    case control::kPid:         // ... + Ki z, z's row added by the caller
      L << -g.Kp, -g.Kd;
      break;
    case control::kPdGravity:   // tau = Kp e + Kd e' + N(q)
    case control::kAugmentedPd: // at a set point: M q''_d + C q'_d = 0, the same law
      L << -g.Kp + dN_dq, -g.Kd;
      break;
    case control::kComputedTorque:   // tau = M(q) (Kd e' + Kp e) + C(q, q') q' + N(q)
      L << -at.M * g.Kp + dN_dq, -at.M * g.Kd;
      break;
    case control::kLocal:       // tau = u_s - K (x - x_s)
      L = -g.K;
      break;
  }
  return L;
}

bool gains_fit(control::StrategyKind kind, const FeedbackGains& g, int n) {
  auto square = [n](const Eigen::MatrixXd& m) { return m.rows() == n && m.cols() == n; };
  switch (kind) {
    case control::kOpenLoop:
      return true;
    case control::kLocal:
      return g.K.rows() == n && g.K.cols() == 2 * n;
    case control::kPid:
      return square(g.Kp) && square(g.Kd) && square(g.Ki);
    default:
      return square(g.Kp) && square(g.Kd);
  }
}

}  // namespace

ClosedLoop closed_loop_from_linearization(const Linearization& at, control::StrategyKind kind,
                                          const FeedbackGains& gains) {
  const int n = static_cast<int>(at.q.size());
  ClosedLoop c;
  c.equilibrium = at.q;
  if (!gains_fit(kind, gains, n)) {
    c.message = "the gains do not fit the model's size";
    return c;
  }
  const Eigen::MatrixXd A = at.A + at.B * law_jacobian(at, kind, gains);
  if (kind == control::kPid) {
    // The integral z of e holds the plant at q_s with Ki z = N(q_s): the equilibrium exists
    // only if N(q_s) is in Ki's range.
    const Eigen::VectorXd z = gains.Ki.colPivHouseholderQr().solve(at.u);
    if (!((gains.Ki * z - at.u).norm() <= 1e-9 * (1.0 + at.u.norm()))) {
      c.message = "the PID loop has no equilibrium at the operating point: Ki z = N(q_s) has "
                  "no solution (give an invertible Ki)";
      return c;
    }
    c.A = Eigen::MatrixXd::Zero(3 * n, 3 * n);
    c.A.topLeftCorner(2 * n, 2 * n) = A;
    c.A.block(0, 2 * n, 2 * n, n) = at.B * gains.Ki;
    c.A.block(2 * n, 0, n, n) = -Eigen::MatrixXd::Identity(n, n);   // z' = e = q_s - q
  } else {
    c.A = A;
  }
  if (!c.A.allFinite()) {
    c.message = "the closed loop's matrix is not finite";
    return c;
  }
  c.poles = sorted_eigenvalues(c.A);
  c.ok = true;
  return c;
}

}  // namespace mbgen
