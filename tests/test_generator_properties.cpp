// Properties of the emitted code itself: it compiles as strict C99 and as freestanding-style
// C++, generation is byte-for-byte deterministic, the inertial parameters can be inputs,
// operation counts grow polynomially with the number of modules, constants are the shortest
// decimals that read back, and inlining a temporary into its single use changes neither a
// result nor an operation count.
#include "mbgen/dynamics/dynamics.hpp"
#include "mbgen/generator/c_printer.hpp"
#include "mbgen/generator/compiled_model.hpp"
#include "mbgen/generator/function_registry.hpp"
#include "mbgen/spatial/rigid_motion.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/compare.hpp"
#include "support/process.hpp"
#include "support/random_models.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

namespace mbgen {
namespace {

namespace fs = std::filesystem;
using generator::GenerateOptions;
using generator::Scalar;
using generator::Target;

ResolvedModel example(const std::string& name) {
  return load_model_file(std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/" + name + ".json");
}

std::string snake_topology(int n) {
  std::string text = fmt::format(
      "{{\"name\": \"snake{}\", \"base\": {{\"module\": \"m0\", \"position\": [0, 0, 0.05]}}, "
      "\"modules\": [{{\"id\": \"m0\", \"type\": \"backbone\"}}", n);
  for (int i = 1; i < n; ++i)
    text += fmt::format(", {{\"id\": \"m{}\", \"type\": \"backbone\", \"parent\": \"m{}\", "
                        "\"parent_dock\": \"front\"}}", i, i - 1);
  return text + "]}";
}

// A fresh folder holding the generated files (and the host DSP library for Blackfin code).
fs::path write_generated(const generator::GeneratedCode& code, const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("mbgen-props-{}-{}", tag, getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& f : code.files) std::ofstream(dir / f.name, std::ios::binary) << f.text;
  for (const auto& f : generator::blackfin_host_library_files())
    std::ofstream(dir / f.name, std::ios::binary) << f.text;
  return dir;
}

// Runs a compiler: "" if it succeeds, else its exit code and messages.
std::string compile(const std::vector<std::string>& argv) {
  const testing::RunResult r = testing::run_program(argv);
  return r.code == 0 ? std::string() : testing::describe(r);
}

TEST(EmittedCodeTest, CompilesAsStrictC99AndAsCppWithoutExceptionsOrRtti) {
  // The quadruped, and the horizontal snake, whose gravity reads no input at all (an unused
  // parameter must not warn); with symbolic parameters too.
  struct Variant { const char* model; Scalar scalar; Target target; bool params; const char* tag; };
  for (const Variant v : {Variant{"quadruped", Scalar::Double, Target::Portable, false, "pd"},
                          Variant{"quadruped", Scalar::Float, Target::Portable, false, "pf"},
                          Variant{"quadruped", Scalar::Float, Target::Blackfin, false, "bf"},
                          Variant{"snake5", Scalar::Float, Target::Portable, false, "spf"},
                          Variant{"snake5", Scalar::Float, Target::Blackfin, false, "sbf"},
                          Variant{"snake5", Scalar::Double, Target::Portable, true, "spp"}}) {
    const ResolvedModel model = example(v.model);
    GenerateOptions options;
    options.scalar = v.scalar;
    options.target = v.target;
    options.symbolic_parameters = v.params;
    const auto code = generator::generate(model, options);
    const fs::path dir = write_generated(code, v.tag);
    const std::string c_file = (dir / code.source_file).string();
    const std::string include = "-I" + dir.string();
    EXPECT_EQ(compile({"cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", include, "-c",
                       c_file, "-o", (dir / "c.o").string()}), "")
        << v.tag << ": as C99";
    EXPECT_EQ(compile({"c++", "-std=c++11", "-x", "c++", "-Wall", "-Wextra", "-Werror",
                       "-pedantic", "-fno-exceptions", "-fno-rtti", include, "-c", c_file, "-o",
                       (dir / "cpp.o").string()}), "")
        << v.tag << ": as C++";
    // The C++ wrapper, used the way a controller uses a model.
    std::ofstream(dir / "use.cpp") << fmt::format(
        "#include \"{0}\"\n"
        "int main() {{ mbgen_generated::{2} m; {1} q[{3}] = {{0}}, M[{3} * {3}];\n"
        "  m.mass_matrix(q, M); return M[0] > 0 ? 0 : 1; }}\n", code.wrapper_file,
        generator::scalar_name(v.scalar), code.class_name, model.nv());
    EXPECT_EQ(compile({"c++", "-std=c++11", "-Wall", "-Wextra", "-Werror", "-fno-exceptions",
                       "-fno-rtti", include, "-c", (dir / "use.cpp").string(), "-o",
                       (dir / "use.o").string()}), "")
        << v.tag << ": C++ wrapper";
    fs::remove_all(dir);
  }
}

TEST(GenerationTest, IsByteForByteDeterministic) {
  // GiNaC orders terms by symbol creation order across the whole process; generating another
  // model in between shifts that order, and the output must not change.
  const ResolvedModel quadruped = example("quadruped");
  GenerateOptions options;
  options.command_line = "mbgen generate quadruped.json";
  const auto first = generator::generate(quadruped, options);
  generator::generate(example("snake5"), options);
  const auto second = generator::generate(quadruped, options);
  ASSERT_EQ(first.files.size(), second.files.size());
  for (std::size_t i = 0; i < first.files.size(); ++i) {
    EXPECT_EQ(first.files[i].name, second.files[i].name);
    EXPECT_TRUE(first.files[i].text == second.files[i].text) << first.files[i].name << " differs";
  }
}

TEST(GenerationTest, SymbolicInertialParametersReproduceTheNumericModel) {
  testing::RandomTreeOptions tree;
  tree.dof = 5;
  const ResolvedModel resolved = testing::random_tree(321, tree);
  GenerateOptions options;
  options.symbolic_parameters = true;
  const auto compiled = generator::CompiledModel::build(resolved, options);
  // The parameters of each body about its joint's point, world axes at q = 0 (the C header).
  std::vector<double> params;
  for (const ResolvedJoint& j : resolved.joints) {
    const SpatialInertia I = SpatialInertia::from_body(j.body.mass, j.body.com - j.point, j.body.inertia);
    params.insert(params.end(), {I.m, I.h.x(), I.h.y(), I.h.z(), I.Ibar(0, 0), I.Ibar(0, 1),
                                 I.Ibar(0, 2), I.Ibar(1, 1), I.Ibar(1, 2), I.Ibar(2, 2)});
  }
  using MassFn = void (*)(const double*, const double*, double*);
  using BiasFn = void (*)(const double*, const double*, const double*, double*);
  const auto mass = reinterpret_cast<MassFn>(compiled->symbol("mass_matrix"));
  const auto bias = reinterpret_cast<BiasFn>(compiled->symbol("bias"));
  const Model model = build_model(resolved);
  Data data(model);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = testing::random_vector(rng, 5, 2.0), qd = testing::random_vector(rng, 5);
    Eigen::Matrix<double, 5, 5, Eigen::RowMajor> M;
    Eigen::VectorXd b(5);
    mass(q.data(), params.data(), M.data());
    bias(q.data(), qd.data(), params.data(), b.data());
    EXPECT_TRUE(testing::agree(M, mass_matrix(model, data, q), 1e-10));
    EXPECT_TRUE(testing::agree(b, bias_forces(model, data, q, qd), 1e-10));
  }
  // And the parameters really are inputs: doubling every mass and inertia doubles M.
  for (double& p : params) p *= 2.0;
  const Eigen::VectorXd q = testing::random_vector(rng, 5, 2.0);
  Eigen::Matrix<double, 5, 5, Eigen::RowMajor> M2;
  mass(q.data(), params.data(), M2.data());
  EXPECT_TRUE(testing::agree(M2, 2.0 * mass_matrix(model, data, q), 1e-10));
}

TEST(GenerationTest, OperationCountsGrowPolynomiallyWithModules) {
  auto ops = [](int n, const std::string& function) {
    const auto code = generator::generate(load_model_text(snake_topology(n), "snake"), {});
    for (const auto& f : code.functions)
      if (f.name == function) return static_cast<double>(f.ops.total());
    return 0.0;
  };
  // Fitted exponents between 8 and 16 modules: about n^2 for M and n for the RNEA bias.
  const double exponent_M = std::log2(ops(16, "mass_matrix") / ops(8, "mass_matrix"));
  const double exponent_b = std::log2(ops(16, "bias") / ops(8, "bias"));
  EXPECT_LT(exponent_M, 2.3);
  EXPECT_LT(exponent_b, 1.3);
  EXPECT_GT(exponent_M, 1.0);   // and the counts are real: M has n (n + 1) / 2 entries
}


// ---- Constants ------------------------------------------------------------------------------

// Significant digits of a decimal literal ("0.0050" -> 1, "9.81" -> 3, "1.5e-07" -> 2).
int significant_digits(const std::string& text) {
  std::string digits;
  for (char c : text) {
    if (c == 'e') break;
    if (c >= '0' && c <= '9') digits += c;
  }
  const auto first = digits.find_first_not_of('0');
  if (first == std::string::npos) return 0;
  const auto last = digits.find_last_not_of('0');
  return static_cast<int>(last - first + 1);
}

TEST(CPrinterTest, ConstantsAreTheShortestDecimalsThatReadBackExactly) {
  const generator::CPrinter d(Scalar::Double), f(Scalar::Float);
  EXPECT_EQ(d.number(9.81), "9.81");
  EXPECT_EQ(d.number(0.05), "0.05");
  EXPECT_EQ(d.number(2.0), "2.0");
  EXPECT_EQ(d.number(1e-5), "1e-05");
  EXPECT_EQ(d.number(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(f.number(9.81), "9.81f");
  EXPECT_EQ(f.number(2.0), "2.0f");
  EXPECT_EQ(f.number(1.0 / 3.0), "0.33333334f");
  // The float nearest to the double: its 9 significant digits (0.00708333333) would read back
  // as the float below.
  EXPECT_EQ(f.number(0.007083333333333336), "0.0070833336f");
  EXPECT_THROW(f.number(1e40), std::domain_error);

  // Values over many magnitudes, and random bit patterns: each literal reads back as the same
  // double (float: as the float nearest the value), and none with one digit fewer would.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(1.0, 10.0);
  std::uniform_int_distribution<int> exponent(-40, 30);
  for (int k = 0; k < 20000; ++k) {
    double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    if (k % 2) {
      const std::uint64_t bits = rng();
      std::memcpy(&v, &bits, sizeof v);
      if (!std::isfinite(v) || v == 0.0) continue;
    }
    v = std::abs(v);
    const std::string text = d.number(v);
    ASSERT_EQ(std::strtod(text.c_str(), nullptr), v) << text;
    const int p = significant_digits(text);
    if (p > 1) {
      EXPECT_NE(std::strtod(fmt::format("{:.{}e}", v, p - 2).c_str(), nullptr), v) << text;
    }
    if (!(v < 3e38) || static_cast<float>(v) == 0.0f) continue;
    const float x = static_cast<float>(v);
    const std::string literal = f.number(v);
    ASSERT_EQ(literal.back(), 'f') << literal;
    const std::string digits = literal.substr(0, literal.size() - 1);
    ASSERT_EQ(std::strtof(digits.c_str(), nullptr), x) << literal;
    const int q = significant_digits(digits);
    if (q > 1) {
      EXPECT_NE(std::strtof(fmt::format("{:.{}e}", x, q - 2).c_str(), nullptr), x) << literal;
    }
  }
}

// ---- Inlining -------------------------------------------------------------------------------

TEST(CPrinterTest, AnInlinedTemporaryKeepsItsGroupingAndItsPlaceAmongOperands) {
  // t0 = a + b, t1 = a*b and t2 = a/b printed inside their use. Operands are ordered by the
  // temporary's name, as if it were not inlined, and parenthesised where C would group the
  // text differently from the temporary.
  const GiNaC::symbol a("a"), b("b"), c("c"), x("x"), t0("t0"), t1("t1"), t2("t2");
  generator::CPrinter printer(Scalar::Double);
  printer.set_name(t0, generator::Printed{"a + b", "t0", generator::Form::Sum, true});
  printer.set_name(t1, generator::Printed{"a*b", "t1", generator::Form::Product, true});
  printer.set_name(t2, generator::Printed{"a/b", "t2", generator::Form::Quotient, true});
  generator::OpCounts ops;
  EXPECT_EQ(printer.print(c - t0, ops), "c - (a + b)");
  EXPECT_EQ(printer.print(c + t0, ops), "c + (a + b)");
  EXPECT_EQ(printer.print(t0 - c, ops), "a + b - c");        // (a + b) - c: C adds from the left
  EXPECT_EQ(printer.print(-t0 - x, ops), "-(a + b) - x");
  EXPECT_EQ(printer.print(c * t1, ops), "c*(a*b)");
  EXPECT_EQ(printer.print(t1 * x, ops), "a*b*x");            // (a*b)*x
  EXPECT_EQ(printer.print(2 * t1, ops), "2.0*(a*b)");
  EXPECT_EQ(printer.print(c + t1, ops), "c + a*b");
  EXPECT_EQ(printer.print(c * t2, ops), "c*(a/b)");
  EXPECT_EQ(printer.print(c / t2, ops), "c/(a/b)");
  EXPECT_EQ(printer.print(c / t1, ops), "c/(a*b)");
  EXPECT_EQ(printer.print(c * t0, ops), "c*(a + b)");
  EXPECT_EQ(printer.print(GiNaC::sin(t0), ops), "sin(a + b)");
  // Only the operations around the inlined text are counted (its own were, where it was printed).
  generator::OpCounts one;
  printer.print(c - t0, one);
  EXPECT_EQ(one.add, 1);
  EXPECT_EQ(one.total(), 1);
}

// Every output of every registry function at one state, in registry order.
std::vector<std::vector<double>> evaluate_all(const generator::CompiledModel& m,
                                              const std::vector<std::vector<double>>& inputs) {
  const int n = m.nv();
  std::vector<std::vector<double>> out;
  for (const generator::FunctionSpec& f : generator::kEmittedFunctions) {
    const double* in[3] = {};
    double* outs[3] = {};
    for (int k = 0; k < f.inputs.size(); ++k) in[k] = inputs[static_cast<std::size_t>(k)].data();
    const std::size_t first = out.size();
    for (int k = 0; k < f.outputs.size(); ++k)
      out.emplace_back(static_cast<std::size_t>(f.outputs[k].size.of(n)));
    for (int k = 0; k < f.outputs.size(); ++k)
      outs[k] = out[first + static_cast<std::size_t>(k)].data();
    m.call(f.id, in, outs);
  }
  return out;
}

TEST(InliningTest, KeepsEveryResultAndEveryOperationCount) {
  struct Case { std::string label; ResolvedModel model; Scalar scalar; Target target; };
  testing::RandomTreeOptions tree;
  tree.dof = 7;
  const std::vector<Case> cases = {
      {"pendulum2", example("pendulum2"), Scalar::Double, Target::Portable},
      {"pendulum2 float", example("pendulum2"), Scalar::Float, Target::Portable},
      {"snake5", example("snake5"), Scalar::Double, Target::Portable},
      {"snake5 float", example("snake5"), Scalar::Float, Target::Portable},
      {"snake5 blackfin", example("snake5"), Scalar::Double, Target::Blackfin},
      {"quadruped", example("quadruped"), Scalar::Double, Target::Portable},
      {"tree7", testing::random_tree(4242, tree), Scalar::Double, Target::Portable}};
  for (const Case& c : cases) {
    GenerateOptions inlined, declared;
    inlined.scalar = declared.scalar = c.scalar;
    inlined.target = declared.target = c.target;
    declared.inline_single_use = false;
    const auto a = generator::CompiledModel::build(c.model, inlined);
    const auto b = generator::CompiledModel::build(c.model, declared);
    long fewer = 0;
    for (std::size_t k = 0; k < a->code().functions.size(); ++k) {
      const generator::FunctionReport& x = a->code().functions[k];
      const generator::FunctionReport& y = b->code().functions[k];
      EXPECT_EQ(x.ops.add, y.ops.add) << c.label << " " << x.name;
      EXPECT_EQ(x.ops.mul, y.ops.mul) << c.label << " " << x.name;
      EXPECT_EQ(x.ops.div, y.ops.div) << c.label << " " << x.name;
      EXPECT_EQ(x.ops.trig, y.ops.trig) << c.label << " " << x.name;
      EXPECT_EQ(x.ops.sqrt, y.ops.sqrt) << c.label << " " << x.name;
      EXPECT_EQ(x.temporaries + x.inlined, y.temporaries) << c.label << " " << x.name;
      EXPECT_EQ(y.inlined, 0);
      fewer += x.inlined;
    }
    EXPECT_GT(fewer, 0) << c.label;
    const int n = c.model.nv();
    std::mt19937 rng(11);
    for (int state = 0; state < 20; ++state) {
      std::vector<std::vector<double>> inputs;
      for (double scale : {2.0, 3.0, 5.0}) {
        const Eigen::VectorXd v = testing::random_vector(rng, n, scale);
        inputs.emplace_back(v.data(), v.data() + n);
      }
      const auto x = evaluate_all(*a, inputs), y = evaluate_all(*b, inputs);
      for (std::size_t k = 0; k < x.size(); ++k)
        for (std::size_t i = 0; i < x[k].size(); ++i)
          ASSERT_LE(std::abs(x[k][i] - y[k][i]), 1e-15 * std::abs(y[k][i]))
              << c.label << ": output " << k << "[" << i << "] " << x[k][i] << " vs " << y[k][i];
    }
  }
}

}  // namespace
}  // namespace mbgen
