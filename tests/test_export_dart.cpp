// The URDF export against DART (its urdfdom-based DartLoader): with the root fixed, DART's mass
// matrix and Coriolis-and-gravity forces from the URDF agree with mbgen's numeric runtime (what
// `mbgen eval` prints) to 1e-9 at random states, for every example and random trees.
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/export/urdf.hpp"
#include "support/compare.hpp"
#include "support/examples.hpp"
#include "support/random_models.hpp"

#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/DegreeOfFreedom.hpp>
#include <dart/dynamics/Joint.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/utils/urdf/DartLoader.hpp>
#include <gtest/gtest.h>

#include <random>
#include <string>

namespace mbgen {
namespace {

constexpr double kTol = 1e-9;

dart::dynamics::SkeletonPtr load_fixed(const std::string& urdf) {
  dart::utils::DartLoader::Options options;
  options.mDefaultRootJointType = dart::utils::DartLoader::RootJointType::FIXED;
  dart::utils::DartLoader loader(options);
  return loader.parseSkeletonString(urdf, dart::common::Uri("file:///mbgen/robot.urdf"));
}

void expect_same_dynamics(const ResolvedModel& model, const std::string& label, int states,
                          std::uint32_t seed) {
  const dart::dynamics::SkeletonPtr skeleton = load_fixed(exporter::urdf_text(model));
  ASSERT_TRUE(skeleton) << label;
  const int n = model.nv();
  ASSERT_EQ(static_cast<int>(skeleton->getNumDofs()), n) << label;
  skeleton->setGravity(model.gravity);
  const exporter::ExportLayout layout = exporter::export_layout(model, {});
  std::vector<std::size_t> dof(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const std::string& name = layout.joint_names[static_cast<std::size_t>(i)];
    const auto* joint = skeleton->getJoint(name);
    ASSERT_NE(joint, nullptr) << label << ": no joint " << name;
    dof[static_cast<std::size_t>(i)] = joint->getDof(0)->getIndexInSkeleton();
  }
  // At q = 0 every body's centre of mass is where the resolved model says (a misplaced tree
  // would keep M and the bias).
  skeleton->setPositions(Eigen::VectorXd::Zero(n));
  for (const ResolvedJoint& joint : model.joints) {
    const auto* body = skeleton->getBodyNode(layout.bodies[static_cast<std::size_t>(
        layout.body_of_joint[static_cast<std::size_t>(joint.index)])].name);
    ASSERT_NE(body, nullptr) << label << " " << joint.name;
    EXPECT_TRUE(testing::agree(body->getCOM(), joint.body.com, 1e-12)) << label << " " << joint.name;
  }
  const NumericModel numeric(model);
  std::mt19937 rng(seed);
  for (int s = 0; s < states; ++s) {
    const Eigen::VectorXd q = testing::random_vector(rng, n, 1.0);
    const Eigen::VectorXd qd = testing::random_vector(rng, n, 2.0);
    Eigen::VectorXd q_dart(n), qd_dart(n);
    for (int i = 0; i < n; ++i) {
      q_dart(static_cast<Eigen::Index>(dof[static_cast<std::size_t>(i)])) = q(i);
      qd_dart(static_cast<Eigen::Index>(dof[static_cast<std::size_t>(i)])) = qd(i);
    }
    skeleton->setPositions(q_dart);
    skeleton->setVelocities(qd_dart);
    const Eigen::MatrixXd& M_dart = skeleton->getMassMatrix();
    const Eigen::VectorXd& bias_dart = skeleton->getCoriolisAndGravityForces();
    Eigen::MatrixXd M_mbgen(n, n), M(n, n);
    Eigen::VectorXd bias_mbgen(n), bias(n);
    numeric.mass_matrix(q.data(), M_mbgen.data());
    numeric.bias(q.data(), qd.data(), bias_mbgen.data());
    for (int r = 0; r < n; ++r) {
      const auto dr = static_cast<Eigen::Index>(dof[static_cast<std::size_t>(r)]);
      bias(r) = bias_dart(dr);
      for (int c = 0; c < n; ++c)
        M(r, c) = M_dart(dr, static_cast<Eigen::Index>(dof[static_cast<std::size_t>(c)]));
    }
    EXPECT_TRUE(testing::agree(M, M_mbgen, kTol)) << label << " M at state " << s;
    EXPECT_TRUE(testing::agree(bias, bias_mbgen, kTol)) << label << " bias at state " << s;
  }
}

TEST(ExportDartTest, UrdfOfEveryExampleAgreesWithTheRuntime) {
  for (const auto& [label, model] : testing::example_models())
    expect_same_dynamics(model, label, 20, 3);
}

TEST(ExportDartTest, UrdfOfRandomTreesAgreesWithTheRuntime) {
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    testing::RandomTreeOptions o;
    o.dof = 3 + static_cast<int>(seed % 9);
    o.chain = seed % 4 == 0;
    expect_same_dynamics(testing::random_tree(seed, o), "random tree " + std::to_string(seed), 10,
                         seed);
  }
}

}  // namespace
}  // namespace mbgen
