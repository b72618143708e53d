// The registry of emitted functions (generator/include/mbgen/generator/function_registry.hpp)
// against everything that lists them: every registry function is emitted with the registry's
// array sizes, declared in the header, bound by the C++ wrapper and by the loader of compiled
// code, offered by mbgen::NumericModel and CompiledModel with the same signature, and shown in
// docs/generator.md.
#include "mbgen/control/model_ref.hpp"
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/generator/compiled_model.hpp"
#include "mbgen/generator/function_registry.hpp"
#include "mbgen/support/process.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/process.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace mbgen {
namespace {

namespace fs = std::filesystem;
using generator::ArraySpec;
using generator::CompiledModel;
using generator::FunctionId;
using generator::FunctionSpec;
using generator::kEmittedFunctions;
using generator::kFunctionCount;

// ---- The signatures of the model types, at compile time --------------------------------------

// void (Model::*)(const S*, ... (A), S*, ... (B)) const
template <typename Model, typename S, std::size_t... I, std::size_t... O>
auto member_type(std::index_sequence<I...>, std::index_sequence<O...>)
    -> void (Model::*)(std::conditional_t<true, const S*, decltype(I)>...,
                       std::conditional_t<true, S*, decltype(O)>...) const;

// The member function type the registry prescribes for `id` on a model of scalar Model::Scalar.
template <typename Model, FunctionId id>
using RegistrySignature = decltype(member_type<Model, typename Model::Scalar>(
    std::make_index_sequence<generator::function_spec(id).inputs.size()>(),
    std::make_index_sequence<generator::function_spec(id).outputs.size()>()));

constexpr bool same_text(const char* a, const char* b) {
  while (*a && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

// The C++ name of each registry function, which only the compiler can look up: each row is held
// to the registry's name and signature below, and the rows to the registry's count and order.
#define MBGEN_REGISTRY_MEMBERS(X)                                                  \
  X(kMassMatrix, mass_matrix) X(kGravity, gravity) X(kBias, bias)                 \
  X(kCoriolis, coriolis) X(kCoriolisTimes, coriolis_times)                        \
  X(kInverseDynamics, inverse_dynamics)                                           \
  X(kInverseDynamicsDerivatives, inverse_dynamics_derivatives)                    \
  X(kForwardDynamics, forward_dynamics) X(kStateJacobians, state_jacobians)       \
  X(kDynamicsTerms, dynamics_terms) X(kEnergy, energy)

#define MBGEN_ROW_ID(id, member) FunctionId::id,
constexpr FunctionId kRows[] = {MBGEN_REGISTRY_MEMBERS(MBGEN_ROW_ID)};
#undef MBGEN_ROW_ID
static_assert(std::size(kRows) == static_cast<std::size_t>(kFunctionCount),
              "MBGEN_REGISTRY_MEMBERS needs one row per registry function");

constexpr bool rows_in_registry_order() {
  for (int i = 0; i < kFunctionCount; ++i)
    if (static_cast<int>(kRows[i]) != i) return false;
  return true;
}
static_assert(rows_in_registry_order(), "MBGEN_REGISTRY_MEMBERS follows the registry's order");

#define MBGEN_ROW_NAME(id, member)                                                   \
  static_assert(same_text(generator::function_name(FunctionId::id), #member),        \
                "the registry names " #id " differently");
MBGEN_REGISTRY_MEMBERS(MBGEN_ROW_NAME)
#undef MBGEN_ROW_NAME

// Model offers every registry function with the registry's signature in Model::Scalar.
template <typename Model>
constexpr bool offers_every_registry_function() {
#define MBGEN_ROW_SIGNATURE(id, member)                                      \
  static_assert(std::is_same<decltype(&Model::member),                     \
                             RegistrySignature<Model, FunctionId::id>>::value, \
                #member ": not the registry's signature");
  MBGEN_REGISTRY_MEMBERS(MBGEN_ROW_SIGNATURE)
#undef MBGEN_ROW_SIGNATURE
  return true;
}
static_assert(offers_every_registry_function<NumericModel>());
static_assert(offers_every_registry_function<CompiledModel>());
static_assert(offers_every_registry_function<control::ModelRef<double>>());   // the handle too
static_assert(std::is_same<decltype(&NumericModel::nv), int (NumericModel::*)() const>::value);
static_assert(std::is_same<decltype(&CompiledModel::nv), int (CompiledModel::*)() const>::value);

// ---- The registry itself ---------------------------------------------------------------------

TEST(FunctionRegistryTest, NamesAreUniqueCIdentifiersAndEveryArrayHasASize) {
  std::set<std::string> names;
  for (const FunctionSpec& f : kEmittedFunctions) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_EQ(generator::c_identifier(f.name), f.name);
    EXPECT_GE(f.inputs.size(), 1) << f.name;
    EXPECT_GE(f.outputs.size(), 1) << f.name;
    EXPECT_FALSE(std::string(f.summary).empty()) << f.name;
    EXPECT_EQ(generator::find_function(f.name), &f);
    std::set<std::string> arrays;
    for (const ArraySpec& a : f.inputs) {
      EXPECT_EQ(a.size.of(5), 5) << f.name << " input " << a.name << ": inputs have n entries";
      EXPECT_TRUE(arrays.insert(a.name).second) << f.name << " " << a.name;
    }
    for (const ArraySpec& a : f.outputs) {
      EXPECT_GT(a.size.of(1), 0) << f.name << " output " << a.name;
      EXPECT_TRUE(arrays.insert(a.name).second) << f.name << " " << a.name;
    }
  }
  EXPECT_EQ(generator::find_function("no_such_function"), nullptr);
  EXPECT_EQ(generator::size_text({4, 0, 0}), "4*n*n");
  EXPECT_EQ(generator::size_text({0, 1, 0}), "n");
  EXPECT_EQ(generator::size_text({0, 0, 2}), "2");
}

// ---- The emitted files -----------------------------------------------------------------------

ResolvedModel example(const std::string& name) {
  return load_model_file(std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/" + name + ".json");
}

const generator::GeneratedFile& file(const generator::GeneratedCode& code,
                                     const std::string& name) {
  for (const auto& f : code.files)
    if (f.name == name) return f;
  throw std::runtime_error("no file " + name);
}

// "double M[25]" and the like: the C declarator of one array of a registry function.
std::string c_array(const char* scalar, const ArraySpec& a, int n, bool input) {
  return fmt::format("{}{} {}[{}]", input ? "const " : "", scalar, a.name, a.size.of(n));
}

TEST(FunctionRegistryTest, EveryFunctionIsEmittedAndDeclaredWithTheRegistrysSizes) {
  const ResolvedModel model = example("snake5");
  const int n = model.nv();
  for (const bool params : {false, true}) {
    generator::GenerateOptions options;
    options.symbolic_parameters = params;
    const auto code = generator::generate(model, options);
    ASSERT_EQ(code.functions.size(), static_cast<std::size_t>(kFunctionCount));
    const std::string& header = file(code, code.header_file).text;
    const std::string& source = file(code, code.source_file).text;
    for (int k = 0; k < kFunctionCount; ++k) {
      const FunctionSpec& f = kEmittedFunctions[k];
      EXPECT_EQ(code.functions[static_cast<std::size_t>(k)].name, f.name);
      std::vector<std::string> args;
      for (const ArraySpec& a : f.inputs) args.push_back(c_array("double", a, n, true));
      if (params) args.push_back(fmt::format("const double params[{}]", 10 * n));
      for (const ArraySpec& a : f.outputs) args.push_back(c_array("double", a, n, false));
      const std::string declarator =
          fmt::format("void {}_{}({})", code.prefix, f.name, fmt::join(args, ", "));
      EXPECT_NE(header.find("/* " + std::string(f.summary) + " */\n" + declarator + ";\n"),
                std::string::npos) << f.name << ": not declared as " << declarator;
      EXPECT_NE(source.find(declarator + "\n{\n"), std::string::npos)
          << f.name << ": not defined as " << declarator;
    }
  }
}

// Runs one step of a build in `dir`: "" if it succeeds, else its exit code and messages.
std::string run_in(const fs::path& dir, const std::vector<std::string>& argv) {
  testing::RunOptions options;
  options.cwd = dir;
  const testing::RunResult r = testing::run_program(argv, options);
  return r.code == 0 ? std::string() : testing::describe(r);
}

TEST(FunctionRegistryTest, TheWrapperBindsEveryFunctionWithItsSignature) {
  // A program written from the registry alone: every function must be a member of the wrapper
  // with the registry's signature, and calling it must compile (-Wshadow too: a parameter named
  // like its member function must not warn).
  if (find_program("c++").empty()) GTEST_SKIP() << "no c++";
  for (const bool params : {false, true}) {
    generator::GenerateOptions options;
    options.scalar = generator::Scalar::Float;
    options.symbolic_parameters = params;
    const ResolvedModel model = example("pendulum2");
    const auto code = generator::generate(model, options);
    const fs::path dir = fs::temp_directory_path() /
                         fmt::format("mbgen-registry-wrapper-{}-{}", params, getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const auto& f : code.files) std::ofstream(dir / f.name, std::ios::binary) << f.text;
    std::string program = fmt::format(
        "#include \"{}\"\n#include <type_traits>\ntypedef mbgen_generated::{} W;\n"
        "static_assert(std::is_same<W::Scalar, float>::value, \"scalar\");\n"
        "int main() {{\n  W w;\n  static W::Scalar in[64], out[3][64];\n",
        code.wrapper_file, code.class_name);
    for (const FunctionSpec& f : kEmittedFunctions) {
      std::vector<std::string> types, args;
      for (int i = 0; i < f.inputs.size(); ++i) {
        types.push_back("const W::Scalar*");
        args.push_back("in");
      }
      for (int i = 0; i < f.outputs.size(); ++i) {
        types.push_back("W::Scalar*");
        args.push_back(fmt::format("out[{}]", i));
      }
      program += fmt::format(
          "  static_assert(std::is_same<decltype(&W::{0}), void (W::*)({1}) const>::value, "
          "\"{0}\");\n  w.{0}({2});\n",
          f.name, fmt::join(types, ", "), fmt::join(args, ", "));
    }
    program += fmt::format("  return w.nv() == {} ? 0 : 1;\n}}\n", model.nv());
    std::ofstream(dir / "use.cpp") << program;
    // The C file first, then the program linked with it.
    std::string built = run_in(dir, {"cc", "-std=c99", "-c", code.source_file, "-o", "dyn.o"});
    built += run_in(dir, {"c++", "-std=c++11", "-Wall", "-Wextra", "-Wshadow", "-Werror",
                          "-fno-exceptions", "-fno-rtti", "-I.", "use.cpp", "dyn.o", "-lm",
                          "-o", "use"});
    ASSERT_EQ(built, "") << "the wrapper does not bind the registry (" << dir << ")\n" << program;
    EXPECT_EQ(run_in(dir, {(dir / "use").string()}), "") << "use: nv() differs";
    fs::remove_all(dir);
  }
}

TEST(FunctionRegistryTest, TheLoaderCallsEveryFunctionWithTheRegistrysSizes) {
  // Every output entry the registry promises is written, and nothing beyond it: outputs start as
  // NaN with a guard band after them.
  const ResolvedModel model = example("snake5");
  const int n = model.nv();
  for (const auto scalar : {generator::Scalar::Double, generator::Scalar::Float}) {
    generator::GenerateOptions options;
    options.scalar = scalar;
    const auto compiled = CompiledModel::build(model, options);
    ASSERT_EQ(compiled->nv(), n);
    const std::vector<double> input(static_cast<std::size_t>(n), 0.3);
    constexpr int kGuard = 8;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const FunctionSpec& f : kEmittedFunctions) {
      std::vector<std::vector<double>> outputs;
      const double* in[3] = {input.data(), input.data(), input.data()};
      double* out[3] = {};
      for (int k = 0; k < f.outputs.size(); ++k) {
        outputs.emplace_back(static_cast<std::size_t>(f.outputs[k].size.of(n) + kGuard), nan);
        out[k] = outputs.back().data();
      }
      compiled->call(f.id, in, out);
      for (int k = 0; k < f.outputs.size(); ++k) {
        const long size = f.outputs[k].size.of(n);
        for (long i = 0; i < size; ++i)
          EXPECT_TRUE(std::isfinite(out[k][i])) << f.name << " " << f.outputs[k].name << i;
        for (long i = size; i < size + kGuard; ++i)
          EXPECT_TRUE(std::isnan(out[k][i])) << f.name << " writes past " << f.outputs[k].name;
      }
    }
  }
}

TEST(FunctionRegistryTest, TheLoaderRefusesTheWrongNumberOfArrays) {
  const auto compiled = CompiledModel::build(example("pendulum2"), generator::GenerateOptions{});
  double q[2] = {0, 0}, M[4];
  EXPECT_THROW(compiled->call(FunctionId::kMassMatrix, {q, q}, {M}), std::logic_error);
  EXPECT_THROW(compiled->call(FunctionId::kBias, {q, q}, {M, M}), std::logic_error);
}

// ---- The documentation -----------------------------------------------------------------------

TEST(FunctionRegistryTest, DocsListEveryFunctionInRegistryOrder) {
  std::ifstream in(std::string(MBGEN_SOURCE_DIR) + "/docs/generator.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string docs = text.str();
  std::size_t at = 0;
  for (const FunctionSpec& f : kEmittedFunctions) {
    auto list = [](const generator::ArrayList& arrays) {
      std::vector<std::string> cells;
      for (const ArraySpec& a : arrays)
        cells.push_back(fmt::format("`{}[{}]`", a.name, generator::size_text(a.size)));
      return fmt::format("{}", fmt::join(cells, ", "));
    };
    const std::string row =
        fmt::format("| `{}` | {} | {} |", f.name, list(f.inputs), list(f.outputs));
    const std::size_t found = docs.find(row, at);
    EXPECT_NE(found, std::string::npos) << "docs/generator.md lacks, in registry order: " << row;
    if (found != std::string::npos) at = found;
  }
}

}  // namespace
}  // namespace mbgen
