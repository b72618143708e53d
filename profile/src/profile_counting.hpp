// Private to profile.cpp and profile_blackfin.cpp: the control code run on CountingScalar. The
// two files build the control headers with different matrix layers (portable loops, or the
// Blackfin DSP library), so this header names no control type in its declarations; the counting
// itself is a template each file instantiates after including its control headers.
#pragma once

#include "mbgen/profile/op_counting.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <memory>
#include <stdexcept>
#include <vector>

namespace mbgen::profile {

/// The controller as profiled: sizes, gains and the samples at which it is counted and timed.
struct ControlSetup {
  int n = 0;
  int strategy = 0;                 // control::StrategyKind
  int estimator = 0;                // control::EstimatorKind
  double h = 1e-3;
  std::vector<double> Kp, Kd, Ki;   // n x n row-major
  std::vector<double> K, u_s;       // local stabilization: n x 2n, n
  std::vector<double> Q, P0, R;     // the EKF's covariances: 2n x 2n, 2n x 2n, n x n
  std::vector<int> coupling;        // the EKF's components (control::Ekf::set_coupling)
  // Per sample: desired q, qd, qdd and measured y. The last sample is the profiled one.
  std::vector<std::vector<double>> q_d, qd_d, qdd_d, y;
};

/// One filter's counts: a prediction, a correction and a whole control step with that filter.
struct FilterCounts {
  OperationTally predict, correct, control_step;
};

struct ControlCounts {
  FilterCounts ekf;     // control::Ekf (control/ekf.hpp)
  FilterCounts dense;   // control::DenseEkf (control/ekf_dense.hpp), the first version
};

/// Counts, for each filter, one EKF prediction, one correction and one whole control step at
/// the setup's last sample, after stepping through the samples before it; portable matrix layer.
ControlCounts count_control_portable(const ResolvedModel& model, const FunctionCosts& costs,
                                     const ControlSetup& setup);
/// The same with the control headers built for the Blackfin DSP library (MBGEN_BLACKFIN_DSP),
/// the library's routines counted by their arithmetic as mbgen's host implementation does it.
ControlCounts count_control_blackfin(const ResolvedModel& model, const FunctionCosts& costs,
                                     const ControlSetup& setup);

}  // namespace mbgen::profile

#if defined(MBGEN_CONTROL_BACKEND)
#include "mbgen/control/ekf_dense.hpp"
#include "mbgen/dynamics/numeric_model.hpp"

namespace mbgen::profile {
namespace {   // each including file has its own instance (its own control backend)

template <typename T>
std::vector<T> converted(const std::vector<double>& v) {
  return std::vector<T>(v.begin(), v.end());
}

// The setup's covariances on either filter (as sim::configure_filter, without Eigen).
template <typename T, int MaxDof>
bool configure_profiled_filter(control::Ekf<T, MaxDof>& f, const ControlSetup& s) {
  return f.set_coupling(s.coupling.data()) && f.set_process_noise(converted<T>(s.Q).data()) &&
         f.set_initial_covariance(converted<T>(s.P0).data()) &&
         f.set_measurement_noise(converted<T>(s.R).data());
}
template <typename T, int MaxDof>
bool configure_profiled_filter(control::DenseEkf<T, MaxDof>& f, const ControlSetup& s) {
  f.set_process_noise(converted<T>(s.Q).data());
  f.set_initial_covariance(converted<T>(s.P0).data());
  f.set_measurement_noise(converted<T>(s.R).data());
  return true;
}

/// Sets up a control::Control on `model` from the setup (gains and the EKF's covariances
/// copied in, no limits).
template <int MaxDof, typename ControlType, typename Model>
void setup_control(ControlType& c, const Model& model, const ControlSetup& s) {
  using T = typename ControlType::Scalar;
  if (!c.init(model, static_cast<control::StrategyKind>(s.strategy),
              static_cast<control::EstimatorKind>(s.estimator), T(s.h)) ||
      !configure_profiled_filter(c.ekf(), s))
    throw std::runtime_error("profile: the controller cannot be set up for this model");
  control::Gains<T, MaxDof>& g = c.strategy().gains();
  for (int i = 0; i < s.n * s.n; ++i) {
    g.Kp[i] = s.Kp[static_cast<std::size_t>(i)];
    g.Kd[i] = s.Kd[static_cast<std::size_t>(i)];
    g.Ki[i] = s.Ki[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < 2 * s.n * s.n; ++i) g.K[i] = s.K[static_cast<std::size_t>(i)];
  for (int i = 0; i < s.n; ++i) g.u_s[i] = s.u_s[static_cast<std::size_t>(i)];
}

/// Sample k of the setup as arrays of T.
template <typename T>
struct SampleArrays {
  std::vector<T> q_d, qd_d, qdd_d, y;
  SampleArrays(const ControlSetup& s, std::size_t k)
      : q_d(s.q_d[k].begin(), s.q_d[k].end()), qd_d(s.qd_d[k].begin(), s.qd_d[k].end()),
        qdd_d(s.qdd_d[k].begin(), s.qdd_d[k].end()), y(s.y[k].begin(), s.y[k].end()) {}
};

template <int MaxDof, typename Filter>
FilterCounts count_filter(const ResolvedModel& model, const FunctionCosts& costs,
                          const ControlSetup& s) {
  using Counting = CountingModel<NumericModel>;
  using ControlType = control::Control<Counting, MaxDof, CountingScalar, Filter>;
  const NumericModel numeric(model);
  const Counting counting(numeric, s.n, costs);
  auto c = std::make_unique<ControlType>();
  setup_control<MaxDof>(*c, counting, s);
  std::vector<CountingScalar> tau(static_cast<std::size_t>(s.n));
  const std::size_t last = s.y.size() - 1;
  for (std::size_t k = 0; k < last; ++k) {
    SampleArrays<CountingScalar> a(s, k);
    c->step(a.q_d.data(), a.qd_d.data(), a.qdd_d.data(), a.y.data(), tau.data());
  }
  SampleArrays<CountingScalar> a(s, last);
  FilterCounts out;
  {
    auto copy = std::make_unique<ControlType>(*c);
    out.control_step = count_operations([&] {
      copy->step(a.q_d.data(), a.qd_d.data(), a.qdd_d.data(), a.y.data(), tau.data());
    });
  }
  if (s.estimator == control::kEkfEstimator) {
    // The very calls the step makes (control.hpp): predict with the last torque and terms.
    auto copy = std::make_unique<ControlType>(*c);
    out.predict = count_operations([&] {
      copy->ekf().predict(counting, copy->tau(), copy->terms(), CountingScalar(s.h));
    });
    out.correct = count_operations([&] { copy->ekf().correct(a.y.data()); });
  }
  return out;
}

template <int MaxDof>
ControlCounts count_control_impl(const ResolvedModel& model, const FunctionCosts& costs,
                                 const ControlSetup& s) {
  ControlCounts out;
  out.ekf = count_filter<MaxDof, control::Ekf<CountingScalar, MaxDof>>(model, costs, s);
  out.dense = count_filter<MaxDof, control::DenseEkf<CountingScalar, MaxDof>>(model, costs, s);
  return out;
}

}  // namespace
}  // namespace mbgen::profile
#endif
