// The structural analysis (design/structure.hpp, design/closed_loop.hpp, `mbgen analyze`)
// against values derived by hand: the double pendulum's linearisation hanging and upright, the
// closed-loop poles of computed torque, PD, PD + gravity, PID and local stabilization on a
// single pendulum, hand-built pairs that lose controllability, observability or a relative
// degree, and the command's JSON and exit codes.
#include "mbgen/control/strategies.hpp"
#include "mbgen/design/structure.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/examples.hpp"
#include "support/process.hpp"
#include "support/random_models.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

namespace mbgen {
namespace {

using Complex = std::complex<double>;
using mbgen::testing::run_program;
using mbgen::testing::RunResult;

constexpr double kG = 9.81;

std::string source_path(const std::string& relative) {
  return std::string(MBGEN_SOURCE_DIR) + "/" + relative;
}

// Sorted as sorted_eigenvalues sorts, for comparing lists of hand-derived roots.
std::vector<Complex> sorted(std::vector<Complex> v) {
  std::sort(v.begin(), v.end(), [](const Complex& a, const Complex& b) {
    if (std::abs(a.real() - b.real()) > 1e-6) return a.real() > b.real();
    return a.imag() > b.imag();
  });
  return v;
}

void expect_same_roots(const Eigen::VectorXcd& computed, const std::vector<Complex>& expected,
                       double tolerance) {
  ASSERT_EQ(computed.size(), static_cast<Eigen::Index>(expected.size()));
  std::vector<Complex> c(computed.data(), computed.data() + computed.size());
  c = sorted(c);
  const std::vector<Complex> e = sorted(expected);
  for (std::size_t k = 0; k < e.size(); ++k)
    EXPECT_LT(std::abs(c[k] - e[k]), tolerance) << "root " << k << ": " << c[k] << " vs " << e[k];
}

// The roots of a s^2 + b s + c.
std::vector<Complex> quadratic_roots(double a, double b, double c) {
  const Complex d = std::sqrt(Complex(b * b - 4 * a * c, 0.0));
  return {(-b + d) / (2 * a), (-b - d) / (2 * a)};
}

// ---- The double pendulum of examples/models (uniform rods, m = 1 kg, L = 1 m) -----------------

// By hand at q2 = 0: with c = L / 2 and I = m L^2 / 12 per rod,
// M = [I1 + m1 c^2 + I2 + m2 (L^2 + c^2 + 2 L c), I2 + m2 (c^2 + L c); ., I2 + m2 c^2]
//   = [8/3, 5/6; 5/6, 1/3];
// V = -g ((m1 c + m2 L) cos q1 + m2 c cos(q1 + q2)), so at q1 = theta, q2 = 0 the stiffness is
// K = g cos(theta) [2, 1/2; 1/2, 1/2].
struct PendulumByHand {
  Eigen::Matrix2d M, K;
};

PendulumByHand double_pendulum_by_hand(double theta) {
  PendulumByHand p;
  p.M << 8.0 / 3.0, 5.0 / 6.0, 5.0 / 6.0, 1.0 / 3.0;
  p.K << 2.0, 0.5, 0.5, 0.5;
  p.K *= kG * std::cos(theta);
  return p;
}

// The eigenvalues of A = [0 I; -M^-1 K 0]: s^2 = -mu for the roots mu of det(K - mu M) =
// a mu^2 + b mu + c with a = det M, b = -(K11 M22 + K22 M11 - 2 K12 M12), c = det K.
std::vector<Complex> double_pendulum_eigenvalues(const PendulumByHand& p) {
  const Eigen::Matrix2d& M = p.M;
  const Eigen::Matrix2d& K = p.K;
  const double a = M(0, 0) * M(1, 1) - M(0, 1) * M(0, 1);
  const double b = -(K(0, 0) * M(1, 1) + K(1, 1) * M(0, 0) - 2 * K(0, 1) * M(0, 1));
  const double c = K(0, 0) * K(1, 1) - K(0, 1) * K(0, 1);
  std::vector<Complex> s;
  for (const Complex mu : quadratic_roots(a, b, c)) {
    s.push_back(std::sqrt(-mu));
    s.push_back(-std::sqrt(-mu));
  }
  return s;
}

ResolvedModel example_double_pendulum() {
  return load_model_file(source_path("examples/models/double_pendulum.json"));
}

void expect_textbook_linearisation(double theta) {
  const NumericModel model(example_double_pendulum());
  const PendulumByHand p = double_pendulum_by_hand(theta);
  const Linearization at = linearize_at_rest(model, Eigen::Vector2d(theta, 0.0));
  // M^-1 by the 2 x 2 formula.
  Eigen::Matrix2d Minv;
  Minv << p.M(1, 1), -p.M(0, 1), -p.M(1, 0), p.M(0, 0);
  Minv /= p.M.determinant();
  EXPECT_LT((at.A.topRightCorner(2, 2) - Eigen::Matrix2d::Identity()).norm(), 1e-14);
  EXPECT_LT((at.A.bottomLeftCorner(2, 2) + Minv * p.K).norm(), 1e-10);
  EXPECT_LT(at.A.bottomRightCorner(2, 2).norm(), 1e-12);
  EXPECT_LT((at.B.bottomRows(2) - Minv).norm(), 1e-12);
  EXPECT_EQ(at.B.topRows(2).norm(), 0.0);
  const StructuralAnalysis s = analyze_linearization(at);
  expect_same_roots(s.eigenvalues, double_pendulum_eigenvalues(p), 1e-9);
  EXPECT_TRUE(s.controllability.controllable);
  EXPECT_TRUE(s.observability.controllable);
}

TEST(AnalyzeTest, DoublePendulumHangingOscillatesAtTheTextbookFrequencies) {
  expect_textbook_linearisation(0.0);
  // Both pairs on the imaginary axis.
  const Eigen::VectorXcd e = analyze_linearization(linearize_at_rest(
      NumericModel(example_double_pendulum()), Eigen::Vector2d::Zero())).eigenvalues;
  EXPECT_LT(e.real().cwiseAbs().maxCoeff(), 1e-9);
}

TEST(AnalyzeTest, DoublePendulumUprightHasTheTextbookUnstableRoots) {
  expect_textbook_linearisation(M_PI);
  const Eigen::VectorXcd e = analyze_linearization(linearize_at_rest(
      NumericModel(example_double_pendulum()), Eigen::Vector2d(M_PI, 0.0))).eigenvalues;
  EXPECT_GT(e.real().maxCoeff(), 1.0);   // real, one pair unstable
  EXPECT_LT(e.imag().cwiseAbs().maxCoeff(), 1e-9);
}

TEST(AnalyzeTest, EveryOutputOfEveryExampleHasRelativeDegreeTwoAndNoZeroDynamics) {
  for (const mbgen::testing::NamedModel& example : mbgen::testing::example_models()) {
    const NumericModel model(example.model);
    const int n = model.nv();
    const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, -0.4, 0.3);
    const StructuralAnalysis s = analyze_linearization(linearize_at_rest(model, q));
    EXPECT_EQ(s.relative_degree.degree, std::vector<int>(static_cast<std::size_t>(n), 2))
        << example.label;
    EXPECT_TRUE(s.relative_degree.nonsingular) << example.label;
    EXPECT_EQ(s.zero_dynamics, 0) << example.label;
    // The decoupling matrix is M^-1, M from the model's CRBA.
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(n, n);
    model.mass_matrix(q.data(), M.data());
    const Eigen::MatrixXd Minv = Eigen::MatrixXd(M).inverse();
    EXPECT_LT((s.relative_degree.decoupling - Minv).norm(), 1e-9 * Minv.norm()) << example.label;
    EXPECT_LT(s.inverse_mass_residual, 1e-9) << example.label;
    EXPECT_TRUE(s.controllability.controllable) << example.label;
    EXPECT_TRUE(s.observability.controllable) << example.label;
    EXPECT_EQ(s.eigenvalues.size(), 2 * n) << example.label;
  }
}

// ---- Closed loops ----------------------------------------------------------------------------

TEST(AnalyzeTest, ComputedTorquePolesAreTheRootsOfEachJointsErrorPolynomial) {
  // e'' + Kd e' + Kp e = 0 per joint, whatever the posture: s^2 + 25 s + 100 = (s + 5)(s + 20)
  // and s^2 + 13 s + 36 = (s + 4)(s + 9).
  const NumericModel model(example_double_pendulum());
  FeedbackGains g;
  g.Kp = Eigen::Vector2d(100.0, 36.0).asDiagonal();
  g.Kd = Eigen::Vector2d(25.0, 13.0).asDiagonal();
  const ClosedLoop c =
      linearize_closed_loop(model, control::kComputedTorque, Eigen::Vector2d(0.4, -0.7), g);
  ASSERT_TRUE(c.ok) << c.message;
  expect_same_roots(c.poles, {-5.0, -20.0, -4.0, -9.0}, 1e-8);
  EXPECT_TRUE(c.stable());
  // The default gains with w = 20, z = 0.5: s^2 + 20 s + 400 twice, -10 +- 10 sqrt(3) i.
  g.Kp = 400.0 * Eigen::Matrix2d::Identity();
  g.Kd = 20.0 * Eigen::Matrix2d::Identity();
  const Complex root(-10.0, 10.0 * std::sqrt(3.0));
  expect_same_roots(
      linearize_closed_loop(model, control::kComputedTorque, Eigen::Vector2d(0.4, -0.7), g).poles,
      {root, root, std::conj(root), std::conj(root)}, 1e-6);
}

// One uniform rod, m = 1.5 kg, l = 0.8 m, hanging along -z from a joint about y:
// I = m l^2 / 3 about the pivot, N(q) = m g l / 2 sin q.
struct Rod {
  double m = 1.5, l = 0.8;
  double inertia() const { return m * l * l / 3.0; }
  double gravity_stiffness() const { return m * kG * l / 2.0; }
};

ResolvedModel single_pendulum() {
  ResolvedModel model = mbgen::testing::double_pendulum(Rod().m, Rod().l, 1.0, 1.0);
  model.joints.resize(1);
  model.name = "pendulum";
  return model;
}

FeedbackGains pd_family_gains(double w, double z, double inertia) {
  FeedbackGains g;
  g.Kp = Eigen::MatrixXd::Constant(1, 1, w * w * inertia);
  g.Kd = Eigen::MatrixXd::Constant(1, 1, 2 * z * w * inertia);
  return g;
}

TEST(AnalyzeTest, PdOnASinglePendulumHangingAddsGravitysStiffness) {
  // I q'' + m g l/2 sin q = -Kp q - Kd q': I s^2 + Kd s + Kp + m g l / 2 = 0.
  const Rod rod;
  const double I = rod.inertia(), w = 20.0, z = 1.0;
  const FeedbackGains g = pd_family_gains(w, z, I);
  const ClosedLoop c = linearize_closed_loop(NumericModel(single_pendulum()), control::kPd,
                                             Eigen::VectorXd::Zero(1), g);
  ASSERT_TRUE(c.ok) << c.message;
  EXPECT_NEAR(c.equilibrium(0), 0.0, 1e-15);
  expect_same_roots(c.poles, quadratic_roots(I, g.Kd(0, 0), g.Kp(0, 0) + rod.gravity_stiffness()),
                    1e-9);
}

TEST(AnalyzeTest, PdOnASinglePendulumSettlesShortOfTheSetPoint) {
  // Kp (q_s - q*) = m g l/2 sin q*, found by bisection; the poles: I s^2 + Kd s + Kp +
  // m g l/2 cos q* = 0.
  const Rod rod;
  const double I = rod.inertia(), q_s = 0.3;
  const FeedbackGains g = pd_family_gains(5.0, 0.7, I);
  const double kp = g.Kp(0, 0), kg = rod.gravity_stiffness();
  double lo = 0.0, hi = q_s;
  for (int i = 0; i < 200; ++i) {
    const double mid = (lo + hi) / 2;
    (kp * (q_s - mid) - kg * std::sin(mid) > 0 ? lo : hi) = mid;
  }
  const ClosedLoop c = linearize_closed_loop(NumericModel(single_pendulum()), control::kPd,
                                             Eigen::VectorXd::Constant(1, q_s), g);
  ASSERT_TRUE(c.ok) << c.message;
  EXPECT_NEAR(c.equilibrium(0), lo, 1e-12);
  EXPECT_LT(c.equilibrium(0), q_s - 0.05);   // a visible offset at this low bandwidth
  expect_same_roots(c.poles, quadratic_roots(I, g.Kd(0, 0), kp + kg * std::cos(lo)), 1e-9);
}

TEST(AnalyzeTest, PdWithGravityCompensationHasTheRequestedPoles) {
  // N(q) cancels gravity's stiffness: s^2 + 2 z w s + w^2 = 0.
  const double w = 12.0, z = 0.5;
  const FeedbackGains g = pd_family_gains(w, z, Rod().inertia());
  for (const control::StrategyKind kind : {control::kPdGravity, control::kAugmentedPd}) {
    const ClosedLoop c = linearize_closed_loop(NumericModel(single_pendulum()), kind,
                                               Eigen::VectorXd::Constant(1, 0.5), g);
    ASSERT_TRUE(c.ok) << c.message;
    expect_same_roots(c.poles, quadratic_roots(1.0, 2 * z * w, w * w), 1e-9);
  }
}

TEST(AnalyzeTest, PidOnASinglePendulumHasTheThirdOrderCharacteristicPolynomial) {
  // I q''' + Kd q'' + (Kp + m g l/2) q' + Ki q = 0 (hanging, q_s = 0): by Vieta, the poles'
  // sum is -Kd/I, their pairwise products sum to (Kp + m g l/2)/I, their product is -Ki/I.
  const Rod rod;
  const double I = rod.inertia(), w = 20.0;
  FeedbackGains g;
  g.Kp = Eigen::MatrixXd::Constant(1, 1, 3 * w * w * I);
  g.Kd = Eigen::MatrixXd::Constant(1, 1, 3 * w * I);
  g.Ki = Eigen::MatrixXd::Constant(1, 1, w * w * w * I);
  const ClosedLoop c = linearize_closed_loop(NumericModel(single_pendulum()), control::kPid,
                                             Eigen::VectorXd::Zero(1), g);
  ASSERT_TRUE(c.ok) << c.message;
  ASSERT_EQ(c.poles.size(), 3);
  const Complex p0 = c.poles(0), p1 = c.poles(1), p2 = c.poles(2);
  EXPECT_LT(std::abs(p0 + p1 + p2 + g.Kd(0, 0) / I), 1e-9);
  EXPECT_LT(std::abs(p0 * p1 + p0 * p2 + p1 * p2 - (g.Kp(0, 0) + rod.gravity_stiffness()) / I),
            1e-7);
  EXPECT_LT(std::abs(p0 * p1 * p2 + g.Ki(0, 0) / I), 1e-6);
  EXPECT_TRUE(c.stable());
  // A singular Ki cannot hold the weight at q_s = 0.5: no equilibrium, said so.
  g.Ki.setZero();
  const ClosedLoop none = linearize_closed_loop(NumericModel(single_pendulum()), control::kPid,
                                                Eigen::VectorXd::Constant(1, 0.5), g);
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.message.find("no equilibrium"), std::string::npos);
}

TEST(AnalyzeTest, LocalStabilizationOfARotorHasTheDoubleIntegratorsLqrPoles) {
  // Gravity along the joint's axis: I q'' = u. With Q = diag(Kp^2, Kd^2), Kp = w^2 I,
  // Kd = 2 z w I, R = 1, the LQR of the double integrator gives
  // s^2 + w sqrt(4 z^2 + 2) s + w^2 (docs/analyze.md).
  ResolvedModel rotor = single_pendulum();
  rotor.gravity = Eigen::Vector3d(0.0, -kG, 0.0);
  const NumericModel model(rotor);
  const double w = 20.0, z = 1.0;
  const LocalDesign d = design_local_stabilization(model, Eigen::VectorXd::Zero(1), w, z);
  ASSERT_TRUE(d.ok()) << d.lqr.message;
  FeedbackGains g;
  g.K = d.lqr.K;
  const ClosedLoop c =
      linearize_closed_loop(model, control::kLocal, Eigen::VectorXd::Zero(1), g);
  ASSERT_TRUE(c.ok) << c.message;
  expect_same_roots(c.poles, quadratic_roots(1.0, w * std::sqrt(4 * z * z + 2), w * w), 1e-7);
}

TEST(AnalyzeTest, OpenLoopPolesAreThePlantsOwn) {
  const NumericModel model(example_double_pendulum());
  const ClosedLoop c =
      linearize_closed_loop(model, control::kOpenLoop, Eigen::Vector2d::Zero(), FeedbackGains{});
  ASSERT_TRUE(c.ok) << c.message;
  expect_same_roots(c.poles, double_pendulum_eigenvalues(double_pendulum_by_hand(0.0)), 1e-9);
}

// The loop as it runs: the control law of control/strategies.hpp (Strategy::compute, the code
// the simulator and the firmware run) fed the true state, into the model's forward dynamics.
Eigen::VectorXd running_loop(const NumericModel& model, control::Strategy<double, 8>& law,
                             const Eigen::VectorXd& q_s, const Eigen::VectorXd& x) {
  const int n = model.nv();
  const Eigen::VectorXd q = x.head(n), qd = x.tail(n), zero = Eigen::VectorXd::Zero(n);
  control::DynamicsTerms<double, 8> d;
  d.M.resize(n, n);
  d.C.resize(n, n);
  d.N.resize(n, 1);
  model.dynamics_terms(q.data(), qd.data(), d.M.data(), d.C.data(), d.N.data());
  const control::ControlInput<double> in{q_s.data(), zero.data(), zero.data(),
                                         q.data(),   qd.data(),   nullptr};
  Eigen::VectorXd tau(n), qdd(n), f(2 * n);
  law.compute(model, in, d, tau.data());
  model.forward_dynamics(q.data(), qd.data(), tau.data(), qdd.data());
  f << qd, qdd;
  return f;
}

TEST(AnalyzeTest, EachLawsLinearisedLoopIsTheJacobianOfTheLoopThatRuns) {
  // Central differences of the running loop at the equilibrium (step 1e-6: error ~1e-10
  // relative) against closed_loop_from_linearization's A + B dtau/dx, for every law but PID,
  // whose equilibrium needs the integral at Ki^-1 N(q_s), which Strategy keeps to itself (its
  // loop is held against its characteristic polynomial above).
  const NumericModel model(example_double_pendulum());
  const Eigen::Vector2d q_s(0.4, -0.7);
  const LocalDesign local = design_local_stabilization(model, q_s, 20.0, 1.0);
  ASSERT_TRUE(local.ok());
  for (int k = 0; k < control::kStrategyCount; ++k) {
    const auto kind = static_cast<control::StrategyKind>(k);
    if (kind == control::kPid) continue;
    control::Strategy<double, 8> law;
    ASSERT_TRUE(law.init(kind, 2, 0.0));
    FeedbackGains g;
    g.Kp = (Eigen::Matrix2d() << 300.0, 20.0, 20.0, 150.0).finished();
    g.Kd = (Eigen::Matrix2d() << 30.0, 2.0, 2.0, 15.0).finished();
    g.K = local.lqr.K;
    Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(law.gains().Kp.data()) = g.Kp;
    Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(law.gains().Kd.data()) = g.Kd;
    Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>>(law.gains().K.data()) = g.K;
    Eigen::Map<Eigen::Vector2d>(law.gains().u_s.data()) = local.u_s;
    const ClosedLoop c = linearize_closed_loop(model, kind, q_s, g);
    ASSERT_TRUE(c.ok) << control::strategy_name(kind) << ": " << c.message;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(4);
    x.head(2) = c.equilibrium;
    EXPECT_LT(running_loop(model, law, q_s, x).norm(), 1e-9) << control::strategy_name(kind)
                                                             << ": not an equilibrium";
    Eigen::MatrixXd numeric(4, 4);
    for (int j = 0; j < 4; ++j) {
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(4);
      dx(j) = 1e-6;
      numeric.col(j) =
          (running_loop(model, law, q_s, x + dx) - running_loop(model, law, q_s, x - dx)) / 2e-6;
    }
    const Eigen::MatrixXd& analytic = c.A;
    EXPECT_LT((numeric - analytic).norm(), 1e-6 * analytic.norm())
        << control::strategy_name(kind) << ":\n" << numeric << "\nvs\n" << analytic;
  }
}

// ---- Hand-built pairs ------------------------------------------------------------------------

TEST(AnalyzeTest, HautusTestsFindTheModeTheInputOrTheSensorMisses) {
  // x1' = -x1 + u, x2' = -2 x2: the input never reaches the mode at -2.
  const Eigen::Matrix2d A = Eigen::Vector2d(-1.0, -2.0).asDiagonal();
  const Eigen::MatrixXd B = Eigen::Vector2d(1.0, 0.0);
  const Eigen::VectorXcd lambda = sorted_eigenvalues(A);
  ASSERT_NEAR(lambda(0).real(), -1.0, 1e-15);
  const HautusResult c = hautus_test_at(A, B, lambda);
  EXPECT_FALSE(c.controllable);
  EXPECT_EQ(c.rank, (std::vector<int>{2, 1}));
  EXPECT_NEAR(hautus_margin(c), 0.0, 1e-15);
  // A sensor on x2 alone never sees the mode at -1; one on x1 + x2 sees both.
  const HautusResult o = observability_test(A, Eigen::RowVector2d(0.0, 1.0), lambda);
  EXPECT_FALSE(o.controllable);
  EXPECT_EQ(o.rank, (std::vector<int>{1, 2}));
  const HautusResult both = observability_test(A, Eigen::RowVector2d(1.0, 1.0), lambda);
  EXPECT_TRUE(both.controllable);
  // [lambda I - A; H] at -1 is [0 0; 0 1; 1 1]: smallest singular value sqrt((3 - sqrt 5)/2).
  EXPECT_NEAR(both.min_singular_value[0], std::sqrt((3.0 - std::sqrt(5.0)) / 2.0), 1e-12);
}

TEST(AnalyzeTest, RelativeDegreeCountsTheIntegratorsBetweenInputAndOutput) {
  // x1' = x2, x2' = x3, x3' = u, y = x1: three integrators, no zero dynamics.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  A(0, 1) = A(1, 2) = 1.0;
  const Eigen::MatrixXd H = Eigen::RowVector3d(1.0, 0.0, 0.0);
  const RelativeDegree three = relative_degrees(A, Eigen::Vector3d(0.0, 0.0, 1.0), H);
  EXPECT_EQ(three.degree, std::vector<int>{3});
  EXPECT_EQ(zero_dynamics_dimension(three, 3), 0);
  // The input at x2 instead: y'' = x3 + u, and x3' = 0 is left over, one dimension.
  const RelativeDegree two = relative_degrees(A, Eigen::Vector3d(0.0, 1.0, 0.0), H);
  EXPECT_EQ(two.degree, std::vector<int>{2});
  EXPECT_EQ(zero_dynamics_dimension(two, 3), 1);
  // An output the input never reaches: x3' = 0 with the input at x1.
  const RelativeDegree none =
      relative_degrees(A, Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::RowVector3d(0.0, 0.0, 1.0));
  EXPECT_EQ(none.degree, std::vector<int>{0});
  EXPECT_FALSE(none.nonsingular);
  EXPECT_EQ(zero_dynamics_dimension(none, 3), -1);
}

// ---- The command -----------------------------------------------------------------------------

RunResult mbgen_run(std::vector<std::string> args) {
  args.insert(args.begin(), MBGEN_EXE);
  return run_program(args);
}

TEST(AnalyzeCommand, JsonHasTheAnalysisKeys) {
  const RunResult r =
      mbgen_run({"analyze", source_path("examples/models/double_pendulum.json"), "--json"});
  ASSERT_EQ(r.code, 0) << mbgen::testing::describe(r);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["relative_degree"], nlohmann::json::array({2, 2}));
  EXPECT_EQ(j["zero_dynamics"]["dimension"], 0);
  EXPECT_EQ(j["controllable"], true);
  EXPECT_EQ(j["observable"], true);
  EXPECT_EQ(j["controller"], "computed-torque");
  EXPECT_EQ(j["operating_point"], nlohmann::json::array({0.3, 0.3}));   // simulate's step
  ASSERT_EQ(j["eigenvalues"].size(), 4u);
  ASSERT_EQ(j["closed_loop_poles"].size(), 4u);
  for (const auto& pole : j["closed_loop_poles"]) {   // s^2 + 40 s + 400: -20 twice
    ASSERT_EQ(pole.size(), 2u);
    EXPECT_LT(std::abs(Complex(pole[0], pole[1]) - Complex(-20.0, 0.0)), 1e-5) << pole;
  }
  EXPECT_GT(j["controllability_margin"].get<double>(), 0.0);
  EXPECT_EQ(j["closed_loop_stable"], true);
}

TEST(AnalyzeCommand, PidHasThreeStatesPerJointAndTheTextSaysWhatItFound) {
  const std::string file = source_path("examples/topologies/pendulum2.json");
  const RunResult json = mbgen_run({"analyze", file, "--controller", "pid", "--json"});
  ASSERT_EQ(json.code, 0) << mbgen::testing::describe(json);
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["closed_loop_poles"].size(), 6u);
  EXPECT_EQ(j["closed_loop_state"], "[q; qd; int e dt]");
  const RunResult text = mbgen_run({"analyze", file});
  ASSERT_EQ(text.code, 0) << mbgen::testing::describe(text);
  for (const char* line : {"relative degree: 2, 2", "zero dynamics: none", "controllable: yes",
                           "observable: yes", "poles: -20 (x4)"})
    EXPECT_NE(text.out.find(line), std::string::npos) << line << " in\n" << text.out;
}

TEST(AnalyzeCommand, BadInputExitsTwoWithNothingOnStdout) {
  const RunResult missing = mbgen_run({"analyze", "no/such/file.json"});
  EXPECT_EQ(missing.code, 2);
  EXPECT_TRUE(missing.out.empty());
  EXPECT_NE(missing.err.find("no/such/file.json"), std::string::npos) << missing.err;
  const RunResult bad = mbgen_run(
      {"analyze", std::string(MBGEN_TEST_DATA) + "/topologies/bad/two_bad_modules.json"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(bad.out.empty());
  EXPECT_NE(bad.err.find("two_bad_modules.json: modules[1].parent_dock"), std::string::npos)
      << bad.err;
  // Options that cannot change the analysis: the estimator's is no option of analyze, and the
  // sine's frequency does not move its operating point.
  const std::string file = source_path("examples/topologies/pendulum2.json");
  const RunResult estimator = mbgen_run({"analyze", file, "--estimator", "ekf"});
  EXPECT_EQ(estimator.code, 2);
  EXPECT_NE(estimator.err.find("--estimator"), std::string::npos) << estimator.err;
  const RunResult frequency =
      mbgen_run({"analyze", file, "--trajectory", "sine", "--frequency", "2"});
  EXPECT_EQ(frequency.code, 2);
  EXPECT_NE(frequency.err.find("--frequency does not move the operating point"),
            std::string::npos)
      << frequency.err;
}

}  // namespace
}  // namespace mbgen
