#include "mbgen/generator/symbolic_dynamics.hpp"

#include "mbgen/spatial/rigid_motion.hpp"

#include <stdexcept>

namespace mbgen::generator {

namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

SVec3 exact(const Eigen::Vector3d& v) {
  SVec3 r;
  for (int i = 0; i < 3; ++i) r[i] = ExpressionBuilder::number(v[i]);
  return r;
}

SVec6 zero6() { return {}; }

}  // namespace

SymbolicDynamics::SymbolicDynamics(const ResolvedModel& model, ExpressionBuilder& builder,
                                   const SVector& inertial_parameters)
    : b_(builder), ops_(builder), n_(model.nv()) {
  if (!inertial_parameters.empty() && inertial_parameters.size() != at(10 * n_))
    throw std::invalid_argument("need 10 inertial parameters per joint");
  for (int i = 0; i < n_; ++i) {
    const ResolvedJoint& joint = model.joints[at(i)];
    if (joint.parent < -1 || joint.parent >= i)
      throw std::invalid_argument("joint parents must come before their children");
    parent_.push_back(joint.parent);
    const bool revolute = joint.type == JointType::Revolute;
    revolute_.push_back(revolute);
    const Eigen::Vector3d axis = joint.axis.normalized();
    axis_.push_back(exact(axis));
    // Body frame: origin at the joint point, world axes at q = 0. The joint twist is then
    // [0; w] or [w; 0] and the offset from the parent's frame is a constant.
    const Eigen::Vector3d parent_origin =
        joint.parent < 0 ? Eigen::Vector3d::Zero() : model.joints[at(joint.parent)].point;
    offset_.push_back(exact(joint.point - parent_origin));
    S_.push_back(revolute ? SVec6{SVec3{}, exact(axis)} : SVec6{exact(axis), SVec3{}});
    SInertia I;
    if (inertial_parameters.empty()) {
      const SpatialInertia numeric = SpatialInertia::from_body(
          joint.body.mass, joint.body.com - joint.point, joint.body.inertia);
      I.m = ExpressionBuilder::number(numeric.m);
      I.h = exact(numeric.h);
      for (int r = 0; r < 3; ++r)
        for (int c = r; c < 3; ++c)
          I.Ibar(r, c) = I.Ibar(c, r) = ExpressionBuilder::number(numeric.Ibar(r, c));
    } else {
      const ex* p = &inertial_parameters[at(10 * i)];
      I.m = p[0];
      I.h = SVec3{{p[1], p[2], p[3]}};
      I.Ibar(0, 0) = p[4];
      I.Ibar(0, 1) = I.Ibar(1, 0) = p[5];
      I.Ibar(0, 2) = I.Ibar(2, 0) = p[6];
      I.Ibar(1, 1) = p[7];
      I.Ibar(1, 2) = I.Ibar(2, 1) = p[8];
      I.Ibar(2, 2) = p[9];
    }
    inertia_.push_back(I);
  }
  gravity_ = exact(model.gravity);
  base_acceleration_.top = SVec3{{-gravity_[0], -gravity_[1], -gravity_[2]}};
  X_parent_.resize(at(n_));
  X_world_.resize(at(n_));
  V_.resize(at(n_));
  A_.resize(at(n_));
  F_.resize(at(n_));
}

void SymbolicDynamics::set_configuration(const SVector& q) {
  for (int i = 0; i < n_; ++i) {
    SMotion X;
    const SVec3& a = axis_[at(i)];
    if (revolute_[at(i)]) {
      // Rodrigues: R = c I + s a^ + (1 - c) a a^T about the axis through the frame origin.
      const ex s = b_.sin(q[at(i)]), c = b_.cos(q[at(i)]);
      const ex W[3][3] = {{0, -a[2], a[1]}, {a[2], 0, -a[0]}, {-a[1], a[0], 0}};
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
          X.R(r, k) = b_.intern((r == k ? c : ex(0)) + s * W[r][k] + (1 - c) * a[r] * a[k]);
      X.p = offset_[at(i)];
    } else {
      X.p = ops_.add(offset_[at(i)], ops_.scale(a, q[at(i)]));
    }
    X_parent_[at(i)] = X;
    const int p = parent_[at(i)];
    X_world_[at(i)] = p < 0 ? X : ops_.compose(X_world_[at(p)], X);
  }
}

SVector SymbolicDynamics::inverse_dynamics(const SVector& qd, const SVector& qdd, bool gravity) {
  SVector tau(at(n_));
  for (int i = 0; i < n_; ++i) {
    const int p = parent_[at(i)];
    const SMotion& X = X_parent_[at(i)];
    const SVec6& S = S_[at(i)];
    const SVec6 V_parent = p < 0 ? zero6() : V_[at(p)];
    const SVec6 A_parent = p < 0 ? (gravity ? base_acceleration_ : zero6()) : A_[at(p)];
    const SVec6 joint_velocity = qd.empty() ? zero6() : ops_.scale(S, qd[at(i)]);
    V_[at(i)] = ops_.add(ops_.twist_to_b(X, V_parent), joint_velocity);
    SVec6 A = ops_.twist_to_b(X, A_parent);
    if (!qdd.empty()) A = ops_.add(A, ops_.scale(S, qdd[at(i)]));
    if (!qd.empty()) A = ops_.add(A, ops_.cross_motion(V_[at(i)], joint_velocity));
    A_[at(i)] = A;
    const SInertia& I = inertia_[at(i)];
    F_[at(i)] = ops_.add(ops_.apply(I, A), ops_.cross_force(V_[at(i)], ops_.apply(I, V_[at(i)])));
  }
  for (int i = n_ - 1; i >= 0; --i) {
    tau[at(i)] = ops_.dot(S_[at(i)], F_[at(i)]);
    const int p = parent_[at(i)];
    if (p >= 0) F_[at(p)] = ops_.add(F_[at(p)], ops_.wrench_to_a(X_parent_[at(i)], F_[at(i)]));
  }
  return tau;
}

SMatrix SymbolicDynamics::mass_matrix() {
  std::vector<SInertia> Ic = inertia_;
  for (int i = n_ - 1; i >= 0; --i) {
    const int p = parent_[at(i)];
    if (p >= 0) Ic[at(p)] = ops_.add(Ic[at(p)], ops_.to_a(Ic[at(i)], X_parent_[at(i)]));
  }
  SMatrix M(at(n_), SVector(at(n_), ex(0)));
  for (int i = n_ - 1; i >= 0; --i) {
    SVec6 F = ops_.apply(Ic[at(i)], S_[at(i)]);
    M[at(i)][at(i)] = ops_.dot(S_[at(i)], F);
    for (int j = i; parent_[at(j)] >= 0;) {
      F = ops_.wrench_to_a(X_parent_[at(j)], F);
      j = parent_[at(j)];
      M[at(i)][at(j)] = M[at(j)][at(i)] = ops_.dot(S_[at(j)], F);
    }
  }
  return M;
}

SVector SymbolicDynamics::tangent(const SVector& qd, int dq_joint, const SVector& dqd,
                                  int dqd_joint) {
  std::vector<SVec6> dV(at(n_)), dA(at(n_)), dF(at(n_));
  for (int i = 0; i < n_; ++i) {
    const int p = parent_[at(i)];
    const SMotion& X = X_parent_[at(i)];
    const SVec6& S = S_[at(i)];
    const ex dqd_i = !dqd.empty() ? dqd[at(i)] : ex(i == dqd_joint ? 1 : 0);
    SVec6 dv = p < 0 ? zero6() : ops_.twist_to_b(X, dV[at(p)]);
    SVec6 da = p < 0 ? zero6() : ops_.twist_to_b(X, dA[at(p)]);
    if (i == dq_joint) {
      const SVec6 A_parent = p < 0 ? base_acceleration_ : A_[at(p)];
      dv = ops_.add(dv, ops_.cross_motion(V_[at(i)], S));
      da = ops_.add(da, ops_.cross_motion(ops_.twist_to_b(X, A_parent), S));
    }
    dv = ops_.add(dv, ops_.scale(S, dqd_i));
    const ex qd_i = qd.empty() ? ex(0) : qd[at(i)];
    da = ops_.add(da, ops_.add(ops_.cross_motion(dv, ops_.scale(S, qd_i)),
                               ops_.cross_motion(V_[at(i)], ops_.scale(S, dqd_i))));
    const SInertia& I = inertia_[at(i)];
    dV[at(i)] = dv;
    dA[at(i)] = da;
    dF[at(i)] = ops_.add(ops_.apply(I, da),
                         ops_.add(ops_.cross_force(dv, ops_.apply(I, V_[at(i)])),
                                  ops_.cross_force(V_[at(i)], ops_.apply(I, dv))));
  }
  SVector out(at(n_));
  for (int i = n_ - 1; i >= 0; --i) {
    out[at(i)] = ops_.dot(S_[at(i)], dF[at(i)]);
    const int p = parent_[at(i)];
    if (p < 0) continue;
    SVec6 f = dF[at(i)];
    if (i == dq_joint) f = ops_.add(f, ops_.cross_force(S_[at(i)], F_[at(i)]));
    dF[at(p)] = ops_.add(dF[at(p)], ops_.wrench_to_a(X_parent_[at(i)], f));
  }
  return out;
}

SMatrix SymbolicDynamics::coriolis_matrix(const SVector& qd) {
  SMatrix C(at(n_), SVector(at(n_)));
  for (int j = 0; j < n_; ++j) {
    const SVector column = tangent(qd, -1, {}, j);
    for (int i = 0; i < n_; ++i) C[at(i)][at(j)] = b_.intern(column[at(i)] / 2);
  }
  return C;
}

SVector SymbolicDynamics::coriolis_times(const SVector& qd, const SVector& v) {
  SVector Cv = tangent(qd, -1, v, -1);
  for (ex& e : Cv) e = b_.intern(e / 2);
  return Cv;
}

void SymbolicDynamics::inverse_dynamics_derivatives(const SVector& qd, const SVector& qdd,
                                                    SMatrix& dtau_dq, SMatrix& dtau_dqd) {
  inverse_dynamics(qd, qdd, true);
  dtau_dq.assign(at(n_), SVector(at(n_)));
  dtau_dqd.assign(at(n_), SVector(at(n_)));
  for (int j = 0; j < n_; ++j) {
    const SVector dq = tangent(qd, j, {}, -1);
    const SVector dqd = tangent(qd, -1, {}, j);
    for (int i = 0; i < n_; ++i) {
      dtau_dq[at(i)][at(j)] = dq[at(i)];
      dtau_dqd[at(i)][at(j)] = dqd[at(i)];
    }
  }
}

SymbolicDynamics::Factor SymbolicDynamics::factor(const SMatrix& M) {
  // Featherstone, RBDA table 6.3, on the tree's sparsity pattern.
  Factor f{M};
  SMatrix& H = f.L;
  for (int k = n_ - 1; k >= 0; --k) {
    const ex inverse = b_.intern(1 / H[at(k)][at(k)]);
    for (int i = parent_[at(k)]; i >= 0; i = parent_[at(i)]) {
      const ex a = b_.intern(H[at(k)][at(i)] * inverse);
      for (int j = i; j >= 0; j = parent_[at(j)])
        H[at(i)][at(j)] = b_.intern(H[at(i)][at(j)] - a * H[at(k)][at(j)]);
      H[at(k)][at(i)] = a;
    }
    H[at(k)][at(k)] = inverse;
  }
  return f;
}

SVector SymbolicDynamics::solve(const Factor& f, const SVector& b) {
  const SMatrix& H = f.L;
  SVector x = b;
  for (int i = n_ - 1; i >= 0; --i)
    for (int j = parent_[at(i)]; j >= 0; j = parent_[at(j)])
      x[at(j)] = b_.intern(x[at(j)] - H[at(i)][at(j)] * x[at(i)]);
  for (int i = 0; i < n_; ++i) x[at(i)] = b_.intern(x[at(i)] * H[at(i)][at(i)]);
  for (int i = 0; i < n_; ++i)
    for (int j = parent_[at(i)]; j >= 0; j = parent_[at(j)])
      x[at(i)] = b_.intern(x[at(i)] - H[at(i)][at(j)] * x[at(j)]);
  return x;
}

ex SymbolicDynamics::kinetic_energy(const SVector& qd) {
  ex energy = 0;
  for (int i = 0; i < n_; ++i) {
    const int p = parent_[at(i)];
    const SVec6 V_parent = p < 0 ? zero6() : V_[at(p)];
    V_[at(i)] = ops_.add(ops_.twist_to_b(X_parent_[at(i)], V_parent), ops_.scale(S_[at(i)], qd[at(i)]));
    energy = b_.intern(energy + ops_.dot(V_[at(i)], ops_.apply(inertia_[at(i)], V_[at(i)])) / 2);
  }
  return energy;
}

ex SymbolicDynamics::potential_energy() {
  // -sum_i g . (m_i c_i(q)) = -sum_i g . (R_i h_i + m_i p_i), valid for massless bodies too.
  ex energy = 0;
  for (int i = 0; i < n_; ++i) {
    const SMotion& X = X_world_[at(i)];
    const SInertia& I = inertia_[at(i)];
    const SVec3 first_moment = ops_.add(ops_.mul(X.R, I.h), ops_.scale(X.p, I.m));
    energy = b_.intern(energy - ops_.dot(gravity_, first_moment));
  }
  return energy;
}

}  // namespace mbgen::generator
