// The reference engine: Chen & Yang's matrix form with dense block matrices, written to mirror
// the equations in chen_yang.hpp rather than to be fast.
#include "mbgen/dynamics/chen_yang.hpp"

#include "mbgen/spatial/spatial.hpp"

#include <Eigen/Cholesky>

namespace mbgen {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// (f x*bar) u = u x* f = -ad_u^T f for a wrench f = [f; n]: [[0, -f^], [-f^, -n^]].
Matrix6 force_cross_bar(const Vector6& f) {
  Matrix6 B = Matrix6::Zero();
  B.block<3, 3>(0, 3) = -hat(f.head<3>());
  B.block<3, 3>(3, 0) = -hat(f.head<3>());
  B.block<3, 3>(3, 3) = -hat(f.tail<3>());
  return B;
}

Vector6 joint_twist(const ResolvedJoint& joint) {
  const Vector3 axis = joint.axis.normalized();
  return joint.type == JointType::Revolute ? revolute_twist(axis, joint.point)
                                           : prismatic_twist(axis);
}

}  // namespace

ChenYangModel::ChenYangModel(const ResolvedModel& model) : n_(model.nv()), model_(model) {}

ChenYangTerms ChenYangModel::evaluate(const VectorXd& q, const VectorXd& qd) const {
  const int n = n_;
  const auto blk = [](int i) { return 6 * i; };

  // S: joint twists on the block diagonal. X_i = Ad_{H_i^-1} with H_i = exp(s_i^ q_i), the pose
  // of body i's frame in its parent's (frames coincide with the world at q = 0).
  MatrixXd S = MatrixXd::Zero(6 * n, n);
  std::vector<Matrix6> X(static_cast<std::size_t>(n));
  MatrixXd Mbody = MatrixXd::Zero(6 * n, 6 * n);
  for (int i = 0; i < n; ++i) {
    const ResolvedJoint& joint = model_.joints[static_cast<std::size_t>(i)];
    const Vector6 s = joint_twist(joint);
    S.block<6, 1>(blk(i), i) = s;
    X[static_cast<std::size_t>(i)] = Ad_inv(exp_se3(s, q[i]));
    Mbody.block<6, 6>(blk(i), blk(i)) =
        spatial_inertia(joint.body.mass, joint.body.com, joint.body.inertia);
  }

  // T = (I - G)^-1: block (i, j) is the twist transform from body j to body i when j is i or an
  // ancestor of i, zero otherwise. T_H0 maps the base (world) into every body.
  MatrixXd T = MatrixXd::Zero(6 * n, 6 * n);
  MatrixXd T_H0 = MatrixXd::Zero(6 * n, 6);
  for (int i = 0; i < n; ++i) {
    const int p = model_.joints[static_cast<std::size_t>(i)].parent;
    const Matrix6& Xi = X[static_cast<std::size_t>(i)];
    T.block<6, 6>(blk(i), blk(i)) = Matrix6::Identity();
    if (p < 0) {
      T_H0.block<6, 6>(blk(i), 0) = Xi;
    } else {
      T.block(blk(i), 0, 6, 6 * n) = Xi * T.block(blk(p), 0, 6, 6 * n);
      T.block<6, 6>(blk(i), blk(i)) = Matrix6::Identity();
      T_H0.block<6, 6>(blk(i), 0) = Xi * T_H0.block<6, 6>(blk(p), 0);
    }
  }

  const VectorXd V = T * S * qd;
  MatrixXd A1 = MatrixXd::Zero(6 * n, 6 * n);   // diag(-ad_{s_i q'_i})
  MatrixXd A2 = MatrixXd::Zero(6 * n, 6 * n);   // diag(-ad_{V_i}^T)
  MatrixXd B = MatrixXd::Zero(6 * n, 6 * n);    // Niemeyer-Slotine body terms
  for (int i = 0; i < n; ++i) {
    const Vector6 s = S.block<6, 1>(blk(i), i);
    const Vector6 Vi = V.segment<6>(blk(i));
    const Matrix6 Mi = Mbody.block<6, 6>(blk(i), blk(i));
    A1.block<6, 6>(blk(i), blk(i)) = -ad(s * qd[i]);
    A2.block<6, 6>(blk(i), blk(i)) = -ad(Vi).transpose();
    B.block<6, 6>(blk(i), blk(i)) =
        0.5 * (Mi * ad(Vi) - ad(Vi).transpose() * Mi + force_cross_bar(Mi * Vi));
  }

  Vector6 base_acceleration;
  base_acceleration << -model_.gravity, Vector3::Zero();

  const MatrixXd TS = T * S;
  const MatrixXd TA1TS = T * A1 * TS;   // the time derivative of the body Jacobians T S
  ChenYangTerms terms;
  terms.M = TS.transpose() * Mbody * TS;
  terms.C = TS.transpose() * (Mbody * TA1TS + B * TS);
  terms.C_chen_yang = TS.transpose() * (Mbody * TA1TS + A2 * Mbody * TS);
  terms.N = TS.transpose() * Mbody * T_H0 * base_acceleration;   // no external wrenches F^e
  terms.bias = terms.C * qd + terms.N;
  return terms;
}

VectorXd ChenYangModel::inverse_dynamics(const VectorXd& q, const VectorXd& qd,
                                         const VectorXd& qdd) const {
  const ChenYangTerms terms = evaluate(q, qd);
  return terms.M * qdd + terms.bias;
}

VectorXd ChenYangModel::forward_dynamics(const VectorXd& q, const VectorXd& qd,
                                         const VectorXd& tau) const {
  const ChenYangTerms terms = evaluate(q, qd);
  return terms.M.llt().solve(tau - terms.bias);
}

}  // namespace mbgen
