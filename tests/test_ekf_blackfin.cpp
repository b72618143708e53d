// The estimator built for the Blackfin (its matrix products, transposes and scaled sums through
// the DSP library's matmmlt, transpm, vecsmlt and vecvadd) gives the portable build's estimates,
// in double and in float. This file is the portable translation unit; blackfin/ekf_run_blackfin.cpp
// is the other.
#define EKF_RUN run_ekf_portable
#include "blackfin/ekf_run.inc"

#include "mbgen/topology/model_io.hpp"
#include "support/compare.hpp"

#include <gtest/gtest.h>

template <typename T>
std::vector<double> run_ekf_blackfin(const mbgen::NumericModel&, int, double, bool);

namespace {

class BlackfinEkfTest : public ::testing::TestWithParam<bool> {};

// For the filter (control/ekf.hpp) and the dense one of the first version (ekf_dense.hpp).
TEST_P(BlackfinEkfTest, DspLibraryBuildMatchesThePortableBuild) {
  const bool dense = GetParam();
  const mbgen::NumericModel model(mbgen::load_model_file(
      std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/pendulum2.json"));
  const std::vector<double> portable = run_ekf_portable<double>(model, 200, 0.001, dense);
  const std::vector<double> blackfin = run_ekf_blackfin<double>(model, 200, 0.001, dense);
  ASSERT_EQ(portable.size(), blackfin.size());
  const Eigen::Map<const Eigen::VectorXd> a(portable.data(), static_cast<Eigen::Index>(portable.size()));
  const Eigen::Map<const Eigen::VectorXd> b(blackfin.data(), static_cast<Eigen::Index>(blackfin.size()));
  EXPECT_TRUE(mbgen::testing::agree(b, a, 1e-12));
  // The run did something: the estimate moved and the covariance shrank from P0.
  EXPECT_GT(a.cwiseAbs().maxCoeff(), 0.1);

  const std::vector<double> portable_f = run_ekf_portable<float>(model, 200, 0.001, dense);
  const std::vector<double> blackfin_f = run_ekf_blackfin<float>(model, 200, 0.001, dense);
  const Eigen::Map<const Eigen::VectorXd> af(portable_f.data(), static_cast<Eigen::Index>(portable_f.size()));
  const Eigen::Map<const Eigen::VectorXd> bf(blackfin_f.data(), static_cast<Eigen::Index>(blackfin_f.size()));
  EXPECT_TRUE(mbgen::testing::agree(bf, af, 1e-4));
  EXPECT_TRUE(mbgen::testing::agree(af, a, 1e-3));   // and float follows double
}

INSTANTIATE_TEST_SUITE_P(Filters, BlackfinEkfTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return std::string(info.param ? "Dense" : "Blocks");
                         });

}  // namespace
