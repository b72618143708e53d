// How each function of the registry (function_registry.hpp) is derived, printed, and assembled
// with the templates into the emitted files.
#include "mbgen/generator/emit.hpp"

#include "mbgen/generator/function_registry.hpp"
#include "mbgen/generator/symbolic_dynamics.hpp"
#include "mbgen/generator/templates.hpp"
#include "mbgen/support/escape.hpp"
#include "mbgen/topology/model_io.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>

namespace mbgen::generator {

using namespace GiNaC;

const char* target_name(Target target) {
  return target == Target::Portable ? "portable" : "blackfin";
}

const char* generator_version() { return MBGEN_VERSION; }

std::string c_identifier(const std::string& name) {
  std::string id;
  bool changed = false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_';
    changed = changed || !ok;
    // No "__" (reserved in C++) and no leading '_' (reserved before a capital).
    if (!ok || c == '_') {
      if (!id.empty() && id.back() != '_') id.push_back('_');
    } else {
      id.push_back(c);
    }
  }
  changed = changed || id.size() != name.size();
  // Names that differ only in what was replaced ("a-b", "a.b", two all-unicode names) keep
  // distinct identifiers: a few hex digits of the original name's hash.
  if (changed) id += (id.empty() || id.back() == '_' ? "" : "_") + sha256_hex(name).substr(0, 8);
  if (id[0] >= '0' && id[0] <= '9') id = "m_" + id;
  return id;
}

namespace {

// A temporary used once is printed inside its use while its text has at most kMaxInlinedLength
// characters, and as long as the statement it goes into stays within kMaxStatementLength (else
// it is declared after all): lines a person reads at a glance (docs/generator.md).
constexpr std::size_t kMaxInlinedLength = 60;
constexpr std::size_t kMaxStatementLength = 72;

struct ArrayArg {
  std::string name;
  long size;
};

// One function under construction: its registry entry, its own builder (so its temporaries are
// exactly what it needs), assignments to output or local arrays, and for the Blackfin target
// some raw C that runs after the straight-line part (DSP-library calls).
struct FunctionDraft {
  const FunctionSpec* spec = nullptr;
  std::vector<ArrayArg> inputs, outputs, locals;
  ExpressionBuilder builder;
  std::vector<std::pair<std::string, ex>> assignments;
  std::string epilogue;
  OpCounts epilogue_ops;     // operations in the epilogue, counted by hand
  double derive_seconds = 0.0;

  SVector input(const std::string& array, int n) {
    SVector v;
    for (int i = 0; i < n; ++i) v.push_back(builder.input(fmt::format("{}[{}]", array, i)));
    return v;
  }
  // The arrays a derivation assigns are the registry's outputs or its own locals.
  void check_target(const std::string& array) const {
    for (const auto* list : {&outputs, &locals})
      for (const ArrayArg& a : *list)
        if (a.name == array) return;
    throw std::logic_error(std::string(spec->name) + " has no output or local array " + array);
  }
  void assign(const std::string& array, const SVector& values) {
    check_target(array);
    for (std::size_t i = 0; i < values.size(); ++i)
      assignments.emplace_back(fmt::format("{}[{}]", array, i), values[i]);
  }
  void assign(const std::string& array, const SMatrix& values) {
    check_target(array);
    const std::size_t cols = values.empty() ? 0 : values[0].size();
    for (std::size_t i = 0; i < values.size(); ++i)
      for (std::size_t j = 0; j < cols; ++j)
        assignments.emplace_back(fmt::format("{}[{}]", array, i * cols + j), values[i][j]);
  }
  void local(const std::string& array, long size) { locals.push_back({array, size}); }
};

// ---- The derivation of each function ---------------------------------------------------------

// What one derivation step works with: the model, the options, and the function's draft.
struct Step {
  const ResolvedModel& model;
  const GenerateOptions& options;
  int n;
  std::string prefix;
  FunctionDraft& f;

  bool blackfin() const { return options.target == Target::Blackfin; }
  // The DSP library's suffix of the scalar: matmmltf for float, matmmlt for double.
  const char* dsp() const { return options.scalar == Scalar::Float ? "f" : ""; }
  SVector input(const char* name) { return f.input(name, n); }
  // The symbolic algorithms on this function's builder, at the configuration q (read first).
  SymbolicDynamics dynamics() {
    SVector params;
    if (options.symbolic_parameters) params = f.input("params", 10 * n);
    SymbolicDynamics d(model, f.builder, params);
    d.set_configuration(input("q"));
    return d;
  }
  // tau - b, entry by entry, as temporaries: the right-hand side of M qdd = tau - b.
  SVector difference(const SVector& tau, const SVector& b) {
    SVector rhs;
    for (std::size_t i = 0; i < tau.size(); ++i) rhs.push_back(f.builder.intern(tau[i] - b[i]));
    return rhs;
  }
};

void derive_mass_matrix(Step& s) {
  SymbolicDynamics d = s.dynamics();
  s.f.assign("M", d.mass_matrix());
}

void derive_gravity(Step& s) {
  SymbolicDynamics d = s.dynamics();
  s.f.assign("N", d.inverse_dynamics({}, {}, true));
}

void derive_bias(Step& s) {
  SymbolicDynamics d = s.dynamics();
  s.f.assign("b", d.inverse_dynamics(s.input("qd"), {}, true));
}

void derive_coriolis(Step& s) {
  SymbolicDynamics d = s.dynamics();
  const SVector qd = s.input("qd");
  d.inverse_dynamics(qd, {}, false);
  s.f.assign("C", d.coriolis_matrix(qd));
}

// Blackfin: C straight-line, then Cv = C v by the DSP library.
void derive_coriolis_times(Step& s) {
  SymbolicDynamics d = s.dynamics();
  const SVector qd = s.input("qd");
  const SVector v = s.input("v");
  d.inverse_dynamics(qd, {}, false);
  if (!s.blackfin()) return s.f.assign("Cv", d.coriolis_times(qd, v));
  const long n = s.n, nn = n * n;
  s.f.local("C_", nn);
  s.f.assign("C_", d.coriolis_matrix(qd));
  s.f.epilogue = fmt::format("    matmmlt{0}(C_, {1}, {1}, v, 1, Cv);\n", s.dsp(), n);
  s.f.epilogue_ops = {nn - n, nn, 0, 0, 0};
}

// Blackfin: M and b straight-line, then tau = M qdd + b by the DSP library.
void derive_inverse_dynamics(Step& s) {
  SymbolicDynamics d = s.dynamics();
  const SVector qd = s.input("qd"), qdd = s.input("qdd");
  if (!s.blackfin()) return s.f.assign("tau", d.inverse_dynamics(qd, qdd, true));
  const long n = s.n, nn = n * n;
  s.f.local("M_", nn);
  s.f.local("b_", n);
  s.f.assign("b_", d.inverse_dynamics(qd, {}, true));
  s.f.assign("M_", d.mass_matrix());
  s.f.epilogue = fmt::format("    matmmlt{0}(M_, {1}, {1}, qdd, 1, tau);\n"
                             "    vecvadd{0}(tau, b_, tau, {1});\n", s.dsp(), n);
  s.f.epilogue_ops = {nn, nn, 0, 0, 0};
}

void derive_inverse_dynamics_derivatives(Step& s) {
  SymbolicDynamics d = s.dynamics();
  SMatrix dq, dqd;
  const SVector qd = s.input("qd");
  d.inverse_dynamics_derivatives(qd, s.input("qdd"), dq, dqd);
  s.f.assign("dtau_dq", dq);
  s.f.assign("dtau_dqd", dqd);
}

// Blackfin: M and b straight-line, then the model's own Cholesky factorisation and solve (the
// DSP library has none).
void derive_forward_dynamics(Step& s) {
  SymbolicDynamics d = s.dynamics();
  const SVector qd = s.input("qd"), tau = s.input("tau");
  const SVector b = d.inverse_dynamics(qd, {}, true);
  const SMatrix M = d.mass_matrix();
  if (!s.blackfin()) {
    const SVector rhs = s.difference(tau, b);
    return s.f.assign("qdd", d.solve(d.factor(M), rhs));
  }
  const long n = s.n, nn = n * n;
  s.f.local("M_", nn);
  s.f.local("b_", n);
  s.f.assign("b_", b);
  s.f.assign("M_", M);
  s.f.epilogue = fmt::format("    vecvsub{0}(tau, b_, qdd, {1});\n"
                             "    {2}_cholesky_factor(M_);\n"
                             "    {2}_cholesky_solve(M_, qdd);\n", s.dsp(), n, s.prefix);
  s.f.epilogue_ops = {n + nn * n / 6 + nn, nn * n / 6 + nn, 2L * n, 0, n};
}

// dfdx = [[0, I], [-M^-1 dtau/dq, -M^-1 dtau/dqd]], dfdu = [[0], [M^-1]], row-major; each
// column of M^-1 (...) by the symbolic solve.
void assign_state_jacobians(Step& s, SymbolicDynamics& d, const SymbolicDynamics::Factor& factor,
                            const SMatrix& dq, const SMatrix& dqd) {
  const auto N = static_cast<std::size_t>(s.n);
  SMatrix dfdx(2 * N, SVector(2 * N, ex(0)));
  SMatrix dfdu(2 * N, SVector(N, ex(0)));
  for (std::size_t j = 0; j < N; ++j) {
    dfdx[j][N + j] = 1;
    SVector col_q(N), col_qd(N), unit(N, ex(0));
    for (std::size_t i = 0; i < N; ++i) {
      col_q[i] = -dq[i][j];
      col_qd[i] = -dqd[i][j];
    }
    unit[j] = 1;
    const SVector a = d.solve(factor, col_q), c = d.solve(factor, col_qd),
                  e = d.solve(factor, unit);
    for (std::size_t i = 0; i < N; ++i) {
      dfdx[N + i][j] = a[i];
      dfdx[N + i][N + j] = c[i];
      dfdu[N + i][j] = e[i];
    }
  }
  s.f.assign("dfdx", dfdx);
  s.f.assign("dfdu", dfdu);
}

// The Blackfin form of state_jacobians: M, dtau/dq and dtau/dqd straight-line, then a Cholesky
// inverse of M and DSP-library products fill the blocks.
void blackfin_state_jacobians(Step& s, const SMatrix& M, const SMatrix& dq, const SMatrix& dqd) {
  const long n = s.n, nn = n * n;
  s.f.local("M_", nn);
  s.f.local("dq_", nn);
  s.f.local("dqd_", nn);
  s.f.assign("M_", M);
  s.f.assign("dq_", dq);
  s.f.assign("dqd_", dqd);
  s.f.local("Minv_", nn);
  s.f.local("block_", nn);
  const bool f32 = s.options.scalar == Scalar::Float;
  s.f.epilogue = fmt::format(
      "    int i, j;\n"
      "    {2}_cholesky_factor(M_);\n"
      "    {2}_cholesky_inverse(M_, Minv_);\n"
      "    for (i = 0; i < {3}; ++i) dfdx[i] = {4};\n"
      "    for (i = 0; i < {7}; ++i) dfdu[i] = {4};\n"
      "    for (i = 0; i < {1}; ++i) dfdx[i * {5} + {1} + i] = {6};\n"
      "    matmmlt{0}(Minv_, {1}, {1}, dq_, {1}, block_);\n"
      "    for (i = 0; i < {1}; ++i) for (j = 0; j < {1}; ++j) dfdx[({1} + i) * {5} + j] = -block_[i * {1} + j];\n"
      "    matmmlt{0}(Minv_, {1}, {1}, dqd_, {1}, block_);\n"
      "    for (i = 0; i < {1}; ++i) for (j = 0; j < {1}; ++j) dfdx[({1} + i) * {5} + {1} + j] = -block_[i * {1} + j];\n"
      "    for (i = 0; i < {1}; ++i) for (j = 0; j < {1}; ++j) dfdu[({1} + i) * {1} + j] = Minv_[i * {1} + j];\n",
      s.dsp(), n, s.prefix, 4L * nn, f32 ? "0.0f" : "0.0", 2 * n, f32 ? "1.0f" : "1.0", 2L * nn);
  s.f.epilogue_ops = {nn * n / 3 + 2 * nn * n, nn * n / 3 + 2 * nn * n, 2L * n, 0, n};
}

void derive_state_jacobians(Step& s) {
  SymbolicDynamics d = s.dynamics();
  const SVector qd = s.input("qd"), tau = s.input("tau");
  const SVector b = d.inverse_dynamics(qd, {}, true);
  const SMatrix M = d.mass_matrix();
  const auto factor = d.factor(M);
  const SVector qdd = d.solve(factor, s.difference(tau, b));
  SMatrix dq, dqd;
  d.inverse_dynamics_derivatives(qd, qdd, dq, dqd);
  if (s.blackfin()) blackfin_state_jacobians(s, M, dq, dqd);
  else assign_state_jacobians(s, d, factor, dq, dqd);
}

void derive_dynamics_terms(Step& s) {
  SymbolicDynamics d = s.dynamics();
  const SVector qd = s.input("qd");
  s.f.assign("N", d.inverse_dynamics({}, {}, true));
  d.inverse_dynamics(qd, {}, false);
  s.f.assign("C", d.coriolis_matrix(qd));
  s.f.assign("M", d.mass_matrix());
}

void derive_energy(Step& s) {
  SymbolicDynamics d = s.dynamics();
  const ex kinetic = d.kinetic_energy(s.input("qd"));
  s.f.assign("energy", SVector{kinetic, d.potential_energy()});
}

// The derivation of each registry function, in registry order.
struct Derivation {
  FunctionId id;
  void (*derive)(Step&);
};
constexpr Derivation kDerivations[] = {
    {FunctionId::kMassMatrix, derive_mass_matrix},
    {FunctionId::kGravity, derive_gravity},
    {FunctionId::kBias, derive_bias},
    {FunctionId::kCoriolis, derive_coriolis},
    {FunctionId::kCoriolisTimes, derive_coriolis_times},
    {FunctionId::kInverseDynamics, derive_inverse_dynamics},
    {FunctionId::kInverseDynamicsDerivatives, derive_inverse_dynamics_derivatives},
    {FunctionId::kForwardDynamics, derive_forward_dynamics},
    {FunctionId::kStateJacobians, derive_state_jacobians},
    {FunctionId::kDynamicsTerms, derive_dynamics_terms},
    {FunctionId::kEnergy, derive_energy},
};

constexpr bool derivations_follow_the_registry() {
  if (std::size(kDerivations) != static_cast<std::size_t>(kFunctionCount)) return false;
  for (int i = 0; i < kFunctionCount; ++i)
    if (static_cast<int>(kDerivations[i].id) != i) return false;
  return true;
}
static_assert(derivations_follow_the_registry(),
              "every registry function needs its derivation, in registry order");

// ---- Printing one function -------------------------------------------------------------------

void collect_symbols(const ex& e, std::vector<ex>& out) {
  for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (is_a<symbol>(*it)) out.push_back(*it);
}

// "void <prefix>_<name>(const S q[n], ..., S M[n*n])": inputs, the parameters, then outputs.
std::string declarator(const FunctionDraft& f, const std::string& prefix, Scalar scalar,
                       const std::string& params_arg) {
  const char* S = scalar_name(scalar);
  std::vector<std::string> args;
  for (const ArrayArg& a : f.inputs)
    args.push_back(fmt::format("const {} {}[{}]", S, a.name, a.size));
  if (!params_arg.empty()) args.push_back(params_arg);
  for (const ArrayArg& a : f.outputs) args.push_back(fmt::format("{} {}[{}]", S, a.name, a.size));
  std::string text = fmt::format("void {}_{}(", prefix, f.spec->name);
  for (std::size_t i = 0; i < args.size(); ++i) text += (i ? ", " : "") + args[i];
  return text + ")";
}

// Whether `code` uses the identifier `name` (indexed, or passed whole to a DSP-library call).
bool reads_array(const std::string& code, const std::string& name) {
  auto identifier = [](char c) {
    return c == '_' || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
  };
  for (std::size_t at = code.find(name); at != std::string::npos; at = code.find(name, at + 1)) {
    const std::size_t end = at + name.size();
    if ((at == 0 || !identifier(code[at - 1])) && (end == code.size() || !identifier(code[end])))
      return true;
  }
  return false;
}

// Dead-code elimination: a temporary's value only refers to earlier ones, so one backward pass
// from the outputs finds every temporary that is needed. Their indices, in order.
std::vector<std::size_t> needed_temporaries(const FunctionDraft& f) {
  const auto& temps = f.builder.temporaries();
  std::vector<char> needed(temps.size(), 0);
  auto mark = [&](const ex& e) {
    std::vector<ex> symbols;
    collect_symbols(e, symbols);
    for (const ex& s : symbols) {
      const int index = f.builder.temporary_index(s);
      if (index >= 0) needed[static_cast<std::size_t>(index)] = 1;
    }
  };
  for (const auto& [target, value] : f.assignments) mark(value);
  for (std::size_t k = temps.size(); k-- > 0;)
    if (needed[k]) mark(temps[k].value);
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < temps.size(); ++k)
    if (needed[k]) order.push_back(k);
  return order;
}

struct Statements {
  std::string text;
  OpCounts ops;
  long temporaries = 0;
  long inlined = 0;
};

// Prints the statements of one function in order. Every temporary keeps, as its key among
// operands, the name it has when none is inlined, so inlining changes the text, never what is
// computed or in which order (c_printer.hpp).
class StatementPrinter {
 public:
  StatementPrinter(const FunctionDraft& f, Scalar scalar, bool inline_single_use)
      : f_(f), scalar_(scalar), printer_(scalar), counter_(scalar) {
    const auto& temps = f.builder.temporaries();
    needed_ = needed_temporaries(f);
    for (std::size_t k = 0; k < needed_.size(); ++k) keys_.push_back(fmt::format("t{}", k));
    if (!inline_single_use) return;   // no uses counted: nothing inlines
    // A dry run counts how often each temporary is printed; only those printed once inline.
    for (std::size_t k = 0; k < needed_.size(); ++k)
      counter_.set_name(temps[needed_[k]].symbol, keys_[k]);
    OpCounts ignored;
    for (std::size_t k : needed_) counter_.print(temps[k].value, ignored);
    for (const auto& [target, value] : f.assignments) counter_.print(value, ignored);
  }

  Statements run() {
    const auto& temps = f_.builder.temporaries();
    for (std::size_t k = 0; k < needed_.size(); ++k) {
      const Temporary& t = temps[needed_[k]];
      const Printed value = print(t.value);
      if (counter_.uses(t.symbol) == 1 && value.text.size() <= kMaxInlinedLength) {
        printer_.set_name(t.symbol, Printed{value.text, keys_[k], value.form, true});
        pending_.emplace(t.symbol, value.text);
        ++out_.inlined;
      } else {
        declare(t.symbol, keys_[k], value.text);
      }
    }
    for (const auto& [target, value] : f_.assignments)
      out_.text += fmt::format("    {} = {};\n", target, print(value).text);
    return out_;
  }

 private:
  // e's text and operations; if inlined operands make it longer than a statement should be,
  // they are declared first after all (each only refers to earlier temporaries).
  Printed print(const ex& e) {
    OpCounts ops;
    Printed text = printer_.print_expression(e, ops);
    if (text.text.size() > kMaxStatementLength && declare_pending_operands(e)) {
      ops = OpCounts{};
      text = printer_.print_expression(e, ops);
    }
    out_.ops += ops;
    return text;
  }

  bool declare_pending_operands(const ex& e) {
    std::vector<ex> symbols;
    collect_symbols(e, symbols);
    std::vector<std::pair<int, ex>> operands;   // in the order of the builder
    for (const ex& s : symbols)
      if (pending_.count(s)) operands.emplace_back(f_.builder.temporary_index(s), s);
    std::sort(operands.begin(), operands.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    operands.erase(std::unique(operands.begin(), operands.end(),
                               [](const auto& a, const auto& b) { return a.first == b.first; }),
                   operands.end());
    for (const auto& [index, s] : operands) {
      const std::size_t k = static_cast<std::size_t>(
          std::lower_bound(needed_.begin(), needed_.end(), static_cast<std::size_t>(index)) -
          needed_.begin());
      declare(s, keys_[k], pending_.at(s));
      pending_.erase(s);
      --out_.inlined;
    }
    return !operands.empty();
  }

  void declare(const ex& symbol, const std::string& key, const std::string& text) {
    const std::string name = fmt::format("t{}", out_.temporaries++);
    printer_.set_name(symbol, Printed{name, key, Form::Atom, false});
    out_.text += fmt::format("    const {} {} = {};\n", scalar_name(scalar_), name, text);
  }

  const FunctionDraft& f_;
  Scalar scalar_;
  CPrinter printer_, counter_;
  std::vector<std::size_t> needed_;   // indices of the needed temporaries, in order
  std::vector<std::string> keys_;     // their names when none is inlined
  std::map<ex, std::string, ex_is_less> pending_;   // inlined so far: their text
  Statements out_;
};

// Casts for inputs the function never reads (a horizontal snake's gravity has no q; they would
// warn under -Wunused-parameter, which firmware projects often build with -Werror), then the
// local arrays.
std::string preamble(const FunctionDraft& f, const std::string& code, Scalar scalar,
                     const std::string& params_arg) {
  std::string text;
  for (const ArrayArg& a : f.inputs)
    if (!reads_array(code, a.name)) text += fmt::format("    (void){};\n", a.name);
  if (!params_arg.empty() && !reads_array(code, "params")) text += "    (void)params;\n";
  for (const ArrayArg& a : f.locals)
    text += fmt::format("    {} {}[{}];\n", scalar_name(scalar), a.name, a.size);
  return text;
}

struct EmittedFunction {
  std::string text;
  FunctionReport report;
};

EmittedFunction print_function(const FunctionDraft& f, const std::string& prefix,
                               const GenerateOptions& options, const std::string& params_arg) {
  const Statements body = StatementPrinter(f, options.scalar, options.inline_single_use).run();
  OpCounts ops = body.ops;
  ops += f.epilogue_ops;
  EmittedFunction out;
  out.report.name = f.spec->name;
  out.report.ops = ops;
  out.report.temporaries = body.temporaries;
  out.report.inlined = body.inlined;
  out.text = fmt::format(
      "/* {}\n   {} add, {} mul, {} div, {} sin/cos, {} sqrt; {} temporaries. */\n"
      "{}\n{{\n{}{}{}}}\n",
      f.spec->summary, ops.add, ops.mul, ops.div, ops.trig, ops.sqrt, body.temporaries,
      declarator(f, prefix, options.scalar, params_arg),
      preamble(f, body.text + f.epilogue, options.scalar, params_arg), body.text, f.epilogue);
  return out;
}

// The prototype line for the header.
std::string prototype(const FunctionDraft& f, const std::string& prefix, Scalar scalar,
                      const std::string& params_arg) {
  return fmt::format("/* {} */\n{};\n", f.spec->summary, declarator(f, prefix, scalar, params_arg));
}

// ---- The files -------------------------------------------------------------------------------

std::string upper_case(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

// snake5_arm -> Snake5Arm
std::string pascal_case(const std::string& identifier) {
  std::string text;
  bool capital = true;
  for (char c : identifier) {
    if (c == '_') {
      capital = true;
      continue;
    }
    text.push_back(capital ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c);
    capital = false;
  }
  return text;
}

// `head(arg, arg, ...) tail`, broken after a comma and aligned with the parenthesis when the
// line would pass 100 characters.
std::string wrapped_call(const std::string& head, const std::vector<std::string>& args,
                         const std::string& tail) {
  std::string text = head + "(", line = text;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string piece = args[i] + (i + 1 < args.size() ? "," : ")" + tail);
    if (i > 0 && line.size() + 1 + piece.size() > 100) {
      text += "\n" + std::string(head.size() + 1, ' ');
      line = std::string(head.size() + 1, ' ');
    } else if (i > 0) {
      text += " ";
      line += " ";
    }
    text += piece;
    line += piece;
  }
  return text;
}

// The wrapper's member functions, one per registry function: the interface of
// mbgen::NumericModel over the C functions, with the inertial parameters passed along.
std::string wrapper_members(const std::string& prefix, bool params) {
  std::string text;
  for (const FunctionSpec& f : kEmittedFunctions) {
    std::vector<std::string> parameters, arguments;
    for (const ArraySpec& a : f.inputs) {
      parameters.push_back(fmt::format("const Scalar* {}", a.name));
      arguments.push_back(a.name);
    }
    if (params) arguments.push_back("params_");
    for (const ArraySpec& a : f.outputs) {
      parameters.push_back(fmt::format("Scalar* {}", a.name));
      arguments.push_back(a.name);
    }
    text += fmt::format("  /// {}\n", f.summary);
    text += wrapped_call(fmt::format("  void {}", f.name), parameters, " const {") + "\n";
    text += wrapped_call(fmt::format("    {}_{}", prefix, f.name), arguments, ";") + "\n  }\n";
  }
  return text;
}

std::string join_reports(const std::vector<FunctionReport>& reports) {
  std::string text;
  for (const FunctionReport& r : reports)
    text += fmt::format("   {:<30} {:>8} add {:>8} mul {:>5} div {:>4} sin/cos {:>3} sqrt\n",
                        r.name + ":", r.ops.add, r.ops.mul, r.ops.div, r.ops.trig, r.ops.sqrt);
  return text;
}

class Generator {
 public:
  Generator(const ResolvedModel& model, const GenerateOptions& options)
      : model_(model), options_(options), n_(model.nv()), prefix_(c_identifier(model.name)) {}

  GeneratedCode run();

 private:
  void derive_all();
  std::string banner(const GeneratedCode& code) const;
  std::string fill(const std::string& name, const GeneratedCode& code, const std::string& banner,
                   const std::string& prototypes, const std::string& definitions,
                   const std::string& helpers) const;

  const ResolvedModel& model_;
  GenerateOptions options_;
  int n_;
  std::string prefix_;
  std::vector<std::unique_ptr<FunctionDraft>> drafts_;
};

// One draft per registry function, each derived by its own step.
void Generator::derive_all() {
  for (const Derivation& derivation : kDerivations) {
    const FunctionSpec& spec = function_spec(derivation.id);
    const auto k = static_cast<double>(drafts_.size());
    if (options_.progress) options_.progress(spec.name, k / kFunctionCount);
    const auto start = std::chrono::steady_clock::now();
    auto f = std::make_unique<FunctionDraft>();
    f->spec = &spec;
    for (const ArraySpec& a : spec.inputs) f->inputs.push_back({a.name, a.size.of(n_)});
    for (const ArraySpec& a : spec.outputs) f->outputs.push_back({a.name, a.size.of(n_)});
    Step step{model_, options_, n_, prefix_, *f};
    derivation.derive(step);
    f->derive_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    drafts_.push_back(std::move(f));
  }
  if (options_.progress) options_.progress("done", 1.0);
}

std::string Generator::banner(const GeneratedCode& code) const {
  return fmt::format(
      "Generated by mbgen {} from topology \"{}\" (sha256 {}). Do not edit.\n"
      "   Regenerate: {}\n"
      "   Target {}, scalar {}, {} degrees of freedom{}.\n"
      "   Operations per function:\n{}",
      generator_version(), escape::c_comment(model_.name), code.model_hash,
      escape::c_comment(options_.command_line),
      target_name(options_.target), scalar_name(options_.scalar), n_,
      options_.symbolic_parameters ? ", inertial parameters as inputs" : "",
      join_reports(code.functions));
}

// templates/model/<name>.in filled in.
std::string Generator::fill(const std::string& name, const GeneratedCode& code,
                            const std::string& banner, const std::string& prototypes,
                            const std::string& definitions, const std::string& helpers) const {
  const bool f32 = options_.scalar == Scalar::Float;
  const bool params = options_.symbolic_parameters;
  const bool blackfin = options_.target == Target::Blackfin;
  return fmt::format(
      fmt::runtime(template_text(name)), fmt::arg("banner", banner),
      fmt::arg("prefix", prefix_), fmt::arg("PREFIX", upper_case(prefix_)),
      fmt::arg("Class", code.class_name), fmt::arg("dof", n_),
      fmt::arg("scalar", scalar_name(options_.scalar)), fmt::arg("prototypes", prototypes),
      fmt::arg("definitions", definitions), fmt::arg("sqrt", f32 ? "sqrtf" : "sqrt"),
      fmt::arg("params", params ? 10 * n_ : 0),
      fmt::arg("includes",
               blackfin ? "#include <matrix.h>\n#include <vector.h>\n" : ""),
      fmt::arg("helpers", helpers), fmt::arg("members", wrapper_members(prefix_, params)),
      fmt::arg("params_member",
               params ? "  /// Inertial parameters, 10 per body (see the C header).\n"
                        "  void set_parameters(const Scalar* p) {\n"
                        "    for (int i = 0; i < kParams; ++i) params_[i] = p[i];\n"
                        "  }\n"
                      : ""),
      fmt::arg("params_storage", params ? "\n private:\n  Scalar params_[kParams] = {};\n" : ""));
}

GeneratedCode Generator::run() {
  GeneratedCode code;
  code.prefix = prefix_;
  code.class_name = pascal_case(prefix_) + "Model";
  code.size_macro = upper_case(prefix_) + "_DOF";
  code.header_file = prefix_ + "_dynamics.h";
  code.source_file = prefix_ + "_dynamics.c";
  code.wrapper_file = prefix_ + "_model.hpp";
  code.model_hash = sha256_hex(to_json(model_).dump());
  derive_all();

  const std::string params_arg =
      options_.symbolic_parameters
          ? fmt::format("const {} params[{}]", scalar_name(options_.scalar), 10 * n_)
          : "";
  std::string definitions, prototypes;
  for (const auto& f : drafts_) {
    const auto start = std::chrono::steady_clock::now();
    EmittedFunction e = print_function(*f, prefix_, options_, params_arg);
    e.report.seconds = f->derive_seconds +
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    definitions += "\n" + e.text;
    prototypes += "\n" + prototype(*f, prefix_, options_.scalar, params_arg);
    code.functions.push_back(e.report);
  }

  const std::string text = banner(code);
  const std::string helpers = options_.target == Target::Blackfin
                                  ? "\n" + fill("blackfin_cholesky.c", code, text, "", "", "")
                                  : std::string();
  code.files.push_back({code.header_file, fill("dynamics.h", code, text, prototypes, "", "")});
  code.files.push_back(
      {code.source_file, fill("dynamics.c", code, text, prototypes, definitions, helpers)});
  code.files.push_back({code.wrapper_file, fill("model.hpp", code, text, "", "", "")});
  return code;
}

}  // namespace

GeneratedCode generate(const ResolvedModel& model, const GenerateOptions& options) {
  return Generator(model, options).run();
}

}  // namespace mbgen::generator
