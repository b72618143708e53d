// The freestanding tree runtime (runtime/include/mbgen/dynamics/tree/) on its own: what
// build_model rejects and how it says so, the frames it chooses for module trees, its two forward
// dynamics algorithms against each other, its sine and cosine against the C library, and its
// float instantiation against its double one.
// (Its results against KDL, Chen-Yang, the generated code and the laws of mechanics are in
// test_kdl_crosscheck, test_dynamics, test_generator and test_physics, through the host API.)
#include "mbgen/dynamics/model.hpp"
#include "mbgen/dynamics/tree/numeric_tree.hpp"
#include "support/compare.hpp"
#include "support/examples.hpp"
#include "support/random_models.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace mbgen {
namespace {

using testing::random_tree;
using testing::random_vector;
using testing::RandomTreeOptions;

constexpr int kCapacity = 32;
using DoubleTree = tree::NumericTree<double, kCapacity>;
using FloatTree = tree::NumericTree<float, kCapacity>;

const double kGravity[3] = {0.0, 0.0, -9.81};

// A valid two-joint chain to break one field at a time.
std::vector<tree::JointSpec> two_joints() {
  const double inf = std::numeric_limits<double>::infinity();
  tree::JointSpec a = {-1, tree::kRevolute, {0, 0, 1}, {0, 0, 0}, 1.0, {0.1, 0, 0},
                       {0.01, 0.02, 0.02, 0, 0, 0}, -inf, inf, inf};
  tree::JointSpec b = a;
  b.parent = 0;
  b.point[0] = 0.2;
  b.com[0] = 0.3;
  return {a, b};
}

tree::BuildStatus build(const std::vector<tree::JointSpec>& specs) {
  auto model = std::make_unique<tree::Model<double, kCapacity>>();
  return tree::build_model(specs.data(), static_cast<int>(specs.size()), kGravity, *model);
}

TEST(TreeBuildTest, AcceptsAValidModel) {
  const tree::BuildStatus status = build(two_joints());
  EXPECT_EQ(status.error, tree::kOk);
  EXPECT_EQ(status.joint, -1);
}

TEST(TreeBuildTest, NamesTheErrorAndTheJoint) {
  struct Case {
    const char* what;
    void (*breaks)(tree::JointSpec&);
    tree::BuildError error;
  };
  const Case cases[] = {
      {"parent after", [](tree::JointSpec& j) { j.parent = 1; }, tree::kParentNotBefore},
      {"parent below -1", [](tree::JointSpec& j) { j.parent = -2; }, tree::kParentNotBefore},
      {"type", [](tree::JointSpec& j) { j.type = 7; }, tree::kUnknownJointType},
      {"zero axis", [](tree::JointSpec& j) { j.axis[0] = j.axis[1] = j.axis[2] = 0; },
       tree::kZeroAxis},
      {"NaN point", [](tree::JointSpec& j) { j.point[1] = std::nan(""); }, tree::kNotFinite},
      {"infinite mass",
       [](tree::JointSpec& j) { j.mass = std::numeric_limits<double>::infinity(); },
       tree::kNotFinite},
      {"negative mass", [](tree::JointSpec& j) { j.mass = -1; }, tree::kNegativeMass},
      {"negative moment", [](tree::JointSpec& j) { j.inertia[0] = -0.01; },
       tree::kInertiaNotPhysical},
      {"triangle inequality", [](tree::JointSpec& j) { j.inertia[2] = 0.1; },
       tree::kInertiaNotPhysical},
      {"not positive definite", [](tree::JointSpec& j) { j.inertia[3] = 0.05; },
       tree::kInertiaNotPhysical},
      {"limits", [](tree::JointSpec& j) { j.lower = 1; j.upper = 0; }, tree::kLimitsReversed},
  };
  for (const Case& c : cases) {
    std::vector<tree::JointSpec> specs = two_joints();
    c.breaks(specs[1]);
    const tree::BuildStatus status = build(specs);
    EXPECT_EQ(status.error, c.error) << c.what;
    EXPECT_EQ(status.joint, 1) << c.what;
    EXPECT_STRNE(tree::build_error_text(status.error), "unknown error") << c.what;
  }
}

TEST(TreeBuildTest, RejectsMoreJointsThanItsCapacity) {
  std::vector<tree::JointSpec> specs(kCapacity + 1, two_joints()[1]);
  for (int i = 0; i < kCapacity + 1; ++i) specs[static_cast<std::size_t>(i)].parent = i - 1;
  EXPECT_EQ(build(specs).error, tree::kTooManyJoints);
  specs.pop_back();
  EXPECT_EQ(build(specs).error, tree::kOk);
  auto model = std::make_unique<tree::Model<double, kCapacity>>();
  EXPECT_EQ(tree::build_model(specs.data(), -1, kGravity, *model).error,
            tree::kNegativeJointCount);
  const double bad_gravity[3] = {0.0, std::nan(""), 0.0};
  EXPECT_EQ(tree::build_model(specs.data(), 2, bad_gravity, *model).error, tree::kNotFinite);
}

TEST(TreeBuildTest, HostBuildSaysWhichJointAndWhy) {
  ResolvedModel resolved = random_tree(5, {});
  resolved.joints[3].parent = 4;
  try {
    build_model(resolved);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 3 (j3)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("parent 4"), std::string::npos) << e.what();
  }
}

// Module axes are coordinate axes of their parent module, so no example needs a turned frame,
// and a rotated copy of an example needs one only at its root.
TEST(TreeFramesTest, ModuleAxesNeedNoTurnedFrames) {
  for (const auto& example : testing::example_models()) {
    const Model model = build_model(example.model);
    for (int i = 0; i < model.nv; ++i) EXPECT_FALSE(model.tree->rotated[i]) << example.label;
  }
  ResolvedModel turned = testing::example_models().front().model;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())
                                .toRotationMatrix();
  for (ResolvedJoint& j : turned.joints) {
    j.axis = R * j.axis;
    j.point = R * j.point;
    j.body.com = R * j.body.com;
    j.body.inertia = R * j.body.inertia * R.transpose();
  }
  const Model model = build_model(turned);
  for (int i = 0; i < model.nv; ++i)
    EXPECT_EQ(model.tree->rotated[i], model.tree->parent[i] < 0) << "joint " << i;
}

std::vector<testing::NamedModel> models() {
  std::vector<testing::NamedModel> all = testing::example_models();
  for (int dof : {1, 3, 7, 12, 20}) {
    RandomTreeOptions tree_options;
    tree_options.dof = dof;
    all.push_back({"tree" + std::to_string(dof), random_tree(8000u + dof, tree_options)});
    tree_options.chain = true;
    all.push_back({"chain" + std::to_string(dof), random_tree(8100u + dof, tree_options)});
  }
  return all;
}

template <typename Tree>
std::unique_ptr<Tree> make_tree(const ResolvedModel& resolved) {
  auto t = std::make_unique<Tree>();
  const std::vector<tree::JointSpec> specs = tree_joint_specs(resolved);
  const double g[3] = {resolved.gravity.x(), resolved.gravity.y(), resolved.gravity.z()};
  EXPECT_EQ(t->build(specs.data(), resolved.nv(), g).error, tree::kOk);
  return t;
}

// The articulated-body algorithm and the factorisation of M are independent algorithms for the
// same q''; forward_dynamics uses one or the other by the tree's shape.
TEST(TreeForwardDynamicsTest, ArticulatedBodyAlgorithmAgreesWithTheFactorisation) {
  std::mt19937 rng(1);
  for (const auto& [label, resolved] : models()) {
    auto t = make_tree<DoubleTree>(resolved);
    auto ws = std::make_unique<DoubleTree::Workspace>();
    const int n = resolved.nv();
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = random_vector(rng, n, 3.0), qd = random_vector(rng, n, 2.0),
                            tau = random_vector(rng, n, 5.0);
      Eigen::VectorXd aba(n), ltdl(n);
      tree::forward_dynamics_aba(t->model(), *ws, q.data(), qd.data(), tau.data(), aba.data());
      tree::forward_dynamics_ltdl(t->model(), *ws, q.data(), qd.data(), tau.data(),
                                  ltdl.data());
      const double scale = std::max(1.0, ltdl.cwiseAbs().maxCoeff());
      EXPECT_LT((aba - ltdl).cwiseAbs().maxCoeff() / scale, 1e-9) << label;
    }
  }
}

// The runtime's own sine and cosine (spatial.hpp) against the C library: within two units in the
// last place on a dense grid of joint angles, on the reduction's quadrant boundaries, and (through
// the library fallback) beyond its exact range, with NaN staying NaN.
TEST(TreeSinCosTest, MatchesTheLibrary) {
  std::vector<double> xs;
  for (int k = -200000; k <= 200000; ++k) xs.push_back(k * 2.5e-4 + 1e-7 * (k % 7));
  for (int j = -64; j <= 64; ++j) {
    const double edge = (j + 0.5) * 1.5707963267948966;   // where j mod 4 changes
    xs.insert(xs.end(), {edge, std::nextafter(edge, 0.0), std::nextafter(edge, 1e9)});
  }
  xs.insert(xs.end(), {0.0, -0.0, 1e-300, 999999.9, 1e6, -3e7, 1e300});
  for (double x : xs) {
    double s, c;
    tree::sin_cos(x, &s, &c);
    ASSERT_NEAR(s, std::sin(x), 2 * std::numeric_limits<double>::epsilon()) << x;
    ASSERT_NEAR(c, std::cos(x), 2 * std::numeric_limits<double>::epsilon()) << x;
    float sf, cf;
    const float xf = static_cast<float>(x);
    if (!std::isfinite(xf)) continue;   // 1e300
    tree::sin_cos(xf, &sf, &cf);
    ASSERT_NEAR(sf, std::sin(xf), 2 * std::numeric_limits<float>::epsilon()) << x;
    ASSERT_NEAR(cf, std::cos(xf), 2 * std::numeric_limits<float>::epsilon()) << x;
  }
  double s, c;
  tree::sin_cos(std::numeric_limits<double>::quiet_NaN(), &s, &c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

// The same source in float: every function within float's accuracy of the double results,
// relative to the largest entry of each result (M's conditioning bounds forward dynamics).
TEST(TreeScalarTest, FloatAgreesWithDouble) {
  std::mt19937 rng(2);
  for (const auto& [label, resolved] : models()) {
    if (label.rfind("chain", 0) == 0 && resolved.nv() > 7) continue;   // ill-conditioned M
    auto d = make_tree<DoubleTree>(resolved);
    auto f = make_tree<FloatTree>(resolved);
    const int n = resolved.nv();
    const Eigen::VectorXf q = random_vector(rng, n, 1.5).cast<float>(),
                          qd = random_vector(rng, n, 1.0).cast<float>(),
                          qdd = random_vector(rng, n, 1.0).cast<float>();
    const Eigen::VectorXd q64 = q.cast<double>(), qd64 = qd.cast<double>(),
                          qdd64 = qdd.cast<double>();
    // A lambda cannot capture a structured binding before C++20 (clang refuses): a name.
    auto compare = [&, name = label](const char* what, const Eigen::VectorXf& x,
                                     const Eigen::VectorXd& y, double tol) {
      const double scale = std::max(1e-3, y.cwiseAbs().maxCoeff());
      EXPECT_LT((x.cast<double>() - y).cwiseAbs().maxCoeff() / scale, tol) << name << " " << what;
    };
    Eigen::VectorXf xf(n * n), yf(n * n);
    Eigen::VectorXd xd(n * n), yd(n * n);
    f->mass_matrix(q.data(), xf.data());
    d->mass_matrix(q64.data(), xd.data());
    compare("M", xf, xd, 1e-5);
    f->coriolis(q.data(), qd.data(), xf.data());
    d->coriolis(q64.data(), qd64.data(), xd.data());
    compare("C", xf, xd, 1e-5);
    f->inverse_dynamics_derivatives(q.data(), qd.data(), qdd.data(), xf.data(), yf.data());
    d->inverse_dynamics_derivatives(q64.data(), qd64.data(), qdd64.data(), xd.data(),
                                    yd.data());
    compare("dtau/dq", xf, xd, 1e-5);
    compare("dtau/dqd", yf, yd, 1e-5);
    Eigen::VectorXf vf(n);
    Eigen::VectorXd vd(n);
    f->inverse_dynamics(q.data(), qd.data(), qdd.data(), vf.data());
    d->inverse_dynamics(q64.data(), qd64.data(), qdd64.data(), vd.data());
    compare("tau", vf, vd, 1e-5);
    f->forward_dynamics(q.data(), qd.data(), qdd.data(), vf.data());
    d->forward_dynamics(q64.data(), qd64.data(), qdd64.data(), vd.data());
    compare("qdd", vf, vd, 1e-3);
  }
}

}  // namespace
}  // namespace mbgen
