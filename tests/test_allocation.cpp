// Every evaluation function of the runtime must run without touching the heap: this binary
// counts the heap allocations inside a window around the calls (support/counting_allocator.hpp)
// and fails on any.
#include "mbgen/dynamics/dynamics.hpp"
#include "mbgen/generator/compiled_model.hpp"
#include "support/counting_allocator.hpp"
#include "support/examples.hpp"
#include "support/random_models.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

namespace mbgen {
namespace {

using testing::allocations_during;

TEST(AllocationCounterTest, CountsAnAllocation) {
  // The counter itself must work, or every other test here would pass vacuously.
  const long count = allocations_during([] {
    Eigen::VectorXd v(100);
    v.setZero();
    volatile double sink = v.sum();
    (void)sink;
  });
  EXPECT_GE(count, 1);
}

std::vector<ResolvedModel> hot_path_models() {
  std::vector<ResolvedModel> models;
  for (auto& example : testing::example_models()) models.push_back(example.model);
  testing::RandomTreeOptions options;
  options.dof = 20;
  models.push_back(testing::random_tree(77, options));
  return models;
}

TEST(AllocationTest, EvaluationFunctionsNeverAllocate) {
  std::mt19937 rng(5);
  for (const ResolvedModel& resolved : hot_path_models()) {
    const Model model = build_model(resolved);
    Data data(model);
    const int n = model.nv;
    const Eigen::VectorXd q = testing::random_vector(rng, n), qd = testing::random_vector(rng, n),
                          qdd = testing::random_vector(rng, n),
                          tau = testing::random_vector(rng, n), v = testing::random_vector(rng, n);
    double energy = 0.0;
    const long count = allocations_during([&] {
      inverse_dynamics(model, data, q, qd, qdd);
      bias_forces(model, data, q, qd);
      gravity_forces(model, data, q);
      mass_matrix(model, data, q);
      coriolis_matrix(model, data, q, qd);
      coriolis_times(model, data, q, qd, v);
      inverse_dynamics_derivatives(model, data, q, qd, qdd);
      forward_dynamics(model, data, q, qd, tau);
      state_derivatives(model, data, q, qd, tau);
      energy += kinetic_energy(model, data, q, qd) + potential_energy(model, data, q);
    });
    EXPECT_EQ(count, 0) << resolved.name << ": heap allocations during evaluation";
    EXPECT_TRUE(std::isfinite(energy));
  }
}

// A generated model loaded in this process (double), as the simulator's controller uses it.
TEST(AllocationTest, LoadedGeneratedModelCallsNeverAllocate) {
  for (const ResolvedModel& resolved : hot_path_models()) {
    if (resolved.nv() > 12) continue;   // keeps compile time down; the 12-DOF quadruped is in
    const auto model = generator::CompiledModel::build(resolved, {});
    const int n = resolved.nv();
    std::mt19937 rng(6);
    const Eigen::VectorXd q = testing::random_vector(rng, n), qd = testing::random_vector(rng, n),
                          u = testing::random_vector(rng, n);
    std::vector<double> a(static_cast<std::size_t>(4 * n * n)), b(a.size()), c(a.size());
    const long count = allocations_during([&] {
      model->mass_matrix(q.data(), a.data());
      model->gravity(q.data(), a.data());
      model->bias(q.data(), qd.data(), a.data());
      model->coriolis(q.data(), qd.data(), a.data());
      model->coriolis_times(q.data(), qd.data(), u.data(), a.data());
      model->inverse_dynamics(q.data(), qd.data(), u.data(), a.data());
      model->inverse_dynamics_derivatives(q.data(), qd.data(), u.data(), a.data(), b.data());
      model->forward_dynamics(q.data(), qd.data(), u.data(), a.data());
      model->state_jacobians(q.data(), qd.data(), u.data(), a.data(), b.data());
      model->dynamics_terms(q.data(), qd.data(), a.data(), b.data(), c.data());
      model->energy(q.data(), qd.data(), a.data());
    });
    EXPECT_EQ(count, 0) << resolved.name;
  }
}

}  // namespace
}  // namespace mbgen
