// The runtime against the laws of mechanics.
#include "mbgen/dynamics/dynamics.hpp"
#include "support/compare.hpp"
#include "support/examples.hpp"
#include "support/random_models.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace mbgen {
namespace {

using testing::agree;
using testing::random_tree;
using testing::random_vector;
using testing::RandomTreeOptions;

std::vector<testing::NamedModel> physical_models() {
  std::vector<testing::NamedModel> models = testing::example_models();
  for (int dof : {2, 4, 7, 12, 20, 30}) {
    RandomTreeOptions options;
    options.dof = dof;
    models.push_back({"tree" + std::to_string(dof), random_tree(3000u + dof, options)});
    options.chain = true;
    models.push_back({"chain" + std::to_string(dof), random_tree(4000u + dof, options)});
  }
  return models;
}

TEST(MassMatrixTest, IsSymmetricPositiveDefinite) {
  std::mt19937 rng(11);
  for (const auto& [label, resolved] : physical_models()) {
    const Model model = build_model(resolved);
    Data data(model);
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::MatrixXd M = mass_matrix(model, data, random_vector(rng, model.nv, 3.0));
      EXPECT_TRUE(agree(M, M.transpose(), 0.0)) << label;
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(M);
      EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0) << label;
    }
  }
}

TEST(CoriolisTest, MassMatrixRateMinusTwiceCoriolisIsSkewSymmetric) {
  std::mt19937 rng(12);
  const double h = 1e-6;
  for (const auto& [label, resolved] : physical_models()) {
    const Model model = build_model(resolved);
    Data data(model);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = random_vector(rng, model.nv, 3.0);
      const Eigen::VectorXd qd = random_vector(rng, model.nv, 2.0);
      // M' = dM/dq . q', by a central difference along q' (a test reference only).
      const Eigen::MatrixXd M_plus = mass_matrix(model, data, q + h * qd);
      const Eigen::MatrixXd M_minus = mass_matrix(model, data, q - h * qd);
      const Eigen::MatrixXd M_dot = (M_plus - M_minus) / (2 * h);
      const Eigen::MatrixXd K = M_dot - 2.0 * coriolis_matrix(model, data, q, qd);
      const double scale = std::max(1.0, M_dot.cwiseAbs().maxCoeff());
      EXPECT_LT((K + K.transpose()).cwiseAbs().maxCoeff() / scale, 1e-6) << label;
      const Eigen::VectorXd x = random_vector(rng, model.nv, 1.0);
      EXPECT_LT(std::abs(x.dot(K * x)) / scale, 1e-6) << label;
    }
  }
}

TEST(GravityTest, EqualsGradientOfPotentialEnergy) {
  std::mt19937 rng(13);
  const double h = 1e-6;
  for (const auto& [label, resolved] : physical_models()) {
    const Model model = build_model(resolved);
    Data data(model);
    const Eigen::VectorXd q = random_vector(rng, model.nv, 3.0);
    Eigen::VectorXd gradient(model.nv);
    for (int j = 0; j < model.nv; ++j) {
      Eigen::VectorXd plus = q, minus = q;
      plus[j] += h;
      minus[j] -= h;
      gradient[j] =
          (potential_energy(model, data, plus) - potential_energy(model, data, minus)) / (2 * h);
    }
    EXPECT_TRUE(agree(gravity_forces(model, data, q), gradient, 1e-7)) << label;
  }
}

TEST(KineticEnergyTest, EqualsHalfVelocityTimesMassMatrixTimesVelocity) {
  std::mt19937 rng(14);
  for (const auto& [label, resolved] : physical_models()) {
    const Model model = build_model(resolved);
    Data data(model);
    const Eigen::VectorXd q = random_vector(rng, model.nv, 3.0);
    const Eigen::VectorXd qd = random_vector(rng, model.nv, 2.0);
    const double from_M = 0.5 * qd.dot(mass_matrix(model, data, q) * qd);
    EXPECT_TRUE(agree(kinetic_energy(model, data, q, qd), from_M, 1e-12)) << label;
  }
}

// tau = 0: the total energy T + V of the free motion must stay constant. RK4 at a small step
// leaves only its O(h^4) truncation error.
TEST(EnergyTest, ConservedInFreeMotion) {
  std::mt19937 rng(15);
  for (const auto& [label, resolved] : physical_models()) {
    if (resolved.nv() > 12) continue;   // keeps the test short; larger trees are covered above
    const Model model = build_model(resolved);
    Data data(model);
    const int n = model.nv;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd q = random_vector(rng, n, 1.0), qd = random_vector(rng, n, 1.0);
    auto energy = [&] { return kinetic_energy(model, data, q, qd) + potential_energy(model, data, q); };
    auto accel = [&](const Eigen::VectorXd& qa, const Eigen::VectorXd& qda) {
      return Eigen::VectorXd(forward_dynamics(model, data, qa, qda, zero));
    };
    const double e0 = energy();
    const double dt = 2e-4;
    double worst = 0.0;
    for (int step = 0; step < 2500; ++step) {   // 0.5 s
      const Eigen::VectorXd k1q = qd, k1v = accel(q, qd);
      const Eigen::VectorXd k2q = qd + 0.5 * dt * k1v, k2v = accel(q + 0.5 * dt * k1q, k2q);
      const Eigen::VectorXd k3q = qd + 0.5 * dt * k2v, k3v = accel(q + 0.5 * dt * k2q, k3q);
      const Eigen::VectorXd k4q = qd + dt * k3v, k4v = accel(q + dt * k3q, k4q);
      q += dt / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
      qd += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
      worst = std::max(worst, std::abs(energy() - e0));
    }
    // Relative to the energy that moves around: the kinetic energy's scale.
    const double scale = std::max(1.0, std::abs(e0));
    EXPECT_LT(worst / scale, 1e-7) << label << ": energy drifted by " << worst;
  }
}

}  // namespace
}  // namespace mbgen
