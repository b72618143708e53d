// Host-side controller design (Eigen): the linearisation at an operating point, the Hautus
// controllability test and the LQR gain of local stabilization. The resulting K is copied into
// the header-only controller (mbgen/control/), which is what runs in a control step.
#pragma once

#include "mbgen/control/model_interface.hpp"

#include <Eigen/Core>

#include <complex>
#include <string>
#include <vector>

namespace mbgen {

/// The Hautus (PBH) test: (A, B) is controllable iff rank [lambda I - A | B] = rows(A) at every
/// eigenvalue lambda of A. Ranks come from singular values, counted above
/// tolerance * max(1, ||[A | B]||_2).
struct HautusResult {
  bool controllable = false;
  int required_rank = 0;                           // rows(A)
  std::vector<std::complex<double>> eigenvalues;   // of A
  std::vector<int> rank;                           // of [lambda I - A | B], per eigenvalue
  std::vector<double> min_singular_value;          // its smallest singular value (of rows(A))
};

HautusResult hautus_test(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         double tolerance = 1e-9);
/// The same test at the given eigenvalues of A (so that two tests report them in one order).
HautusResult hautus_test_at(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                            const Eigen::VectorXcd& eigenvalues, double tolerance = 1e-9);
/// The observability of (A, H) by the same test on the dual pair (A^T, H^T): rank
/// [lambda I - A^T | H^T] = rows(A) at every eigenvalue lambda of A (given, as in hautus_test_at).
/// The result's `controllable` is the dual pair's, that is (A, H)'s observability.
HautusResult observability_test(const Eigen::MatrixXd& A, const Eigen::MatrixXd& H,
                                const Eigen::VectorXcd& eigenvalues, double tolerance = 1e-9);
/// The smallest of the test's smallest singular values: how far the pair is from losing rank.
double hautus_margin(const HautusResult& result);

/// The eigenvalues of A, the largest real part first (for equal real parts, the larger
/// imaginary part first), so that reports list the slowest or unstable modes first.
Eigen::VectorXcd sorted_eigenvalues(const Eigen::MatrixXd& A);

/// The continuous-time LQR: the stabilizing solution X of the algebraic Riccati equation
/// A^T X + X A - X B R^-1 B^T X + Q = 0, and K = R^-1 B^T X (u = -K x). Solved by the matrix
/// sign function of the Hamiltonian (Newton iteration with determinant scaling; Gardiner & Laub
/// 1986), then refined by Newton-Kleinman steps whose Lyapunov equations are solved by
/// Bartels-Stewart on a complex Schur form.
struct LqrResult {
  bool ok = false;
  std::string message;               // why not, when !ok
  Eigen::MatrixXd X, K;
  // ||A^T X + X A - X G X + Q|| / (||Q|| + 2 ||A|| ||X|| + ||G|| ||X||^2), G = B R^-1 B^T
  double riccati_residual = 0.0;
  Eigen::VectorXcd closed_loop_eigenvalues;   // of A - B K; all with negative real part if ok
  int sign_iterations = 0, newton_steps = 0;
};

LqrResult solve_lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                    const Eigen::MatrixXd& R);

/// Solves A^T X + X A = -C for X (A with no eigenvalue pair lambda_i + conj(lambda_j) = 0).
Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C);

/// The linearisation of x' = f(x, u) = [q'; M(q)^-1 (u - C(q, q') q' - N(q))] at rest:
/// x = [q; 0] held by u = N(q). A = df/dx = [0 I; dq''/dq dq''/dq'] and B = df/du = [0; M^-1]
/// come from the model's analytic state_jacobians.
struct Linearization {
  Eigen::VectorXd q, u;      // the state's angles and the torque that holds them, N(q)
  Eigen::MatrixXd A, B, M;   // 2n x 2n, 2n x n, and M(q)
};

template <typename Model>
Linearization linearize_at_rest(const Model& model, const Eigen::VectorXd& q) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int n = model.nv();
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(n);
  Linearization l;
  l.q = q;
  l.u.resize(n);
  model.gravity(q.data(), l.u.data());
  RowMajor dfdx(2 * n, 2 * n), dfdu(2 * n, n), M(n, n);
  model.state_jacobians(q.data(), qd.data(), l.u.data(), dfdx.data(), dfdu.data());
  model.mass_matrix(q.data(), M.data());
  l.A = dfdx;
  l.B = dfdu;
  l.M = M;
  return l;
}

/// Local stabilization designed from the model at x_s = [q_s; 0], u_s = N(q_s):
/// A = df/dx and B = df/du there (linearize_at_rest), the Hautus test, and
/// the LQR with Q = blkdiag(Kp^T Kp, Kd^T Kd), R = I, where Kp = w^2 M(q_s) and
/// Kd = 2 z w M(q_s) are the PD family's default gains: a state error costs what the PD law
/// would spend on it as torque.
struct LocalDesign {
  Eigen::VectorXd q_s, u_s;
  Eigen::MatrixXd A, B, Q, R;
  HautusResult hautus;
  LqrResult lqr;
  bool ok() const { return hautus.controllable && lqr.ok; }
};

LocalDesign design_local_from_linearization(const Eigen::VectorXd& q_s, const Eigen::VectorXd& u_s,
                                            const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                            const Eigen::MatrixXd& M_s, double bandwidth,
                                            double damping);

template <typename Model>
LocalDesign design_local_stabilization(const Model& model, const Eigen::VectorXd& q_s,
                                       double bandwidth, double damping) {
  const Linearization l = linearize_at_rest(model, q_s);
  return design_local_from_linearization(l.q, l.u, l.A, l.B, l.M, bandwidth, damping);
}

}  // namespace mbgen
