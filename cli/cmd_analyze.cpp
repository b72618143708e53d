// `mbgen analyze FILE [--json]`: the structural analysis of the organism at the operating point
// of the scenario `mbgen simulate` would run (docs/analyze.md): relative degrees, zero dynamics,
// linearisation, Hautus tests, the closed-loop poles of the controller's gains.
#include "cli_common.hpp"
#include "scenario_options.hpp"

#include "mbgen/design/structure.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/controller_setup.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <utility>

namespace mbgen::cli {

namespace {

struct AnalyzeOptions {
  std::string path;
  ScenarioOptions scenario;
  bool json = false;
  CLI::App* app = nullptr;
};

struct Analysis {
  std::string name;
  sim::Scenario scenario;
  sim::ControllerSetup setup;
  StructuralAnalysis result;
  bool given_gains = false;
  const ScenarioOptions* options = nullptr;
};

// The scenario options that do not change a linear, continuous-time analysis with the true
// state fed back. add_strategy_options and add_gain_options declare them for simulate and
// firmware; analyze takes them away again, so that they are unknown options (exit 2), except
// --frequency and --phase, which make_trajectory reads: those are refused (docs/cli.md).
constexpr const char* kOptionsWithoutEffect[] = {"--estimator",  "--no-anti-windup",
                                                  "--no-limits",  "--no-effort-limits",
                                                  "--ekf-preset", "--ekf-bandwidth",
                                                  "--ekf-q",      "--ekf-r"};

void refuse_options_that_do_not_apply(const AnalyzeOptions& o) {
  for (const char* name : {"--frequency", "--phase"}) {
    if (o.app->get_option(name)->count() > 0)
      throw UsageError(fmt::format("{} does not move the operating point (docs/analyze.md)", name));
  }
  if (o.app->get_option("--amplitude")->count() > 0 && o.scenario.trajectory != "step")
    throw UsageError("--amplitude moves the operating point of the step trajectory only; the " +
                     o.scenario.trajectory + "'s is fixed");
}

Analysis run_analysis(const AnalyzeOptions& o) {
  refuse_options_that_do_not_apply(o);
  const ResolvedModel model = load_model(o.path);
  Analysis a;
  a.name = model.name.empty() ? file_label(o.path) : model.name;
  apply_controller_options(o.scenario, model, a.scenario);
  a.scenario.trajectory = make_trajectory(o.scenario, model);
  a.options = &o.scenario;
  a.given_gains = !o.scenario.kp.empty() || !o.scenario.kd.empty() || !o.scenario.ki.empty();
  const NumericModel numeric(model);
  try {
    a.setup = sim::controller_setup(model, numeric, a.scenario);
  } catch (const sim::ScenarioError& e) {
    throw UsageError(e.what());
  }
  const FeedbackGains gains{a.setup.Kp, a.setup.Kd, a.setup.Ki, a.setup.K};
  a.result = analyze_structure(numeric, a.scenario.trajectory->operating_point(),
                               a.setup.strategy, gains);
  return a;
}

// ---- Text ----------------------------------------------------------------------------------

// 4 significant digits; rounding noise (below 5e-13) shown as 0.
std::string short_number(double x) {
  if (std::abs(x) < 5e-13) x = 0.0;
  return fmt::format("{:.4g}", x);
}

std::vector<std::string> short_items(const Eigen::VectorXd& v) {
  std::vector<std::string> items;
  for (Eigen::Index i = 0; i < v.size(); ++i) items.push_back(short_number(v(i)));
  return items;
}

// An eigenvalue to 4 significant digits of its modulus: a part below 5e-5 |lambda| (the
// imaginary part that rounding gives a repeated root) and a modulus below 1e-6 `scale` (the
// matrix's norm: a zero eigenvalue's rounding) are shown as 0.
std::string short_complex(std::complex<double> z, double scale) {
  const double modulus = std::abs(z);
  if (modulus <= 1e-6 * scale) return "0";
  double re = std::abs(z.real()) < 5e-5 * modulus ? 0.0 : z.real();
  double im = std::abs(z.imag()) < 5e-5 * modulus ? 0.0 : z.imag();
  if (im == 0.0) return fmt::format("{:.4g}", re);
  const std::string imaginary = fmt::format("{:.4g}i", std::abs(im));
  if (re == 0.0) return (im < 0 ? "-" : "") + imaginary;
  return fmt::format("{:.4g}{}{}", re, im < 0 ? "-" : "+", imaginary);
}

// The values as items of a list, equal ones once with their count: "-20 (x4)", "3.1".
std::vector<std::string> eigenvalue_items(const Eigen::VectorXcd& values, double scale) {
  std::vector<std::pair<std::string, int>> seen;
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    const std::string text = short_complex(values(k), scale);
    auto it = std::find_if(seen.begin(), seen.end(),
                           [&](const auto& s) { return s.first == text; });
    if (it == seen.end()) {
      seen.emplace_back(text, 1);
    } else {
      ++it->second;
    }
  }
  std::vector<std::string> items;
  for (const auto& [text, count] : seen)
    items.push_back(text + (count > 1 ? fmt::format(" (x{})", count) : ""));
  return items;
}

// "  label: a, b, c" with lines of at most 100 characters, continued under the first item.
void print_wrapped(std::ostream& out, const std::string& label,
                   const std::vector<std::string>& items) {
  const std::string indent(label.size(), ' ');
  std::string line = label;
  bool first_on_line = true;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string item = items[i] + (i + 1 < items.size() ? "," : "");
    if (!first_on_line && line.size() + 1 + item.size() > 100) {
      out << line << '\n';
      line = indent;
    }
    line += " " + item;
    first_on_line = false;
  }
  out << line << '\n';
}

std::string yes_no(bool b) { return b ? "yes" : "no"; }

void print_header(std::ostream& out, const Analysis& a, const std::string& path) {
  const StructuralAnalysis& s = a.result;
  const int n = static_cast<int>(s.at.q.size());
  out << fmt::format("{} ({}): {}, state x = [q; q'] of dimension {}, outputs y = q\n",
                     a.name, file_label(path),
                     count_noun(n, "degree of freedom", "degrees of freedom"), 2 * n);
  out << fmt::format("operating point ({} trajectory): x_s = [q_s; 0], held by u_s = N(q_s)\n",
                     a.scenario.trajectory->name());
  print_wrapped(out, "  q_s =", short_items(s.at.q));
  print_wrapped(out, "  u_s =", short_items(s.at.u));
  std::string given;
  for (const auto& [name, text] : {std::pair{"--kp", &a.options->kp}, {"--kd", &a.options->kd},
                                   {"--ki", &a.options->ki}})
    if (!text->empty()) given += std::string(given.empty() ? "" : ", ") + name;
  const std::string gains =
      fmt::format("the default gains of bandwidth {} rad/s and damping {}{}",
                  short_number(a.scenario.bandwidth), short_number(a.scenario.damping),
                  given.empty() ? "" : " except those given: " + given);
  out << fmt::format("controller: {} with {}\n\n", control::strategy_name(a.setup.strategy),
                     a.setup.strategy == control::kOpenLoop ? "no gains" : gains);
}

void print_relative_degree(std::ostream& out, const StructuralAnalysis& s) {
  const RelativeDegree& r = s.relative_degree;
  std::string degrees;
  for (int d : r.degree)
    degrees += (degrees.empty() ? "" : ", ") + (d ? std::to_string(d) : std::string("none"));
  out << fmt::format("relative degree: {} (one per output y_i = q_i)\n", degrees);
  const Eigen::VectorXd& sv = r.singular_values;
  out << fmt::format("  L_g h = 0; L_g L_f h = D, the decoupling matrix: D = M(q_s)^-1 "
                     "(|D M(q_s) - I| = {:.0e})\n",
                     s.inverse_mass_residual);
  out << fmt::format("  D is {}: singular values {} to {}\n",
                     r.nonsingular ? "non-singular" : "SINGULAR",
                     short_number(sv.size() ? sv(0) : 0.0),
                     short_number(sv.size() ? sv(sv.size() - 1) : 0.0));
  const int states = static_cast<int>(s.at.A.rows());
  if (s.zero_dynamics == 0) {
    out << fmt::format("zero dynamics: none: the total relative degree {} is the state's "
                       "dimension {}:\n  y and y' (q and q') are the whole state, no internal "
                       "dynamics are left\n",
                       r.total(), states);
  } else if (s.zero_dynamics > 0) {
    out << fmt::format("zero dynamics: of dimension {} (state {} - total relative degree {})\n",
                       s.zero_dynamics, states, r.total());
  } else {
    out << "zero dynamics: not defined: the decoupling matrix is singular at the operating "
           "point\n";
  }
}

void print_linear(std::ostream& out, const StructuralAnalysis& s) {
  const int m = static_cast<int>(s.at.A.rows());
  const double scale = std::max(1.0, s.at.A.norm());
  out << "linearisation at (x_s, u_s): A = [0 I; dq''/dq dq''/dq'], B = [0; M(q_s)^-1]\n";
  print_wrapped(out, "  eigenvalues of A:", eigenvalue_items(s.eigenvalues, scale));
  out << fmt::format("controllable: {} (Hautus: rank [lambda I - A | B] = {} at every "
                     "eigenvalue;\n  smallest singular value {})\n",
                     yes_no(s.controllability.controllable), m,
                     short_number(hautus_margin(s.controllability)));
  out << fmt::format("observable: {} (the EKF's H = [I 0]; Hautus on (A^T, H^T): rank "
                     "[lambda I - A^T | H^T] = {};\n  smallest singular value {})\n",
                     yes_no(s.observability.controllable), m,
                     short_number(hautus_margin(s.observability)));
}

// What the closed loop is for each law (docs/analyze.md).
std::string loop_meaning(control::StrategyKind kind) {
  switch (kind) {
    case control::kOpenLoop:
      return "the plant under the constant torque N(q_s), no feedback";
    case control::kPd:
      return "Kp (q_s - q*) = N(q*): without gravity compensation PD settles short of q_s";
    case control::kPdGravity:
      return "N(q) cancels gravity's stiffness: M e'' + Kd e' + Kp e = 0";
    case control::kAugmentedPd:
      return "at a set point the law of pd-gravity: M e'' + Kd e' + Kp e = 0";
    case control::kPid:
      return "x = [q; q'; int e dt], the integral holding N(q_s)";
    case control::kComputedTorque:
      return "e'' + Kd e' + Kp e = 0 in every joint";
    case control::kLocal:
      return "A - B K";
  }
  return "";
}

void print_closed_loop(std::ostream& out, const Analysis& a) {
  const ClosedLoop& c = a.result.closed_loop;
  if (!c.ok) {
    out << "closed loop: " << c.message << '\n';
    return;
  }
  out << fmt::format("closed loop: {} holding the set point q_s, linearised at its equilibrium "
                     "{}:\n  {}\n",
                     control::strategy_name(a.setup.strategy),
                     a.setup.strategy == control::kPd ? "q*" : "q_s",
                     loop_meaning(a.setup.strategy));
  if (a.setup.strategy == control::kPd) print_wrapped(out, "  q* =", short_items(c.equilibrium));
  print_wrapped(out, "  poles:", eigenvalue_items(c.poles, std::max(1.0, c.A.norm())));
  const std::string largest = short_number(c.poles.real().maxCoeff());
  if (c.stable()) {
    out << fmt::format("  stable: the largest real part is {}\n", largest);
  } else if (c.marginal()) {
    out << "  not asymptotically stable: poles on the imaginary axis\n";
  } else {
    out << fmt::format("  UNSTABLE: the largest real part is {}\n", largest);
  }
}

// ---- JSON ----------------------------------------------------------------------------------

Eigen::MatrixXd pairs(const Eigen::VectorXcd& values) {
  Eigen::MatrixXd m(values.size(), 2);
  m.col(0) = values.real();
  m.col(1) = values.imag();
  return m;
}

std::string int_list(const std::vector<int>& values, bool zero_is_null) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i)
    out += (i ? ", " : "") + (zero_is_null && values[i] == 0 ? "null" : std::to_string(values[i]));
  return out + "]";
}

void add_linear_members(JsonObjectWriter& w, const StructuralAnalysis& s) {
  const RelativeDegree& r = s.relative_degree;
  const int states = static_cast<int>(s.at.A.rows());
  w.add_raw("relative_degree", int_list(r.degree, true));
  w.add_matrix("decoupling_matrix", r.decoupling);
  w.add_vector("decoupling_singular_values", r.singular_values);
  w.add_bool("decoupling_nonsingular", r.nonsingular);
  w.add_number("inverse_mass_residual", s.inverse_mass_residual);
  w.add_raw("zero_dynamics",
            fmt::format("{{\"dimension\": {}, \"total_relative_degree\": {}, "
                        "\"state_dimension\": {}}}",
                        s.zero_dynamics >= 0 ? std::to_string(s.zero_dynamics) : "null",
                        r.total(), states));
  w.add_matrix("A", s.at.A);
  w.add_matrix("B", s.at.B);
  w.add_matrix("eigenvalues", pairs(s.eigenvalues));
  w.add_bool("controllable", s.controllability.controllable);
  w.add_raw("controllability_rank", int_list(s.controllability.rank, false));
  w.add_number("controllability_margin", hautus_margin(s.controllability));
  w.add_bool("observable", s.observability.controllable);
  w.add_raw("observability_rank", int_list(s.observability.rank, false));
  w.add_number("observability_margin", hautus_margin(s.observability));
}

void add_closed_loop_members(JsonObjectWriter& w, const Analysis& a) {
  const ClosedLoop& c = a.result.closed_loop;
  const control::StrategyKind kind = a.setup.strategy;
  if (kind != control::kOpenLoop && kind != control::kLocal) {
    w.add_matrix("Kp", a.setup.Kp);
    w.add_matrix("Kd", a.setup.Kd);
  }
  if (kind == control::kPid) w.add_matrix("Ki", a.setup.Ki);
  if (kind == control::kLocal) w.add_matrix("K", a.setup.K);
  w.add_string("closed_loop_state", kind == control::kPid ? "[q; qd; int e dt]" : "[q; qd]");
  w.add_vector("closed_loop_equilibrium", c.equilibrium);
  if (!c.ok) {
    w.add_raw("closed_loop_poles", "null");
    w.add_string("closed_loop_message", c.message);
    return;
  }
  w.add_matrix("closed_loop_poles", pairs(c.poles));
  w.add_bool("closed_loop_stable", c.stable());
  w.add_number("closed_loop_largest_real_part", c.largest_real_part());
}

std::string json_report(const Analysis& a) {
  const StructuralAnalysis& s = a.result;
  JsonObjectWriter w;
  w.add_string("model", a.name);
  w.add_integer("dof", static_cast<long long>(s.at.q.size()));
  w.add_integer("state_dimension", static_cast<long long>(s.at.A.rows()));
  w.add_string("controller", control::strategy_name(a.setup.strategy));
  w.add_string("trajectory", a.scenario.trajectory->name());
  w.add_number("bandwidth", a.scenario.bandwidth);
  w.add_number("damping", a.scenario.damping);
  w.add_bool("given_gains", a.given_gains);
  w.add_vector("operating_point", s.at.q);
  w.add_vector("operating_torque", s.at.u);
  add_linear_members(w, s);
  add_closed_loop_members(w, a);
  return w.str();
}

int run_analyze(const AnalyzeOptions& o) {
  const Analysis a = run_analysis(o);
  if (o.json) {
    std::cout << json_report(a);
    return kExitOk;
  }
  print_header(std::cout, a, o.path);
  print_relative_degree(std::cout, a.result);
  print_linear(std::cout, a.result);
  print_closed_loop(std::cout, a);
  return kExitOk;
}

}  // namespace

void add_analyze_command(CLI::App& root, Commands& commands) {
  auto o = std::make_shared<AnalyzeOptions>();
  CLI::App* app = root.add_subcommand(
      "analyze", "Structural analysis at the operating point: relative degrees, zero dynamics, "
                 "linearisation, Hautus controllability and observability, closed-loop poles");
  o->app = app;
  add_model_file_argument(*app, o->path);
  ScenarioDefaults defaults;
  defaults.controller_required = false;   // as the firmware: computed torque
  add_strategy_options(*app, o->scenario, defaults);
  add_gain_options(*app, o->scenario);
  for (const char* name : kOptionsWithoutEffect) app->remove_option(app->get_option(name));
  app->add_flag("--json", o->json, "Print the analysis as one JSON object");
  app->footer("The operating point and the gains are those `mbgen simulate` and `mbgen firmware` "
              "derive from the same options (docs/analyze.md).");
  commands.push_back({app, [o] { return run_analyze(*o); }});
}

}  // namespace mbgen::cli
