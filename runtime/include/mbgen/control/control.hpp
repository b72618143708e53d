// The Control object of the original framework: an estimator and a strategy composed, run once
// per sample. Inputs: the desired q_d, qd_d, qdd_d and the sensor reading y (the n hinge
// angles); output: tau clamped to the actuators' effort. One step:
//
//   1. the state used by the law: the EKF's estimate (predict from the previous estimate with the
//      previous torque, correct with y), or without estimator q = y and qd = the backward
//      difference (y - y_prev) / h (there are no velocity sensors). The first step after
//      reset() starts from the plant's initial state where it is known (set_initial_state: the
//      EKF's estimate is that state, P = P0; without estimator q = y and qd = its velocity),
//      and only where nothing is known from q = y, qd = 0;
//   2. M, C and N at that state, once (the model's dynamics_terms): the law uses them, and the
//      next step's EKF prediction reuses them for its first RK4 stage;
//   3. the law, then the effort clamp; the anti-windup flags for the next step.
//
// Templated on the model (NumericModel, a generated model wrapper, CompiledModel) and the
// filter (control/ekf.hpp's Ekf; control/ekf_dense.hpp's DenseEkf, the first version, for
// comparison). C++11, no heap, no exceptions: this is the code the firmware compiles.
#pragma once

#include "mbgen/control/ekf.hpp"
#include "mbgen/control/matrix.hpp"
#include "mbgen/control/model_interface.hpp"
#include "mbgen/control/names.hpp"
#include "mbgen/control/strategies.hpp"

namespace mbgen {
namespace control {
inline namespace MBGEN_CONTROL_BACKEND {

// Each estimator once, as the strategies (strategies.hpp, names.hpp).
#define MBGEN_CONTROL_ESTIMATORS(X)                                                           \
  X(kNoEstimator, "none", "the measured angles and their backward difference")               \
  X(kEkfEstimator, "ekf", "the extended Kalman filter (ekf.hpp)")

enum EstimatorKind { MBGEN_CONTROL_ESTIMATORS(MBGEN_CONTROL_ENUMERATOR) };

static const int kEstimatorCount = 0 MBGEN_CONTROL_ESTIMATORS(MBGEN_CONTROL_ENUM_COUNT);

/// One row per estimator, in enum order.
inline const EnumName* estimator_names() {
  static const EnumName table[] = {MBGEN_CONTROL_ESTIMATORS(MBGEN_CONTROL_ENUM_NAME)};
  return table;
}
/// "ekf" for kEkfEstimator; "?" for no estimator kind.
inline const char* estimator_name(EstimatorKind kind) {
  const EnumName* row = find_enum_value(estimator_names(), kEstimatorCount, kind);
  return row ? row->name : "?";
}
/// The estimator named `name` (estimator_name's), if there is one.
inline bool parse_estimator(const char* name, EstimatorKind* kind) {
  const EnumName* row = find_enum_name(estimator_names(), kEstimatorCount, name);
  if (row) *kind = static_cast<EstimatorKind>(row->value);
  return row != 0;
}

template <typename Model, int MaxDof, typename T = typename Model::Scalar,
          typename Filter = Ekf<T, MaxDof> >
class Control {
 public:
  typedef T Scalar;
  typedef Filter FilterType;

  Control() : model_(0), n_(0), h_(0), estimator_(kNoEstimator), limit_tolerance_(T(1e-3)),
              first_(true), has_initial_(false) {}

  /// Binds the model (which must outlive this object), sizes everything for its degrees of
  /// freedom and sets the sample time h (s). Limits default to none; gains to zero. Returns
  /// false if the model has more than MaxDof degrees of freedom or h is not positive.
  bool init(const Model& model, StrategyKind strategy, EstimatorKind estimator, T h) {
    const int n = model.nv();
    if (n < 1 || n > MaxDof || !(h > T(0))) return false;
    model_ = &model;
    n_ = n;
    h_ = h;
    estimator_ = estimator;
    has_initial_ = false;
    if (!strategy_.init(strategy, n, h) || !ekf_.init(n)) return false;
    terms_.M.resize(n, n);
    terms_.C.resize(n, n);
    terms_.N.resize(n, 1);
    for (int i = 0; i < n; ++i) {
      lower_[i] = -T(HUGE_VAL);
      upper_[i] = T(HUGE_VAL);
      effort_[i] = T(HUGE_VAL);
      q0_[i] = qd0_[i] = T(0);
    }
    reset();
    return true;
  }

  /// Software position limits and actuator effort limits (n entries each; HUGE_VAL for none).
  void set_limits(const T* lower, const T* upper, const T* effort) {
    for (int i = 0; i < n_; ++i) {
      lower_[i] = lower[i];
      upper_[i] = upper[i];
      effort_[i] = effort[i];
    }
  }
  /// A joint within this distance of a limit (rad or m) counts as held there (anti-windup).
  void set_limit_tolerance(T tolerance) { limit_tolerance_ = tolerance; }

  /// The plant's state at the first step after reset() (n entries each), where it is known (the
  /// simulator's initial state, the firmware's trajectory at t = 0): the first estimate is then
  /// that state instead of (y, 0). Kept across reset(); init() forgets it.
  void set_initial_state(const T* q0, const T* qd0) {
    for (int i = 0; i < n_; ++i) {
      q0_[i] = q0[i];
      qd0_[i] = qd0[i];
    }
    has_initial_ = true;
  }
  bool has_initial_state() const { return has_initial_; }

  /// Forgets the past: the next step is a first step (integral, estimate, difference restart).
  void reset() {
    first_ = true;
    strategy_.reset();
    for (int i = 0; i < n_; ++i) {
      q_[i] = qd_[i] = y_prev_[i] = tau_[i] = tau_raw_[i] = T(0);
      freeze_[i] = 0;
    }
  }

  Strategy<T, MaxDof>& strategy() { return strategy_; }
  const Strategy<T, MaxDof>& strategy() const { return strategy_; }
  Filter& ekf() { return ekf_; }
  const Filter& ekf() const { return ekf_; }
  EstimatorKind estimator() const { return estimator_; }

  /// One control step; tau receives n torques (or forces), clamped to the effort limits.
  void step(const T* q_d, const T* qd_d, const T* qdd_d, const T* y, T* tau) {
    const int n = n_;
    if (first_) {
      const bool ekf = estimator_ == kEkfEstimator;
      for (int i = 0; i < n; ++i) {
        q_[i] = has_initial_ && ekf ? q0_[i] : y[i];
        qd_[i] = has_initial_ ? qd0_[i] : T(0);
      }
      if (ekf) ekf_.reset(q_, qd_);
    } else if (estimator_ == kEkfEstimator) {
      ekf_.predict(*model_, tau_, terms_, h_);   // terms_ and tau_ are the previous step's
      ekf_.correct(y);
      for (int i = 0; i < n; ++i) {
        q_[i] = ekf_.q()[i];
        qd_[i] = ekf_.qd()[i];
      }
    } else {
      for (int i = 0; i < n; ++i) {
        q_[i] = y[i];
        qd_[i] = (y[i] - y_prev_[i]) / h_;
      }
    }
    for (int i = 0; i < n; ++i) y_prev_[i] = y[i];

    model_->dynamics_terms(q_, qd_, terms_.M.data(), terms_.C.data(), terms_.N.data());

    // Anti-windup: which way each joint's integral must not grow this step.
    for (int i = 0; i < n; ++i) {
      signed char s = 0;
      if (q_[i] >= upper_[i] - limit_tolerance_ || tau_raw_[i] > effort_[i]) s = 1;
      if (q_[i] <= lower_[i] + limit_tolerance_ || tau_raw_[i] < -effort_[i]) s = -1;
      freeze_[i] = s;
    }
    ControlInput<T> in;
    in.q_d = q_d;
    in.qd_d = qd_d;
    in.qdd_d = qdd_d;
    in.q = q_;
    in.qd = qd_;
    in.freeze_sign = freeze_;
    strategy_.compute(*model_, in, terms_, tau_raw_);
    for (int i = 0; i < n; ++i) {
      T u = tau_raw_[i];
      if (u > effort_[i]) u = effort_[i];
      if (u < -effort_[i]) u = -effort_[i];
      tau_[i] = u;
      tau[i] = u;
    }
    first_ = false;
  }

  int dof() const { return n_; }
  T sample_time() const { return h_; }
  const T* q() const { return q_; }              // the state the last step's law used
  const T* qd() const { return qd_; }
  const T* tau() const { return tau_; }          // after the effort clamp
  const T* tau_unclamped() const { return tau_raw_; }
  const signed char* freeze_sign() const { return freeze_; }
  const DynamicsTerms<T, MaxDof>& terms() const { return terms_; }

 private:
  const Model* model_;
  int n_;
  T h_;
  EstimatorKind estimator_;
  T limit_tolerance_;
  bool first_, has_initial_;
  Strategy<T, MaxDof> strategy_;
  Filter ekf_;
  DynamicsTerms<T, MaxDof> terms_;
  T lower_[MaxDof], upper_[MaxDof], effort_[MaxDof];
  T q_[MaxDof], qd_[MaxDof], y_prev_[MaxDof], tau_[MaxDof], tau_raw_[MaxDof];
  T q0_[MaxDof], qd0_[MaxDof];   // the plant's initial state, if has_initial_
  signed char freeze_[MaxDof];
};

}  // inline namespace MBGEN_CONTROL_BACKEND
}  // namespace control
}  // namespace mbgen
