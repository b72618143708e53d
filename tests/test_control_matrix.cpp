// The matrix layer's structure-exploiting products against Eigen's dense ones, and the EKF's
// covariance propagation and correction (which use them) against the textbook formulas written
// densely with Eigen, on the quadruped, whose front and rear halves do not couple.
#include "mbgen/control/control.hpp"
#include "mbgen/control/ekf_dense.hpp"
#include "mbgen/topology/model_io.hpp"
#include "mbgen/dynamics/numeric_model.hpp"

#include <Eigen/Core>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>

namespace mbgen {
namespace {

constexpr int kCap = 24;      // matrices of the product tests
constexpr int kDofCap = 12;   // the quadruped's joints
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Mat = control::Matrix<double, kCap, kCap>;

// A random matrix of which about `zeros` of the entries are exactly zero.
Eigen::MatrixXd sparse_random(std::mt19937& rng, int rows, int cols, double zeros) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pick(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = pick(rng) < zeros ? 0.0 : u(rng);
  return m;
}

Mat to_matrix(const Eigen::MatrixXd& m) {
  Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()));
  out.assign(RowMajor(m).data());
  return out;
}

template <typename M>
Eigen::MatrixXd to_eigen(const M& m) {
  return Eigen::Map<const RowMajor>(m.data(), m.rows(), m.cols());
}

Eigen::MatrixXd upper(const Eigen::MatrixXd& m) {
  return m.triangularView<Eigen::Upper>();
}

TEST(MatrixLayerTest, SparseProductsEqualDenseProducts) {
  std::mt19937 rng(5);
  for (double zeros : {0.0, 0.5, 0.9}) {
    const Eigen::MatrixXd A = sparse_random(rng, 7, 5, zeros), B = sparse_random(rng, 5, 9, 0.2);
    Mat C;
    control::multiply_sparse(to_matrix(A), to_matrix(B), C);
    EXPECT_TRUE(to_eigen(C).isApprox(A * B, 1e-14)) << zeros;

    // Upper triangle of a square A X^T; the lower triangle stays zero until mirrored.
    const Eigen::MatrixXd S = sparse_random(rng, 6, 8, zeros), X = sparse_random(rng, 6, 8, 0.1);
    Mat U;
    control::multiply_transposed_upper(to_matrix(S), to_matrix(X), U);
    const Eigen::MatrixXd full = S * X.transpose();
    EXPECT_TRUE(to_eigen(U).isApprox(upper(full), 1e-14)) << zeros;
    EXPECT_EQ(to_eigen(U).triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(), 0.0);
    control::mirror_upper(U);
    const Eigen::MatrixXd mirrored = upper(full) + upper(full).transpose() -
                                     Eigen::MatrixXd(full.diagonal().asDiagonal());
    EXPECT_TRUE(to_eigen(U).isApprox(mirrored, 1e-14)) << zeros;

    // C += A^T B on the upper triangle only.
    const Eigen::MatrixXd K = sparse_random(rng, 4, 6, zeros), Y = sparse_random(rng, 4, 6, 0.1);
    const Eigen::MatrixXd C0 = sparse_random(rng, 6, 6, 0.0);
    Mat Cu = to_matrix(C0);
    control::add_transposed_product_upper(Cu, to_matrix(K), to_matrix(Y));
    const Eigen::MatrixXd expected = C0 + K.transpose() * Y;
    EXPECT_TRUE(upper(to_eigen(Cu)).isApprox(upper(expected), 1e-14)) << zeros;
    EXPECT_EQ((to_eigen(Cu) - C0).triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(),
              0.0);
  }
}

// A dense symmetric positive definite matrix: the structure of A must not be assumed of P.
Eigen::MatrixXd random_covariance(std::mt19937& rng, int m) {
  const Eigen::MatrixXd L = sparse_random(rng, m, m, 0.0);
  return 0.01 * L * L.transpose() + 1e-3 * Eigen::MatrixXd::Identity(m, m);
}

TEST(EkfStructureTest, QuadrupedCovarianceUpdatesEqualTheDenseFormulas) {
  const ResolvedModel resolved =
      load_model_file(std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/quadruped.json");
  const NumericModel model(resolved);
  const int n = resolved.nv(), m = 2 * n;
  ASSERT_LE(n, kDofCap);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Eigen::VectorXd q(n), qd(n), tau(n), y(n);
  for (int i = 0; i < n; ++i) {
    q(i) = u(rng);
    qd(i) = 3 * u(rng);
    tau(i) = u(rng);
    y(i) = q(i) + 0.1 * u(rng);
  }
  const Eigen::MatrixXd P0 = random_covariance(rng, m);
  const Eigen::MatrixXd Q = random_covariance(rng, m);
  const Eigen::MatrixXd R = random_covariance(rng, n);

  auto ekf = std::make_unique<control::DenseEkf<double, kDofCap>>();
  ASSERT_TRUE(ekf->init(n));
  ekf->set_initial_covariance(RowMajor(P0).data());
  ekf->set_process_noise(RowMajor(Q).data());
  ekf->set_measurement_noise(RowMajor(R).data());
  ekf->reset(q.data(), qd.data());
  control::DynamicsTerms<double, kDofCap> d;
  d.M.resize(n, n);
  d.C.resize(n, n);
  d.N.resize(n, 1);
  model.dynamics_terms(q.data(), qd.data(), d.M.data(), d.C.data(), d.N.data());
  const double h = 1e-3;
  ekf->predict(model, tau.data(), d, h);

  // The transition is the fourth-order series of h F, F from the model's state Jacobian.
  RowMajor F(m, m), G(m, n);
  model.state_jacobians(q.data(), qd.data(), tau.data(), F.data(), G.data());
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(m, m), term = A;
  for (int k = 1; k <= 4; ++k) {
    term = term * (h * F) / k;
    A += term;
  }
  const Eigen::MatrixXd A_filter = to_eigen(ekf->transition());
  EXPECT_TRUE(A_filter.isApprox(A, 1e-13));
  // The structure the products skip: the front and rear halves do not couple.
  EXPECT_GT((A.array() == 0.0).count(), m * m / 3);
  const Eigen::MatrixXd P_pred = A_filter * P0 * A_filter.transpose() + Q;
  const Eigen::MatrixXd P1 = Eigen::Map<const RowMajor>(ekf->covariance().data(), m, m);
  EXPECT_TRUE(P1.isApprox(P_pred, 1e-13));
  EXPECT_EQ((P1 - P1.transpose()).norm(), 0.0);

  const Eigen::VectorXd x_pred = Eigen::Map<const Eigen::VectorXd>(ekf->state(), m);
  ASSERT_TRUE(ekf->correct(y.data()));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, m);
  H.leftCols(n).setIdentity();
  const Eigen::MatrixXd K = P1 * H.transpose() * (H * P1 * H.transpose() + R).inverse();
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(m, m) - K * H;
  const Eigen::MatrixXd P_expected = IKH * P1 * IKH.transpose() + K * R * K.transpose();
  const Eigen::VectorXd x_expected = x_pred + K * (y - x_pred.head(n));
  EXPECT_TRUE(Eigen::Map<const Eigen::VectorXd>(ekf->state(), m).isApprox(x_expected, 1e-12));
  const Eigen::MatrixXd P2 = Eigen::Map<const RowMajor>(ekf->covariance().data(), m, m);
  EXPECT_TRUE(P2.isApprox(P_expected, 1e-12));
  EXPECT_EQ((P2 - P2.transpose()).norm(), 0.0);
}

}  // namespace
}  // namespace mbgen
