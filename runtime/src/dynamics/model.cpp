#include "mbgen/dynamics/model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mbgen {

Model build_model(const ResolvedModel& resolved) {
  Model model;
  const int n = resolved.nv();
  model.nv = n;
  model.name = resolved.name;
  model.gravity = resolved.gravity;
  model.base_acceleration = stack(-resolved.gravity, Vector3::Zero());
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const ResolvedJoint& joint = resolved.joints[static_cast<std::size_t>(i)];
    if (joint.parent < -1 || joint.parent >= i) {
      throw std::invalid_argument("joint " + std::to_string(i) + " (" + joint.name +
                                  "): its parent " + std::to_string(joint.parent) +
                                  " does not come before it");
    }
    if (!(joint.axis.norm() > 0.0)) {
      throw std::invalid_argument("joint " + std::to_string(i) + " (" + joint.name +
                                  "): zero axis");
    }
    const Vector3 axis = joint.axis.normalized();
    model.parent.push_back(joint.parent);
    model.joint_type.push_back(joint.type);
    model.axis.push_back(axis);
    model.point.push_back(joint.point);
    model.S.push_back(joint.type == JointType::Revolute ? revolute_twist(axis, joint.point)
                                                        : prismatic_twist(axis));
    // Body frames coincide with the world at q = 0, so the resolved (world) com and inertia are
    // already the body-frame values.
    model.inertia.push_back(
        SpatialInertia::from_body(joint.body.mass, joint.body.com, joint.body.inertia));
    model.joint_name.push_back(joint.name);
    model.lower_limit.push_back(joint.limits ? (*joint.limits)[0] : -inf);
    model.upper_limit.push_back(joint.limits ? (*joint.limits)[1] : inf);
    model.effort_limit.push_back(joint.effort ? *joint.effort : inf);
    model.depth.push_back(joint.parent < 0 ? 0 : model.depth[static_cast<std::size_t>(joint.parent)] + 1);
  }
  return model;
}

Data::Data(const Model& model) {
  const auto n = static_cast<std::size_t>(model.nv);
  X_parent.resize(n);
  X_world.resize(n);
  V.assign(n, Vector6::Zero());
  A.assign(n, Vector6::Zero());
  F.assign(n, Vector6::Zero());
  dV.assign(n, Vector6::Zero());
  dA.assign(n, Vector6::Zero());
  dF.assign(n, Vector6::Zero());
  V2.assign(n, Vector6::Zero());
  Ic.resize(n);
  const int nv = model.nv;
  tau = Eigen::VectorXd::Zero(nv);
  bias = Eigen::VectorXd::Zero(nv);
  gravity_torque = Eigen::VectorXd::Zero(nv);
  Cv = Eigen::VectorXd::Zero(nv);
  qdd = Eigen::VectorXd::Zero(nv);
  M = Eigen::MatrixXd::Zero(nv, nv);
  C = Eigen::MatrixXd::Zero(nv, nv);
  dtau_dq = Eigen::MatrixXd::Zero(nv, nv);
  dtau_dqd = Eigen::MatrixXd::Zero(nv, nv);
  dfdx = Eigen::MatrixXd::Zero(2 * nv, 2 * nv);
  dfdu = Eigen::MatrixXd::Zero(2 * nv, nv);
  LTDL = Eigen::MatrixXd::Zero(nv, nv);
  work = Eigen::VectorXd::Zero(nv);
}

}  // namespace mbgen
