// `mbgen eval FILE --q .. --qd ..`: the dynamics terms at one state, as one JSON object.
#include "cli_common.hpp"

#include "mbgen/dynamics/chen_yang.hpp"
#include "mbgen/dynamics/dynamics.hpp"
#include "mbgen/generator/compiled_model.hpp"
#include "mbgen/dynamics/model.hpp"

#include <iostream>
#include <memory>

namespace mbgen::cli {

namespace {

struct EvalOptions {
  std::string path;
  std::string q, qd, qdd, tau;
  CLI::Option* q_option = nullptr;
  CLI::Option* qd_option = nullptr;
  CLI::Option* qdd_option = nullptr;
  CLI::Option* tau_option = nullptr;
  bool jacobian = false;
  std::string engine = "numeric";
  std::string scalar = "double";     // --engine generated only
  std::string target = "portable";   // --engine generated only
};

struct EvalResult {
  Eigen::MatrixXd M, C;
  Eigen::VectorXd N, bias;
  Eigen::VectorXd tau, qdd;      // set when --qdd, --tau were given
  Eigen::MatrixXd dfdx, dfdu;    // set with --jacobian
};

EvalResult eval_numeric(const ResolvedModel& resolved, const Eigen::VectorXd& q,
                        const Eigen::VectorXd& qd, const Eigen::VectorXd* qdd,
                        const Eigen::VectorXd* tau, bool jacobian) {
  const Model model = build_model(resolved);
  Data data(model);
  EvalResult r;
  // Each algorithm writes its own buffer in data; copy results out before the next one runs.
  r.M = mass_matrix(model, data, q);
  r.C = coriolis_matrix(model, data, q, qd);
  r.N = gravity_forces(model, data, q);
  r.bias = bias_forces(model, data, q, qd);
  if (qdd) r.tau = inverse_dynamics(model, data, q, qd, *qdd);
  if (tau) r.qdd = forward_dynamics(model, data, q, qd, *tau);
  if (jacobian) {
    // The linearisation point's torque: --tau, else the torque that --qdd needs, else zero.
    const Eigen::VectorXd u = tau ? *tau : qdd ? r.tau : Eigen::VectorXd::Zero(model.nv);
    state_derivatives(model, data, q, qd, u);
    r.dfdx = data.dfdx;
    r.dfdu = data.dfdu;
  }
  return r;
}

EvalResult eval_chen_yang(const ResolvedModel& resolved, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qd, const Eigen::VectorXd* qdd,
                          const Eigen::VectorXd* tau) {
  const ChenYangModel model(resolved);
  const ChenYangTerms terms = model.evaluate(q, qd);
  EvalResult r;
  r.M = terms.M;
  r.C = terms.C;
  r.N = terms.N;
  r.bias = terms.bias;
  if (qdd) r.tau = model.inverse_dynamics(q, qd, *qdd);
  if (tau) r.qdd = model.forward_dynamics(q, qd, *tau);
  return r;
}

// The generated code for this model, compiled into a cached shared object and loaded: what the
// firmware computes, checkable against the numeric engine for any topology.
EvalResult eval_generated(const ResolvedModel& resolved, const EvalOptions& o,
                          const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                          const Eigen::VectorXd* qdd, const Eigen::VectorXd* tau) {
  generator::GenerateOptions options;
  options.scalar = o.scalar == "float" ? generator::Scalar::Float : generator::Scalar::Double;
  options.target = o.target == "blackfin" ? generator::Target::Blackfin : generator::Target::Portable;
  options.command_line = "mbgen eval --engine generated";
  const auto model = generator::CompiledModel::build(resolved, options);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int n = resolved.nv();
  RowMajor M(n, n), C(n, n), dfdx(2 * n, 2 * n), dfdu(2 * n, n);
  EvalResult r;
  r.N.resize(n);
  r.bias.resize(n);
  model->dynamics_terms(q.data(), qd.data(), M.data(), C.data(), r.N.data());
  model->bias(q.data(), qd.data(), r.bias.data());
  r.M = M;
  r.C = C;
  if (qdd) {
    r.tau.resize(n);
    model->inverse_dynamics(q.data(), qd.data(), qdd->data(), r.tau.data());
  }
  if (tau) {
    r.qdd.resize(n);
    model->forward_dynamics(q.data(), qd.data(), tau->data(), r.qdd.data());
  }
  if (o.jacobian) {
    const Eigen::VectorXd u = tau ? *tau : qdd ? r.tau : Eigen::VectorXd::Zero(n);
    model->state_jacobians(q.data(), qd.data(), u.data(), dfdx.data(), dfdu.data());
    r.dfdx = dfdx;
    r.dfdu = dfdu;
  }
  return r;
}

int run_eval(const EvalOptions& o) {
  if (o.engine != "generated" && (o.scalar != "double" || o.target != "portable"))
    throw UsageError("--scalar and --target apply to --engine generated only");
  if (o.engine == "chen-yang" && o.jacobian) {
    throw UsageError(
        "--jacobian is not available with --engine chen-yang: the Jacobians come from the "
        "recursive runtime's analytic derivatives, and the Chen-Yang engine is the reference "
        "for M, C and N only; use --engine numeric");
  }
  const ResolvedModel resolved = load_model(o.path);
  const int n = resolved.nv();
  // A missing --q or --qd means zeros.
  auto vector_or_zero = [n](const CLI::Option* option, const char* name, const std::string& text) {
    return option->count() > 0 ? parse_vector(name, text, n)
                               : Eigen::VectorXd(Eigen::VectorXd::Zero(n));
  };
  const Eigen::VectorXd q = vector_or_zero(o.q_option, "--q", o.q);
  const Eigen::VectorXd qd = vector_or_zero(o.qd_option, "--qd", o.qd);
  const bool has_qdd = o.qdd_option->count() > 0, has_tau = o.tau_option->count() > 0;
  const Eigen::VectorXd qdd = has_qdd ? parse_vector("--qdd", o.qdd, n) : Eigen::VectorXd();
  const Eigen::VectorXd tau = has_tau ? parse_vector("--tau", o.tau, n) : Eigen::VectorXd();

  const Eigen::VectorXd* qdd_in = has_qdd ? &qdd : nullptr;
  const Eigen::VectorXd* tau_in = has_tau ? &tau : nullptr;
  const EvalResult r =
      o.engine == "chen-yang"   ? eval_chen_yang(resolved, q, qd, qdd_in, tau_in)
      : o.engine == "generated" ? eval_generated(resolved, o, q, qd, qdd_in, tau_in)
                                : eval_numeric(resolved, q, qd, qdd_in, tau_in, o.jacobian);

  // Built completely before anything is printed, so that an error leaves stdout empty.
  JsonObjectWriter out;
  out.add_string("model", resolved.name);
  out.add_string("engine", o.engine);
  out.add_vector("q", q);
  out.add_vector("qd", qd);
  out.add_matrix("M", r.M);
  out.add_matrix("C", r.C);
  out.add_vector("N", r.N);
  out.add_vector("bias", r.bias);
  if (has_qdd) out.add_vector("tau", r.tau);
  if (has_tau) out.add_vector("qdd", r.qdd);
  if (o.jacobian) {
    out.add_matrix("dfdx", r.dfdx);
    out.add_matrix("dfdu", r.dfdu);
  }
  std::cout << out.str();
  return kExitOk;
}

CLI::Option* add_number_list(CLI::App& app, const std::string& name, std::string& value,
                             const std::string& help) {
  number_list_options().insert(name);
  return app.add_option(name, value, help)->type_name("X1,X2,..");
}

}  // namespace

void add_eval_command(CLI::App& root, Commands& commands) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* app = root.add_subcommand(
      "eval", "Evaluate M, C, N and the bias (and tau, qdd, Jacobians) at one state, as JSON");
  add_model_file_argument(*app, o->path);
  o->q_option = add_number_list(*app, "--q", o->q, "Joint positions (rad or m); default zeros");
  o->qd_option = add_number_list(*app, "--qd", o->qd, "Joint velocities; default zeros");
  o->qdd_option = add_number_list(*app, "--qdd", o->qdd,
                                  "Joint accelerations: adds \"tau\", the inverse dynamics");
  o->tau_option = add_number_list(*app, "--tau", o->tau,
                                  "Joint forces (N m or N): adds \"qdd\", the forward dynamics");
  app->add_flag("--jacobian", o->jacobian,
                "Add \"dfdx\" (2n x 2n) and \"dfdu\" (2n x n), the Jacobians of "
                "x' = f(x, tau) with x = [q; qd], at tau = --tau, else the tau of --qdd, else 0 "
                "(numeric and generated engines)");
  app->add_option("--engine", o->engine,
                  "numeric (the recursive runtime), chen-yang (the matrix-form reference "
                  "engine) or generated (the generated code, compiled with $CC or cc into a "
                  "shared object cached by content hash in $MBGEN_CACHE_DIR, else "
                  "~/.cache/mbgen)")
      ->check(CLI::IsMember({"numeric", "chen-yang", "generated"}))
      ->capture_default_str();
  app->add_option("--scalar", o->scalar, "With --engine generated: double or float code")
      ->check(CLI::IsMember({"double", "float"}))
      ->capture_default_str();
  app->add_option("--target", o->target,
                  "With --engine generated: portable or blackfin (linked against mbgen's host "
                  "implementation of the Blackfin DSP library)")
      ->check(CLI::IsMember({"portable", "blackfin"}))
      ->capture_default_str();
  app->footer("Vectors are comma-separated, one value per degree of freedom in the order of q "
              "(the joint indices of `mbgen describe`), e.g. --q 0.1,-0.2 or --q \"0.1, -0.2\". "
              "Numbers are printed with 17 significant digits, so they read back exactly.");
  commands.push_back({app, [o] { return run_eval(*o); }});
}

}  // namespace mbgen::cli
