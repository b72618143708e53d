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
// Templated on the model (NumericModel, a generated model wrapper, CompiledModel, or
// ModelRef<T>, which is any of them behind one type) and the filter (control/ekf.hpp's Ekf;
// control/ekf_dense.hpp's DenseEkf, the first version, for comparison). reconfigure() swaps the
// model at a change of topology without a bump (docs/reconfiguration.md; with the block filter).
// C++11, no heap, no exceptions: this is the code the firmware compiles.
#pragma once

#include "mbgen/control/ekf.hpp"
#include "mbgen/control/matrix.hpp"
#include "mbgen/control/model_interface.hpp"
#include "mbgen/control/model_ref.hpp"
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

namespace control_detail {
// How Control holds its model: a model by pointer (it must outlive the controller), a ModelRef
// by value (it is itself the pointer, so a temporary handle may be passed).
template <typename Model>
struct ModelSlot {
  const Model* model;
  ModelSlot() : model(0) {}
  void set(const Model& m) { model = &m; }
  const Model& get() const { return *model; }
};
template <typename T>
struct ModelSlot<ModelRef<T> > {
  ModelRef<T> model;
  void set(const ModelRef<T>& m) { model = m; }
  const ModelRef<T>& get() const { return model; }
};
}  // namespace control_detail

/// What a reconfiguration brings (Control::reconfigure), for the new model's n joints; every
/// array is read during the call only.
template <typename T, int MaxDof>
struct Reconfiguration {
  const int* previous_index;   // per joint: its index before the event, or -1 for a new joint
  const T* lower;              // software limits and effort limits (HUGE_VAL for none)
  const T* upper;
  const T* effort;
  const Gains<T, MaxDof>* gains;   // the new model's (default_gains at the new operating point)
  // The EKF's (ignored without it): components as Ekf::set_coupling, Q and P0 (2n x 2n), R
  // (n x n, diagonal), all row-major.
  const int* coupling;
  const T* Q;
  const T* P0;
  const T* R;
};

template <typename Model, int MaxDof, typename T = typename Model::Scalar,
          typename Filter = Ekf<T, MaxDof> >
class Control {
 public:
  typedef T Scalar;
  typedef Filter FilterType;

  Control() : n_(0), h_(0), estimator_(kNoEstimator), limit_tolerance_(T(1e-3)),
              first_(true), has_initial_(false), predicted_(false) {}

  /// Binds the model (which must outlive this object), sizes everything for its degrees of
  /// freedom and sets the sample time h (s). Limits default to none; gains to zero. Returns
  /// false if the model has more than MaxDof degrees of freedom or h is not positive.
  bool init(const Model& model, StrategyKind strategy, EstimatorKind estimator, T h) {
    const int n = model.nv();
    if (n < 1 || n > MaxDof || !(h > T(0))) return false;
    model_.set(model);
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
    predicted_ = false;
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
      // terms_ and tau_ are the previous step's; after a reconfiguration the prediction over
      // the last sample was made then, on the model the plant had over it.
      if (!predicted_) ekf_.predict(model_.get(), tau_, terms_, h_);
      predicted_ = false;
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

    model_.get().dynamics_terms(q_, qd_, terms_.M.data(), terms_.C.data(), terms_.N.data());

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
    strategy_.compute(model_.get(), in, terms_, tau_raw_);
    for (int i = 0; i < n; ++i) {
      T u = tau_raw_[i];
      if (u > effort_[i]) u = effort_[i];
      if (u < -effort_[i]) u = -effort_[i];
      tau_[i] = u;
      tau[i] = u;
    }
    first_ = false;
  }

  /// At a change of topology, between two steps (docs/reconfiguration.md): the controller runs
  /// `model` from the next step on, with the change's limits and gains. With the EKF, the
  /// prediction over the last sample is made now on the old model (the plant over that sample),
  /// then the estimate and the covariance block of every persisting joint are carried over
  /// (Ekf::reconfigure), a new joint starting at the measured angle y_i (n entries, the new
  /// joint order), zero velocity and P0. A persisting joint keeps its PID integral, its previous
  /// torque and its anti-windup state; the next step is not a first step. Returns false, and
  /// changes nothing, before the first step, for a size or index out of range, or a covariance
  /// the new components cannot hold.
  bool reconfigure(const Model& model, const Reconfiguration<T, MaxDof>& change, const T* y) {
    const int n = model.nv(), n_old = n_;
    if (first_ || n < 1 || n > MaxDof) return false;
    const int* from = change.previous_index;
    for (int i = 0; i < n; ++i)
      if (from[i] < -1 || from[i] >= n_old) return false;
    const bool ekf = estimator_ == kEkfEstimator;
    if (ekf && !ekf_.accepts(n, from, change.coupling, change.Q, change.P0, change.R))
      return false;
    if (ekf) {
      ekf_.predict(model_.get(), tau_, terms_, h_);
      ekf_.reconfigure(n, from, change.coupling, change.Q, change.P0, change.R, y);
      predicted_ = true;
    }
    strategy_.reconfigure(n, from, *change.gains);
    reindex(n, from, y);
    model_.set(model);
    n_ = n;
    terms_.M.resize(n, n);
    terms_.C.resize(n, n);
    terms_.N.resize(n, 1);
    set_limits(change.lower, change.upper, change.effort);
    return true;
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
  // The per-joint state of reconfigure(): persisting joints keep theirs, new ones start at
  // (y_i, 0) with no previous torque.
  void reindex(int n, const int* from, const T* y) {
    T q[MaxDof], qd[MaxDof], y_prev[MaxDof], tau[MaxDof], tau_raw[MaxDof];
    signed char freeze[MaxDof];
    for (int i = 0; i < n; ++i) {
      const int p = from[i];
      q[i] = p >= 0 ? q_[p] : y[i];
      qd[i] = p >= 0 ? qd_[p] : T(0);
      y_prev[i] = p >= 0 ? y_prev_[p] : y[i];
      tau[i] = p >= 0 ? tau_[p] : T(0);
      tau_raw[i] = p >= 0 ? tau_raw_[p] : T(0);
      freeze[i] = p >= 0 ? freeze_[p] : 0;
    }
    for (int i = 0; i < n; ++i) {
      q_[i] = q[i];
      qd_[i] = qd[i];
      y_prev_[i] = y_prev[i];
      tau_[i] = tau[i];
      tau_raw_[i] = tau_raw[i];
      freeze_[i] = freeze[i];
    }
  }

  control_detail::ModelSlot<Model> model_;
  int n_;
  T h_;
  EstimatorKind estimator_;
  T limit_tolerance_;
  bool first_, has_initial_;
  bool predicted_;   // reconfigure() made the prediction of the coming step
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
