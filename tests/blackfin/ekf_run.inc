// The body of an EKF run, included twice by tests/test_ekf_blackfin.cpp's two translation units:
// once as the portable build of the control headers and once with MBGEN_BLACKFIN_DSP, whose
// matrix work goes through the (host) Blackfin DSP library. EKF_RUN names the function.
#include "mbgen/control/ekf.hpp"
#include "mbgen/control/ekf_dense.hpp"
#include "mbgen/dynamics/numeric_model.hpp"

#include <cmath>
#include <vector>

namespace {

// The numeric model in a scalar type T, for a float run of the filter.
template <typename T>
struct ScalarModel {
  const mbgen::NumericModel& model;
  int nv() const { return model.nv(); }
  std::vector<double> in(const T* x, int size) const { return std::vector<double>(x, x + size); }
  static void out(const std::vector<double>& y, T* x) {
    for (std::size_t i = 0; i < y.size(); ++i) x[i] = static_cast<T>(y[i]);
  }
  void forward_dynamics(const T* q, const T* qd, const T* tau, T* qdd) const {
    const int n = nv();
    std::vector<double> a(static_cast<std::size_t>(n));
    model.forward_dynamics(in(q, n).data(), in(qd, n).data(), in(tau, n).data(), a.data());
    out(a, qdd);
  }
  void state_jacobians(const T* q, const T* qd, const T* tau, T* dfdx, T* dfdu) const {
    const int n = nv();
    std::vector<double> A(static_cast<std::size_t>(4 * n * n)), B(static_cast<std::size_t>(2 * n * n));
    model.state_jacobians(in(q, n).data(), in(qd, n).data(), in(tau, n).data(), A.data(), B.data());
    out(A, dfdx);
    out(B, dfdu);
  }
  void dynamics_terms(const T* q, const T* qd, T* M, T* C, T* N) const {
    const int n = nv();
    std::vector<double> Md(static_cast<std::size_t>(n * n)), Cd(Md.size()), Nd(static_cast<std::size_t>(n));
    model.dynamics_terms(in(q, n).data(), in(qd, n).data(), Md.data(), Cd.data(), Nd.data());
    out(Md, M);
    out(Cd, C);
    out(Nd, N);
  }
};

}  // namespace

// Runs `steps` predict/correct cycles of the filter (control::Ekf, or control::DenseEkf if
// `dense`) at sample time h from rest at q0 with a fixed torque and measurements
// y_k = q0 + 0.01 sin(k); returns every state estimate and covariance.
template <typename T, typename Filter>
std::vector<double> run_filter(const mbgen::NumericModel& numeric, int steps, double h) {
  constexpr int kMaxDof = 4;
  const ScalarModel<T> model{numeric};
  const int n = model.nv();
  Filter ekf;
  ekf.init(n);
  std::vector<T> q0(static_cast<std::size_t>(n)), zero(static_cast<std::size_t>(n), T(0)),
      tau(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    q0[static_cast<std::size_t>(i)] = static_cast<T>(0.2 * (i + 1));
    tau[static_cast<std::size_t>(i)] = static_cast<T>(0.05 * (i + 1));
  }
  ekf.reset(q0.data(), zero.data());
  mbgen::control::DynamicsTerms<T, kMaxDof> terms;
  terms.M.resize(n, n);
  terms.C.resize(n, n);
  terms.N.resize(n, 1);
  std::vector<double> trace;
  for (int k = 0; k < steps; ++k) {
    model.dynamics_terms(ekf.q(), ekf.qd(), terms.M.data(), terms.C.data(), terms.N.data());
    ekf.predict(model, tau.data(), terms, static_cast<T>(h));
    for (int i = 0; i < n; ++i)
      y[static_cast<std::size_t>(i)] = q0[static_cast<std::size_t>(i)] + static_cast<T>(0.01 * std::sin(k + i));
    ekf.correct(y.data());
    for (int i = 0; i < 2 * n; ++i) trace.push_back(static_cast<double>(ekf.state()[i]));
    for (int i = 0; i < 2 * n; ++i)
      for (int j = 0; j < 2 * n; ++j) trace.push_back(static_cast<double>(ekf.covariance(i, j)));
  }
  return trace;
}

template <typename T>
std::vector<double> EKF_RUN(const mbgen::NumericModel& numeric, int steps, double h, bool dense) {
  return dense ? run_filter<T, mbgen::control::DenseEkf<T, 4>>(numeric, steps, h)
               : run_filter<T, mbgen::control::Ekf<T, 4>>(numeric, steps, h);
}

template std::vector<double> EKF_RUN<double>(const mbgen::NumericModel&, int, double, bool);
template std::vector<double> EKF_RUN<float>(const mbgen::NumericModel&, int, double, bool);
