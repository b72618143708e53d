// `mbgen profile` and the operation counting behind it: the counting scalar against counts
// derived by hand, the counting model's charges against the generator's, the EKF's n^3 term
// against its hand-derived coefficient, and the command's JSON and text.
#include "mbgen/control/control.hpp"
#include "mbgen/control/ekf_dense.hpp"
#include "mbgen/targets/cortex_m4.hpp"
#include "mbgen/generator/emit.hpp"
#include "mbgen/profile/op_counting.hpp"
#include "mbgen/profile/profile.hpp"
#include "mbgen/topology/model_io.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "support/process.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using mbgen::profile::CountingModel;
using mbgen::profile::CountingScalar;
using mbgen::profile::OperationTally;
using mbgen::profile::count_operations;
using nlohmann::json;

// ---- Running the mbgen binary. ----------------------------------------------------------------

using mbgen::testing::RunOptions;
using mbgen::testing::RunResult;
using mbgen::testing::TempDir;
using mbgen::testing::describe;

// Runs mbgen with `args`; `path` (if not empty) replaces PATH in its environment, and CC is
// unset, so that the tools the profile looks for can be hidden.
RunResult run_mbgen(const std::vector<std::string>& args, const std::string& path = "") {
  std::vector<std::string> command = {MBGEN_EXE};
  command.insert(command.end(), args.begin(), args.end());
  RunOptions options;
  if (!path.empty()) {
    options.set_env.push_back({"PATH", path});
    options.unset_env.push_back("CC");
  }
  return mbgen::testing::run_program(command, options);
}

std::string example(const std::string& name) {
  return std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/" + name;
}

// The quick profile: one short batch per timing, Cortex-M4F from the cost table.
const std::vector<std::string> kQuick = {"--repeat", "1", "--batch-ms", "1", "--no-emulator"};

std::vector<std::string> args(std::vector<std::string> a, const std::vector<std::string>& more) {
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

// A planar chain of n backbones hanging from a locked mount, every hinge axis horizontal (as
// examples/topologies/pendulum2.json): gravity couples every joint to every other, so the
// EKF's Jacobians have no structural zeros beyond F's [0 I] top half.
mbgen::ResolvedModel planar_chain(int n) {
  std::string text =
      "{\"name\": \"chain\", \"gravity\": [0, 0, -9.81], \"base\": {\"module\": \"mount\", "
      "\"position\": [0, 0, 1], \"rpy\": [0, 1.5707963267948966, 0]}, \"modules\": [{\"id\": "
      "\"mount\", \"type\": \"backbone\", \"locked\": true}";
  for (int i = 0; i < n; ++i)
    text += fmt::format(", {{\"id\": \"m{}\", \"type\": \"backbone\", \"parent\": \"{}\", "
                        "\"parent_dock\": \"front\", \"dock\": \"rear\"}}",
                        i, i == 0 ? std::string("mount") : fmt::format("m{}", i - 1));
  return mbgen::load_model_text(text + "]}", fmt::format("chain{}", n));
}

// ---- The counting scalar. ---------------------------------------------------------------------

TEST(CountingScalar, MatrixProductCountsNCubedMultipliesAndNSquaredNMinusOneAdds) {
  // C = A B for n x n, each entry a[i][0] b[0][j] + ... + a[i][n-1] b[n-1][j]: n multiplies and
  // n - 1 additions per entry, n^2 entries.
  for (int n : {1, 2, 3, 5}) {
    std::vector<CountingScalar> A(n * n), B(n * n), C(n * n);
    for (int i = 0; i < n * n; ++i) {
      A[i] = 0.5 + i;
      B[i] = 2.0 - i;
    }
    const OperationTally t = count_operations([&] {
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          CountingScalar s = A[i * n] * B[j];
          for (int k = 1; k < n; ++k) s += A[i * n + k] * B[k * n + j];
          C[i * n + j] = s;
        }
    });
    EXPECT_EQ(t.ops.mul, n * n * n) << n;
    EXPECT_EQ(t.ops.add, n * n * (n - 1)) << n;
    EXPECT_EQ(t.ops.div + t.ops.trig + t.ops.sqrt + t.compare + t.neg, 0) << n;
    // And the values are the double product's.
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        double s = 0;
        for (int k = 0; k < n; ++k) s += (0.5 + i * n + k) * (2.0 - (k * n + j));
        EXPECT_DOUBLE_EQ(C[i * n + j].value(), s);
      }
  }
}

TEST(CountingScalar, EachOperatorCountsOnceInItsClass) {
  CountingScalar a = 3.0, b = 4.0;
  OperationTally t = count_operations([&] {
    CountingScalar c = a - b;    // add
    c += 2;                      // add
    c = -c * a / b;              // neg, mul, div
    volatile bool less = c < a;  // compare
    (void)less;
    c = mbgen::control::math_abs(c);   // the control headers' template: compare (+ neg if < 0)
    c = math_sqrt(c) + sin(a) * cos(b);  // sqrt, 2 trig, mul, add
    a = c;
  });
  EXPECT_EQ(t.ops.add, 3);
  EXPECT_EQ(t.ops.mul, 2);
  EXPECT_EQ(t.ops.div, 1);
  EXPECT_EQ(t.ops.sqrt, 1);
  EXPECT_EQ(t.ops.trig, 2);
  EXPECT_EQ(t.compare, 2);
  // c = -(1) * 3 / 4 = -0.75 < 0: math_abs negates it, the second neg.
  EXPECT_EQ(t.neg, 2);
  EXPECT_DOUBLE_EQ(a.value(), std::sqrt(0.75) + std::sin(3.0) * std::cos(4.0));
}

TEST(CountingScalar, CholeskyOfThreeByThreeCountsAsDerivedByHand) {
  // cholesky_factor (control/matrix.hpp), column j: d = a_jj - sum_{k<j} l_jk^2 (j mul, j add),
  // one compare, one sqrt and one divide (1 / d); each of the n-1-j rows below: j mul, j add and
  // one mul by 1 / d. For n = 3: mul = sum_j j + (n-1-j)(j+1) = 2 + 3 + 2 = 7,
  // add = sum_j j (n - j) = 0 + 2 + 2 = 4, div = sqrt = compare = 3.
  std::vector<CountingScalar> A = {4, 2, 1, 2, 5, 3, 1, 3, 6};
  bool ok = false;
  const OperationTally t =
      count_operations([&] { ok = mbgen::control::cholesky_factor(A.data(), 3); });
  ASSERT_TRUE(ok);
  EXPECT_EQ(t.ops.mul, 7);
  EXPECT_EQ(t.ops.add, 4);
  EXPECT_EQ(t.ops.div, 3);
  EXPECT_EQ(t.ops.sqrt, 3);
  EXPECT_EQ(t.compare, 3);
  EXPECT_EQ(t.neg, 0);
  EXPECT_DOUBLE_EQ(A[0].value(), 2.0);   // l_00 = sqrt(4)
  EXPECT_DOUBLE_EQ(A[3].value(), 1.0);   // l_10 = 2 / 2
  EXPECT_DOUBLE_EQ(A[4].value(), 2.0);   // l_11 = sqrt(5 - 1)
}

// ---- The counting model. ----------------------------------------------------------------------

TEST(CountingModel, ChargesTheGeneratedFunctionsCountsAndReturnsTheModelsValues) {
  const mbgen::ResolvedModel model = mbgen::load_model_file(example("pendulum2.json"));
  const mbgen::NumericModel numeric(model);
  mbgen::generator::GenerateOptions options;
  const auto code = mbgen::generator::generate(model, options);
  const CountingModel<mbgen::NumericModel> counting(numeric, 2,
                                                    mbgen::profile::function_costs(code));
  std::vector<CountingScalar> q = {0.3, -0.2}, qd = {0.5, 1.0}, tau = {0.1, -0.4}, qdd(2), M(4),
                              C(4), N(2);
  for (const auto& f : code.functions) {
    OperationTally t;
    if (f.name == "forward_dynamics") {
      t = count_operations([&] { counting.forward_dynamics(q.data(), qd.data(), tau.data(),
                                                           qdd.data()); });
    } else if (f.name == "dynamics_terms") {
      t = count_operations([&] { counting.dynamics_terms(q.data(), qd.data(), M.data(),
                                                         C.data(), N.data()); });
    } else {
      continue;
    }
    EXPECT_EQ(t.ops.add, f.ops.add) << f.name;
    EXPECT_EQ(t.ops.mul, f.ops.mul) << f.name;
    EXPECT_EQ(t.ops.div, f.ops.div) << f.name;
    EXPECT_EQ(t.ops.trig, f.ops.trig) << f.name;
    EXPECT_EQ(t.ops.sqrt, f.ops.sqrt) << f.name;
  }
  double qv[2] = {0.3, -0.2}, qdv[2] = {0.5, 1.0}, tv[2] = {0.1, -0.4}, a[2], Mv[4];
  numeric.forward_dynamics(qv, qdv, tv, a);
  numeric.mass_matrix(qv, Mv);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(qdd[i].value(), a[i]);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(M[i].value(), Mv[i]);
}

// ---- The EKF's counts. ------------------------------------------------------------------------

// Multiplies in one EKF prediction of the chain of n, the model's own functions charged nothing
// (so only the filter's matrix work counts), after two predict-correct cycles.
long predict_multiplies(int n) {
  const mbgen::ResolvedModel model = planar_chain(n);
  const mbgen::NumericModel numeric(model);
  mbgen::profile::FunctionCosts free;
  for (const char* f : {"mass_matrix", "gravity", "coriolis", "forward_dynamics",
                        "state_jacobians", "dynamics_terms", "inverse_dynamics"})
    free[f] = {};
  const CountingModel<mbgen::NumericModel> counting(numeric, n, free);
  // The dense filter of the first version (control/ekf_dense.hpp), for which the cubic below was
  // derived.
  using Control = mbgen::control::Control<CountingModel<mbgen::NumericModel>, 8, CountingScalar,
                                          mbgen::control::DenseEkf<CountingScalar, 8>>;
  auto c = std::make_unique<Control>();
  EXPECT_TRUE(c->init(counting, mbgen::control::kComputedTorque, mbgen::control::kEkfEstimator,
                      CountingScalar(1e-3)));
  // Computed torque with nonzero gains and a desired acceleration, so that the filter's state
  // moves (with zero gains the torque would cancel gravity exactly and qd stay exactly 0).
  for (int i = 0; i < n; ++i) {
    c->strategy().gains().Kp(i, i) = 400.0;
    c->strategy().gains().Kd(i, i) = 40.0;
  }
  std::vector<CountingScalar> q_d(n), qd_d(n), qdd_d(n), y(n), tau(n);
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < n; ++i) {
      q_d[i] = 0.1 * (i + 1);
      qd_d[i] = 0.3 - 0.1 * i;
      qdd_d[i] = 0.5 - 0.2 * i;
      y[i] = 0.08 * (i + 1) - 0.02 + 1e-3 * k * (i + 1);
    }
    c->step(q_d.data(), qd_d.data(), qdd_d.data(), y.data(), tau.data());
  }
  return count_operations([&] {
           c->ekf().predict(counting, c->tau(), c->terms(), CountingScalar(1e-3));
         }).ops.mul;
}

TEST(EkfCounts, PredictionsMultipliesFollowTheHandDerivedCubic) {
  // One prediction with m = 2n (ekf.hpp and matrix.hpp as written), counting multiplies:
  //   A = I + (h/4) F:                    m^2
  //   3 x { F A (F's top half is [0 I], one nonzero per row; bottom half dense): n m + n m^2,
  //         except the first: A's top rows are then [I (h/4) I], two nonzeros each, which the
  //         product skips on the right too: n m + n (2 n + n m), 2 n^3 - 2 n^2 fewer;
  //         A = I + (h/k) F A: m^2 }
  //   RK4 stage 1: C qd (n^2), Cholesky of M ((n^3 - n) / 6, and n (n - 1) / 2 by the column's
  //   reciprocal pivot), its solve (n (n - 1)); stages 2-4: 2 m each; the final sum: 3 m
  //   A P (A dense): m^3; A (A P)^T, upper triangle: m^2 (m + 1) / 2; + W Q W^T: m^2;
  //   symmetrize: m (m - 1) / 2 (halving by a multiply)
  // = 133/6 n^3 + 69/2 n^2 + 46/3 n.
  // (n = 1 has a structural zero more: one joint has no velocity coupling, so Y = 0.)
  for (int n : {2, 3, 4, 5}) {
    const long expected = (133L * n * n * n + 207L * n * n + 92L * n) / 6;
    EXPECT_EQ(predict_multiplies(n), expected) << "chain of " << n;
  }
}

// ---- The command. ---------------------------------------------------------------------------

TEST(ProfileCommand, JsonHasTheRequiredNamesInOrderAndEveryRequiredKey) {
  const RunResult r = run_mbgen(args({"profile", example("pendulum2.json"), "--json"}, kQuick));
  ASSERT_EQ(r.code, 0) << describe(r);
  const json j = json::parse(r.out);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("topology"), "pendulum2.json");
  // The required keys in the required order, in the text itself.
  const std::size_t topology_at = r.out.find("\"topology\""), functions_at =
                                                                   r.out.find("\"functions\"");
  ASSERT_NE(topology_at, std::string::npos);
  ASSERT_NE(functions_at, std::string::npos);
  EXPECT_LT(topology_at, functions_at);
  EXPECT_EQ(r.out.find_first_not_of(" \n{"), topology_at);
  const std::vector<std::string> names = {"mass_matrix", "bias", "coriolis",
                                          "inverse_dynamics_derivatives", "forward_dynamics",
                                          "ekf_predict", "ekf_correct", "control_step",
                                          "ekf_predict_dense", "ekf_correct_dense",
                                          "control_step_dense"};
  ASSERT_EQ(j.at("functions").size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    const json& f = j.at("functions").at(i);
    EXPECT_EQ(f.at("name"), names[i]);
    for (const char* key : {"add", "mul", "div", "trig", "sqrt"})
      EXPECT_TRUE(f.at("ops").at(key).is_number_integer()) << names[i] << " " << key;
    EXPECT_GT(f.at("host_ns").at("generated").get<double>(), 0.0) << names[i];
    EXPECT_GT(f.at("host_ns").at("numeric").get<double>(), 0.0) << names[i];
    EXPECT_GT(f.at("blackfin_cycles").get<double>(), 0.0) << names[i];
    EXPECT_GT(f.at("cortex_m4_cycles").get<double>(), 0.0) << names[i];
    EXPECT_EQ(f.at("cortex_m4_source"), "cost-table") << names[i];
    EXPECT_TRUE(f.at("cortex_m4_cycles_numeric").is_null()) << names[i];   // QEMU's only
  }
  // Each function object starts with the required keys, in order.
  std::size_t at = functions_at;
  for (const std::string& name : names) {
    at = r.out.find("{\"name\": \"" + name + "\"", at);
    ASSERT_NE(at, std::string::npos) << name;
    const std::size_t ops = r.out.find("\"ops\"", at), host = r.out.find("\"host_ns\"", at),
                      bf = r.out.find("\"blackfin_cycles\"", at),
                      m4 = r.out.find("\"cortex_m4_cycles\"", at);
    EXPECT_LT(ops, host) << name;
    EXPECT_LT(host, bf) << name;
    EXPECT_LT(bf, m4) << name;
  }
}

TEST(ProfileCommand, GeneratedFunctionsOpsAreTheGeneratorsAndCyclesAreOpsTimesTheTable) {
  const RunResult r = run_mbgen(args({"profile", example("pendulum2.json"), "--json"}, kQuick));
  ASSERT_EQ(r.code, 0) << describe(r);
  const json j = json::parse(r.out);
  const mbgen::ResolvedModel model = mbgen::load_model_file(example("pendulum2.json"));
  mbgen::generator::GenerateOptions portable;
  portable.scalar = mbgen::generator::Scalar::Float;
  mbgen::generator::GenerateOptions blackfin = portable;
  blackfin.target = mbgen::generator::Target::Blackfin;
  const auto costs = mbgen::profile::function_costs(mbgen::generator::generate(model, portable));
  const auto bf_costs =
      mbgen::profile::function_costs(mbgen::generator::generate(model, blackfin));

  // The two figures for the BF561's emulated float; the rest of the table is the JSON's.
  const json& bt = j.at("cost_tables").at("blackfin");
  EXPECT_EQ(bt.at("mul").get<double>(), 70.0);
  EXPECT_EQ(bt.at("div").get<double>(), 250.0);
  const json& mt = j.at("cost_tables").at("cortex_m4");
  auto cycles = [](const json& ops, const json& table, long compare, long neg, bool loop) {
    const double arithmetic = ops.at("add").get<double>() + ops.at("mul").get<double>() +
                              ops.at("div").get<double>() + ops.at("trig").get<double>() +
                              ops.at("sqrt").get<double>();
    return ops.at("add").get<double>() * table.at("add").get<double>() +
           ops.at("mul").get<double>() * table.at("mul").get<double>() +
           ops.at("div").get<double>() * table.at("div").get<double>() +
           ops.at("trig").get<double>() * table.at("trig").get<double>() +
           ops.at("sqrt").get<double>() * table.at("sqrt").get<double>() +
           compare * table.at("compare").get<double>() + neg * table.at("neg").get<double>() +
           arithmetic * (table.at("memory").get<double>() +
                         (loop ? table.at("loop").get<double>() : 0.0));
  };
  for (const json& f : j.at("functions")) {
    const std::string name = f.at("name");
    const json& bops = f.at("blackfin_ops");
    // Loop code: the counted functions, not the generated straight-line ones.
    const bool loop = f.at("loop_code").get<bool>();
    EXPECT_EQ(loop, name.rfind("ekf_", 0) == 0 || name.rfind("control_step", 0) == 0) << name;
    EXPECT_EQ(f.at("blackfin_cycles").get<double>(),
              cycles(bops, bt, bops.at("compare"), bops.at("neg"), loop))
        << name;
    // The Blackfin range: the mul and div within 15 %, the reasoned figures from 0.7 to
    // 1.4 times, the loop allowance 1 to 4 (docs/profile.md), written out here.
    const json low = {{"add", 56.0},      {"mul", 59.5}, {"div", 212.5}, {"trig", 875.0},
                      {"sqrt", 245.0},    {"compare", 14.0}, {"neg", 2.0}, {"memory", 0.0},
                      {"loop", 1.0}};
    const json high = {{"add", 112.0},    {"mul", 80.5}, {"div", 287.5}, {"trig", 1750.0},
                       {"sqrt", 490.0},   {"compare", 28.0}, {"neg", 2.0}, {"memory", 0.0},
                       {"loop", 4.0}};
    const json& range = f.at("blackfin_cycles_range");
    EXPECT_NEAR(range.at(0).get<double>(),
                cycles(bops, low, bops.at("compare"), bops.at("neg"), loop), 0.5) << name;
    EXPECT_NEAR(range.at(1).get<double>(),
                cycles(bops, high, bops.at("compare"), bops.at("neg"), loop), 0.5) << name;
    EXPECT_EQ(f.at("cortex_m4_cycles").get<double>(),
              cycles(f.at("ops"), mt, f.at("other_ops").at("compare"),
                     f.at("other_ops").at("neg"), loop))
        << name;
    const auto found = costs.find(name);
    if (found == costs.end()) continue;   // the EKF and the control step: counted
    const json& ops = f.at("ops");
    EXPECT_EQ(ops.at("add").get<long>(), found->second.add) << name;
    EXPECT_EQ(ops.at("mul").get<long>(), found->second.mul) << name;
    EXPECT_EQ(ops.at("div").get<long>(), found->second.div) << name;
    EXPECT_EQ(ops.at("trig").get<long>(), found->second.trig) << name;
    EXPECT_EQ(ops.at("sqrt").get<long>(), found->second.sqrt) << name;
    const auto& b = bf_costs.at(name);
    EXPECT_EQ(bops.at("add").get<long>(), b.add) << name;
    EXPECT_EQ(bops.at("mul").get<long>(), b.mul) << name;
    EXPECT_EQ(bops.at("div").get<long>(), b.div) << name;
    EXPECT_EQ(bops.at("sqrt").get<long>(), b.sqrt) << name;
  }
  // The control step contains the EKF: its counts are at least the prediction's plus the
  // correction's, plus the dynamics terms it evaluates.
  const json& fs = j.at("functions");
  for (const char* key : {"add", "mul", "div"})
    EXPECT_GE(fs.at(7).at("ops").at(key).get<long>(),
              fs.at(5).at("ops").at(key).get<long>() + fs.at(6).at("ops").at(key).get<long>() +
                  costs.at("dynamics_terms").add * (std::string(key) == "add") +
                  costs.at("dynamics_terms").mul * (std::string(key) == "mul"))
        << key;
}

TEST(ProfileCommand, BlackfinCountsDifferFromPortableOnlyByTheGeneratedFunctionsCalled) {
  // The two builds of the matrix layer do the same arithmetic (the DSP library's vecsmlt +
  // vecvadd are add_scaled's multiply and add; the sparse products are shared), so one
  // prediction differs only by the Blackfin target's state_jacobians and its four RK4
  // forward_dynamics calls (control/ekf.hpp: every stage from the forward dynamics); the
  // correction calls no model function and is the same; the step differs by the prediction's difference (its
  // dynamics_terms is the same generated code in both targets).
  const RunResult r = run_mbgen(args({"profile", example("pendulum2.json"), "--json"}, kQuick));
  ASSERT_EQ(r.code, 0) << describe(r);
  const json j = json::parse(r.out);
  const mbgen::ResolvedModel model = mbgen::load_model_file(example("pendulum2.json"));
  mbgen::generator::GenerateOptions portable;
  portable.scalar = mbgen::generator::Scalar::Float;
  mbgen::generator::GenerateOptions blackfin = portable;
  blackfin.target = mbgen::generator::Target::Blackfin;
  const auto p = mbgen::profile::function_costs(mbgen::generator::generate(model, portable));
  const auto b = mbgen::profile::function_costs(mbgen::generator::generate(model, blackfin));
  ASSERT_EQ(b.at("dynamics_terms").total(), p.at("dynamics_terms").total());
  const json& fs = j.at("functions");
  auto field = [](const mbgen::generator::OpCounts& o, const std::string& key) {
    return key == "add" ? o.add : key == "mul" ? o.mul : key == "div" ? o.div
                        : key == "trig" ? o.trig : o.sqrt;
  };
  for (const std::string key : {"add", "mul", "div", "trig", "sqrt"}) {
    const long model_difference =
        field(b.at("state_jacobians"), key) - field(p.at("state_jacobians"), key) +
        4 * (field(b.at("forward_dynamics"), key) - field(p.at("forward_dynamics"), key));
    for (int i : {5, 7})
      EXPECT_EQ(fs.at(i).at("blackfin_ops").at(key).get<long>() -
                    fs.at(i).at("ops").at(key).get<long>(),
                model_difference)
          << fs.at(i).at("name") << " " << key;
    EXPECT_EQ(fs.at(6).at("blackfin_ops").at(key), fs.at(6).at("ops").at(key)) << key;
  }
  for (int i : {5, 6, 7})
    EXPECT_EQ(fs.at(i).at("blackfin_ops").at("compare"), fs.at(i).at("other_ops").at("compare"));
}

TEST(ProfileCommand, TextHasTheTableAndTheVerdicts) {
  const RunResult r = run_mbgen(args({"profile", example("pendulum2.json")}, kQuick));
  ASSERT_EQ(r.code, 0) << describe(r);
  for (const char* name : {"mass_matrix", "ekf_predict", "control_step"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
  EXPECT_NE(r.out.find("Verdict: Cortex-M4F at 168 MHz: control step"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("Verdict: Blackfin BF561 at 600 MHz: control step"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("goal 1000 Hz"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("goal 100 Hz"), std::string::npos) << r.out;
}

TEST(ProfileCommand, VerdictFollowsTheClock) {
  // The same counts at a clock too slow for the goal: the verdict says so and names the clock
  // that would do, cycles x goal rate.
  const RunResult r = run_mbgen(args({"profile", example("pendulum2.json"), "--json",
                                      "--blackfin-mhz", "0.5", "--cortex-m4-mhz", "1000"},
                                     kQuick));
  ASSERT_EQ(r.code, 0) << describe(r);
  const json j = json::parse(r.out);
  const json& bf = j.at("goal").at("blackfin");
  const double cycles = j.at("functions").at(7).at("blackfin_cycles").get<double>();
  EXPECT_FALSE(bf.at("fits").get<bool>());
  EXPECT_DOUBLE_EQ(bf.at("required_mhz").get<double>(), cycles * 100.0 / 1e6);
  EXPECT_NE(bf.at("text").get<std::string>().find("does NOT fit"), std::string::npos);
  EXPECT_TRUE(j.at("goal").at("cortex_m4").at("fits").get<bool>());
}

TEST(ProfileCommand, BadInputExitsTwoNamingTheFile) {
  const RunResult missing = run_mbgen({"profile", "no_such_topology.json", "--no-emulator"});
  EXPECT_EQ(missing.code, 2) << describe(missing);
  EXPECT_NE(missing.err.find("no_such_topology.json"), std::string::npos) << describe(missing);
  EXPECT_TRUE(missing.out.empty()) << describe(missing);
  const RunResult scalar =
      run_mbgen({"profile", example("pendulum2.json"), "--scalar", "half", "--no-emulator"});
  EXPECT_EQ(scalar.code, 2) << describe(scalar);
  const RunResult repeat =
      run_mbgen({"profile", example("pendulum2.json"), "--repeat", "0", "--no-emulator"});
  EXPECT_EQ(repeat.code, 2) << describe(repeat);
}

TEST(ProfileCommand, MissingEmulatorFallsBackToTheCostTableUnlessRequired) {
  // A PATH with the host compiler and assembler only: no arm-none-eabi-gcc, no qemu-system-arm.
  TempDir bin;
  for (const char* tool : {"cc", "as", "ld"}) {
    const fs::path target = fs::path("/usr/bin") / tool;
    if (fs::exists(target)) fs::create_symlink(target, bin.path() / tool);
  }
  const std::string path = bin.path().string();
  const RunResult fallback =
      run_mbgen({"profile", example("pendulum2.json"), "--json", "--repeat", "1", "--batch-ms",
                 "1"}, path);
  ASSERT_EQ(fallback.code, 0) << describe(fallback);
  const json j = json::parse(fallback.out);
  EXPECT_EQ(j.at("cortex_m4_source"), "cost-table");
  EXPECT_NE(j.at("emulator_note").get<std::string>().find("cost table"), std::string::npos)
      << j.at("emulator_note");
  for (const json& f : j.at("functions")) EXPECT_EQ(f.at("cortex_m4_source"), "cost-table");
  const RunResult text = run_mbgen({"profile", example("pendulum2.json"), "--repeat", "1",
                                    "--batch-ms", "1"}, path);
  ASSERT_EQ(text.code, 0) << describe(text);
  EXPECT_NE(text.out.find("(Cortex-M4F cycles from the cost table"), std::string::npos)
      << text.out;

  const RunResult required = run_mbgen({"profile", example("pendulum2.json"), "--emulator",
                                        "--repeat", "1", "--batch-ms", "1"}, path);
  EXPECT_EQ(required.code, 2) << describe(required);
  EXPECT_NE(required.err.find("--emulator"), std::string::npos) << describe(required);
  EXPECT_TRUE(required.out.empty()) << describe(required);
}

// The one test that builds and runs the Cortex-M4F profile image (about 10 s for the double
// pendulum): it must fail, not skip, in CI when the toolchain or QEMU is missing.
TEST(ProfileCommand, CortexM4CyclesComeFromQemuWhenAvailable) {
  try {
    mbgen::targets::require_qemu(mbgen::targets::find_arm_toolchain());
  } catch (const std::exception& e) {
    const char* ci = std::getenv("CI");
    if (ci && std::string(ci) == "true")
      FAIL() << "CI needs the ARM toolchain and QEMU: " << e.what();
    GTEST_SKIP() << "no ARM toolchain or QEMU here: " << e.what();
  }
  const RunResult r = run_mbgen({"profile", example("pendulum2.json"), "--json", "--emulator",
                                 "--repeat", "1", "--batch-ms", "1"});
  ASSERT_EQ(r.code, 0) << describe(r);
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("cortex_m4_source"), "qemu");
  std::map<std::string, long> count;
  for (const json& f : j.at("functions")) {
    const std::string name = f.at("name");
    EXPECT_EQ(f.at("cortex_m4_source"), "qemu") << name;
    count[name] = f.at("cortex_m4_instructions").get<long>();
    EXPECT_GT(count[name], 0) << name;
    // Cycles are the instructions weighted by the Cortex-M4 manual's counts (docs/targets.md):
    // none takes less than one cycle, none more than 17 (a load or store of 16 registers).
    const double cycles = f.at("cortex_m4_cycles").get<double>();
    EXPECT_GE(cycles, static_cast<double>(count[name])) << name;
    EXPECT_LE(cycles, 17.0 * static_cast<double>(count[name])) << name;
  }
  // The numeric fallback's counts beside the generated code's, for the model functions only.
  std::map<std::string, long> numeric;
  for (const json& f : j.at("functions")) {
    const std::string name = f.at("name");
    const json& n = f.at("cortex_m4_cycles_numeric");
    if (name.rfind("ekf_", 0) == 0 || name.rfind("control_step", 0) == 0) {   // also *_dense
      EXPECT_TRUE(n.is_null()) << name;
    } else {
      ASSERT_TRUE(n.is_number_integer()) << name;
      numeric[name] = n.get<long>();
      EXPECT_GT(numeric[name], 0) << name;
    }
  }
  // Its forward dynamics on the double pendulum computes a bias, M (sharing their joint
  // transforms) and a 2 x 2 factorisation: more than either of the two alone.
  EXPECT_GT(numeric["forward_dynamics"], numeric["bias"]);
  EXPECT_GT(numeric["forward_dynamics"], numeric["mass_matrix"]);
  // The firmware's control step runs the prediction, the correction and the dynamics terms
  // (at least a mass matrix's worth) among other things.
  EXPECT_GT(count["control_step"],
            count["ekf_predict"] + count["ekf_correct"] + count["mass_matrix"]);
  // Each function executes at least one instruction per two counted operations (a fused
  // multiply-add does two in one).
  for (const json& f : j.at("functions")) {
    const json& o = f.at("ops");
    const long ops = o.at("add").get<long>() + o.at("mul").get<long>() +
                     o.at("div").get<long>() + o.at("sqrt").get<long>();
    EXPECT_GE(2 * count[f.at("name").get<std::string>()], ops) << f.at("name");
  }
}

}  // namespace
