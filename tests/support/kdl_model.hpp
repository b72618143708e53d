// orocos KDL (1.5) models of a resolved model, the independent engine that the cross-check and
// the benchmark compare mbgen's runtime with.
//
// Convention. The resolved model gives everything in world coordinates at q = 0, so every KDL
// segment is built to coincide with the world frame at q = 0: segment i carries a KDL::Joint
// whose origin is the joint's point and whose axis is the joint's axis, f_tip = identity (KDL's
// Segment stores joint.pose(0)^-1 f_tip, so the tip frame is the world frame at q = 0) and the
// body inertia about that tip frame, which is the world origin in world axes at q = 0.
// Segment i hangs on the segment of joint parent(i), the root segment is "world".
#pragma once

#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/tree.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>

#include <memory>
#include <string>
#include <vector>

namespace mbgen::testing {

/// The name of the KDL root segment every model hangs on.
inline const char* kdl_root_name() { return "world"; }

/// The name of the KDL segment that joint i moves ("body<i>", unique whatever the joint names).
std::string kdl_segment_name(int joint);

/// True when joint i's parent is joint i - 1 for every i: a serial chain in the order of q.
bool is_serial_chain(const ResolvedModel& model);

/// The KDL segment of one joint and its body, coinciding with the world frame at q = 0.
KDL::Segment to_kdl_segment(const ResolvedJoint& joint);

/// The whole model as a KDL tree, segments added in joint order (parents first).
KDL::Tree to_kdl_tree(const ResolvedModel& model);

/// The model as a KDL chain. Throws std::invalid_argument unless is_serial_chain(model).
KDL::Chain to_kdl_chain(const ResolvedModel& model);

KDL::Vector to_kdl(const Eigen::Vector3d& v);

/// KDL's solvers for one model, built once. KDL solvers keep references to their tree and
/// chain, so this object owns both and can be neither copied nor moved. Inputs and outputs are
/// in mbgen's order of q; the tree's joint numbering (q_nr, depth-first in KDL 1.5, so not
/// q's order when subtrees are scattered) is mapped explicitly.
///
/// The chain_* functions use KDL's chain solvers and need a serial chain; the tree_* ones use
/// TreeIdSolver_RNE (KDL 1.5 has no tree mass matrix or forward dynamics, so those are built
/// from it). The functions without a prefix take the chain solvers when the model is a chain.
/// Every call throws std::runtime_error if a KDL solver reports an error.
class KdlDynamics {
 public:
  explicit KdlDynamics(const ResolvedModel& model);
  KdlDynamics(const KdlDynamics&) = delete;
  KdlDynamics& operator=(const KdlDynamics&) = delete;

  int nv() const { return n_; }
  bool is_chain() const { return chain_ != nullptr; }
  const KDL::Tree& tree() const { return *tree_; }
  const KDL::Chain& chain() const;
  /// tree_q_index()[i] is KDL's tree q_nr of mbgen's joint i.
  const std::vector<int>& tree_q_index() const { return tree_q_index_; }

  // Chain solvers: ChainDynParam::JntToMass, JntToCoriolis (C q'), JntToGravity,
  // JntToCoriolis + JntToGravity, ChainIdSolver_RNE and ChainFdSolver_RNE.
  Eigen::MatrixXd chain_mass_matrix(const Eigen::VectorXd& q);
  Eigen::VectorXd chain_coriolis(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  Eigen::VectorXd chain_gravity(const Eigen::VectorXd& q);
  Eigen::VectorXd chain_bias(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  Eigen::VectorXd chain_inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                         const Eigen::VectorXd& qdd);
  Eigen::VectorXd chain_forward_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                         const Eigen::VectorXd& tau);

  // Tree solvers, all from TreeIdSolver_RNE: M column by column (zero gravity, q' = 0, unit q''),
  // the bias as ID(q, q', 0), gravity as ID(q, 0, 0), and forward dynamics as M^-1 (tau - b)
  // with an Eigen LDLT.
  Eigen::MatrixXd tree_mass_matrix(const Eigen::VectorXd& q);
  Eigen::VectorXd tree_bias(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  Eigen::VectorXd tree_gravity(const Eigen::VectorXd& q);
  Eigen::VectorXd tree_inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                        const Eigen::VectorXd& qdd);
  Eigen::VectorXd tree_forward_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                        const Eigen::VectorXd& tau);

  // The chain solver when the model is a chain, else the tree solver.
  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q);
  Eigen::VectorXd bias(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  Eigen::VectorXd gravity(const Eigen::VectorXd& q);
  Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                   const Eigen::VectorXd& qdd);
  Eigen::VectorXd forward_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                   const Eigen::VectorXd& tau);

  // Raw solvers and buffers, for the benchmark to call KDL with no conversion in the loop.
  struct ChainSolvers {
    ChainSolvers(const KDL::Chain& chain, const KDL::Vector& gravity);
    KDL::ChainDynParam dyn_param;
    KDL::ChainIdSolver_RNE id;
    KDL::ChainFdSolver_RNE fd;
    KDL::Wrenches no_wrenches;          // one zero wrench per segment
  };
  struct TreeSolvers {
    TreeSolvers(const KDL::Tree& tree, const KDL::Vector& gravity);
    KDL::TreeIdSolver_RNE id;           // with gravity
    KDL::TreeIdSolver_RNE id_no_gravity;
    KDL::WrenchMap no_wrenches;         // empty: no external wrench on any segment
  };
  ChainSolvers& chain_solvers();
  TreeSolvers& tree_solvers() { return *tree_solvers_; }

 private:
  // Copies between mbgen's q order and KDL's (identity for chains).
  void to_tree_order(const Eigen::VectorXd& x, KDL::JntArray& out) const;
  Eigen::VectorXd from_tree_order(const KDL::JntArray& x) const;
  void check_size(const Eigen::VectorXd& x, const char* what) const;

  int n_ = 0;
  std::unique_ptr<KDL::Tree> tree_;
  std::unique_ptr<KDL::Chain> chain_;           // null unless the model is a serial chain
  std::vector<int> tree_q_index_;
  std::unique_ptr<ChainSolvers> chain_solvers_;
  std::unique_ptr<TreeSolvers> tree_solvers_;
  KDL::JntArray q_, qd_, qdd_, out_;
  KDL::JntSpaceInertiaMatrix H_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

}  // namespace mbgen::testing
