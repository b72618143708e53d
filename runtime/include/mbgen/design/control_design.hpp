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

/// Local stabilization designed from the model at x_s = [q_s; 0], u_s = N(q_s):
/// A = df/dx and B = df/du there (the model's analytic state_jacobians), the Hautus test, and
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
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int n = model.nv();
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd u_s(n);
  model.gravity(q_s.data(), u_s.data());
  RowMajor dfdx(2 * n, 2 * n), dfdu(2 * n, n), M(n, n);
  model.state_jacobians(q_s.data(), qd.data(), u_s.data(), dfdx.data(), dfdu.data());
  model.mass_matrix(q_s.data(), M.data());
  return design_local_from_linearization(q_s, u_s, dfdx, dfdu, M, bandwidth, damping);
}

}  // namespace mbgen
