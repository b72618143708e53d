// Counting the floating-point operations that code really executes: CountingScalar wraps a
// double and charges every + - * /, comparison, negation, sqrt, sin and cos to a per-thread
// tally. The controllers and the EKF (runtime/include/mbgen/control) are templates on their
// scalar, so running them on CountingScalar counts what the firmware computes, branch by branch
// (the EKF's products skip zero entries, so counts depend on the state like the firmware's time).
//
// CountingModel puts a double model (NumericModel, CompiledModel) behind the control code's model
// interface in CountingScalar: each call evaluates the double model and charges the generated C
// function's own operation counts (generator::generate's FunctionReport::ops), so a count of the
// control step includes the model functions it calls as the firmware would run them.
//
// The counting follows the generator's printer (c_printer.cpp) where they overlap: a subtraction
// is an add; negation is not an arithmetic operation there and is tallied apart here (`neg`),
// as are comparisons (`compare`), which generated code never makes.
#pragma once

#include "mbgen/generator/c_printer.hpp"
#include "mbgen/generator/emit.hpp"
#include "mbgen/generator/function_registry.hpp"

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace mbgen::profile {

// The generator's types this part reads (operation counts, scalars, generate()).
using namespace mbgen::generator;


/// What a piece of code executed: OpCounts plus what generated code has no use for.
struct OperationTally {
  OpCounts ops;        // add (incl. sub), mul, div, trig (sin, cos), sqrt
  long compare = 0;    // < > <= >= == !=
  long neg = 0;        // unary minus

  OperationTally& operator+=(const OperationTally& o) {
    ops += o.ops;
    compare += o.compare;
    neg += o.neg;
    return *this;
  }
  friend OperationTally operator-(OperationTally a, const OperationTally& b) {
    a.ops.add -= b.ops.add;
    a.ops.mul -= b.ops.mul;
    a.ops.div -= b.ops.div;
    a.ops.trig -= b.ops.trig;
    a.ops.sqrt -= b.ops.sqrt;
    a.compare -= b.compare;
    a.neg -= b.neg;
    return a;
  }
  friend bool operator==(const OperationTally& a, const OperationTally& b) {
    return a.ops.add == b.ops.add && a.ops.mul == b.ops.mul && a.ops.div == b.ops.div &&
           a.ops.trig == b.ops.trig && a.ops.sqrt == b.ops.sqrt && a.compare == b.compare &&
           a.neg == b.neg;
  }
};

/// The running tally of this thread (every CountingScalar operation adds to it).
inline OperationTally& operation_tally() {
  thread_local OperationTally tally;
  return tally;
}

/// The operations that `body` executes on this thread.
template <typename Body>
OperationTally count_operations(Body&& body) {
  const OperationTally before = operation_tally();
  body();
  return operation_tally() - before;
}

/// A double whose arithmetic is counted. Converts implicitly from numbers (so `T(0)`, `2 * x`
/// and `T s = 0` in the control code work) and only explicitly back to double, so that calls
/// such as math_sqrt(x) find the counting overloads below (by argument-dependent lookup) rather
/// than a double one through a conversion.
class CountingScalar {
 public:
  CountingScalar() = default;
  CountingScalar(double value) : value_(value) {}   // NOLINT: implicit by design
  explicit operator double() const { return value_; }
  double value() const { return value_; }

  friend CountingScalar operator+(CountingScalar a, CountingScalar b) {
    ++operation_tally().ops.add;
    return a.value_ + b.value_;
  }
  friend CountingScalar operator-(CountingScalar a, CountingScalar b) {
    ++operation_tally().ops.add;
    return a.value_ - b.value_;
  }
  friend CountingScalar operator*(CountingScalar a, CountingScalar b) {
    ++operation_tally().ops.mul;
    return a.value_ * b.value_;
  }
  friend CountingScalar operator/(CountingScalar a, CountingScalar b) {
    ++operation_tally().ops.div;
    return a.value_ / b.value_;
  }
  friend CountingScalar operator-(CountingScalar a) {
    ++operation_tally().neg;
    return -a.value_;
  }
  friend CountingScalar operator+(CountingScalar a) { return a; }
  CountingScalar& operator+=(CountingScalar b) { return *this = *this + b; }
  CountingScalar& operator-=(CountingScalar b) { return *this = *this - b; }
  CountingScalar& operator*=(CountingScalar b) { return *this = *this * b; }
  CountingScalar& operator/=(CountingScalar b) { return *this = *this / b; }

  friend bool operator<(CountingScalar a, CountingScalar b) { return counted(a.value_ < b.value_); }
  friend bool operator>(CountingScalar a, CountingScalar b) { return counted(a.value_ > b.value_); }
  friend bool operator<=(CountingScalar a, CountingScalar b) {
    return counted(a.value_ <= b.value_);
  }
  friend bool operator>=(CountingScalar a, CountingScalar b) {
    return counted(a.value_ >= b.value_);
  }
  friend bool operator==(CountingScalar a, CountingScalar b) {
    return counted(a.value_ == b.value_);
  }
  friend bool operator!=(CountingScalar a, CountingScalar b) {
    return counted(a.value_ != b.value_);
  }

  // The math the control headers and the trajectories call, found by argument-dependent lookup.
  friend CountingScalar math_sqrt(CountingScalar a) {
    ++operation_tally().ops.sqrt;
    return std::sqrt(a.value_);
  }
  friend CountingScalar sqrt(CountingScalar a) { return math_sqrt(a); }
  friend CountingScalar math_sin(CountingScalar a) {
    ++operation_tally().ops.trig;
    return std::sin(a.value_);
  }
  friend CountingScalar math_cos(CountingScalar a) {
    ++operation_tally().ops.trig;
    return std::cos(a.value_);
  }
  friend CountingScalar sin(CountingScalar a) { return math_sin(a); }
  friend CountingScalar cos(CountingScalar a) { return math_cos(a); }

 private:
  static bool counted(bool result) {
    ++operation_tally().compare;
    return result;
  }
  double value_ = 0.0;
};

/// The operation counts of each generated function, by name ("mass_matrix", ...).
using FunctionCosts = std::map<std::string, OpCounts>;

inline FunctionCosts function_costs(const GeneratedCode& code) {
  FunctionCosts costs;
  for (const FunctionReport& f : code.functions) costs[f.name] = f.ops;
  return costs;
}

/// A double model (NumericModel, CompiledModel, ...) seen through the control code's model
/// interface in CountingScalar. Every call evaluates `inner` in double and charges the generated
/// function of the same name with its operation counts. Host only (it allocates its buffers once).
template <typename Inner>
class CountingModel {
 public:
  typedef CountingScalar Scalar;

  CountingModel(const Inner& inner, int nv, FunctionCosts costs)
      : inner_(&inner), n_(nv), costs_(std::move(costs)) {
    for (auto& b : in_) b.resize(static_cast<std::size_t>(n_));
    for (auto& b : out_) b.resize(static_cast<std::size_t>(4 * n_ * n_));
  }

  int nv() const { return n_; }

  void mass_matrix(const Scalar* q, Scalar* M) const {
    charge(FunctionId::kMassMatrix);
    inner_->mass_matrix(in(0, q), out(0));
    store(0, M, n_ * n_);
  }
  void gravity(const Scalar* q, Scalar* N) const {
    charge(FunctionId::kGravity);
    inner_->gravity(in(0, q), out(0));
    store(0, N, n_);
  }
  void bias(const Scalar* q, const Scalar* qd, Scalar* b) const {
    charge(FunctionId::kBias);
    inner_->bias(in(0, q), in(1, qd), out(0));
    store(0, b, n_);
  }
  void coriolis(const Scalar* q, const Scalar* qd, Scalar* C) const {
    charge(FunctionId::kCoriolis);
    inner_->coriolis(in(0, q), in(1, qd), out(0));
    store(0, C, n_ * n_);
  }
  void coriolis_times(const Scalar* q, const Scalar* qd, const Scalar* v, Scalar* Cv) const {
    charge(FunctionId::kCoriolisTimes);
    inner_->coriolis_times(in(0, q), in(1, qd), in(2, v), out(0));
    store(0, Cv, n_);
  }
  void inverse_dynamics(const Scalar* q, const Scalar* qd, const Scalar* qdd, Scalar* tau) const {
    charge(FunctionId::kInverseDynamics);
    inner_->inverse_dynamics(in(0, q), in(1, qd), in(2, qdd), out(0));
    store(0, tau, n_);
  }
  void inverse_dynamics_derivatives(const Scalar* q, const Scalar* qd, const Scalar* qdd,
                                    Scalar* dtau_dq, Scalar* dtau_dqd) const {
    charge(FunctionId::kInverseDynamicsDerivatives);
    inner_->inverse_dynamics_derivatives(in(0, q), in(1, qd), in(2, qdd), out(0), out(1));
    store(0, dtau_dq, n_ * n_);
    store(1, dtau_dqd, n_ * n_);
  }
  void forward_dynamics(const Scalar* q, const Scalar* qd, const Scalar* tau, Scalar* qdd) const {
    charge(FunctionId::kForwardDynamics);
    inner_->forward_dynamics(in(0, q), in(1, qd), in(2, tau), out(0));
    store(0, qdd, n_);
  }
  void state_jacobians(const Scalar* q, const Scalar* qd, const Scalar* tau, Scalar* dfdx,
                       Scalar* dfdu) const {
    charge(FunctionId::kStateJacobians);
    inner_->state_jacobians(in(0, q), in(1, qd), in(2, tau), out(0), out(1));
    store(0, dfdx, 4 * n_ * n_);
    store(1, dfdu, 2 * n_ * n_);
  }
  void dynamics_terms(const Scalar* q, const Scalar* qd, Scalar* M, Scalar* C, Scalar* N) const {
    charge(FunctionId::kDynamicsTerms);
    inner_->dynamics_terms(in(0, q), in(1, qd), out(0), out(1), out(2));
    store(0, M, n_ * n_);
    store(1, C, n_ * n_);
    store(2, N, n_);
  }

 private:
  void charge(FunctionId function) const {
    const auto found = costs_.find(function_name(function));
    if (found == costs_.end())
      throw std::logic_error(std::string("no operation counts for generated function ") +
                             function_name(function));
    operation_tally().ops += found->second;
  }
  const double* in(int slot, const Scalar* x) const {
    std::vector<double>& b = in_[slot];
    for (int i = 0; i < n_; ++i) b[static_cast<std::size_t>(i)] = x[i].value();
    return b.data();
  }
  double* out(int slot) const { return out_[slot].data(); }
  void store(int slot, Scalar* to, int count) const {
    for (int i = 0; i < count; ++i) to[i] = out_[slot][static_cast<std::size_t>(i)];
  }

  const Inner* inner_;
  int n_;
  FunctionCosts costs_;
  mutable std::vector<double> in_[3], out_[3];
};

}  // namespace mbgen::profile
