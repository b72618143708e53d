// Cross-check of mbgen's recursive runtime against orocos KDL, an independent engine with its own
// frame conventions and its own recursive algorithms. First the conversion to KDL is checked on
// its own (hand-derived models, KDL forward kinematics, KDL's chain against KDL's tree solver),
// then mbgen's M, bias, gravity, inverse and forward dynamics are compared with KDL's.
#include "mbgen/dynamics/dynamics.hpp"
#include "mbgen/dynamics/model.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/kdl_model.hpp"
#include "support/random_models.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <kdl/treefksolverpos_recursive.hpp>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace mbgen {
namespace {

using testing::KdlDynamics;

// The brief's agreement: every entry within 1e-10 of the reference, relative to max(1, |ref|).
constexpr double kTol = 1e-10;
constexpr double kPi = 3.14159265358979323846;

std::string format(const Eigen::MatrixXd& x) {
  std::ostringstream out;
  out << x.format(Eigen::IOFormat(Eigen::FullPrecision, Eigen::DontAlignCols, ", ", "; ", "", "",
                                  "[", "]"));
  return out.str();
}

// Entry-wise |actual - expected| <= tol * max(1, |expected|), naming the worst entry.
::testing::AssertionResult close(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected,
                                 double tol = kTol) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    return ::testing::AssertionFailure() << "size " << actual.rows() << "x" << actual.cols()
                                         << " vs " << expected.rows() << "x" << expected.cols();
  }
  double worst = 0.0;
  Eigen::Index wr = 0, wc = 0;
  for (Eigen::Index r = 0; r < actual.rows(); ++r) {
    for (Eigen::Index c = 0; c < actual.cols(); ++c) {
      const double err = std::abs(actual(r, c) - expected(r, c)) /
                         std::max(1.0, std::abs(expected(r, c)));
      if (!(err <= worst)) {  // also catches NaN
        worst = err;
        wr = r;
        wc = c;
      }
    }
  }
  if (worst <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "entry (" << wr << ", " << wc << "): " << actual(wr, wc) << " vs reference "
         << expected(wr, wc) << ", relative error " << worst << " > " << tol;
}

struct State {
  Eigen::VectorXd q, qd, qdd, tau;
};

// Revolute angles over a full turn, prismatic strokes of +-0.5 m, rates of +-2, accelerations
// of +-3 and torques of +-5 (SI).
State random_state(std::mt19937& rng, const ResolvedModel& model) {
  const int n = model.nv();
  State s;
  s.q = testing::random_vector(rng, n, kPi);
  for (int i = 0; i < n; ++i) {
    if (model.joints[static_cast<std::size_t>(i)].type == JointType::Prismatic) s.q[i] /= 2 * kPi;
  }
  s.qd = testing::random_vector(rng, n, 2.0);
  s.qdd = testing::random_vector(rng, n, 3.0);
  s.tau = testing::random_vector(rng, n, 5.0);
  return s;
}

std::string describe(const std::string& label, int k, const State& s) {
  return label + ", state " + std::to_string(k) + ": q = " + format(s.q) + ", q' = " +
         format(s.qd) + ", q'' = " + format(s.qdd) + ", tau = " + format(s.tau);
}

// The largest relative error seen per quantity, printed by each test for the record.
struct WorstErrors {
  double M = 0, bias = 0, gravity = 0, id = 0, fd = 0;
  int models = 0, states = 0, fd_states = 0;
  void print(const char* test) const {
    std::printf("[ KDL      ] %s: %d models, %d states (%d with forward dynamics); worst relative "
                "error M %.2e, bias %.2e, gravity %.2e, ID %.2e, FD %.2e\n",
                test, models, states, fd_states, M, bias, gravity, id, fd);
  }
};

double worst_relative_error(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected) {
  return ((actual - expected).cwiseAbs().array() /
          expected.cwiseAbs().array().max(1.0)).maxCoeff();
}

// Compares mbgen with KDL on `states` random states; stops at a model's first failing state so
// that one wrong model does not drown the log. Forward dynamics is compared only when asked:
// models with massless bodies may have a singular M, for which q'' is undefined.
// Returns the number of states compared.
int cross_check(const ResolvedModel& resolved, int states, std::uint32_t seed,
                const std::string& label, bool check_forward_dynamics, WorstErrors& worst) {
  ++worst.models;
  const Model model = build_model(resolved);
  Data data(model);
  KdlDynamics kdl(resolved);
  std::mt19937 rng(seed);
  for (int k = 0; k < states; ++k) {
    const State s = random_state(rng, resolved);
    const std::string where = describe(label, k, s);
    bool ok = true;
    auto expect = [&](const ::testing::AssertionResult& r, const char* what) {
      EXPECT_TRUE(r) << what << " differs from KDL (" << (kdl.is_chain() ? "chain" : "tree")
                     << " solver) on " << where;
      ok = ok && static_cast<bool>(r);
    };
    ++worst.states;
    const Eigen::MatrixXd M = mass_matrix(model, data, s.q);
    const Eigen::MatrixXd M_kdl = kdl.mass_matrix(s.q);
    expect(close(M, M_kdl), "mass_matrix");
    worst.M = std::max(worst.M, worst_relative_error(M, M_kdl));
    const Eigen::VectorXd b = bias_forces(model, data, s.q, s.qd), b_kdl = kdl.bias(s.q, s.qd);
    expect(close(b, b_kdl), "bias_forces");
    worst.bias = std::max(worst.bias, worst_relative_error(b, b_kdl));
    const Eigen::VectorXd N = gravity_forces(model, data, s.q), N_kdl = kdl.gravity(s.q);
    expect(close(N, N_kdl), "gravity_forces");
    worst.gravity = std::max(worst.gravity, worst_relative_error(N, N_kdl));
    const Eigen::VectorXd tau = inverse_dynamics(model, data, s.q, s.qd, s.qdd);
    const Eigen::VectorXd tau_kdl = kdl.inverse_dynamics(s.q, s.qd, s.qdd);
    expect(close(tau, tau_kdl), "inverse_dynamics");
    worst.id = std::max(worst.id, worst_relative_error(tau, tau_kdl));
    if (check_forward_dynamics) {
      // q'' inherits M's conditioning: allow the reference's own rounding, cond(M) * 1e-15.
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M_kdl);
      const double cond = svd.singularValues()(0) / svd.singularValues().tail<1>()(0);
      const Eigen::VectorXd qdd = forward_dynamics(model, data, s.q, s.qd, s.tau);
      const Eigen::VectorXd qdd_kdl = kdl.forward_dynamics(s.q, s.qd, s.tau);
      expect(close(qdd, qdd_kdl, std::max(kTol, 1e-15 * cond)), "forward_dynamics");
      worst.fd = std::max(worst.fd, worst_relative_error(qdd, qdd_kdl));
      ++worst.fd_states;
    }
    if (!ok) return k + 1;
  }
  return states;
}

// True when some joint's subtree is not a contiguous block of q (the case a naive CRBA gets
// wrong), so that the shuffled-tree test is known to exercise it.
bool has_scattered_subtree(const ResolvedModel& model) {
  const int n = model.nv();
  for (int i = 0; i < n; ++i) {
    int last = i;
    for (int j = i + 1; j < n; ++j) {
      int a = j;
      while (a > i) a = model.joints[static_cast<std::size_t>(a)].parent;
      if (a == i) {
        if (j != last + 1) return true;
        last = j;
      }
    }
  }
  return false;
}

// ---- the conversion to KDL, checked without mbgen's algorithms -----------------------------

// KDL's RigidBodyInertia(m, c, I) takes the rotational inertia about the com and stores it
// about the reference point (here the world origin): I_c - m [c]x^2 (parallel axes).
TEST(KdlConversion, SegmentInertiaIsTheBodyInertiaAboutTheWorldOrigin) {
  const ResolvedModel model = testing::random_tree(11, {});
  for (const ResolvedJoint& joint : model.joints) {
    const KDL::RigidBodyInertia I = testing::to_kdl_segment(joint).getInertia();
    const Eigen::Vector3d c = joint.body.com;
    const Eigen::Matrix3d cx = (Eigen::Matrix3d() << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(),
                                c.x(), 0).finished();
    const Eigen::Matrix3d expected = joint.body.inertia - joint.body.mass * cx * cx;
    const KDL::RotationalInertia Io = I.getRotationalInertia();
    const Eigen::Matrix3d actual = Eigen::Map<const Eigen::Matrix3d>(Io.data);
    EXPECT_TRUE(close(actual, expected, 1e-14));
    EXPECT_DOUBLE_EQ(I.getMass(), joint.body.mass);
    const KDL::Vector cog = I.getCOG();
    EXPECT_TRUE(close(Eigen::Vector3d(cog.x(), cog.y(), cog.z()), c, 1e-14));
    // RotationalInertia * omega is the tensor times omega.
    const Eigen::Vector3d w(0.3, -1.2, 0.7);
    const KDL::Vector Lw = Io * testing::to_kdl(w);
    EXPECT_TRUE(close(Eigen::Vector3d(Lw.x(), Lw.y(), Lw.z()), expected * w, 1e-14));
  }
}

// Every segment frame is the world frame at q = 0 and then moves by the joint's exponential:
// T_i(q) = T_parent(q) exp(s_i^ q_i), computed here with Eigen's angle-axis.
TEST(KdlConversion, SegmentFramesFollowTheProductOfExponentials) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const ResolvedModel model = testing::random_tree(seed, {12, false, 0.3, true, false});
    const KDL::Tree tree = testing::to_kdl_tree(model);
    KDL::TreeFkSolverPos_recursive fk(tree);
    KdlDynamics dyn(model);
    std::mt19937 rng(seed);
    for (int k = 0; k < 5; ++k) {
      const int n = model.nv();
      // q = 0 first, then random configurations.
      const Eigen::VectorXd q = k == 0 ? Eigen::VectorXd::Zero(n).eval()
                                       : testing::random_vector(rng, n, kPi);
      KDL::JntArray q_kdl(static_cast<unsigned>(n));
      for (int i = 0; i < n; ++i) q_kdl(static_cast<unsigned>(dyn.tree_q_index()[i])) = q[i];
      std::vector<Eigen::Isometry3d> T(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) {
        const ResolvedJoint& j = model.joints[static_cast<std::size_t>(i)];
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        if (j.type == JointType::Revolute) {
          X.linear() = Eigen::AngleAxisd(q[i], j.axis.normalized()).toRotationMatrix();
          X.translation() = j.point - X.linear() * j.point;
        } else {
          X.translation() = j.axis.normalized() * q[i];
        }
        T[static_cast<std::size_t>(i)] =
            j.parent < 0 ? X : T[static_cast<std::size_t>(j.parent)] * X;
        KDL::Frame F;
        ASSERT_GE(fk.JntToCart(q_kdl, F, testing::kdl_segment_name(i)), 0);
        Eigen::Matrix4d actual = Eigen::Matrix4d::Identity();
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) actual(r, c) = F.M(r, c);
          actual(r, 3) = F.p(r);
        }
        EXPECT_TRUE(close(actual, T[static_cast<std::size_t>(i)].matrix(), 1e-12))
            << "segment " << i << " of " << model.name << ", configuration " << k;
      }
    }
  }
}

// The planar double pendulum of uniform rods about world y, hanging along -z, angles from the
// downward vertical, q1 relative (Spong, Hutchinson & Vidyasagar, Robot Modeling and Control,
// 7.3): with lc = l / 2, I = m l^2 / 12 and h = m2 l1 lc2,
//   M00 = I1 + I2 + m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q1),
//   M01 = M10 = I2 + m2 (lc2^2 + l1 lc2 cos q1),   M11 = I2 + m2 lc2^2,
//   C q' = [-h sin q1 (2 q0' q1' + q1'^2); h sin q1 q0'^2],
//   N = g [(m1 lc1 + m2 l1) sin q0 + m2 lc2 sin(q0 + q1); m2 lc2 sin(q0 + q1)].
TEST(KdlConversion, DoublePendulumMatchesTheTextbook) {
  const double m1 = 1.3, l1 = 0.7, m2 = 0.8, l2 = 0.45, g = 9.81;
  const ResolvedModel model = testing::double_pendulum(m1, l1, m2, l2);
  KdlDynamics kdl(model);
  ASSERT_TRUE(kdl.is_chain());
  const Model mb_model = build_model(model);
  Data data(mb_model);
  const double lc1 = l1 / 2, lc2 = l2 / 2, I1 = m1 * l1 * l1 / 12, I2 = m2 * l2 * l2 / 12;
  const double h = m2 * l1 * lc2;
  std::mt19937 rng(7);
  for (int k = 0; k < 20; ++k) {
    const State s = random_state(rng, model);
    const double c1 = std::cos(s.q[1]), s1 = std::sin(s.q[1]);
    Eigen::Matrix2d M;
    M(0, 0) = I1 + I2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c1);
    M(0, 1) = M(1, 0) = I2 + m2 * (lc2 * lc2 + l1 * lc2 * c1);
    M(1, 1) = I2 + m2 * lc2 * lc2;
    const Eigen::Vector2d Cqd(-h * s1 * (2 * s.qd[0] * s.qd[1] + s.qd[1] * s.qd[1]),
                              h * s1 * s.qd[0] * s.qd[0]);
    const double s01 = std::sin(s.q[0] + s.q[1]);
    const Eigen::Vector2d N(g * ((m1 * lc1 + m2 * l1) * std::sin(s.q[0]) + m2 * lc2 * s01),
                            g * m2 * lc2 * s01);
    const Eigen::Vector2d tau = M * s.qdd + Cqd + N;
    const Eigen::Vector2d qdd = M.ldlt().solve(s.tau - Cqd - N);
    const std::string where = describe("double pendulum", k, s);
    EXPECT_TRUE(close(kdl.chain_mass_matrix(s.q), M, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.tree_mass_matrix(s.q), M, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.chain_coriolis(s.q, s.qd), Cqd, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.chain_gravity(s.q), N, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.tree_gravity(s.q), N, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.tree_bias(s.q, s.qd), Cqd + N, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.chain_inverse_dynamics(s.q, s.qd, s.qdd), tau, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.tree_inverse_dynamics(s.q, s.qd, s.qdd), tau, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.chain_forward_dynamics(s.q, s.qd, s.tau), qdd, 1e-12)) << where;
    // mbgen on the same hand derivation.
    EXPECT_TRUE(close(mass_matrix(mb_model, data, s.q), M, 1e-12)) << where;
    EXPECT_TRUE(close(bias_forces(mb_model, data, s.q, s.qd), Cqd + N, 1e-12)) << where;
    EXPECT_TRUE(close(gravity_forces(mb_model, data, s.q), N, 1e-12)) << where;
    EXPECT_TRUE(close(inverse_dynamics(mb_model, data, s.q, s.qd, s.qdd), tau, 1e-12)) << where;
  }
}

// The cart-pole: a cart of mass mc sliding along world x (prismatic joint 0) carrying a pole of
// mass mp, com at distance l above the pivot at q = 0 and inertia Iyy about its com, turning
// about world y (revolute joint 1). Lagrange's equations give
//   M = [[mc + mp, mp l cos q1], [mp l cos q1, mp l^2 + Iyy]],
//   C q' = [-mp l sin q1 q1'^2; 0],   N = [0; -mp g l sin q1].
TEST(KdlConversion, CartPoleMatchesLagrangesEquations) {
  const double mc = 2.1, mp = 0.35, l = 0.6, Iyy = 0.02, g = 9.81;
  ResolvedModel model;
  model.name = "cart_pole";
  ResolvedJoint cart;
  cart.index = 0;
  cart.name = "cart";
  cart.parent = -1;
  cart.type = JointType::Prismatic;
  cart.axis = Eigen::Vector3d::UnitX();
  cart.body.mass = mc;
  cart.body.com = Eigen::Vector3d(0.1, -0.05, 0.02);
  cart.body.inertia = Eigen::Vector3d(0.03, 0.05, 0.04).asDiagonal();
  ResolvedJoint pole;
  pole.index = 1;
  pole.name = "pole";
  pole.parent = 0;
  pole.type = JointType::Revolute;
  pole.axis = Eigen::Vector3d::UnitY();
  pole.point = Eigen::Vector3d::Zero();
  pole.body.mass = mp;
  pole.body.com = Eigen::Vector3d(0.0, 0.0, l);
  pole.body.inertia = Eigen::Vector3d(0.015, Iyy, 0.001).asDiagonal();
  model.joints = {cart, pole};
  KdlDynamics kdl(model);
  ASSERT_TRUE(kdl.is_chain());
  std::mt19937 rng(3);
  for (int k = 0; k < 20; ++k) {
    const State s = random_state(rng, model);
    const double c = std::cos(s.q[1]), sn = std::sin(s.q[1]);
    Eigen::Matrix2d M;
    M << mc + mp, mp * l * c, mp * l * c, mp * l * l + Iyy;
    const Eigen::Vector2d Cqd(-mp * l * sn * s.qd[1] * s.qd[1], 0.0);
    const Eigen::Vector2d N(0.0, -mp * g * l * sn);
    const Eigen::Vector2d tau = M * s.qdd + Cqd + N;
    const std::string where = describe("cart-pole", k, s);
    EXPECT_TRUE(close(kdl.chain_mass_matrix(s.q), M, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.tree_mass_matrix(s.q), M, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.chain_bias(s.q, s.qd), Cqd + N, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.tree_bias(s.q, s.qd), Cqd + N, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.chain_inverse_dynamics(s.q, s.qd, s.qdd), tau, 1e-12)) << where;
    EXPECT_TRUE(close(kdl.tree_inverse_dynamics(s.q, s.qd, s.qdd), tau, 1e-12)) << where;
  }
}

// KDL's chain solvers (ChainDynParam, ChainIdSolver_RNE, ChainFdSolver_RNE) and its tree solver
// (TreeIdSolver_RNE) are separate code: on a chain built both ways they must agree.
TEST(KdlConversion, ChainAndTreeSolversAgreeOnChains) {
  int compared = 0;
  for (int dof = 2; dof <= 30; ++dof) {
    const std::uint32_t seed = 1000 + static_cast<std::uint32_t>(dof);
    const ResolvedModel model = testing::random_tree(seed, {dof, true, 0.3, false, false});
    KdlDynamics kdl(model);
    ASSERT_TRUE(kdl.is_chain());
    std::mt19937 rng(seed);
    for (int k = 0; k < 10; ++k, ++compared) {
      const State s = random_state(rng, model);
      const std::string where = describe(model.name, k, s);
      const Eigen::MatrixXd M = kdl.chain_mass_matrix(s.q);
      EXPECT_TRUE(close(M, kdl.tree_mass_matrix(s.q))) << "M, " << where;
      EXPECT_TRUE(close(kdl.chain_bias(s.q, s.qd), kdl.tree_bias(s.q, s.qd))) << "b, " << where;
      EXPECT_TRUE(close(kdl.chain_gravity(s.q), kdl.tree_gravity(s.q))) << "N, " << where;
      EXPECT_TRUE(close(kdl.chain_inverse_dynamics(s.q, s.qd, s.qdd),
                        kdl.tree_inverse_dynamics(s.q, s.qd, s.qdd)))
          << "ID, " << where;
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
      const double cond = svd.singularValues()(0) / svd.singularValues().tail<1>()(0);
      EXPECT_TRUE(close(kdl.chain_forward_dynamics(s.q, s.qd, s.tau),
                        kdl.tree_forward_dynamics(s.q, s.qd, s.tau), std::max(kTol, 1e-15 * cond)))
          << "FD, " << where;
    }
  }
  EXPECT_EQ(compared, 29 * 10);
}

// ---- mbgen against KDL -----------------------------------------------------------------------

// Per dof 2..30: two chains with massive bodies, one where some bodies are massless.
TEST(KdlCrossCheck, RandomChainsWithPrismaticJointsMatchKdl) {
  WorstErrors worst;
  for (int dof = 2; dof <= 30; ++dof) {
    for (std::uint32_t rep = 0; rep < 3; ++rep) {
      const std::uint32_t seed = 100 * static_cast<std::uint32_t>(dof) + rep;
      const bool massless = rep == 2;
      const ResolvedModel model = testing::random_tree(seed, {dof, true, 0.3, false, massless});
      ASSERT_TRUE(testing::is_serial_chain(model));
      cross_check(model, 20, seed, model.name + " (chain, " + std::to_string(dof) + " dof)",
                  !massless, worst);
    }
  }
  worst.print("random chains");
}

// Per dof 2..30: two trees with massive bodies, one where some bodies are massless; joints
// listed breadth-first, so that subtrees are scattered through q.
TEST(KdlCrossCheck, RandomTreesInNonDepthFirstOrderMatchKdl) {
  WorstErrors worst;
  int scattered = 0;
  for (int dof = 2; dof <= 30; ++dof) {
    for (std::uint32_t rep = 0; rep < 3; ++rep) {
      const std::uint32_t seed = 5000 + 100 * static_cast<std::uint32_t>(dof) + rep;
      const bool massless = rep == 2;
      const ResolvedModel model = testing::random_tree(seed, {dof, false, 0.2, true, massless});
      scattered += has_scattered_subtree(model) ? 1 : 0;
      cross_check(model, 20, seed, model.name + " (tree, " + std::to_string(dof) + " dof)",
                  !massless, worst);
    }
  }
  worst.print("random trees");
  // The shuffled order must really scatter subtrees, or this test would not test it.
  EXPECT_GE(scattered, 40);
}

TEST(KdlCrossCheck, ExampleTopologiesAndModelsMatchKdl) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (const char* folder : {"examples/topologies", "examples/models"}) {
    const fs::path dir = fs::path(MBGEN_SOURCE_DIR) / folder;
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.is_regular_file() && entry.path().extension() == ".json") {
        files.push_back(entry.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 3u) << "expected at least 3 example files in " << MBGEN_SOURCE_DIR
                              << "/examples/{topologies,models}/*.json";
  WorstErrors worst;
  std::uint32_t seed = 77;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    ResolvedModel model;
    try {
      model = load_model_file(file.string());
    } catch (const InputError& e) {
      ADD_FAILURE() << file << " does not load: " << e.what();
      continue;
    }
    ASSERT_GT(model.nv(), 0) << file;
    // Modules have mass, so M is positive definite and forward dynamics is compared too.
    const int compared = cross_check(model, 50, seed++, file.filename().string(), true, worst);
    EXPECT_GT(compared, 0);
    std::printf("[ KDL      ] %s: %d dof, %s\n", file.filename().string().c_str(), model.nv(),
                testing::is_serial_chain(model) ? "chain" : "tree");
  }
  worst.print("example files");
}

}  // namespace
}  // namespace mbgen
