// The recursive Newton-Euler algorithm in each body's own frame (Featherstone 2008, table 5.1):
// inverse dynamics, the bias C q' + N, gravity N, and the product C(q, q') v by one tangent sweep
// (docs/dynamics.md). O(n). Fills ws.v, ws.a, ws.f (and ws.v2 for coriolis_times). C++11,
// freestanding.
#ifndef MBGEN_DYNAMICS_TREE_RNEA_HPP
#define MBGEN_DYNAMICS_TREE_RNEA_HPP

#include "mbgen/dynamics/tree/kinematics.hpp"

namespace mbgen {
namespace tree {

namespace detail {

// The base's acceleration: -g makes gravity act on every body (Featherstone 2008, 5.3).
template <typename S, int C>
inline Motion<S> base_acceleration(const Model<S, C>& model, bool gravity) {
  return gravity ? motion(zero3<S>(), -model.gravity) : zero_motion<S>();
}

// tau_i = S_i^T f_i from the leaves in, each body's force added to its parent's.
template <typename S, int C>
void rnea_backward(const Model<S, C>& model, Workspace<S, C>& ws, S* tau) {
  for (int i = model.n - 1; i >= 0; --i) {
    tau[i] = joint_force(model, i, ws.f[i]);
    const int p = model.parent[i];
    if (p >= 0) ws.f[p] += to_parent(model, ws, i, ws.f[i]);
  }
}

}  // namespace detail

/// After joint_transforms: tau = M q'' + C q' + N with q' = 0 if qd is null, q'' = 0 if qdd is
/// null, and N = 0 unless `gravity`.
template <typename S, int C>
void rnea(const Model<S, C>& model, Workspace<S, C>& ws, const S* qd, const S* qdd, bool gravity,
          S* tau) {
  const Motion<S> base = detail::base_acceleration(model, gravity);
  for (int i = 0; i < model.n; ++i) {
    const int p = model.parent[i];
    Motion<S> a = to_child(model, ws, i, p < 0 ? base : ws.a[p]);
    if (qdd) a = a + joint_motion(model, i, qdd[i]);
    if (qd) {
      const Motion<S> joint = joint_motion(model, i, qd[i]);
      const Motion<S> v = (p < 0 ? joint : to_child(model, ws, i, ws.v[p]) + joint);
      ws.v[i] = v;
      a = a + cross(v, joint);
      ws.f[i] = body_force(model.body[i], v, a);
    } else {
      ws.v[i] = zero_motion<S>();
      ws.f[i] = body_force(model.body[i], ws.v[i], a);
    }
    ws.a[i] = a;
  }
  detail::rnea_backward(model, ws, tau);
}

/// tau = M(q) q'' + C(q, q') q' + N(q).
template <typename S, int C>
void inverse_dynamics(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, const S* qd,
                      const S* qdd, S* tau) {
  joint_transforms(model, ws, q);
  rnea(model, ws, qd, qdd, true, tau);
}

/// b = C(q, q') q' + N(q).
template <typename S, int C>
void bias(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, const S* qd, S* b) {
  joint_transforms(model, ws, q);
  rnea(model, ws, qd, static_cast<const S*>(0), true, b);
}

/// N(q), the generalized gravity force.
template <typename S, int C>
void gravity(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, S* N) {
  joint_transforms(model, ws, q);
  rnea(model, ws, static_cast<const S*>(0), static_cast<const S*>(0), true, N);
}

/// C(q, q') v in one sweep: the velocity terms are the quadratic form Gamma(q', q'), so
/// C v = Gamma(q', v) = 1/2 d/de tau_velocity(q' + e v) (docs/dynamics.md). With V the body
/// velocities of q' and W those of v: dA_i = X_i dA_p + W_i x S_i q'_i + V_i x S_i v_i,
/// dF_i = I_i dA_i + W_i x* I_i V_i + V_i x* I_i W_i.
template <typename S, int C>
void coriolis_times(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, const S* qd,
                    const S* v, S* Cv) {
  joint_transforms(model, ws, q);
  for (int i = 0; i < model.n; ++i) {
    const int p = model.parent[i];
    const Motion<S> Sqd = joint_motion(model, i, qd[i]), Sv = joint_motion(model, i, v[i]);
    const Motion<S> V = p < 0 ? Sqd : to_child(model, ws, i, ws.v[p]) + Sqd;
    const Motion<S> W = p < 0 ? Sv : to_child(model, ws, i, ws.v2[p]) + Sv;
    Motion<S> dA = cross(W, Sqd) + cross(V, Sv);
    if (p >= 0) dA = dA + to_child(model, ws, i, ws.a[p]);
    ws.v[i] = V;
    ws.v2[i] = W;
    ws.a[i] = dA;
    // I dA + W x* I V + V x* I W, with body_force's centre-of-mass form for the first two
    // terms' symmetric part: body_force(V + W) - body_force(V) - body_force(W) = W x* I V +
    // V x* I W at zero acceleration.
    const BodyInertia<S>& I = model.body[i];
    const Motion<S> zero = zero_motion<S>();
    const Motion<S> VW = V + W;
    ws.f[i] = body_force(I, zero, dA) + body_force(I, VW, zero) - body_force(I, V, zero) -
              body_force(I, W, zero);
  }
  detail::rnea_backward(model, ws, Cv);
  for (int i = 0; i < model.n; ++i) Cv[i] = S(0.5) * Cv[i];
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_RNEA_HPP
