// A control step and a filter step never touch the heap: this binary counts the heap
// allocations inside a window around the calls (support/counting_allocator.hpp) and fails on any.
#include "mbgen/control/control.hpp"
#include "mbgen/control/ekf_dense.hpp"
#include "mbgen/topology/model_io.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/controller_setup.hpp"
#include "support/counting_allocator.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace mbgen {
namespace {

using testing::allocations_during;

TEST(ControlAllocationTest, CounterCountsAnAllocation) {
  const long n = allocations_during([] { delete new int(3); });
  EXPECT_GE(n, 1);
}

TEST(ControlAllocationTest, ControlAndFilterStepsDoNotAllocate) {
  for (const char* file : {"pendulum2.json", "quadruped.json"}) {
    const ResolvedModel resolved =
        load_model_file(std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/" + file);
    const NumericModel model(resolved);
    const int n = resolved.nv();
    for (control::StrategyKind kind :
         {control::kOpenLoop, control::kPd, control::kPdGravity, control::kAugmentedPd,
          control::kPid, control::kComputedTorque, control::kLocal}) {
      for (control::EstimatorKind estimator : {control::kNoEstimator, control::kEkfEstimator}) {
        auto c = std::make_unique<control::Control<NumericModel, 16>>();
        ASSERT_TRUE(c->init(model, kind, estimator, 1e-3));
        for (int i = 0; i < n; ++i) {
          c->strategy().gains().Kp(i, i) = 1.0;
          c->strategy().gains().Kd(i, i) = 0.1;
          c->strategy().gains().Ki(i, i) = 0.5;
          c->strategy().gains().K(i, i) = 1.0;
        }
        std::vector<double> q_d(n, 0.1), qd_d(n, 0.2), qdd_d(n, 0.3), y(n, 0.05), tau(n);
        const long during = allocations_during([&] {
          for (int k = 0; k < 5; ++k) {
            y[0] += 1e-3;
            c->step(q_d.data(), qd_d.data(), qdd_d.data(), y.data(), tau.data());
          }
        });
        EXPECT_EQ(during, 0) << file << " strategy " << kind << " estimator " << estimator;
        EXPECT_TRUE(std::isfinite(tau[0]));
      }
    }
    // The filters' steps on their own: the one of control/ekf.hpp with the topology's
    // components, and the dense one of the first version.
    auto filter_allocations = [&](auto& ekf) {
      control::DynamicsTerms<double, 16> d;
      d.M.resize(n, n);
      d.C.resize(n, n);
      d.N.resize(n, 1);
      std::vector<double> q(n, 0.1), qd(n, 0.0), u(n, 0.01);
      ekf.reset(q.data(), qd.data());
      model.dynamics_terms(q.data(), qd.data(), d.M.data(), d.C.data(), d.N.data());
      return allocations_during([&] {
        ekf.predict(model, u.data(), d, 1e-3);
        ekf.correct(q.data());
      });
    };
    auto ekf = std::make_unique<control::Ekf<double, 16>>();
    ASSERT_TRUE(ekf->init(n));
    ASSERT_TRUE(ekf->set_coupling(sim::topology_coupling(resolved).data()));
    EXPECT_EQ(filter_allocations(*ekf), 0) << file;
    auto dense = std::make_unique<control::DenseEkf<double, 16>>();
    ASSERT_TRUE(dense->init(n));
    EXPECT_EQ(filter_allocations(*dense), 0) << file;
  }
}

}  // namespace
}  // namespace mbgen
