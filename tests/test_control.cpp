// The controllers, the EKF and the design tools against formulas computed independently here
// (with the Eigen-level dynamics API), finite differences and closed-form solutions; the
// simulator's outputs (CSV determinism, JSON keys); the generated model in the loop.
#include "mbgen/control/control.hpp"
#include "mbgen/control/ekf_dense.hpp"
#include "mbgen/design/control_design.hpp"
#include "mbgen/dynamics/dynamics.hpp"
#include "mbgen/generator/compiled_model.hpp"
#include "mbgen/generator/emit.hpp"
#include "mbgen/topology/model_io.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/simulation.hpp"
#include "mbgen/support/process.hpp"
#include "support/process.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <regex>
#include <sstream>

namespace mbgen {
namespace {

constexpr int kCap = 8;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string example(const std::string& name) {
  return std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/" + name;
}

const ResolvedModel& pendulum() {
  static const ResolvedModel model = load_model_file(example("pendulum2.json"));
  return model;
}

Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

Eigen::MatrixXd random_matrix(std::mt19937& rng, int rows, int cols, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = u(rng);
  return m;
}

// One law evaluation through Strategy::compute with the model's own dynamics terms.
struct LawCase {
  ResolvedModel resolved = pendulum();
  NumericModel model{resolved};
  Model eigen_model = build_model(resolved);
  int n = resolved.nv();
  Eigen::VectorXd q, qd, q_d, qd_d, qdd_d;
  Eigen::MatrixXd Kp, Kd, Ki, K;
  Eigen::VectorXd u_s;

  explicit LawCase(unsigned seed) {
    std::mt19937 rng(seed);
    q = random_vector(rng, n, 0.7);
    qd = random_vector(rng, n, 2.0);
    q_d = random_vector(rng, n, 0.7);
    qd_d = random_vector(rng, n, 2.0);
    qdd_d = random_vector(rng, n, 5.0);
    Kp = random_matrix(rng, n, n, 10.0);
    Kd = random_matrix(rng, n, n, 3.0);
    Ki = random_matrix(rng, n, n, 20.0);
    K = random_matrix(rng, n, 2 * n, 5.0);
    u_s = random_vector(rng, n, 1.0);
  }

  Eigen::VectorXd run(control::StrategyKind kind, int steps = 1, double h = 1e-3,
                      const signed char* freeze = nullptr,
                      control::Strategy<double, kCap>* keep = nullptr) {
    control::Strategy<double, kCap> local;
    control::Strategy<double, kCap>& s = keep ? *keep : local;
    EXPECT_TRUE(s.init(kind, n, h));
    Eigen::Map<RowMajor>(s.gains().Kp.data(), n, n) = Kp;
    Eigen::Map<RowMajor>(s.gains().Kd.data(), n, n) = Kd;
    Eigen::Map<RowMajor>(s.gains().Ki.data(), n, n) = Ki;
    Eigen::Map<RowMajor>(s.gains().K.data(), n, 2 * n) = K;
    Eigen::Map<Eigen::VectorXd>(s.gains().u_s.data(), n) = u_s;
    control::DynamicsTerms<double, kCap> d;
    d.M.resize(n, n);
    d.C.resize(n, n);
    d.N.resize(n, 1);
    model.dynamics_terms(q.data(), qd.data(), d.M.data(), d.C.data(), d.N.data());
    control::ControlInput<double> in{q_d.data(), qd_d.data(), qdd_d.data(), q.data(), qd.data(),
                                     freeze};
    Eigen::VectorXd tau(n);
    for (int k = 0; k < steps; ++k) s.compute(model, in, d, tau.data());
    return tau;
  }
};

TEST(ControlLawTest, EachStrategyMatchesItsFormula) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    LawCase c(seed);
    Data data(c.eigen_model);
    const Eigen::MatrixXd M = mass_matrix(c.eigen_model, data, c.q);
    const Eigen::MatrixXd C = coriolis_matrix(c.eigen_model, data, c.q, c.qd);
    const Eigen::VectorXd N = gravity_forces(c.eigen_model, data, c.q);
    const Eigen::MatrixXd Md = mass_matrix(c.eigen_model, data, c.q_d);
    const Eigen::MatrixXd Cd = coriolis_matrix(c.eigen_model, data, c.q_d, c.qd_d);
    const Eigen::VectorXd Nd = gravity_forces(c.eigen_model, data, c.q_d);
    const Eigen::VectorXd e = c.q_d - c.q, ed = c.qd_d - c.qd;
    const double tol = 1e-12;

    EXPECT_TRUE(c.run(control::kOpenLoop).isApprox(Md * c.qdd_d + Cd * c.qd_d + Nd, tol));
    EXPECT_TRUE(c.run(control::kPd).isApprox(c.Kp * e + c.Kd * ed, tol));
    EXPECT_TRUE(c.run(control::kPdGravity).isApprox(c.Kp * e + c.Kd * ed + N, tol));
    EXPECT_TRUE(c.run(control::kAugmentedPd)
                    .isApprox(M * c.qdd_d + C * c.qd_d + N + c.Kd * ed + c.Kp * e, tol));
    EXPECT_TRUE(c.run(control::kComputedTorque)
                    .isApprox(M * (c.qdd_d + c.Kd * ed + c.Kp * e) + C * c.qd + N, tol));
    Eigen::VectorXd x(2 * c.n), x_d(2 * c.n);
    x << c.q, c.qd;
    x_d << c.q_d, c.qd_d;
    EXPECT_TRUE(c.run(control::kLocal).isApprox(c.u_s - c.K * (x - x_d), tol));
    // PID after 3 steps with the same error: the integral is 3 h e (rectangle rule).
    const double h = 2e-3;
    EXPECT_TRUE(c.run(control::kPid, 3, h).isApprox(c.Kp * e + c.Ki * (3 * h * e) + c.Kd * ed,
                                                    tol));
    // Computed torque's two parts add up to the law.
    Eigen::VectorXd ff(c.n), fb(c.n);
    control::computed_torque_feedforward(c.n, RowMajor(M).data(), RowMajor(C).data(), N.data(),
                                         c.qd.data(), c.qdd_d.data(), ff.data());
    control::computed_torque_feedback(c.n, RowMajor(M).data(), RowMajor(c.Kp).data(),
                                      RowMajor(c.Kd).data(), e.data(), ed.data(), fb.data());
    EXPECT_TRUE(ff.isApprox(M * c.qdd_d + C * c.qd + N, tol));
    EXPECT_TRUE(fb.isApprox(M * (c.Kd * ed + c.Kp * e), tol));
  }
}

TEST(ControlLawTest, AntiWindupHoldsTheIntegralOnlyInTheFrozenDirection) {
  LawCase c(7);
  const double h = 1e-3;
  c.q_d = c.q + Eigen::VectorXd::Constant(c.n, 0.1);   // e > 0 on every joint
  c.q_d(1) = c.q(1) - 0.2;                             // except joint 1: e < 0
  const signed char freeze[2] = {1, 1};                // both may not grow upwards
  control::Strategy<double, kCap> s;
  c.run(control::kPid, 5, h, freeze, &s);
  EXPECT_EQ(s.integral()[0], 0.0);                     // held: e > 0 pushes up
  EXPECT_NEAR(s.integral()[1], 5 * h * -0.2, 1e-15);   // free: e < 0 unwinds
  s.set_anti_windup(false);
  control::DynamicsTerms<double, kCap> d;
  d.M.resize(c.n, c.n);
  d.C.resize(c.n, c.n);
  d.N.resize(c.n, 1);
  control::ControlInput<double> in{c.q_d.data(), c.qd_d.data(), c.qdd_d.data(), c.q.data(),
                                   c.qd.data(), freeze};
  double tau[2];
  s.compute(c.model, in, d, tau);
  EXPECT_NEAR(s.integral()[0], h * 0.1, 1e-15);        // without anti-windup it grows
}

TEST(ControlLawTest, DefaultGainsFollowFromBandwidthAndMass) {
  const NumericModel model(pendulum());
  Model eigen_model = build_model(pendulum());
  Data data(eigen_model);
  const Eigen::VectorXd q_s = Eigen::Vector2d(0.2, -0.3);
  const Eigen::MatrixXd M = mass_matrix(eigen_model, data, q_s);
  const double w = 15.0, z = 0.8;
  double work[4];
  control::Gains<double, kCap> g;
  control::default_gains(model, control::kComputedTorque, q_s.data(), w, z, g, work);
  EXPECT_TRUE(Eigen::Map<RowMajor>(g.Kp.data(), 2, 2).isApprox(w * w * Eigen::Matrix2d::Identity()));
  EXPECT_TRUE(Eigen::Map<RowMajor>(g.Kd.data(), 2, 2)
                  .isApprox(2 * z * w * Eigen::Matrix2d::Identity()));
  control::default_gains(model, control::kPdGravity, q_s.data(), w, z, g, work);
  EXPECT_TRUE(Eigen::Map<RowMajor>(g.Kp.data(), 2, 2).isApprox(w * w * M, 1e-12));
  EXPECT_TRUE(Eigen::Map<RowMajor>(g.Kd.data(), 2, 2).isApprox(2 * z * w * M, 1e-12));
  control::default_gains(model, control::kPid, q_s.data(), w, z, g, work);
  // The decoupled loop m s^3 + kd s^2 + kp s + ki = m (s + w)^3.
  EXPECT_TRUE(Eigen::Map<RowMajor>(g.Kd.data(), 2, 2).isApprox(3 * w * M, 1e-12));
  EXPECT_TRUE(Eigen::Map<RowMajor>(g.Kp.data(), 2, 2).isApprox(3 * w * w * M, 1e-12));
  EXPECT_TRUE(Eigen::Map<RowMajor>(g.Ki.data(), 2, 2).isApprox(w * w * w * M, 1e-12));
}

TEST(ControlTest, TorqueIsClampedToTheEffortLimit) {
  const NumericModel model(pendulum());
  control::Control<NumericModel, kCap> c;
  ASSERT_TRUE(c.init(model, control::kPd, control::kNoEstimator, 1e-3));
  c.strategy().gains().Kp(0, 0) = 100.0;
  c.strategy().gains().Kp(1, 1) = 100.0;
  const double lower[2] = {-1, -1}, upper[2] = {1, 1}, effort[2] = {1.5, 0.5};
  c.set_limits(lower, upper, effort);
  const double q_d[2] = {0.1, -0.5}, zero[2] = {0, 0}, y[2] = {0, 0};
  double tau[2];
  c.step(q_d, zero, zero, y, tau);
  EXPECT_DOUBLE_EQ(c.tau_unclamped()[0], 10.0);
  EXPECT_DOUBLE_EQ(c.tau_unclamped()[1], -50.0);
  EXPECT_DOUBLE_EQ(tau[0], 1.5);
  EXPECT_DOUBLE_EQ(tau[1], -0.5);
  // Saturation freezes the integral's growth on the next step, in the saturated direction.
  c.step(q_d, zero, zero, y, tau);
  EXPECT_EQ(c.freeze_sign()[0], 1);
  EXPECT_EQ(c.freeze_sign()[1], -1);
}

TEST(ControlTest, WithoutEstimatorTheVelocityIsTheBackwardDifference) {
  const NumericModel model(pendulum());
  control::Control<NumericModel, kCap> c;
  const double h = 2e-3;
  ASSERT_TRUE(c.init(model, control::kPd, control::kNoEstimator, h));
  const double zero[2] = {0, 0}, y0[2] = {0.1, 0.2}, y1[2] = {0.13, 0.18};
  double tau[2];
  c.step(zero, zero, zero, y0, tau);
  EXPECT_EQ(c.qd()[0], 0.0);
  c.step(zero, zero, zero, y1, tau);
  EXPECT_NEAR(c.qd()[0], 0.03 / h, 1e-9);
  EXPECT_NEAR(c.qd()[1], -0.02 / h, 1e-9);
  EXPECT_EQ(c.q()[1], 0.18);
}

// ---- The EKF. -------------------------------------------------------------------------------

// One RK4 step of x' = f(x, u), written here from the model's forward dynamics.
Eigen::VectorXd rk4(const NumericModel& model, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                    double h) {
  const int n = static_cast<int>(u.size());
  auto f = [&](const Eigen::VectorXd& s) {
    Eigen::VectorXd d(2 * n);
    d.head(n) = s.tail(n);
    Eigen::VectorXd qdd(n);
    model.forward_dynamics(s.data(), s.data() + n, u.data(), qdd.data());
    d.tail(n) = qdd;
    return d;
  };
  const Eigen::VectorXd k1 = f(x), k2 = f(x + h / 2 * k1), k3 = f(x + h / 2 * k2),
                        k4 = f(x + h * k3);
  return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

TEST(DenseEkfTest, PredictionIsRk4AndTransitionMatchesFiniteDifferences) {
  for (const char* file : {"pendulum2.json", "snake5.json"}) {
    const ResolvedModel resolved = load_model_file(example(file));
    const NumericModel model(resolved);
    const int n = resolved.nv();
    std::mt19937 rng(3);
    const Eigen::VectorXd q = random_vector(rng, n, 0.6), qd = random_vector(rng, n, 1.5);
    const Eigen::VectorXd u = random_vector(rng, n, 0.3);
    std::vector<double> errors;
    for (double h : {1e-3, 1e-4}) {
      auto ekf = std::make_unique<control::DenseEkf<double, kCap>>();
      ASSERT_TRUE(ekf->init(n));
      ekf->reset(q.data(), qd.data());
      control::DynamicsTerms<double, kCap> d;
      d.M.resize(n, n);
      d.C.resize(n, n);
      d.N.resize(n, 1);
      model.dynamics_terms(q.data(), qd.data(), d.M.data(), d.C.data(), d.N.data());
      ekf->predict(model, u.data(), d, h);
      Eigen::VectorXd x(2 * n);
      x << q, qd;
      const Eigen::VectorXd expected = rk4(model, x, u, h);
      EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(ekf->state(), 2 * n) - expected).norm(),
                1e-12 * (1 + expected.norm()))
          << file;
      // Central differences of the RK4 map. A is the RK4 Jacobian with F frozen over the
      // step: the two differ by the change of F along the step, O(h^2).
      Eigen::MatrixXd fd(2 * n, 2 * n);
      const double eps = 1e-6;
      for (int j = 0; j < 2 * n; ++j) {
        Eigen::VectorXd xp = x, xm = x;
        xp(j) += eps;
        xm(j) -= eps;
        fd.col(j) = (rk4(model, xp, u, h) - rk4(model, xm, u, h)) / (2 * eps);
      }
      const Eigen::MatrixXd A =
          Eigen::Map<const RowMajor>(ekf->transition().data(), 2 * n, 2 * n);
      const double step = (fd - Eigen::MatrixXd::Identity(2 * n, 2 * n)).norm();
      errors.push_back((A - fd).norm());
      // Within 0.5 % of the step's change at 1 ms.
      if (h > 5e-4) {
        EXPECT_LT(errors.back(), 5e-3 * step) << file;
      }
    }
    // The difference is second order in h: ten times smaller steps, at least 50 times smaller.
    EXPECT_GT(errors[0] / errors[1], 50.0) << file << ": " << errors[0] << ", " << errors[1];
  }
}

TEST(DenseEkfTest, CorrectionIsTheKalmanUpdateInJosephForm) {
  const int n = 2;
  auto ekf = std::make_unique<control::DenseEkf<double, kCap>>();
  ASSERT_TRUE(ekf->init(n));
  std::mt19937 rng(11);
  const Eigen::MatrixXd L = random_matrix(rng, 4, 4);
  const Eigen::MatrixXd P0 = L * L.transpose() + 0.1 * Eigen::MatrixXd::Identity(4, 4);
  const Eigen::Matrix2d R = Eigen::Vector2d(0.3, 0.05).asDiagonal();
  const Eigen::Matrix2d V = (Eigen::Matrix2d() << 1.0, 0.2, 0.0, 0.9).finished();
  ekf->set_initial_covariance(RowMajor(P0).data());
  ekf->set_measurement_noise(RowMajor(R).data());
  ekf->set_measurement_noise_input(RowMajor(V).data());
  const Eigen::Vector2d q(0.1, -0.2), qd(0.5, 0.7), y(0.15, -0.1);
  ekf->reset(q.data(), qd.data());
  ASSERT_TRUE(ekf->correct(y.data()));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, 4);
  H.leftCols(2).setIdentity();
  const Eigen::MatrixXd Rv = V * R * V.transpose();
  const Eigen::MatrixXd K = P0 * H.transpose() * (H * P0 * H.transpose() + Rv).inverse();
  Eigen::VectorXd x(4);
  x << q, qd;
  const Eigen::VectorXd x_expected = x + K * (y - q);
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(4, 4) - K * H;
  const Eigen::MatrixXd P_expected = IKH * P0 * IKH.transpose() + K * Rv * K.transpose();
  EXPECT_TRUE(Eigen::Map<const Eigen::VectorXd>(ekf->state(), 4).isApprox(x_expected, 1e-12));
  const Eigen::MatrixXd P = Eigen::Map<const RowMajor>(ekf->covariance().data(), 4, 4);
  EXPECT_TRUE(P.isApprox(P_expected, 1e-12));
  EXPECT_EQ((P - P.transpose()).norm(), 0.0);
  // The Joseph form equals the short form (I - K H) P- for the optimal gain.
  EXPECT_TRUE(P.isApprox(IKH * P0, 1e-10));
}

TEST(DenseEkfTest, DefaultsAreThoseOfTheOriginalExperiments) {
  auto ekf = std::make_unique<control::DenseEkf<double, kCap>>();
  ASSERT_TRUE(ekf->init(3));
  const double z[3] = {0, 0, 0};
  ekf->reset(z, z);
  const Eigen::MatrixXd P = Eigen::Map<const RowMajor>(ekf->covariance().data(), 6, 6);
  Eigen::VectorXd diag(6);
  diag << 0.1, 0.1, 0.1, 1e-4, 1e-4, 1e-4;
  EXPECT_TRUE(P.isApprox(Eigen::MatrixXd(diag.asDiagonal())));
  // With P = P0 = Q and R = V = I, the angle gain is 0.1 / 1.1 and the velocity gain zero.
  const double y[3] = {1.1, 0, 0};
  ASSERT_TRUE(ekf->correct(y));
  EXPECT_NEAR(ekf->q()[0], 0.1 / 1.1 * 1.1, 1e-15);
  EXPECT_EQ(ekf->qd()[0], 0.0);
}

// ---- Design: Riccati and Hautus. --------------------------------------------------------------

TEST(DesignTest, RiccatiOfTheDoubleIntegratorHasItsClosedForm) {
  // x'' = u, Q = I, R = 1: X = [[sqrt 3, 1], [1, sqrt 3]], K = [1, sqrt 3].
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  const Eigen::Vector2d B(0, 1);
  const LqrResult r = solve_lqr(A, B, Eigen::Matrix2d::Identity(), Eigen::MatrixXd::Identity(1, 1));
  ASSERT_TRUE(r.ok) << r.message;
  const double s3 = std::sqrt(3.0);
  EXPECT_NEAR(r.X(0, 0), s3, 1e-12);
  EXPECT_NEAR(r.X(0, 1), 1.0, 1e-12);
  EXPECT_NEAR(r.X(1, 1), s3, 1e-12);
  EXPECT_NEAR(r.K(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(r.K(0, 1), s3, 1e-12);
}

TEST(DesignTest, RiccatiSolutionOfRandomAndUnstableSystems) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const int m = 2 + trial % 7, k = 1 + trial % 3;
    const Eigen::MatrixXd A = random_matrix(rng, m, m, 2.0);   // often unstable
    const Eigen::MatrixXd B = random_matrix(rng, m, k);
    const Eigen::MatrixXd Lq = random_matrix(rng, m, m);
    const Eigen::MatrixXd Q = Lq * Lq.transpose() + 1e-2 * Eigen::MatrixXd::Identity(m, m);
    const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(k, k) * (0.5 + trial);
    const LqrResult r = solve_lqr(A, B, Q, R);
    ASSERT_TRUE(r.ok) << r.message;
    const Eigen::MatrixXd G = B * R.inverse() * B.transpose();
    const Eigen::MatrixXd res = A.transpose() * r.X + r.X * A - r.X * G * r.X + Q;
    const double scale = Q.norm() + 2 * A.norm() * r.X.norm() + G.norm() * r.X.squaredNorm();
    EXPECT_LT(res.norm(), 1e-12 * scale) << "trial " << trial << ", |X| = " << r.X.norm();
    EXPECT_NEAR(r.riccati_residual, res.norm() / scale, 1e-13);
    EXPECT_LT(Eigen::EigenSolver<Eigen::MatrixXd>(A - B * r.K).eigenvalues().real().maxCoeff(), 0);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.X).eigenvalues().minCoeff(), 0);
  }
}

TEST(DesignTest, HautusTestFindsTheUncontrollableMode) {
  // Two decoupled pendulums, only the first actuated: B has a zero row block.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4);
  A.topRightCorner(2, 2).setIdentity();
  A(2, 0) = -9.0;
  A(3, 1) = -4.0;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(4, 1);
  B(2, 0) = 1.0;
  const HautusResult r = hautus_test(A, B);
  EXPECT_FALSE(r.controllable);
  ASSERT_EQ(r.eigenvalues.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    // +-3i (the actuated one) keep full rank, +-2i (the other one) lose one.
    const bool second = std::abs(std::abs(r.eigenvalues[k].imag()) - 2.0) < 1e-9;
    EXPECT_EQ(r.rank[k], second ? 3 : 4) << r.eigenvalues[k];
  }
  B(3, 0) = 1.0;   // actuating both through one input makes it controllable (distinct modes)
  EXPECT_TRUE(hautus_test(A, B).controllable);
  EXPECT_FALSE(solve_lqr(A, Eigen::MatrixXd(Eigen::MatrixXd::Zero(4, 1)),
                         Eigen::MatrixXd::Identity(4, 4), Eigen::MatrixXd::Identity(1, 1)).ok);
}

TEST(DesignTest, LocalDesignOfEveryExampleIsControllableAndStable) {
  for (const char* file : {"pendulum2.json", "snake5.json", "quadruped.json"}) {
    const ResolvedModel resolved = load_model_file(example(file));
    const NumericModel model(resolved);
    const int n = resolved.nv();
    const LocalDesign d =
        design_local_stabilization(model, Eigen::VectorXd::Constant(n, 0.1), 20.0, 1.0);
    EXPECT_TRUE(d.hautus.controllable) << file;
    ASSERT_TRUE(d.lqr.ok) << file << ": " << d.lqr.message;
    EXPECT_LT(d.lqr.riccati_residual, 1e-9) << file;
    EXPECT_LT(d.lqr.closed_loop_eigenvalues.real().maxCoeff(), 0.0) << file;
    // B is [0; M^-1]: the linearisation comes from the model's analytic Jacobians.
    Model m = build_model(resolved);
    Data data(m);
    const Eigen::MatrixXd Minv = mass_matrix(m, data, d.q_s).inverse();
    EXPECT_TRUE(d.B.bottomRows(n).isApprox(Minv, 1e-9)) << file;
    EXPECT_EQ(d.B.topRows(n).norm(), 0.0);
  }
}

// ---- The simulator's outputs. ------------------------------------------------------------------

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("mbgen_test_control_" + std::to_string(::getpid()) + "_" + name)).string();
}

// Runs mbgen with the blank-separated `args`; its exit code, stdout and stderr into `out`.
int run(const std::string& args, std::string* out = nullptr) {
  std::vector<std::string> argv = {MBGEN_EXE};
  for (const std::string& word : split_words(args)) argv.push_back(word);
  const testing::RunResult r = testing::run_program(argv);
  if (out) *out = r.out + r.err;
  return r.code;
}

TEST(SimulateCliTest, SameSeedGivesTheSameCsvByteForByte) {
  const std::string a = temp_path("a.csv"), b = temp_path("b.csv"), c = temp_path("c.csv");
  const std::string args = "simulate " + example("pendulum2.json") +
                           " --controller computed-torque --estimator ekf --trajectory sine "
                           "--duration 0.5 --noise 0.0003 --disturbance 0.2:0:-0.15 --csv ";
  ASSERT_EQ(run(args + a + " --seed 7"), 0);
  ASSERT_EQ(run(args + b + " --seed 7"), 0);
  ASSERT_EQ(run(args + c + " --seed 8"), 0);
  const std::string ta = read_text(a), tb = read_text(b), tc = read_text(c);
  EXPECT_FALSE(ta.empty());
  EXPECT_EQ(ta, tb);
  EXPECT_NE(ta, tc);
  // The header of simulation-output.md; one row per controller sample (0 .. 0.5 s at 1 ms).
  std::string header = "t";
  for (int i = 0; i < 2; ++i)
    for (const char* c : {"q_des_", "q_", "qd_", "y_", "q_est_", "qd_est_", "tau_"})
      header += "," + std::string(c) + std::to_string(i);
  EXPECT_EQ(ta.substr(0, ta.find('\n')), header);
  EXPECT_EQ(std::count(ta.begin(), ta.end(), '\n'), 1 + 501);
  for (const std::string& p : {a, b, c}) std::remove(p.c_str());
}

TEST(SimulateCliTest, JsonSummaryHasTheSpecifiedKeys) {
  std::string out;
  ASSERT_EQ(run("simulate " + example("pendulum2.json") +
                    " --controller pd-gravity --trajectory sine --duration 1.5 --json "
                    "--disturbance 0.55:0:-0.15 --disturbance 1.0:lower:0.15",
                &out),
            0)
      << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("controller"), "pd-gravity");
  EXPECT_EQ(j.at("estimator"), "none");
  EXPECT_EQ(j.at("duration"), 1.5);
  EXPECT_EQ(j.at("dt"), 0.001);
  for (const char* key : {"rms_error", "max_error", "steady_state_error", "peak_torque"})
    EXPECT_EQ(j.at(key).size(), 2u) << key;
  ASSERT_EQ(j.at("disturbances").size(), 2u);
  const auto& d1 = j.at("disturbances")[1];
  EXPECT_EQ(d1.at("t"), 1.0);
  EXPECT_EQ(d1.at("joint"), 1);   // "lower" is joint 1
  EXPECT_EQ(d1.at("delta"), 0.15);
  EXPECT_TRUE(d1.at("recovery_time").is_number() || d1.at("recovery_time").is_null());
  // The keys come in the order of the spec.
  std::vector<std::string> keys;
  for (const char* key : {"\"controller\"", "\"estimator\"", "\"duration\"", "\"dt\"",
                          "\"rms_error\"", "\"max_error\"", "\"steady_state_error\"",
                          "\"peak_torque\"", "\"disturbances\""})
    keys.push_back(key);
  std::size_t at = 0;
  for (const std::string& key : keys) {
    const std::size_t found = out.find(key, at);
    ASSERT_NE(found, std::string::npos) << key;
    at = found;
  }
}

TEST(SimulateCliTest, BadInputExitsWithTwo) {
  const std::string p = example("pendulum2.json");
  EXPECT_EQ(run("simulate " + p + " --controller warp"), 2);
  EXPECT_EQ(run("simulate " + p + " --controller pd --disturbance 0.5:7:0.1"), 2);
  EXPECT_EQ(run("simulate " + p + " --controller pd --disturbance 0.5-0-0.1"), 2);
  EXPECT_EQ(run("simulate " + p + " --controller pd --trajectory gait"), 2);
  EXPECT_EQ(run("simulate " + p + " --controller pd --kp 1,2,3"), 2);
  EXPECT_EQ(run("simulate " + p + " --controller pd --dt 0.001 --control-dt 0.0015"), 2);
  EXPECT_EQ(run("simulate /nonexistent.json --controller pd"), 2);
  std::string out;
  EXPECT_EQ(run("simulate " + p + " --controller pd --duration 0.2", &out), 0);
  EXPECT_NE(out.find("rms error"), std::string::npos) << out;
}

TEST(SimulateCliTest, PlotIsAPng) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "no gnuplot";
  const std::string png = temp_path("plot.png");
  ASSERT_EQ(run("simulate " + example("pendulum2.json") +
                " --controller pid --trajectory sine --duration 0.6 --disturbance 0.3:0:-0.15 "
                "--plot " + png),
            0);
  const std::string bytes = read_text(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  std::remove(png.c_str());
}

// ---- The generated model in the loop. ----------------------------------------------------------

TEST(GeneratedModelTest, SimulationWithCompiledModelMatchesTheNumericModel) {
  const ResolvedModel& resolved = pendulum();
  const auto compiled = generator::CompiledModel::build(resolved, generator::GenerateOptions{});
  for (control::StrategyKind controller : {control::kComputedTorque, control::kLocal}) {
    sim::Scenario s;
    s.controller = controller;
    s.estimator = control::kEkfEstimator;
    s.trajectory = sim::sine_trajectory(2, 0.3, 1.0, 0.785);
    s.duration = 1.2;
    s.noise_variance = 3e-4;
    s.disturbances = {{0.55, 0, -0.15}, {1.0, 1, 0.15}};
    const sim::SimulationResult a = sim::simulate(resolved, s);
    const sim::SimulationResult b = sim::simulate(resolved, *compiled, s);
    ASSERT_EQ(a.samples(), b.samples());
    EXPECT_LT((a.q - b.q).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((a.qd - b.qd).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((a.q_est - b.q_est).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((a.tau - b.tau).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// The firmware compiles these same headers with a generated model: C++11, no exceptions, no
// RTTI, warnings as errors; the float build must give the double run's torques to float accuracy.
TEST(GeneratedModelTest, ControlHeadersBuildFreestandingWithTheGeneratedWrapper) {
  if (find_program("c++").empty() || find_program("cc").empty()) GTEST_SKIP() << "no cc, c++";
  generator::GenerateOptions options;
  options.scalar = generator::Scalar::Float;
  const generator::GeneratedCode code = generator::generate(pendulum(), options);
  const std::filesystem::path dir = temp_path("firmware");
  std::filesystem::create_directories(dir);
  for (const generator::GeneratedFile& f : code.files) std::ofstream(dir / f.name) << f.text;
  const std::string& wrapper_class = code.class_name;
  const std::string& wrapper_file = code.wrapper_file;
  const std::string& c_file = code.source_file;
  std::ofstream(dir / "main.cpp")
      << "#include \"" << wrapper_file << "\"\n#include \"mbgen/control/control.hpp\"\n"
      << "#include <stdio.h>\n"
      << "static mbgen::control::Control<mbgen_generated::" << wrapper_class << ", 2> c;\n"
      << "int main() {\n  mbgen_generated::" << wrapper_class << " model;\n"
      << "  if (!c.init(model, mbgen::control::kComputedTorque, mbgen::control::kEkfEstimator, "
         "0.001f)) return 1;\n"
      << "  c.strategy().gains().Kp(0, 0) = 400; c.strategy().gains().Kp(1, 1) = 400;\n"
      << "  c.strategy().gains().Kd(0, 0) = 40; c.strategy().gains().Kd(1, 1) = 40;\n"
      << "  float qd[2] = {0.3f, -0.2f}, z[2] = {0, 0}, tau[2];\n"
      << "  for (int k = 0; k < 5; ++k) { float y[2] = {0.01f * k, -0.02f * k};\n"
      << "    c.step(qd, z, z, y, tau); printf(\"%.9g %.9g\\n\", tau[0], tau[1]); }\n"
      << "  return 0;\n}\n";
  const testing::RunOptions in_dir = {dir, {}, {}};
  const std::vector<std::vector<std::string>> steps = {
      {"cc", "-std=c99", "-O1", "-c", c_file, "-o", "dyn.o"},
      {"c++", "-std=c++11", "-O1", "-fno-exceptions", "-fno-rtti", "-Wall", "-Wextra", "-Werror",
       "-I" + std::string(MBGEN_SOURCE_DIR) + "/runtime/include", "-I.", "main.cpp", "dyn.o",
       "-lm", "-o", "firmware"},
      {(dir / "firmware").string()}};
  testing::RunResult r;
  for (const std::vector<std::string>& step : steps) {
    r = testing::run_program(step, in_dir);
    ASSERT_EQ(r.code, 0) << step[0] << ": " << testing::describe(r);
  }
  std::istringstream out(r.out);
  // The same steps on the host, in double with the numeric model.
  const NumericModel model(pendulum());
  control::Control<NumericModel, 2> host;
  ASSERT_TRUE(host.init(model, control::kComputedTorque, control::kEkfEstimator, 0.001));
  host.strategy().gains().Kp(0, 0) = host.strategy().gains().Kp(1, 1) = 400;
  host.strategy().gains().Kd(0, 0) = host.strategy().gains().Kd(1, 1) = 40;
  const double q_d[2] = {0.3, -0.2}, z[2] = {0, 0};
  for (int k = 0; k < 5; ++k) {
    const double y[2] = {static_cast<double>(0.01f * k), static_cast<double>(-0.02f * k)};
    double tau[2], t0 = 0, t1 = 0;
    host.step(q_d, z, z, y, tau);
    ASSERT_TRUE(out >> t0 >> t1);
    EXPECT_NEAR(t0, tau[0], 1e-4 * (1 + std::abs(tau[0]))) << k;
    EXPECT_NEAR(t1, tau[1], 1e-4 * (1 + std::abs(tau[1]))) << k;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mbgen
