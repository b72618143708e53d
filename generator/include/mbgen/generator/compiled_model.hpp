// A generated model compiled into a shared object and loaded into this process, so that any
// topology's generated code can be checked against the numeric runtime (mbgen eval --engine
// generated, and the tests). Compiled objects are cached by the hash of their source.
#pragma once

#include "mbgen/generator/emit.hpp"
#include "mbgen/generator/function_registry.hpp"

#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

namespace mbgen::generator {

struct CompileOptions {
  std::string compiler;      // empty: $CC, else "cc"
  std::string cache_dir;     // empty: $MBGEN_CACHE_DIR, $XDG_CACHE_HOME/mbgen or ~/.cache/mbgen
  std::string optimisation = "-O1";   // quick to compile; the benchmark builds with -O2 itself
};

class CompiledModel {
 public:
  /// Generates (if `code` is null), compiles (unless cached) and loads. Throws std::runtime_error
  /// with the compiler's output when compilation fails.
  static std::shared_ptr<CompiledModel> build(const ResolvedModel& model,
                                              const GenerateOptions& generate_options,
                                              const CompileOptions& compile_options = {});
  ~CompiledModel();
  CompiledModel(const CompiledModel&) = delete;
  CompiledModel& operator=(const CompiledModel&) = delete;

  using Scalar = double;   // the interface's scalar, whatever the generated one

  int nv() const { return n_; }
  generator::Scalar generated_scalar() const { return scalar_; }
  const std::string& library_path() const { return path_; }
  const GeneratedCode& code() const { return code_; }

  // The generated functions (function_registry.hpp), called in double whatever the generated
  // scalar (inputs are rounded to float for a float model). Arrays as in the generated header:
  // matrices row-major. A double model is called directly and allocates nothing; a float model
  // converts through buffers allocated per call (a checking path, not a control loop's).
  void mass_matrix(const double* q, double* M) const { call(FunctionId::kMassMatrix, {q}, {M}); }
  void gravity(const double* q, double* N) const { call(FunctionId::kGravity, {q}, {N}); }
  void bias(const double* q, const double* qd, double* b) const {
    call(FunctionId::kBias, {q, qd}, {b});
  }
  void coriolis(const double* q, const double* qd, double* C) const {
    call(FunctionId::kCoriolis, {q, qd}, {C});
  }
  void coriolis_times(const double* q, const double* qd, const double* v, double* Cv) const {
    call(FunctionId::kCoriolisTimes, {q, qd, v}, {Cv});
  }
  void inverse_dynamics(const double* q, const double* qd, const double* qdd, double* tau) const {
    call(FunctionId::kInverseDynamics, {q, qd, qdd}, {tau});
  }
  void inverse_dynamics_derivatives(const double* q, const double* qd, const double* qdd,
                                    double* dtau_dq, double* dtau_dqd) const {
    call(FunctionId::kInverseDynamicsDerivatives, {q, qd, qdd}, {dtau_dq, dtau_dqd});
  }
  void forward_dynamics(const double* q, const double* qd, const double* tau, double* qdd) const {
    call(FunctionId::kForwardDynamics, {q, qd, tau}, {qdd});
  }
  void state_jacobians(const double* q, const double* qd, const double* tau, double* dfdx,
                       double* dfdu) const {
    call(FunctionId::kStateJacobians, {q, qd, tau}, {dfdx, dfdu});
  }
  void dynamics_terms(const double* q, const double* qd, double* M, double* C, double* N) const {
    call(FunctionId::kDynamicsTerms, {q, qd}, {M, C, N});
  }
  void energy(const double* q, const double* qd, double* kinetic_potential) const {
    call(FunctionId::kEnergy, {q, qd}, {kinetic_potential});
  }

  /// Calls the registry function `function` with its inputs and outputs in registry order
  /// (sizes from the registry). Throws std::logic_error if the counts do not match it.
  void call(FunctionId function, std::initializer_list<const double*> inputs,
            std::initializer_list<double*> outputs) const;
  /// The same with as many inputs and outputs as the registry gives the function.
  void call(FunctionId function, const double* const* inputs, double* const* outputs) const;

  /// The generated C function `<prefix>_<function>` itself (e.g. "mass_matrix"), for callers
  /// that cast it to its C signature and call it without conversion (the benchmark).
  void* symbol(const std::string& function) const;

 private:
  CompiledModel() = default;

  int n_ = 0;
  generator::Scalar scalar_ = generator::Scalar::Double;
  std::string path_;
  std::string prefix_;
  void* handle_ = nullptr;
  void* functions_[kFunctionCount] = {};   // registry order, resolved once at load
  GeneratedCode code_;
};

/// The C source of mbgen's host implementation of the Blackfin DSP library (vector.h,
/// matrix.h and their implementation), written next to generated code compiled on the host.
std::vector<GeneratedFile> blackfin_host_library_files();

}  // namespace mbgen::generator
