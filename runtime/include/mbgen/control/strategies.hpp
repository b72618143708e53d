// The control strategies of the original study, each a law tau(q_d, qd_d, qdd_d, q, qd) with
// e = q_d - q (docs/control.md has every formula). The laws are free functions over raw arrays,
// so tests can hold each against its formula; Strategy holds the gains and the integral state
// and dispatches. C++11, no heap, no exceptions.
#pragma once

#include "mbgen/control/matrix.hpp"
#include "mbgen/control/model_interface.hpp"
#include "mbgen/control/names.hpp"

namespace mbgen {
namespace control {
inline namespace MBGEN_CONTROL_BACKEND {

// Each strategy once: its enumerator, its name on the command line and in output files, and its
// law. StrategyKind and strategy_names() are both expanded from this list (names.hpp).
#define MBGEN_CONTROL_STRATEGIES(X)                                                          \
  X(kOpenLoop, "open-loop", "tau = M(q_d) qdd_d + C(q_d, qd_d) qd_d + N(q_d)")              \
  X(kPd, "pd", "tau = Kp e + Kd e'")                                                         \
  X(kPdGravity, "pd-gravity", "tau = Kp e + Kd e' + N(q)")                                   \
  X(kAugmentedPd, "augmented-pd", "tau = M(q) qdd_d + C(q, qd) qd_d + N(q) + Kd e' + Kp e") \
  X(kPid, "pid", "tau = Kp e + Ki int(e) dt + Kd e', with anti-windup")                      \
  X(kComputedTorque, "computed-torque",                                                      \
    "tau = M(q) (qdd_d + Kd e' + Kp e) + C(q, qd) qd + N(q)")                                \
  X(kLocal, "local", "tau = u_s - K (x - x_d), x = [q; qd], K from an LQR design at x_s")

enum StrategyKind { MBGEN_CONTROL_STRATEGIES(MBGEN_CONTROL_ENUMERATOR) };

static const int kStrategyCount = 0 MBGEN_CONTROL_STRATEGIES(MBGEN_CONTROL_ENUM_COUNT);

/// One row per strategy, in enum order.
inline const EnumName* strategy_names() {
  static const EnumName table[] = {MBGEN_CONTROL_STRATEGIES(MBGEN_CONTROL_ENUM_NAME)};
  return table;
}
/// "computed-torque" for kComputedTorque; "?" for no strategy.
inline const char* strategy_name(StrategyKind kind) {
  const EnumName* row = find_enum_value(strategy_names(), kStrategyCount, kind);
  return row ? row->name : "?";
}
/// The strategy named `name` (strategy_name's), if there is one.
inline bool parse_strategy(const char* name, StrategyKind* kind) {
  const EnumName* row = find_enum_name(strategy_names(), kStrategyCount, name);
  if (row) *kind = static_cast<StrategyKind>(row->value);
  return row != 0;
}

/// M, C and N at the controller's state (q, qd), evaluated once per control step and shared by
/// the control law and the estimator.
template <typename T, int MaxDof>
struct DynamicsTerms {
  Matrix<T, MaxDof, MaxDof> M, C;
  Matrix<T, MaxDof> N;
};

template <typename T, int MaxDof>
struct Gains {
  Matrix<T, MaxDof, MaxDof> Kp, Kd, Ki;    // n x n; zero blocks give P, PI, PD, I...
  Matrix<T, MaxDof, 2 * MaxDof> K;         // local stabilization: n x 2n
  Matrix<T, MaxDof> u_s;                   // local stabilization: torque at the operating point

  /// Sizes every gain for n joints and zeroes it.
  bool resize(int n) {
    return Kp.resize(n, n) && Kd.resize(n, n) && Ki.resize(n, n) && K.resize(n, 2 * n) &&
           u_s.resize(n, 1);
  }
};

// ---- The laws, over raw arrays of n entries (matrices row-major n x n). --------------------

/// tau = Kp e + Kd e'.
template <typename T>
void pd_law(int n, const T* Kp, const T* Kd, const T* e, const T* ed, T* tau) {
  for (int i = 0; i < n; ++i) {
    T s = 0;
    for (int j = 0; j < n; ++j) s += Kp[i * n + j] * e[j] + Kd[i * n + j] * ed[j];
    tau[i] = s;
  }
}

/// tau = Kp e + Kd e' + N(q).
template <typename T>
void pd_gravity_law(int n, const T* Kp, const T* Kd, const T* e, const T* ed, const T* N,
                    T* tau) {
  pd_law(n, Kp, Kd, e, ed, tau);
  for (int i = 0; i < n; ++i) tau[i] += N[i];
}

/// tau = M(q) qdd_d + C(q, qd) qd_d + N(q) + Kd e' + Kp e.
template <typename T>
void augmented_pd_law(int n, const T* M, const T* C, const T* N, const T* qd_d, const T* qdd_d,
                      const T* Kp, const T* Kd, const T* e, const T* ed, T* tau) {
  pd_law(n, Kp, Kd, e, ed, tau);
  for (int i = 0; i < n; ++i) {
    T s = N[i];
    for (int j = 0; j < n; ++j) s += M[i * n + j] * qdd_d[j] + C[i * n + j] * qd_d[j];
    tau[i] += s;
  }
}

/// tau = Kp e + Ki integral + Kd e'.
template <typename T>
void pid_law(int n, const T* Kp, const T* Ki, const T* Kd, const T* e, const T* integral,
             const T* ed, T* tau) {
  pd_law(n, Kp, Kd, e, ed, tau);
  for (int i = 0; i < n; ++i) {
    T s = 0;
    for (int j = 0; j < n; ++j) s += Ki[i * n + j] * integral[j];
    tau[i] += s;
  }
}

/// Computed torque, feedforward part: M(q) qdd_d + C(q, qd) qd + N(q).
template <typename T>
void computed_torque_feedforward(int n, const T* M, const T* C, const T* N, const T* qd,
                                 const T* qdd_d, T* tau) {
  for (int i = 0; i < n; ++i) {
    T s = N[i];
    for (int j = 0; j < n; ++j) s += M[i * n + j] * qdd_d[j] + C[i * n + j] * qd[j];
    tau[i] = s;
  }
}

/// Computed torque, feedback part: M(q) (Kd e' + Kp e), each entry of the bracket formed once
/// and spread over its column of M (the sums run in the same order as M's rows times it).
template <typename T>
void computed_torque_feedback(int n, const T* M, const T* Kp, const T* Kd, const T* e,
                              const T* ed, T* tau) {
  for (int i = 0; i < n; ++i) tau[i] = 0;
  for (int j = 0; j < n; ++j) {
    T a = 0;   // (Kd e' + Kp e)_j
    for (int k = 0; k < n; ++k) a += Kd[j * n + k] * ed[k] + Kp[j * n + k] * e[k];
    for (int i = 0; i < n; ++i) tau[i] += M[i * n + j] * a;
  }
}

/// Local stabilization: tau = u_s - K (x - x_d) with x = [q; qd], x_d = [q_d; qd_d], K n x 2n.
template <typename T>
void local_law(int n, const T* K, const T* u_s, const T* q, const T* qd, const T* q_d,
               const T* qd_d, T* tau) {
  for (int i = 0; i < n; ++i) {
    T s = u_s[i];
    for (int j = 0; j < n; ++j)
      s -= K[i * 2 * n + j] * (q[j] - q_d[j]) + K[i * 2 * n + n + j] * (qd[j] - qd_d[j]);
    tau[i] = s;
  }
}

// ---- Default gains from the model. -----------------------------------------------------------

/// One joint's gains in acceleration units for bandwidth w and damping z (default_gains scales
/// them by M(q_s) for the laws that output torque; computed torque takes them as they are):
/// computed torque, PD, PD + gravity, augmented PD: kp = w^2, kd = 2 z w, ki = 0; PID: kp = 3 w^2,
/// kd = 3 w, ki = w^3. Open loop and local stabilization: 0.
template <typename T>
void acceleration_gains(StrategyKind kind, T w, T z, T* kp, T* kd, T* ki) {
  *kp = *kd = *ki = T(0);
  if (kind == kOpenLoop || kind == kLocal) return;
  *kp = w * w;
  *kd = 2 * z * w;
  if (kind == kPid) {
    *kp = 3 * w * w;
    *kd = 3 * w;
    *ki = w * w * w;
  }
}

/// Gains from per-joint bandwidths w_j (rad/s) and damping z at the operating point q_s, with
/// (kp_j, kd_j, ki_j) = acceleration_gains(w_j): computed torque Kp = diag(kp_j),
/// Kd = diag(kd_j); the laws that output torque Kp = M(q_s) diag(kp_j) (column j of M(q_s)
/// times kp_j), Kd and Ki alike, so that their torque at q_s is computed torque's feedback
/// M (Kd e' + Kp e). With every w_j = w these are default_gains'. `M_work` holds n x n entries.
template <typename Model, typename T, int MaxDof>
void default_gains_per_joint(const Model& model, StrategyKind kind, const T* q_s, const T* w,
                             T z, Gains<T, MaxDof>& gains, T* M_work) {
  const int n = model.nv();
  // resize refuses n > MaxDof: returning then also tells the compiler the arrays suffice.
  if (!gains.resize(n) || n > MaxDof || kind == kOpenLoop || kind == kLocal) return;
  T kp[MaxDof], kd[MaxDof], ki[MaxDof];
  for (int j = 0; j < n; ++j) acceleration_gains(kind, w[j], z, &kp[j], &kd[j], &ki[j]);
  if (kind == kComputedTorque) {
    for (int i = 0; i < n; ++i) {
      gains.Kp(i, i) = kp[i];
      gains.Kd(i, i) = kd[i];
    }
    return;
  }
  model.mass_matrix(q_s, M_work);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      gains.Kp[i * n + j] = kp[j] * M_work[i * n + j];
      gains.Kd[i * n + j] = kd[j] * M_work[i * n + j];
      gains.Ki[i * n + j] = ki[j] * M_work[i * n + j];
    }
}

/// Gains from a requested closed-loop bandwidth w (rad/s) and damping z, at the operating point
/// q_s (docs/control.md): default_gains_per_joint with w in every joint, that is
/// - computed torque (the error dynamics are e'' + Kd e' + Kp e = 0): Kp = w^2 I, Kd = 2 z w I;
/// - PD, PD + gravity, augmented PD: Kp = w^2 M(q_s), Kd = 2 z w M(q_s), so that the loop
///   M e'' + Kd e' + Kp e = 0 linearised at q_s has the same bandwidth in every joint;
/// - PID: the three poles of M e''' + Kd e'' + Kp e' + Ki e = 0 all at -w:
///   Kp = 3 w^2 M(q_s), Kd = 3 w M(q_s), Ki = w^3 M(q_s).
/// Open loop and local stabilization take no gains here (local: see control_design.hpp).
/// `M_work` must hold n x n entries.
template <typename Model, typename T, int MaxDof>
void default_gains(const Model& model, StrategyKind kind, const T* q_s, T w, T z,
                   Gains<T, MaxDof>& gains, T* M_work) {
  T every[MaxDof];
  for (int j = 0; j < model.nv() && j < MaxDof; ++j) every[j] = w;
  default_gains_per_joint(model, kind, q_s, every, z, gains, M_work);
}

// ---- The strategy object. ----------------------------------------------------------------------

/// What a strategy reads at one control step (arrays of n entries).
template <typename T>
struct ControlInput {
  const T* q_d;
  const T* qd_d;
  const T* qdd_d;
  const T* q;      // measured or estimated
  const T* qd;
  // Anti-windup: joint i's integral must not grow in the direction of freeze_sign[i] (+1 or -1;
  // 0 for no restriction), because that joint is held at a software limit or its actuator
  // saturates in that direction.
  const signed char* freeze_sign;
};

template <typename T, int MaxDof>
class Strategy {
 public:
  Strategy() : kind_(kPd), n_(0), h_(0), anti_windup_(true) {}

  /// n joints, sample time h (s). The gains are sized and zeroed; set them afterwards.
  bool init(StrategyKind kind, int n, T h) {
    if (n < 1 || n > MaxDof) return false;
    kind_ = kind;
    n_ = n;
    h_ = h;
    reset();
    return gains_.resize(n);
  }
  void reset() { integral_.resize(n_, 1); }

  /// A reconfiguration: n joints, joint i the former joint previous_index[i] (its integral
  /// kept) or new (-1: integral 0), with the new model's gains.
  bool reconfigure(int n, const int* previous_index, const Gains<T, MaxDof>& gains) {
    if (n < 1 || n > MaxDof) return false;
    T kept[MaxDof];
    for (int i = 0; i < n; ++i)
      kept[i] = previous_index[i] >= 0 ? integral_[previous_index[i]] : T(0);
    n_ = n;
    integral_.resize(n, 1);
    for (int i = 0; i < n; ++i) integral_[i] = kept[i];
    gains_ = gains;
    return true;
  }

  StrategyKind kind() const { return kind_; }
  int dof() const { return n_; }
  Gains<T, MaxDof>& gains() { return gains_; }
  const Gains<T, MaxDof>& gains() const { return gains_; }
  /// Conditional integration (on by default): PID's integral stops growing while the joint is
  /// held at its software limit or its actuator saturates.
  void set_anti_windup(bool on) { anti_windup_ = on; }
  bool anti_windup() const { return anti_windup_; }
  const T* integral() const { return integral_.data(); }

  /// tau (n entries, before effort limits) from the input and the dynamics terms at (q, qd).
  /// The open-loop law evaluates the model's inverse dynamics at the desired state.
  template <typename Model>
  void compute(const Model& model, const ControlInput<T>& in, const DynamicsTerms<T, MaxDof>& d,
               T* tau) {
    const int n = n_;
    T e[MaxDof] = {}, ed[MaxDof] = {};
    for (int i = 0; i < n; ++i) {
      e[i] = in.q_d[i] - in.q[i];
      ed[i] = in.qd_d[i] - in.qd[i];
    }
    const T* Kp = gains_.Kp.data();
    const T* Kd = gains_.Kd.data();
    switch (kind_) {
      case kOpenLoop:
        model.inverse_dynamics(in.q_d, in.qd_d, in.qdd_d, tau);
        break;
      case kPd:
        pd_law(n, Kp, Kd, e, ed, tau);
        break;
      case kPdGravity:
        pd_gravity_law(n, Kp, Kd, e, ed, d.N.data(), tau);
        break;
      case kAugmentedPd:
        augmented_pd_law(n, d.M.data(), d.C.data(), d.N.data(), in.qd_d, in.qdd_d, Kp, Kd, e, ed,
                         tau);
        break;
      case kPid:
        // Rectangle rule: the integral includes this step's error, unless anti-windup holds it.
        for (int i = 0; i < n; ++i) {
          const T step = e[i] * h_;
          const signed char s = in.freeze_sign ? in.freeze_sign[i] : 0;
          const bool frozen = anti_windup_ && ((s > 0 && step > 0) || (s < 0 && step < 0));
          if (!frozen) integral_[i] += step;
        }
        pid_law(n, Kp, gains_.Ki.data(), Kd, e, integral_.data(), ed, tau);
        break;
      case kComputedTorque: {
        T feedback[MaxDof] = {};
        computed_torque_feedforward(n, d.M.data(), d.C.data(), d.N.data(), in.qd, in.qdd_d, tau);
        computed_torque_feedback(n, d.M.data(), Kp, Kd, e, ed, feedback);
        for (int i = 0; i < n; ++i) tau[i] += feedback[i];
        break;
      }
      case kLocal:
        local_law(n, gains_.K.data(), gains_.u_s.data(), in.q, in.qd, in.q_d, in.qd_d, tau);
        break;
    }
  }

 private:
  StrategyKind kind_;
  int n_;
  T h_;
  bool anti_windup_;
  Gains<T, MaxDof> gains_;
  Matrix<T, MaxDof> integral_;
};

}  // inline namespace MBGEN_CONTROL_BACKEND
}  // namespace control
}  // namespace mbgen
