#include "support/kdl_model.hpp"

#include <kdl/frames.hpp>
#include <kdl/joint.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>

#include <stdexcept>

namespace mbgen::testing {

namespace {

void check(int code, const KDL::SolverI& solver, const char* what) {
  if (code < 0) {
    throw std::runtime_error(std::string("KDL ") + what + " failed: " + solver.strError(code));
  }
}

}  // namespace

KDL::Vector to_kdl(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

std::string kdl_segment_name(int joint) { return "body" + std::to_string(joint); }

bool is_serial_chain(const ResolvedModel& model) {
  for (int i = 0; i < model.nv(); ++i) {
    if (model.joints[static_cast<std::size_t>(i)].parent != i - 1) return false;
  }
  return true;
}

KDL::Segment to_kdl_segment(const ResolvedJoint& joint) {
  const KDL::Joint::JointType type =
      joint.type == JointType::Revolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis;
  const KDL::Joint kdl_joint(joint.name, to_kdl(joint.point), to_kdl(joint.axis.normalized()),
                             type);
  // The rotational inertia about the com, in world axes (symmetric, so storage order does not
  // matter); RigidBodyInertia moves it to the reference point, the tip frame's origin.
  KDL::RotationalInertia I_com;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) I_com.data[3 * r + c] = joint.body.inertia(r, c);
  }
  const KDL::RigidBodyInertia inertia(joint.body.mass, to_kdl(joint.body.com), I_com);
  return KDL::Segment(kdl_segment_name(joint.index), kdl_joint, KDL::Frame::Identity(), inertia);
}

KDL::Tree to_kdl_tree(const ResolvedModel& model) {
  KDL::Tree tree(kdl_root_name());
  for (int i = 0; i < model.nv(); ++i) {
    const ResolvedJoint& joint = model.joints[static_cast<std::size_t>(i)];
    if (joint.index != i || joint.parent < -1 || joint.parent >= i) {
      throw std::invalid_argument("to_kdl_tree: joint " + std::to_string(i) +
                                  " is out of order or its parent does not precede it");
    }
    const std::string hook = joint.parent < 0 ? kdl_root_name() : kdl_segment_name(joint.parent);
    if (!tree.addSegment(to_kdl_segment(joint), hook)) {
      throw std::invalid_argument("to_kdl_tree: KDL refused segment " + kdl_segment_name(i));
    }
  }
  return tree;
}

KDL::Chain to_kdl_chain(const ResolvedModel& model) {
  if (!is_serial_chain(model)) {
    throw std::invalid_argument("to_kdl_chain: model " + model.name + " is not a serial chain");
  }
  KDL::Chain chain;
  for (const ResolvedJoint& joint : model.joints) chain.addSegment(to_kdl_segment(joint));
  return chain;
}

KdlDynamics::ChainSolvers::ChainSolvers(const KDL::Chain& chain, const KDL::Vector& gravity)
    : dyn_param(chain, gravity),
      id(chain, gravity),
      fd(chain, gravity),
      no_wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero()) {}

KdlDynamics::TreeSolvers::TreeSolvers(const KDL::Tree& tree, const KDL::Vector& gravity)
    : id(tree, gravity), id_no_gravity(tree, KDL::Vector::Zero()) {}

KdlDynamics::KdlDynamics(const ResolvedModel& model)
    : n_(model.nv()),
      tree_(std::make_unique<KDL::Tree>(to_kdl_tree(model))),
      q_(static_cast<unsigned>(n_)),
      qd_(static_cast<unsigned>(n_)),
      qdd_(static_cast<unsigned>(n_)),
      out_(static_cast<unsigned>(n_)),
      H_(static_cast<unsigned>(n_)),
      ldlt_(n_) {
  const KDL::Vector gravity = to_kdl(model.gravity);
  // KDL 1.5 renumbers a tree's joints depth-first (children in insertion order) whenever a
  // segment is added, which differs from q when subtrees are not contiguous: read it back.
  std::vector<bool> taken(static_cast<std::size_t>(n_), false);
  for (int i = 0; i < n_; ++i) {
    const auto it = tree_->getSegment(kdl_segment_name(i));
    const int q_nr = static_cast<int>(GetTreeElementQNr(it->second));
    if (q_nr < 0 || q_nr >= n_ || taken[static_cast<std::size_t>(q_nr)]) {
      throw std::logic_error("KdlDynamics: KDL tree joint numbering is not a permutation");
    }
    taken[static_cast<std::size_t>(q_nr)] = true;
    tree_q_index_.push_back(q_nr);
  }
  tree_solvers_ = std::make_unique<TreeSolvers>(*tree_, gravity);
  if (is_serial_chain(model)) {
    chain_ = std::make_unique<KDL::Chain>(to_kdl_chain(model));
    chain_solvers_ = std::make_unique<ChainSolvers>(*chain_, gravity);
  }
}

const KDL::Chain& KdlDynamics::chain() const {
  if (!chain_) throw std::logic_error("KdlDynamics: the model is not a serial chain");
  return *chain_;
}

KdlDynamics::ChainSolvers& KdlDynamics::chain_solvers() {
  if (!chain_solvers_) throw std::logic_error("KdlDynamics: the model is not a serial chain");
  return *chain_solvers_;
}

void KdlDynamics::check_size(const Eigen::VectorXd& x, const char* what) const {
  if (x.size() != n_) {
    throw std::invalid_argument(std::string("KdlDynamics: ") + what + " has size " +
                                std::to_string(x.size()) + ", expected " + std::to_string(n_));
  }
}

void KdlDynamics::to_tree_order(const Eigen::VectorXd& x, KDL::JntArray& out) const {
  for (int i = 0; i < n_; ++i) out(static_cast<unsigned>(tree_q_index_[i])) = x[i];
}

Eigen::VectorXd KdlDynamics::from_tree_order(const KDL::JntArray& x) const {
  Eigen::VectorXd out(n_);
  for (int i = 0; i < n_; ++i) out[i] = x(static_cast<unsigned>(tree_q_index_[i]));
  return out;
}

// ---- chain solvers (chain q order is segment order, which is mbgen's q order) -------------

Eigen::MatrixXd KdlDynamics::chain_mass_matrix(const Eigen::VectorXd& q) {
  check_size(q, "q");
  ChainSolvers& s = chain_solvers();
  q_.data = q;
  check(s.dyn_param.JntToMass(q_, H_), s.dyn_param, "ChainDynParam::JntToMass");
  return H_.data;
}

Eigen::VectorXd KdlDynamics::chain_coriolis(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  check_size(q, "q");
  check_size(qd, "q'");
  ChainSolvers& s = chain_solvers();
  q_.data = q;
  qd_.data = qd;
  check(s.dyn_param.JntToCoriolis(q_, qd_, out_), s.dyn_param, "ChainDynParam::JntToCoriolis");
  return out_.data;
}

Eigen::VectorXd KdlDynamics::chain_gravity(const Eigen::VectorXd& q) {
  check_size(q, "q");
  ChainSolvers& s = chain_solvers();
  q_.data = q;
  check(s.dyn_param.JntToGravity(q_, out_), s.dyn_param, "ChainDynParam::JntToGravity");
  return out_.data;
}

Eigen::VectorXd KdlDynamics::chain_bias(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return chain_coriolis(q, qd) + chain_gravity(q);
}

Eigen::VectorXd KdlDynamics::chain_inverse_dynamics(const Eigen::VectorXd& q,
                                                    const Eigen::VectorXd& qd,
                                                    const Eigen::VectorXd& qdd) {
  check_size(q, "q");
  check_size(qd, "q'");
  check_size(qdd, "q''");
  ChainSolvers& s = chain_solvers();
  q_.data = q;
  qd_.data = qd;
  qdd_.data = qdd;
  check(s.id.CartToJnt(q_, qd_, qdd_, s.no_wrenches, out_), s.id, "ChainIdSolver_RNE");
  return out_.data;
}

Eigen::VectorXd KdlDynamics::chain_forward_dynamics(const Eigen::VectorXd& q,
                                                    const Eigen::VectorXd& qd,
                                                    const Eigen::VectorXd& tau) {
  check_size(q, "q");
  check_size(qd, "q'");
  check_size(tau, "tau");
  ChainSolvers& s = chain_solvers();
  q_.data = q;
  qd_.data = qd;
  qdd_.data = tau;  // the torque input; out_ receives q''
  check(s.fd.CartToJnt(q_, qd_, qdd_, s.no_wrenches, out_), s.fd, "ChainFdSolver_RNE");
  return out_.data;
}

// ---- tree solvers ---------------------------------------------------------------------------

Eigen::MatrixXd KdlDynamics::tree_mass_matrix(const Eigen::VectorXd& q) {
  check_size(q, "q");
  TreeSolvers& s = tree_solvers();
  to_tree_order(q, q_);
  qd_.data.setZero();
  Eigen::MatrixXd M(n_, n_);
  for (int j = 0; j < n_; ++j) {
    // Column j is ID(q, 0, e_j) without gravity.
    qdd_.data.setZero();
    qdd_(static_cast<unsigned>(tree_q_index_[j])) = 1.0;
    check(s.id_no_gravity.CartToJnt(q_, qd_, qdd_, s.no_wrenches, out_), s.id_no_gravity,
          "TreeIdSolver_RNE");
    M.col(j) = from_tree_order(out_);
  }
  return M;
}

Eigen::VectorXd KdlDynamics::tree_inverse_dynamics(const Eigen::VectorXd& q,
                                                   const Eigen::VectorXd& qd,
                                                   const Eigen::VectorXd& qdd) {
  check_size(q, "q");
  check_size(qd, "q'");
  check_size(qdd, "q''");
  TreeSolvers& s = tree_solvers();
  to_tree_order(q, q_);
  to_tree_order(qd, qd_);
  to_tree_order(qdd, qdd_);
  check(s.id.CartToJnt(q_, qd_, qdd_, s.no_wrenches, out_), s.id, "TreeIdSolver_RNE");
  return from_tree_order(out_);
}

Eigen::VectorXd KdlDynamics::tree_bias(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return tree_inverse_dynamics(q, qd, Eigen::VectorXd::Zero(n_));
}

Eigen::VectorXd KdlDynamics::tree_gravity(const Eigen::VectorXd& q) {
  return tree_inverse_dynamics(q, Eigen::VectorXd::Zero(n_), Eigen::VectorXd::Zero(n_));
}

Eigen::VectorXd KdlDynamics::tree_forward_dynamics(const Eigen::VectorXd& q,
                                                   const Eigen::VectorXd& qd,
                                                   const Eigen::VectorXd& tau) {
  check_size(tau, "tau");
  const Eigen::MatrixXd M = tree_mass_matrix(q);
  const Eigen::VectorXd rhs = tau - tree_bias(q, qd);
  ldlt_.compute(M);
  if (ldlt_.info() != Eigen::Success) {
    throw std::runtime_error("KdlDynamics: LDLT of the tree mass matrix failed");
  }
  return ldlt_.solve(rhs);
}

// ---- dispatch -------------------------------------------------------------------------------

Eigen::MatrixXd KdlDynamics::mass_matrix(const Eigen::VectorXd& q) {
  return is_chain() ? chain_mass_matrix(q) : tree_mass_matrix(q);
}

Eigen::VectorXd KdlDynamics::bias(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return is_chain() ? chain_bias(q, qd) : tree_bias(q, qd);
}

Eigen::VectorXd KdlDynamics::gravity(const Eigen::VectorXd& q) {
  return is_chain() ? chain_gravity(q) : tree_gravity(q);
}

Eigen::VectorXd KdlDynamics::inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                              const Eigen::VectorXd& qdd) {
  return is_chain() ? chain_inverse_dynamics(q, qd, qdd) : tree_inverse_dynamics(q, qd, qdd);
}

Eigen::VectorXd KdlDynamics::forward_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                              const Eigen::VectorXd& tau) {
  return is_chain() ? chain_forward_dynamics(q, qd, tau) : tree_forward_dynamics(q, qd, tau);
}

}  // namespace mbgen::testing
