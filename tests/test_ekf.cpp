// The estimator of control/ekf.hpp against formulas computed independently here with Eigen: the
// prediction is RK4 and A P A^T + Q with A = I + hF; the k scalar updates are the batch Kalman
// update; the blocks follow the topology. Then against the dense filter of the first version
// (control/ekf_dense.hpp): the same estimates at first order, and what the order of the
// discretisation changes; and P after 10^6 steps in float.
#include "mbgen/control/control.hpp"
#include "mbgen/control/ekf.hpp"
#include "mbgen/control/ekf_dense.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/plant/gaussian_noise.hpp"
#include "mbgen/plant/rk4.hpp"
#include "mbgen/simulation/simulation.hpp"
#include "mbgen/topology/model_io.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace mbgen {
namespace {

constexpr int kCap = 12;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One step of the simulator's integrator (plant/rk4.hpp) on the numeric plant.
void rk4_step(const mbgen::NumericModel& model, double h, const double* tau, Eigen::VectorXd& q,
              Eigen::VectorXd& qd) {
  const auto forward_dynamics = [&model](const double* a, const double* b, const double* u,
                                         double* qdd) { model.forward_dynamics(a, b, u, qdd); };
  mbgen::plant::rk4_step<mbgen::sim::kMaxDof>(forward_dynamics, static_cast<int>(q.size()), h,
                                              tau, q.data(), qd.data());
}

ResolvedModel example(const std::string& name) {
  return load_model_file(std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/" + name);
}

ResolvedModel test_topology(const std::string& name) {
  return load_model_file(std::string(MBGEN_TEST_DATA) + "/topologies/good/" + name);
}

Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

// A random covariance over x = [q; qd] that does not couple joints of different components.
Eigen::MatrixXd block_covariance(std::mt19937& rng, const std::vector<int>& component) {
  const int n = static_cast<int>(component.size());
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2 * n; ++i)
    for (int j = 0; j <= i; ++j)
      if (component[i % n] == component[j % n]) L(i, j) = u(rng);
  return 1e-3 * (L * L.transpose() + 0.1 * Eigen::MatrixXd::Identity(2 * n, 2 * n));
}

Eigen::MatrixXd covariance_of(const control::Ekf<double, kCap>& ekf) {
  const int m = 2 * ekf.dof();
  Eigen::MatrixXd P(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) P(i, j) = ekf.covariance(i, j);
  return P;
}

// RK4 of x' = f(x, u) over h with the model's forward dynamics.
Eigen::VectorXd rk4(const NumericModel& model, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                    double h) {
  const int n = static_cast<int>(u.size());
  auto f = [&](const Eigen::VectorXd& s) {
    Eigen::VectorXd d(2 * n), qdd(n);
    model.forward_dynamics(s.data(), s.data() + n, u.data(), qdd.data());
    d << s.tail(n), qdd;
    return d;
  };
  const Eigen::VectorXd k1 = f(x), k2 = f(x + h / 2 * k1), k3 = f(x + h / 2 * k2),
                        k4 = f(x + h * k3);
  return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

TEST(EkfTest, PredictionIsRk4AndFirstOrderCovariancePropagation) {
  for (const char* file : {"pendulum2.json", "snake5.json", "quadruped.json"}) {
    const ResolvedModel resolved = example(file);
    const NumericModel model(resolved);
    const int n = resolved.nv(), m = 2 * n;
    const std::vector<int> component = sim::topology_coupling(resolved);
    std::mt19937 rng(5);
    const Eigen::VectorXd q = random_vector(rng, n, 0.5), qd = random_vector(rng, n, 1.5),
                          u = random_vector(rng, n, 0.3);
    const Eigen::MatrixXd P0 = block_covariance(rng, component);
    const Eigen::MatrixXd Q = block_covariance(rng, component);
    auto ekf = std::make_unique<control::Ekf<double, kCap>>();
    ASSERT_TRUE(ekf->init(n));
    ASSERT_TRUE(ekf->set_coupling(component.data()));
    ASSERT_TRUE(ekf->set_initial_covariance(RowMajor(P0).data()));
    ASSERT_TRUE(ekf->set_process_noise(RowMajor(Q).data()));
    ekf->reset(q.data(), qd.data());
    control::DynamicsTerms<double, kCap> d;   // not read by this filter
    const double h = 1e-3;
    ekf->predict(model, u.data(), d, h);

    Eigen::VectorXd x(m);
    x << q, qd;
    const Eigen::VectorXd expected = rk4(model, x, u, h);
    EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(ekf->state(), m) - expected).norm(),
              1e-12 * (1 + expected.norm()))
        << file;
    RowMajor F(m, m), B(m, n);
    model.state_jacobians(q.data(), qd.data(), u.data(), F.data(), B.data());
    const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(m, m) + h * Eigen::MatrixXd(F);
    const Eigen::MatrixXd P_expected = A * P0 * A.transpose() + Q;
    const Eigen::MatrixXd P = covariance_of(*ekf);
    EXPECT_LT((P - P_expected).norm(), 1e-13 * P_expected.norm()) << file;
    EXPECT_EQ((P - P.transpose()).norm(), 0.0) << file;
  }
}

TEST(EkfTest, ScalarUpdatesAreTheBatchKalmanUpdate) {
  const ResolvedModel resolved = example("quadruped.json");
  const int n = resolved.nv(), m = 2 * n;
  const std::vector<int> component = sim::topology_coupling(resolved);
  std::mt19937 rng(8);
  const Eigen::MatrixXd P0 = block_covariance(rng, component);
  Eigen::VectorXd r(n);
  for (int i = 0; i < n; ++i) r(i) = 1e-4 * (1 + i);
  const Eigen::MatrixXd R = r.asDiagonal();
  auto ekf = std::make_unique<control::Ekf<double, kCap>>();
  ASSERT_TRUE(ekf->init(n));
  ASSERT_TRUE(ekf->set_coupling(component.data()));
  ASSERT_TRUE(ekf->set_initial_covariance(RowMajor(P0).data()));
  ASSERT_TRUE(ekf->set_measurement_noise(RowMajor(R).data()));
  const Eigen::VectorXd q = random_vector(rng, n, 0.5), qd = random_vector(rng, n, 1.0);
  const Eigen::VectorXd y = q + random_vector(rng, n, 0.05);
  ekf->reset(q.data(), qd.data());
  ASSERT_TRUE(ekf->correct(y.data()));

  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, m);
  H.leftCols(n).setIdentity();
  const Eigen::MatrixXd K = P0 * H.transpose() * (H * P0 * H.transpose() + R).inverse();
  Eigen::VectorXd x(m);
  x << q, qd;
  const Eigen::VectorXd x_expected = x + K * (y - q);
  const Eigen::MatrixXd P_expected = (Eigen::MatrixXd::Identity(m, m) - K * H) * P0;
  EXPECT_LT((Eigen::Map<const Eigen::VectorXd>(ekf->state(), m) - x_expected).norm(),
            1e-12 * x_expected.norm());
  const Eigen::MatrixXd P = covariance_of(*ekf);
  EXPECT_LT((P - P_expected).norm(), 1e-11 * P0.norm());
  EXPECT_EQ((P - P.transpose()).norm(), 0.0);
}

TEST(EkfTest, ComponentsFollowTheTopologyAndTheSettersKeepThem) {
  // The example quadruped: its front and rear halves meet only at the fixed torso.
  const ResolvedModel quadruped = example("quadruped.json");
  const std::vector<int> halves = sim::topology_coupling(quadruped);
  auto ekf = std::make_unique<control::Ekf<double, kCap>>();
  ASSERT_TRUE(ekf->init(12));
  EXPECT_EQ(ekf->components(), 1);
  ASSERT_TRUE(ekf->set_coupling(halves.data()));
  EXPECT_EQ(ekf->components(), 2);
  // The second quadruped hangs all its legs from one spine chain: one component.
  const std::vector<int> spine = sim::topology_coupling(test_topology("quadruped_spine.json"));
  for (int c : spine) EXPECT_EQ(c, 0);
  // F really is block diagonal over the halves.
  const NumericModel model(quadruped);
  std::mt19937 rng(2);
  const Eigen::VectorXd q = random_vector(rng, 12, 0.5), qd = random_vector(rng, 12, 1.0),
                        u = random_vector(rng, 12, 0.3);
  RowMajor F(24, 24), B(24, 12);
  model.state_jacobians(q.data(), qd.data(), u.data(), F.data(), B.data());
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < 24; ++j)
      if (halves[i % 12] != halves[j % 12]) {
        EXPECT_EQ(F(i, j), 0.0) << i << ", " << j;
      }
  // A Q that couples the halves, or a correlated R, is refused and leaves the filter as it was.
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(24, 24);
  int front = 0, rear = 0;
  while (halves[rear] == halves[front]) ++rear;
  Q(front, rear) = Q(rear, front) = 0.1;
  EXPECT_FALSE(ekf->set_process_noise(RowMajor(Q).data()));
  EXPECT_EQ(ekf->covariance(0, 0), 0.1);   // P = P0 = the original Q
  Eigen::MatrixXd R = Eigen::MatrixXd::Identity(12, 12);
  R(0, 1) = R(1, 0) = 0.01;
  EXPECT_FALSE(ekf->set_measurement_noise(RowMajor(R).data()));
  // The simulator's set-up joins what the scenario's covariances couple.
  sim::Scenario s;
  s.estimator = control::kEkfEstimator;
  s.trajectory = sim::gait_trajectory(quadruped, 0.3, 1.0, 1.5707963267948966);
  s.ekf_Q = Q;
  const sim::ControllerSetup setup = sim::controller_setup(quadruped, model, s);
  for (int c : setup.coupling) EXPECT_EQ(c, setup.coupling[0]);
}

// Runs one closed loop (computed torque, the plant by RK4, measurement noise) with the filter
// type F and returns the RMS velocity-estimate error over all joints and samples.
template <typename Filter>
double velocity_error(const ResolvedModel& model, const sim::Scenario& s, int order = 4) {
  using ControlType = control::Control<NumericModel, kCap, double, Filter>;
  const NumericModel numeric(model);
  const sim::ControllerSetup setup = sim::controller_setup(model, numeric, s);
  auto c = std::make_unique<ControlType>();
  EXPECT_TRUE(sim::configure_controller(*c, numeric, setup));
  if constexpr (std::is_same_v<Filter, control::DenseEkf<double, kCap>>)
    c->ekf().set_series_order(order);
  const int n = setup.n;
  Eigen::VectorXd q = setup.q0, qd = setup.qd0, q_d(n), qd_d(n), qdd_d(n), y(n), tau(n);
  plant::GaussianNoise noise(s.seed);
  const long steps = std::lround(s.duration / s.control_dt);
  double sum = 0.0;
  for (long k = 0; k <= steps; ++k) {
    s.trajectory->evaluate(k * s.control_dt, q_d.data(), qd_d.data(), qdd_d.data());
    for (int i = 0; i < n; ++i) y(i) = q(i) + std::sqrt(s.noise_variance) * noise.next();
    c->step(q_d.data(), qd_d.data(), qdd_d.data(), y.data(), tau.data());
    sum += (Eigen::Map<const Eigen::VectorXd>(c->qd(), n) - qd).squaredNorm();
    rk4_step(numeric, s.control_dt, tau.data(), q, qd);
  }
  return std::sqrt(sum / (n * (steps + 1)));
}

// The order of the discretisation of A: the block filter (first order) gives the dense filter's
// first-order estimates, and the fourth-order series changes the velocity estimate's error by
// far less than the noise itself does (the measured justification of A = I + hF).
TEST(EkfTest, FirstOrderTransitionEstimatesAsWellAsTheFourthOrderSeries) {
  for (const char* file : {"pendulum2.json", "quadruped.json"}) {
    const ResolvedModel model = example(file);
    sim::Scenario s;
    s.controller = control::kComputedTorque;
    s.estimator = control::kEkfEstimator;
    s.noise_variance = 3e-4;
    s.duration = 2.0;
    s.trajectory = std::string(file) == "quadruped.json"
                       ? sim::gait_trajectory(model, 0.3, 1.0, 1.5707963267948966)
                       : sim::sine_trajectory(2, 0.3, 1.0, 0.7853981633974483);
    using Dense = control::DenseEkf<double, kCap>;
    const double blocks = velocity_error<control::Ekf<double, kCap>>(model, s);
    const double first = velocity_error<Dense>(model, s, 1);
    const double second = velocity_error<Dense>(model, s, 2);
    const double fourth = velocity_error<Dense>(model, s, 4);
    EXPECT_NEAR(blocks, first, 1e-9 * first) << file;
    EXPECT_NEAR(first, fourth, 0.01 * fourth) << file << ": first " << first << ", second "
                                              << second << ", fourth " << fourth;
    EXPECT_NEAR(second, fourth, 0.01 * fourth) << file;
    EXPECT_LT(blocks, 0.2) << file;
  }
}

// The numeric model behind the control code's interface in float (the covariance arithmetic is
// float, as on the module's processor).
struct FloatModel {
  typedef float Scalar;
  const NumericModel& model;
  int nv() const { return model.nv(); }
  template <typename F>
  void call(F f, std::initializer_list<std::pair<const float*, int>> in,
            std::initializer_list<std::pair<float*, int>> out) const {
    std::vector<std::vector<double>> a, b;
    for (const auto& [p, size] : in) a.emplace_back(p, p + size);
    for (const auto& [p, size] : out) b.emplace_back(static_cast<std::size_t>(size));
    f(a, b);
    std::size_t k = 0;
    for (const auto& [p, size] : out) {
      for (int i = 0; i < size; ++i) p[i] = static_cast<float>(b[k][static_cast<std::size_t>(i)]);
      ++k;
    }
  }
  void forward_dynamics(const float* q, const float* qd, const float* tau, float* qdd) const {
    const int n = nv();
    call([&](auto& a, auto& b) { model.forward_dynamics(a[0].data(), a[1].data(), a[2].data(),
                                                        b[0].data()); },
         {{q, n}, {qd, n}, {tau, n}}, {{qdd, n}});
  }
  void state_jacobians(const float* q, const float* qd, const float* tau, float* dfdx,
                       float* dfdu) const {
    const int n = nv();
    call([&](auto& a, auto& b) { model.state_jacobians(a[0].data(), a[1].data(), a[2].data(),
                                                       b[0].data(), b[1].data()); },
         {{q, n}, {qd, n}, {tau, n}}, {{dfdx, 4 * n * n}, {dfdu, 2 * n * n}});
  }
  void inverse_dynamics(const float* q, const float* qd, const float* qdd, float* tau) const {
    const int n = nv();
    call([&](auto& a, auto& b) { model.inverse_dynamics(a[0].data(), a[1].data(), a[2].data(),
                                                        b[0].data()); },
         {{q, n}, {qd, n}, {qdd, n}}, {{tau, n}});
  }
  void mass_matrix(const float* q, float* M) const {
    const int n = nv();
    call([&](auto& a, auto& b) { model.mass_matrix(a[0].data(), b[0].data()); }, {{q, n}},
         {{M, n * n}});
  }
  void dynamics_terms(const float* q, const float* qd, float* M, float* C, float* N) const {
    const int n = nv();
    call([&](auto& a, auto& b) { model.dynamics_terms(a[0].data(), a[1].data(), b[0].data(),
                                                      b[1].data(), b[2].data()); },
         {{q, n}, {qd, n}}, {{M, n * n}, {C, n * n}, {N, n}});
  }
};

bool positive_definite(const Eigen::MatrixXd& P) {
  return (P - P.transpose()).norm() == 0.0 && Eigen::LLT<Eigen::MatrixXd>(P).info() == Eigen::Success &&
         Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff() > 0.0;
}

// The double pendulum's sine under computed torque, the filter in float with the sensor preset,
// for 10^6 samples (1000 s) with noise of variance 3e-4 and, the hardest case for the scalar
// updates, with noiseless sensors (R at its floor): P stays symmetric positive definite.
TEST(EkfTest, CovarianceStaysPositiveDefiniteOverAMillionFloatSteps) {
  const ResolvedModel resolved = example("pendulum2.json");
  const NumericModel numeric(resolved);
  const FloatModel model{numeric};
  for (double noise : {3e-4, 0.0}) {
    sim::Scenario s;
    s.controller = control::kComputedTorque;
    s.estimator = control::kEkfEstimator;
    s.noise_variance = noise;
    s.trajectory = sim::sine_trajectory(2, 0.3, 1.0, 0.7853981633974483);
    const sim::ControllerSetup setup = sim::controller_setup(resolved, numeric, s);
    auto c = std::make_unique<control::Control<FloatModel, 2, float>>();
    ASSERT_TRUE(sim::configure_controller(*c, model, setup));
    Eigen::VectorXd q = setup.q0, qd = setup.qd0;
    plant::GaussianNoise gauss(1);
    float q_d[2], qd_d[2], qdd_d[2], y[2], tau[2];
    double worst_error = 0.0;
    for (long k = 0; k < 1000000; ++k) {
      double a[2], b[2], d[2];
      s.trajectory->evaluate(static_cast<double>(k) * 1e-3, a, b, d);
      for (int i = 0; i < 2; ++i) {
        q_d[i] = static_cast<float>(a[i]);
        qd_d[i] = static_cast<float>(b[i]);
        qdd_d[i] = static_cast<float>(d[i]);
        y[i] = static_cast<float>(q(i) + std::sqrt(noise) * gauss.next());
      }
      c->step(q_d, qd_d, qdd_d, y, tau);
      const Eigen::Vector2d applied(tau[0], tau[1]);
      rk4_step(numeric, 1e-3, applied.data(), q, qd);
      if (k > 1000) worst_error = std::max(worst_error, (q - Eigen::Vector2d(a[0], a[1])).norm());
    }
    Eigen::MatrixXd P(4, 4);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) P(i, j) = c->ekf().covariance(i, j);
    EXPECT_TRUE(positive_definite(P)) << "noise " << noise << "\n" << P;
    EXPECT_LT(worst_error, 0.1) << "noise " << noise;   // and the loop kept tracking
  }
}

}  // namespace
}  // namespace mbgen
