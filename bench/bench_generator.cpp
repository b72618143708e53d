// The generator's costs and gains, measured side by side in one run, for snakes of 2..24
// backbones and the four-legged organism: generation time, operation counts of M, b, C and
// dID, compile time of the emitted code (-O2), and ns per call of the generated functions
// against the numeric runtime and KDL (median of repeated batches).
//
// Usage: bench_generator [--csv FILE] [--quick]. scripts/bench-generator.sh runs it, renders the
// plots and writes the table into docs/generator.md's companion docs/generator-benchmarks.md.
#include "mbgen/dynamics/dynamics.hpp"
#include "mbgen/generator/compiled_model.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/kdl_model.hpp"
#include "support/random_models.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

std::string snake_topology(int n) {
  std::string text = fmt::format(
      "{{\"name\": \"snake{}\", \"gravity\": [0, 0, -9.81], \"base\": {{\"module\": \"m0\", "
      "\"position\": [0, 0, 0.05], \"rpy\": [0, 0, 0]}}, \"modules\": [{{\"id\": \"m0\", "
      "\"type\": \"backbone\"}}",
      n);
  for (int i = 1; i < n; ++i)
    text += fmt::format(", {{\"id\": \"m{}\", \"type\": \"backbone\", \"parent\": \"m{}\", "
                        "\"parent_dock\": \"front\"}}", i, i - 1);
  return text + "]}";
}

// Median over `batches` of the mean time per call in a batch of `calls`.
double median_ns(const std::function<void(int)>& body, int batches, int calls) {
  std::vector<double> per_call;
  for (int b = 0; b < batches; ++b) {
    const auto start = Clock::now();
    for (int k = 0; k < calls; ++k) body(k);
    per_call.push_back(std::chrono::duration<double, std::nano>(Clock::now() - start).count() / calls);
  }
  std::sort(per_call.begin(), per_call.end());
  return per_call[per_call.size() / 2];
}

volatile double sink;

struct Row {
  std::string model;
  int dof;
  double generate_s, compile_s;
  long ops_M, ops_b, ops_C, ops_dID;
  double gen_M, num_M, kdl_M, gen_b, num_b, kdl_b, gen_C, num_C, gen_dID, num_dID, gen_FD, num_FD;
};

// Generation time and the operation counts of M, b, C and dID.
void generate_timed(const mbgen::ResolvedModel& resolved,
                    const mbgen::generator::GenerateOptions& options, Row& row) {
  const auto start = Clock::now();
  const mbgen::generator::GeneratedCode code = mbgen::generator::generate(resolved, options);
  row.generate_s = std::chrono::duration<double>(Clock::now() - start).count();
  using mbgen::generator::FunctionId;
  auto ops = [&code](FunctionId f) { return code.functions[static_cast<int>(f)].ops.total(); };
  row.ops_M = ops(FunctionId::kMassMatrix);
  row.ops_b = ops(FunctionId::kBias);
  row.ops_C = ops(FunctionId::kCoriolis);
  row.ops_dID = ops(FunctionId::kInverseDynamicsDerivatives);
}

// ns per call of the generated functions, the numeric runtime and KDL on a pool of random
// states (fixed seed), each engine on the same states.
void time_functions(const mbgen::ResolvedModel& resolved,
                    const mbgen::generator::CompiledModel& compiled, int batches, int calls,
                    Row& row) {
  using F1 = void (*)(const double*, double*);
  using F2 = void (*)(const double*, const double*, double*);
  using F3 = void (*)(const double*, const double*, const double*, double*);
  using F3x2 = void (*)(const double*, const double*, const double*, double*, double*);
  using mbgen::generator::FunctionId;
  auto symbol = [&compiled](FunctionId f) {
    return compiled.symbol(mbgen::generator::function_name(f));
  };
  const auto gen_M = reinterpret_cast<F1>(symbol(FunctionId::kMassMatrix));
  const auto gen_b = reinterpret_cast<F2>(symbol(FunctionId::kBias));
  const auto gen_C = reinterpret_cast<F2>(symbol(FunctionId::kCoriolis));
  const auto gen_dID = reinterpret_cast<F3x2>(symbol(FunctionId::kInverseDynamicsDerivatives));
  const auto gen_FD = reinterpret_cast<F3>(symbol(FunctionId::kForwardDynamics));

  const int n = row.dof;
  const mbgen::Model model = mbgen::build_model(resolved);
  mbgen::Data data(model);
  mbgen::testing::KdlDynamics kdl(resolved);
  std::mt19937 rng(7);
  const int pool = 32;
  std::vector<Eigen::VectorXd> q, qd, x3;
  for (int k = 0; k < pool; ++k) {
    q.push_back(mbgen::testing::random_vector(rng, n, 1.0));
    qd.push_back(mbgen::testing::random_vector(rng, n, 1.0));
    x3.push_back(mbgen::testing::random_vector(rng, n, 1.0));
  }
  const auto size = static_cast<std::size_t>(n * n);
  std::vector<double> out(size), out2(size);
  auto at = [&](int k) { return k % pool; };
  auto timed = [&](int divisor, const std::function<void(int)>& body) {
    return median_ns(body, batches, calls / divisor);
  };
  row.gen_M = timed(1, [&](int k) {
    gen_M(q[at(k)].data(), out.data());
    sink = out[0];
  });
  row.num_M = timed(1, [&](int k) { sink = mbgen::mass_matrix(model, data, q[at(k)])(0, 0); });
  row.kdl_M = timed(4, [&](int k) { sink = kdl.mass_matrix(q[at(k)])(0, 0); });
  row.gen_b = timed(1, [&](int k) {
    gen_b(q[at(k)].data(), qd[at(k)].data(), out.data());
    sink = out[0];
  });
  row.num_b = timed(1, [&](int k) {
    sink = mbgen::bias_forces(model, data, q[at(k)], qd[at(k)])[0];
  });
  row.kdl_b = timed(4, [&](int k) { sink = kdl.bias(q[at(k)], qd[at(k)])[0]; });
  row.gen_C = timed(4, [&](int k) {
    gen_C(q[at(k)].data(), qd[at(k)].data(), out.data());
    sink = out[0];
  });
  row.num_C = timed(4, [&](int k) {
    sink = mbgen::coriolis_matrix(model, data, q[at(k)], qd[at(k)])(0, 0);
  });
  row.gen_dID = timed(4, [&](int k) {
    gen_dID(q[at(k)].data(), qd[at(k)].data(), x3[at(k)].data(), out.data(), out2.data());
    sink = out[0];
  });
  row.num_dID = timed(4, [&](int k) {
    mbgen::inverse_dynamics_derivatives(model, data, q[at(k)], qd[at(k)], x3[at(k)]);
    sink = data.dtau_dq(0, 0);
  });
  row.gen_FD = timed(1, [&](int k) {
    gen_FD(q[at(k)].data(), qd[at(k)].data(), x3[at(k)].data(), out.data());
    sink = out[0];
  });
  row.num_FD = timed(1, [&](int k) {
    sink = mbgen::forward_dynamics(model, data, q[at(k)], qd[at(k)], x3[at(k)])[0];
  });
}

// One model's row: generate, compile (-O2, timed from a fresh cache), time.
Row measure(const std::string& name, const mbgen::ResolvedModel& resolved, int batches,
            int calls) {
  Row row{};
  row.model = name;
  row.dof = resolved.nv();
  mbgen::generator::GenerateOptions options;
  options.command_line = "bench";
  generate_timed(resolved, options, row);
  const auto cache = std::filesystem::temp_directory_path() /
                     fmt::format("mbgen-bench-{}-{}", name, ::getpid());
  mbgen::generator::CompileOptions compile;
  compile.cache_dir = cache.string();
  compile.optimisation = "-O2";
  const auto start = Clock::now();
  const auto compiled = mbgen::generator::CompiledModel::build(resolved, options, compile);
  row.compile_s = std::chrono::duration<double>(Clock::now() - start).count();
  time_functions(resolved, *compiled, batches, calls, row);
  std::error_code ignored;
  std::filesystem::remove_all(cache, ignored);
  return row;
}

void print_table(const std::vector<Row>& rows) {
  std::cout << "| model | DOF | generate [s] | compile -O2 [s] | ops M | ops b | ops C | ops dID | "
               "M gen / num / KDL [ns] | M num/gen | b gen / num / KDL [ns] | b num/gen | "
               "C gen / num [ns] | dID gen / num [ns] | FD gen / num [ns] |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    std::cout << fmt::format(
        "| {} | {} | {:.2f} | {:.2f} | {} | {} | {} | {} | {:.0f} / {:.0f} / {:.0f} | {:.1f}x | "
        "{:.0f} / {:.0f} / {:.0f} | {:.1f}x | {:.0f} / {:.0f} | {:.0f} / {:.0f} | "
        "{:.0f} / {:.0f} |\n",
        r.model, r.dof, r.generate_s, r.compile_s, r.ops_M, r.ops_b, r.ops_C, r.ops_dID, r.gen_M,
        r.num_M, r.kdl_M, r.num_M / r.gen_M, r.gen_b, r.num_b, r.kdl_b, r.num_b / r.gen_b,
        r.gen_C, r.num_C, r.gen_dID, r.num_dID, r.gen_FD, r.num_FD);
}

void write_csv(const std::vector<Row>& rows, const std::string& path) {
  std::ofstream csv(path);
  csv << "model,dof,generate_s,compile_s,ops_M,ops_b,ops_C,ops_dID,gen_M_ns,num_M_ns,kdl_M_ns,"
         "gen_b_ns,num_b_ns,kdl_b_ns,gen_C_ns,num_C_ns,gen_dID_ns,num_dID_ns,gen_FD_ns,"
         "num_FD_ns\n";
  for (const Row& r : rows)
    csv << fmt::format("{},{},{:.4f},{:.4f},{},{},{},{},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f},"
                       "{:.1f},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f}\n",
                       r.model, r.dof, r.generate_s, r.compile_s, r.ops_M, r.ops_b, r.ops_C,
                       r.ops_dID, r.gen_M, r.num_M, r.kdl_M, r.gen_b, r.num_b, r.kdl_b, r.gen_C,
                       r.num_C, r.gen_dID, r.num_dID, r.gen_FD, r.num_FD);
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv_path;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--csv" && i + 1 < argc) csv_path = argv[++i];
    else if (arg == "--quick") quick = true;
    else {
      std::cerr << "usage: bench_generator [--csv FILE] [--quick]\n";
      return 2;
    }
  }
  std::vector<std::pair<std::string, mbgen::ResolvedModel>> models;
  for (int n : {2, 4, 8, 12, 16, 24})
    models.emplace_back(fmt::format("snake{}", n),
                        mbgen::load_model_text(snake_topology(n), "snake"));
  models.emplace_back("quadruped", mbgen::load_model_file(std::string(MBGEN_SOURCE_DIR) +
                                                          "/examples/topologies/quadruped.json"));
  const int batches = quick ? 5 : 21, calls = quick ? 200 : 2000;

  std::vector<Row> rows;
  for (const auto& [name, resolved] : models) {
    rows.push_back(measure(name, resolved, batches, calls));
    std::cerr << "bench_generator: " << name << " done\n";
  }
  print_table(rows);
  if (!csv_path.empty()) write_csv(rows, csv_path);
  return 0;
}
