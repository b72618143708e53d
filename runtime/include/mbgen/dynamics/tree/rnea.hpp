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

// What an RNEA sweep includes: the same code gives inverse dynamics, the bias and gravity.
template <typename S>
struct RneaInputs {
  const S* qd;    // null: q' = 0
  const S* qdd;   // null: q'' = 0
  Motion<S> base;
};

struct RneaForwardStep {
  template <int K, typename S, int C>
  static void run(const Model<S, C>& model, Workspace<S, C>& ws, const RneaInputs<S>& in,
                  const int& i) {
    const int p = model.parent[i];
    Motion<S> a = to_child<K>(model, ws, i, p < 0 ? in.base : ws.a[p]);
    if (in.qdd) a = plus_joint<K>(model, i, a, in.qdd[i]);
    Motion<S> v = zero_motion<S>();
    if (in.qd) {
      if (p >= 0) v = to_child<K>(model, ws, i, ws.v[p]);
      v = plus_joint<K>(model, i, v, in.qd[i]);
      a = a + cross_joint<K>(model, i, v, in.qd[i]);
    }
    ws.v[i] = v;
    ws.a[i] = a;
    ws.f[i] = body_force(model.body[i], v, a);
  }
};

struct RneaBackwardStep {
  template <int K, typename S, int C>
  static void run(const Model<S, C>& model, Workspace<S, C>& ws, S* const& tau, const int& i) {
    tau[i] = joint_force<K>(model, i, ws.f[i]);
    const int p = model.parent[i];
    if (p >= 0) ws.f[p] += to_parent<K>(model, ws, i, ws.f[i]);
  }
};

// tau_i = S_i^T f_i from the leaves in, each body's force added to its parent's.
template <typename S, int C>
void rnea_backward(const Model<S, C>& model, Workspace<S, C>& ws, S* tau) {
  for (int i = model.n - 1; i >= 0; --i)
    by_axis<RneaBackwardStep>(model.axis[i], model, ws, tau, i);
}

}  // namespace detail

/// After joint_transforms: tau = M q'' + C q' + N with q' = 0 if qd is null, q'' = 0 if qdd is
/// null, and N = 0 unless `gravity`.
template <typename S, int C>
void rnea(const Model<S, C>& model, Workspace<S, C>& ws, const S* qd, const S* qdd, bool gravity,
          S* tau) {
  const detail::RneaInputs<S> in = {qd, qdd, detail::base_acceleration(model, gravity)};
  for (int i = 0; i < model.n; ++i)
    by_axis<detail::RneaForwardStep>(model.axis[i], model, ws, in, i);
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

namespace detail {

struct CoriolisTimesStep {
  template <int K, typename S, int C>
  static void run(const Model<S, C>& model, Workspace<S, C>& ws, const S* const& qd,
                  const S* const& v, const int& i) {
    const int p = model.parent[i];
    Motion<S> V = zero_motion<S>(), W = zero_motion<S>(), dA = zero_motion<S>();
    if (p >= 0) {
      V = to_child<K>(model, ws, i, ws.v[p]);
      W = to_child<K>(model, ws, i, ws.v2[p]);
      dA = to_child<K>(model, ws, i, ws.a[p]);
    }
    V = plus_joint<K>(model, i, V, qd[i]);
    W = plus_joint<K>(model, i, W, v[i]);
    dA = dA + cross_joint<K>(model, i, W, qd[i]) + cross_joint<K>(model, i, V, v[i]);
    ws.v[i] = V;
    ws.v2[i] = W;
    ws.a[i] = dA;
    // I dA + W x* I V + V x* I W: body_force is linear in the acceleration and quadratic in the
    // velocity, so the velocity terms are its polarisation at zero acceleration.
    const BodyInertia<S>& I = model.body[i];
    const Motion<S> zero = zero_motion<S>();
    ws.f[i] = body_force(I, zero, dA) + body_force(I, V + W, zero) - body_force(I, V, zero) -
              body_force(I, W, zero);
  }
};

}  // namespace detail

/// C(q, q') v in one sweep: the velocity terms are the quadratic form Gamma(q', q'), so
/// C v = Gamma(q', v) = 1/2 d/de tau_velocity(q' + e v) (docs/dynamics.md). With V the body
/// velocities of q' and W those of v: dA_i = X_i dA_p + W_i x S_i q'_i + V_i x S_i v_i,
/// dF_i = I_i dA_i + W_i x* I_i V_i + V_i x* I_i W_i.
template <typename S, int C>
void coriolis_times(const Model<S, C>& model, Workspace<S, C>& ws, const S* q, const S* qd,
                    const S* v, S* Cv) {
  joint_transforms(model, ws, q);
  for (int i = 0; i < model.n; ++i)
    by_axis<detail::CoriolisTimesStep>(model.axis[i], model, ws, qd, v, i);
  detail::rnea_backward(model, ws, Cv);
  for (int i = 0; i < model.n; ++i) Cv[i] = S(0.5) * Cv[i];
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_RNEA_HPP
