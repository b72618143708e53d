#include "mbgen/dynamics/model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mbgen {

std::vector<tree::JointSpec> tree_joint_specs(const ResolvedModel& resolved) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<tree::JointSpec> specs;
  for (const ResolvedJoint& joint : resolved.joints) {
    tree::JointSpec s{};
    s.parent = joint.parent;
    s.type = joint.type == JointType::Revolute ? tree::kRevolute : tree::kPrismatic;
    const Eigen::Matrix3d& I = joint.body.inertia;
    for (int k = 0; k < 3; ++k) {
      s.axis[k] = joint.axis[k];
      s.point[k] = joint.point[k];
      s.com[k] = joint.body.com[k];
    }
    s.mass = joint.body.mass;
    const double inertia[6] = {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)};
    for (int k = 0; k < 6; ++k) s.inertia[k] = inertia[k];
    s.lower = joint.limits ? (*joint.limits)[0] : -inf;
    s.upper = joint.limits ? (*joint.limits)[1] : inf;
    s.effort = joint.effort ? *joint.effort : inf;
    specs.push_back(s);
  }
  return specs;
}

Model build_model(const ResolvedModel& resolved) {
  const std::vector<tree::JointSpec> specs = tree_joint_specs(resolved);
  const double gravity[3] = {resolved.gravity.x(), resolved.gravity.y(), resolved.gravity.z()};
  auto tree_model = std::make_shared<TreeModel>();
  const tree::BuildStatus status =
      tree::build_model(specs.data(), static_cast<int>(specs.size()), gravity, *tree_model);
  if (status.error != tree::kOk) {
    std::string where = "model " + resolved.name;
    if (status.joint >= 0) {
      const ResolvedJoint& joint = resolved.joints[static_cast<std::size_t>(status.joint)];
      where = "joint " + std::to_string(status.joint) + " (" + joint.name + ")";
    }
    std::string detail = tree::build_error_text(status.error);
    if (status.error == tree::kTooManyJoints) {
      detail = std::to_string(specs.size()) + " joints, more than the numeric runtime's " +
               std::to_string(kNumericCapacity);
    } else if (status.error == tree::kParentNotBefore) {
      detail = "its parent " + std::to_string(specs[static_cast<std::size_t>(status.joint)].parent) +
               " does not come before it";
    }
    throw std::invalid_argument(where + ": " + detail);
  }
  Model model;
  model.nv = resolved.nv();
  model.name = resolved.name;
  for (const ResolvedJoint& joint : resolved.joints) model.joint_name.push_back(joint.name);
  model.tree = std::move(tree_model);
  return model;
}

Data::Data(const Model& model) : ws(std::make_unique<TreeWorkspace>()) {
  const int n = model.nv;
  tau = Eigen::VectorXd::Zero(n);
  bias = Eigen::VectorXd::Zero(n);
  gravity_torque = Eigen::VectorXd::Zero(n);
  Cv = Eigen::VectorXd::Zero(n);
  qdd = Eigen::VectorXd::Zero(n);
  M = RowMatrix::Zero(n, n);
  C = RowMatrix::Zero(n, n);
  dtau_dq = RowMatrix::Zero(n, n);
  dtau_dqd = RowMatrix::Zero(n, n);
  dfdx = RowMatrix::Zero(2 * n, 2 * n);
  dfdu = RowMatrix::Zero(2 * n, n);
}

Data::Data(const Data& other)
    : ws(std::make_unique<TreeWorkspace>(*other.ws)), tau(other.tau), bias(other.bias),
      gravity_torque(other.gravity_torque), Cv(other.Cv), qdd(other.qdd), M(other.M),
      C(other.C), dtau_dq(other.dtau_dq), dtau_dqd(other.dtau_dqd), dfdx(other.dfdx),
      dfdu(other.dfdu) {}

Data& Data::operator=(const Data& other) {
  if (this != &other) {
    Data copy(other);
    std::swap(ws, copy.ws);
    tau.swap(copy.tau);
    bias.swap(copy.bias);
    gravity_torque.swap(copy.gravity_torque);
    Cv.swap(copy.Cv);
    qdd.swap(copy.qdd);
    M.swap(copy.M);
    C.swap(copy.C);
    dtau_dq.swap(copy.dtau_dq);
    dtau_dqd.swap(copy.dtau_dqd);
    dfdx.swap(copy.dfdx);
    dfdu.swap(copy.dfdu);
  }
  return *this;
}

}  // namespace mbgen
