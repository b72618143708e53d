// The recursive runtime against itself (RNEA vs CRBA, FD vs ID, derivatives vs finite
// differences), against the Chen-Yang matrix form, and against textbook formulas.
#include "mbgen/dynamics/chen_yang.hpp"
#include "mbgen/dynamics/dynamics.hpp"
#include "support/compare.hpp"
#include "support/examples.hpp"
#include "support/random_models.hpp"

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace mbgen {
namespace {

using testing::agree;
using testing::random_tree;
using testing::random_vector;
using testing::RandomTreeOptions;

struct Case {
  std::string label;
  ResolvedModel model;
};

// Random trees of 1..30 DOF (shuffled, non-depth-first order, prismatic joints, massless bodies),
// random chains, and every example.
std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (int dof : {1, 2, 3, 5, 8, 12, 18, 24, 30}) {
    RandomTreeOptions tree;
    tree.dof = dof;
    tree.massless_bodies = true;
    cases.push_back({"tree" + std::to_string(dof), random_tree(1000u + dof, tree)});
    RandomTreeOptions chain;
    chain.dof = dof;
    chain.chain = true;
    cases.push_back({"chain" + std::to_string(dof), random_tree(2000u + dof, chain)});
  }
  for (auto& example : testing::example_models()) cases.push_back({example.label, example.model});
  return cases;
}

// A mass matrix needs every joint to move some mass; massless leaves would make M singular.
bool has_regular_mass_matrix(const Model& model) {
  Data data(model);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nv);
  Eigen::LLT<Eigen::MatrixXd> llt(mass_matrix(model, data, q));
  return llt.info() == Eigen::Success;
}

TEST(RneaTest, MatchesCrbaTimesAccelerationPlusBias) {
  std::mt19937 rng(1);
  for (const Case& c : all_cases()) {
    const Model model = build_model(c.model);
    Data data(model);
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = random_vector(rng, model.nv, 3.0);
      const Eigen::VectorXd qd = random_vector(rng, model.nv, 2.0);
      const Eigen::VectorXd qdd = random_vector(rng, model.nv, 2.0);
      const Eigen::VectorXd bias = bias_forces(model, data, q, qd);
      const Eigen::MatrixXd M = mass_matrix(model, data, q);
      const Eigen::VectorXd tau = inverse_dynamics(model, data, q, qd, qdd);
      EXPECT_TRUE(agree(tau, M * qdd + bias, 1e-12)) << c.label;
    }
  }
}

TEST(EnginesTest, RecursiveRuntimeAgreesWithChenYangMatrixForm) {
  std::mt19937 rng(2);
  for (const Case& c : all_cases()) {
    const Model model = build_model(c.model);
    Data data(model);
    const ChenYangModel reference(c.model);
    const int trials = model.nv > 12 ? 5 : 20;
    for (int trial = 0; trial < trials; ++trial) {
      const Eigen::VectorXd q = random_vector(rng, model.nv, 3.0);
      const Eigen::VectorXd qd = random_vector(rng, model.nv, 2.0);
      const ChenYangTerms cy = reference.evaluate(q, qd);
      EXPECT_TRUE(agree(mass_matrix(model, data, q), cy.M, 1e-10)) << c.label << " M";
      EXPECT_TRUE(agree(coriolis_matrix(model, data, q, qd), cy.C, 1e-10)) << c.label << " C";
      EXPECT_TRUE(agree(gravity_forces(model, data, q), cy.N, 1e-10)) << c.label << " N";
      EXPECT_TRUE(agree(bias_forces(model, data, q, qd), cy.bias, 1e-10)) << c.label << " bias";
    }
  }
}

TEST(EnginesTest, ChenYangOwnCoriolisMatrixGivesTheSameBias) {
  std::mt19937 rng(3);
  for (const Case& c : all_cases()) {
    const ChenYangModel reference(c.model);
    const int n = c.model.nv();
    const Eigen::VectorXd q = random_vector(rng, n, 3.0);
    const Eigen::VectorXd qd = random_vector(rng, n, 2.0);
    const ChenYangTerms cy = reference.evaluate(q, qd);
    EXPECT_TRUE(agree(cy.C_chen_yang * qd, cy.C * qd, 1e-10)) << c.label;
  }
}

// Why mbgen does not use Chen & Yang's A2 M term for C (docs/dynamics.md): it factors the bias
// correctly, but M' - 2C is not skew-symmetric with it.
TEST(EnginesTest, ChenYangOwnCoriolisMatrixIsNotSkewConsistentInGeneral) {
  RandomTreeOptions options;
  options.dof = 3;
  options.chain = true;
  options.prismatic_fraction = 0.0;
  const ResolvedModel resolved = random_tree(42, options);
  const Model model = build_model(resolved);
  Data data(model);
  const ChenYangModel reference(resolved);
  std::mt19937 rng(10);
  const Eigen::VectorXd q = random_vector(rng, 3, 3.0), qd = random_vector(rng, 3, 2.0);
  const double h = 1e-6;
  const Eigen::MatrixXd M_dot =
      (reference.evaluate(q + h * qd, qd).M - reference.evaluate(q - h * qd, qd).M) / (2 * h);
  const ChenYangTerms cy = reference.evaluate(q, qd);
  const Eigen::MatrixXd K_cy = M_dot - 2.0 * cy.C_chen_yang, K = M_dot - 2.0 * cy.C;
  EXPECT_GT((K_cy + K_cy.transpose()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((K + K.transpose()).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(ForwardDynamicsTest, InvertsInverseDynamics) {
  std::mt19937 rng(4);
  for (const Case& c : all_cases()) {
    const Model model = build_model(c.model);
    if (!has_regular_mass_matrix(model)) continue;
    Data data(model);
    const ChenYangModel reference(c.model);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = random_vector(rng, model.nv, 3.0);
      const Eigen::VectorXd qd = random_vector(rng, model.nv, 2.0);
      const Eigen::VectorXd tau = random_vector(rng, model.nv, 5.0);
      const Eigen::VectorXd qdd = forward_dynamics(model, data, q, qd, tau);
      EXPECT_TRUE(agree(inverse_dynamics(model, data, q, qd, qdd), tau, 1e-9)) << c.label;
      EXPECT_TRUE(agree(qdd, reference.forward_dynamics(q, qd, tau), 1e-7)) << c.label;
    }
  }
}

TEST(CoriolisTest, ProductWithVectorEqualsMatrixTimesVector) {
  std::mt19937 rng(5);
  for (const Case& c : all_cases()) {
    const Model model = build_model(c.model);
    Data data(model);
    const Eigen::VectorXd q = random_vector(rng, model.nv, 3.0);
    const Eigen::VectorXd qd = random_vector(rng, model.nv, 2.0);
    const Eigen::VectorXd v = random_vector(rng, model.nv, 2.0);
    const Eigen::MatrixXd C = coriolis_matrix(model, data, q, qd);
    EXPECT_TRUE(agree(coriolis_times(model, data, q, qd, v), C * v, 1e-11)) << c.label;
    // And C q' is the velocity part of the bias.
    const Eigen::VectorXd velocity_part =
        bias_forces(model, data, q, qd) - gravity_forces(model, data, q);
    EXPECT_TRUE(agree(C * qd, velocity_part, 1e-11)) << c.label;
  }
}

// Central differences of tau, a reference only: the runtime's derivatives are exact sweeps. The
// step is near eps^(1/3) (6e-6), where the difference's rounding error (~ eps |tau| / h) and its
// truncation error (~ h^2 times tau's third derivative) balance; at 1e-6 rounding alone reached
// 1.2e-6 on the 30-link chain in a clang -O1 build.
TEST(DerivativesTest, InverseDynamicsDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(6);
  const double h = 6e-6;
  for (const Case& c : all_cases()) {
    const Model model = build_model(c.model);
    Data data(model), probe(model);
    const int n = model.nv;
    const Eigen::VectorXd q = random_vector(rng, n, 3.0);
    const Eigen::VectorXd qd = random_vector(rng, n, 2.0);
    const Eigen::VectorXd qdd = random_vector(rng, n, 2.0);
    inverse_dynamics_derivatives(model, data, q, qd, qdd);
    // inverse_dynamics returns a reference into probe: copy before the second call.
    auto tau_at = [&](const Eigen::VectorXd& qa, const Eigen::VectorXd& qda) {
      return Eigen::VectorXd(inverse_dynamics(model, probe, qa, qda, qdd));
    };
    Eigen::MatrixXd fd_q(n, n), fd_qd(n, n);
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd plus = q, minus = q;
      plus[j] += h;
      minus[j] -= h;
      fd_q.col(j) = (tau_at(plus, qd) - tau_at(minus, qd)) / (2 * h);
      plus = qd;
      minus = qd;
      plus[j] += h;
      minus[j] -= h;
      fd_qd.col(j) = (tau_at(q, plus) - tau_at(q, minus)) / (2 * h);
    }
    EXPECT_TRUE(agree(data.dtau_dq, fd_q, 1e-6)) << c.label;
    EXPECT_TRUE(agree(data.dtau_dqd, fd_qd, 1e-6)) << c.label;
  }
}

TEST(DerivativesTest, CoriolisMatrixIsHalfTheVelocityDerivative) {
  std::mt19937 rng(7);
  for (const Case& c : all_cases()) {
    const Model model = build_model(c.model);
    Data data(model);
    const Eigen::VectorXd q = random_vector(rng, model.nv, 3.0);
    const Eigen::VectorXd qd = random_vector(rng, model.nv, 2.0);
    const Eigen::VectorXd qdd = random_vector(rng, model.nv, 2.0);
    inverse_dynamics_derivatives(model, data, q, qd, qdd);
    EXPECT_TRUE(agree(coriolis_matrix(model, data, q, qd), 0.5 * data.dtau_dqd, 1e-12))
        << c.label;
  }
}

TEST(DerivativesTest, StateJacobiansMatchFiniteDifferencesOfForwardDynamics) {
  std::mt19937 rng(8);
  const double h = 1e-6;
  for (const Case& c : all_cases()) {
    const Model model = build_model(c.model);
    if (!has_regular_mass_matrix(model) || model.nv > 18) continue;
    Data data(model), probe(model);
    const int n = model.nv;
    const Eigen::VectorXd q = random_vector(rng, n, 1.0);
    const Eigen::VectorXd qd = random_vector(rng, n, 1.0);
    const Eigen::VectorXd tau = random_vector(rng, n, 1.0);
    state_derivatives(model, data, q, qd, tau);
    auto f = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
      Eigen::VectorXd out(2 * n);
      out << x.tail(n), forward_dynamics(model, probe, x.head(n), x.tail(n), u);
      return out;
    };
    Eigen::VectorXd x(2 * n);
    x << q, qd;
    Eigen::MatrixXd fd_x(2 * n, 2 * n), fd_u(2 * n, n);
    for (int j = 0; j < 2 * n; ++j) {
      Eigen::VectorXd plus = x, minus = x;
      plus[j] += h;
      minus[j] -= h;
      fd_x.col(j) = (f(plus, tau) - f(minus, tau)) / (2 * h);
    }
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd plus = tau, minus = tau;
      plus[j] += h;
      minus[j] -= h;
      fd_u.col(j) = (f(x, plus) - f(x, minus)) / (2 * h);
    }
    // Forward dynamics of random trees can be ill-conditioned: compare relative to the scale.
    const double scale_x = std::max(1.0, fd_x.cwiseAbs().maxCoeff());
    const double scale_u = std::max(1.0, fd_u.cwiseAbs().maxCoeff());
    EXPECT_LT((data.dfdx - fd_x).cwiseAbs().maxCoeff() / scale_x, 1e-5) << c.label;
    EXPECT_LT((data.dfdu - fd_u).cwiseAbs().maxCoeff() / scale_u, 1e-5) << c.label;
  }
}

// Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control", 2006, section 7.3.3: the planar
// elbow manipulator, angles from the downward vertical, centres of mass at l_ci.
TEST(DoublePendulumTest, MatchesTextbookFormulas) {
  const double m1 = 1.3, l1 = 0.7, m2 = 0.8, l2 = 0.5, g = 9.81;
  const Model model = build_model(testing::double_pendulum(m1, l1, m2, l2));
  Data data(model);
  const double lc1 = l1 / 2, lc2 = l2 / 2, I1 = m1 * l1 * l1 / 12, I2 = m2 * l2 * l2 / 12;
  std::mt19937 rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_vector(rng, 2, 3.0);
    const Eigen::VectorXd qd = random_vector(rng, 2, 2.0);
    const double c2 = std::cos(q[1]);
    Eigen::Matrix2d M;
    M(0, 0) = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I1 + I2;
    M(0, 1) = M(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2;
    M(1, 1) = m2 * lc2 * lc2 + I2;
    const double h = -m2 * l1 * lc2 * std::sin(q[1]);
    Eigen::Matrix2d C;
    C << h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0;
    const Eigen::Vector2d N((m1 * lc1 + m2 * l1) * g * std::sin(q[0]) +
                                m2 * lc2 * g * std::sin(q[0] + q[1]),
                            m2 * lc2 * g * std::sin(q[0] + q[1]));
    EXPECT_TRUE(agree(mass_matrix(model, data, q), M, 1e-13));
    EXPECT_TRUE(agree(coriolis_matrix(model, data, q, qd), C, 1e-13));
    EXPECT_TRUE(agree(gravity_forces(model, data, q), N, 1e-13));
  }
}

}  // namespace
}  // namespace mbgen
