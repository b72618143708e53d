// Host-side controller design: Hautus test, Lyapunov and Riccati solvers, local stabilization.
#include "mbgen/design/control_design.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace mbgen {

HautusResult hautus_test(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double tolerance) {
  return hautus_test_at(A, B, Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues(),
                        tolerance);
}

HautusResult hautus_test_at(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                            const Eigen::VectorXcd& lambda, double tolerance) {
  using Complex = std::complex<double>;
  HautusResult r;
  const int m = static_cast<int>(A.rows());
  r.required_rank = m;
  Eigen::MatrixXd AB(m, A.cols() + B.cols());
  AB << A, B;
  const double scale = std::max(1.0, AB.jacobiSvd().singularValues()(0));
  r.controllable = true;
  for (int k = 0; k < lambda.size(); ++k) {
    Eigen::MatrixXcd P(m, A.cols() + B.cols());
    P.leftCols(A.cols()) = lambda(k) * Eigen::MatrixXcd::Identity(m, m) - A.cast<Complex>();
    P.rightCols(B.cols()) = B.cast<Complex>();
    const Eigen::VectorXd s = P.jacobiSvd().singularValues();   // m values, descending
    int rank = 0;
    for (int i = 0; i < s.size(); ++i) rank += s(i) > tolerance * scale ? 1 : 0;
    r.eigenvalues.push_back(lambda(k));
    r.rank.push_back(rank);
    r.min_singular_value.push_back(s(s.size() - 1));
    if (rank < m) r.controllable = false;
  }
  return r;
}

HautusResult observability_test(const Eigen::MatrixXd& A, const Eigen::MatrixXd& H,
                                const Eigen::VectorXcd& eigenvalues, double tolerance) {
  // A^T has the eigenvalues of A, and [lambda I - A^T | H^T] is the transpose of
  // [lambda I - A; H]: the same rank and singular values.
  return hautus_test_at(A.transpose(), H.transpose(), eigenvalues, tolerance);
}

double hautus_margin(const HautusResult& result) {
  double margin = HUGE_VAL;
  for (double s : result.min_singular_value) margin = std::min(margin, s);
  return margin;
}

Eigen::VectorXcd sorted_eigenvalues(const Eigen::MatrixXd& A) {
  Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  std::sort(lambda.data(), lambda.data() + lambda.size(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              if (a.real() != b.real()) return a.real() > b.real();
              return a.imag() > b.imag();
            });
  return lambda;
}

Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  // A = U T U^*, T upper triangular. With Y = U^* X U and F = -U^* C U the equation becomes
  // T^* Y + Y T = F; column j: (T^* + T_jj I) y_j = f_j - sum_{k<j} T_kj y_k, a lower-triangular
  // solve (Bartels & Stewart 1972).
  using Complex = std::complex<double>;
  const int m = static_cast<int>(A.rows());
  Eigen::ComplexSchur<Eigen::MatrixXd> schur(A);
  const Eigen::MatrixXcd& T = schur.matrixT();
  const Eigen::MatrixXcd& U = schur.matrixU();
  const Eigen::MatrixXcd F = -(U.adjoint() * C.cast<Complex>() * U);
  Eigen::MatrixXcd Y = Eigen::MatrixXcd::Zero(m, m);
  const Eigen::MatrixXcd Ts = T.adjoint();
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXcd rhs = F.col(j);
    for (int k = 0; k < j; ++k) rhs -= T(k, j) * Y.col(k);
    Eigen::MatrixXcd L = Ts;
    L.diagonal().array() += T(j, j);
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  Eigen::MatrixXd X = (U * Y * U.adjoint()).real();
  return (X + X.transpose()) / 2;
}

namespace {

// The residual relative to the size of its terms (a backward error): ||A^T X + X A - X G X + Q||
// / (||Q|| + 2 ||A|| ||X|| + ||G|| ||X||^2), Frobenius norms.
double riccati_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                        const Eigen::MatrixXd& Q, const Eigen::MatrixXd& X) {
  const Eigen::MatrixXd res = A.transpose() * X + X * A - X * G * X + Q;
  const double x = X.norm();
  const double scale = Q.norm() + 2 * A.norm() * x + G.norm() * x * x;
  return res.norm() / std::max(scale, 1e-300);
}

}  // namespace

LqrResult solve_lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                    const Eigen::MatrixXd& R) {
  LqrResult r;
  const int m = static_cast<int>(A.rows());
  Eigen::LLT<Eigen::MatrixXd> R_llt(R);
  if (R_llt.info() != Eigen::Success) {
    r.message = "R is not positive definite";
    return r;
  }
  const Eigen::MatrixXd Rinv_Bt = R_llt.solve(B.transpose());
  const Eigen::MatrixXd G = B * Rinv_Bt;
  // The Hamiltonian; its stable invariant subspace is the range of [I; X].
  Eigen::MatrixXd Z(2 * m, 2 * m);
  Z << A, -G, -Q, -A.transpose();
  // sign(H) by Z <- (Z / c + c Z^-1) / 2 with c = |det Z|^(1 / 2m) (determinant scaling).
  // Quadratic convergence stalls at rounding level, so the test is loose and one more step
  // follows; the Newton-Kleinman refinement below then polishes X.
  double change = HUGE_VAL;
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(Z);
    double log_det = 0.0;
    for (int i = 0; i < 2 * m; ++i) log_det += std::log(std::abs(lu.matrixLU()(i, i)));
    if (!std::isfinite(log_det)) {
      r.message = "the Hamiltonian has eigenvalues on the imaginary axis (not stabilizable or "
                  "not detectable)";
      return r;
    }
    const double c = converged ? 1.0 : std::exp(log_det / (2 * m));
    const Eigen::MatrixXd Z_next = 0.5 * (Z / c + c * lu.inverse());
    change = (Z_next - Z).lpNorm<1>() / Z_next.lpNorm<1>();
    Z = Z_next;
    r.sign_iterations = it + 1;
    if (converged) break;
    if (change <= 1e-10) converged = true;
  }
  if (!(change <= 1e-6) || !Z.allFinite()) {
    r.message = "the sign iteration of the Hamiltonian did not converge";
    return r;
  }
  // sign(H) [I; X] = -[I; X]: [W12; W22 + I] X = -[W11 + I; W21], in the least-squares sense.
  Eigen::MatrixXd lhs(2 * m, m), rhs(2 * m, m);
  lhs << Z.topRightCorner(m, m), Z.bottomRightCorner(m, m) + Eigen::MatrixXd::Identity(m, m);
  rhs << -(Z.topLeftCorner(m, m) + Eigen::MatrixXd::Identity(m, m)), -Z.bottomLeftCorner(m, m);
  Eigen::MatrixXd X = lhs.colPivHouseholderQr().solve(rhs);
  X = (X + X.transpose()) / 2;

  // Newton-Kleinman refinement: (A - G X)^T X+ + X+ (A - G X) = -(Q + X G X).
  double residual = riccati_residual(A, G, Q, X);
  for (int k = 0; k < 8 && residual > 1e-14; ++k) {
    const Eigen::MatrixXd Ak = A - G * X;
    const Eigen::MatrixXd Xn = solve_lyapunov(Ak, Q + X * G * X);
    const double rn = riccati_residual(A, G, Q, Xn);
    if (!Xn.allFinite() || !(rn < residual)) break;
    X = Xn;
    residual = rn;
    r.newton_steps = k + 1;
  }
  r.X = X;
  r.K = Rinv_Bt * X;
  r.riccati_residual = residual;
  r.closed_loop_eigenvalues =
      Eigen::EigenSolver<Eigen::MatrixXd>(A - B * r.K, false).eigenvalues();
  r.ok = r.closed_loop_eigenvalues.real().maxCoeff() < 0.0 && residual < 1e-8;
  if (!r.ok) {
    r.message = residual >= 1e-8 ? "the Riccati solution is inaccurate"
                                 : "the closed loop A - B K is not Hurwitz";
  }
  return r;
}

LocalDesign design_local_from_linearization(const Eigen::VectorXd& q_s, const Eigen::VectorXd& u_s,
                                            const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                            const Eigen::MatrixXd& M_s, double bandwidth,
                                            double damping) {
  const int n = static_cast<int>(q_s.size());
  LocalDesign d;
  d.q_s = q_s;
  d.u_s = u_s;
  d.A = A;
  d.B = B;
  const Eigen::MatrixXd Kp = bandwidth * bandwidth * M_s;
  const Eigen::MatrixXd Kd = 2.0 * damping * bandwidth * M_s;
  d.Q = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  d.Q.topLeftCorner(n, n) = Kp.transpose() * Kp;
  d.Q.bottomRightCorner(n, n) = Kd.transpose() * Kd;
  d.R = Eigen::MatrixXd::Identity(n, n);
  d.hautus = hautus_test(A, B);
  if (d.hautus.controllable) {
    d.lqr = solve_lqr(A, B, d.Q, d.R);
  } else {
    d.lqr.message = "the linearisation is not controllable (Hautus test)";
  }
  return d;
}

}  // namespace mbgen
