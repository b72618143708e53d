// Time per call of mbgen's numeric runtime (tree/*.hpp through NumericModel, the interface the
// controllers call), of the generated code (compiled -O2, double), of orocos KDL 1.5 and of
// MuJoCo 2.2.2 on the same resolved models and states: the snakes of 5, 12 and 24 backbones,
// the four-legged organism of examples/topologies/quadruped.json and random trees. Benchmark
// names are <function>/<engine>/<model>; the label says which routine was timed.
// scripts/bench.sh runs this and turns the result into docs/benchmarks.md.
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/generator/compiled_model.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/kdl_model.hpp"
#include "support/random_models.hpp"
#ifdef MBGEN_BENCH_MUJOCO
#include "mujoco_engine.hpp"
#endif

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using mbgen::testing::KdlDynamics;

// A topology of n backbones docked front to rear, lying along +x (like examples/snake5.json).
std::string snake_topology(int n) {
  std::string text = "{\n  \"name\": \"snake" + std::to_string(n) +
                     "\",\n  \"gravity\": [0, 0, -9.81],\n"
                     "  \"base\": {\"module\": \"m0\", \"position\": [0, 0, 0.05], "
                     "\"rpy\": [0, 0, 0]},\n  \"modules\": [\n"
                     "    {\"id\": \"m0\", \"type\": \"backbone\"}";
  for (int i = 1; i < n; ++i) {
    text += ",\n    {\"id\": \"m" + std::to_string(i) + "\", \"type\": \"backbone\", " +
            "\"parent\": \"m" + std::to_string(i - 1) +
            "\", \"parent_dock\": \"front\", \"dock\": \"rear\"}";
  }
  return text + "\n  ]\n}\n";
}

struct State {
  std::vector<double> q, qd, qdd, tau;
  KDL::JntArray kq, kqd, kqdd, ktau;  // the same in KDL's order (tree order for trees)
  std::vector<double> mq, mqd, mqdd, mtau;   // and in MuJoCo's
};

using F1 = void (*)(const double*, double*);
using F2 = void (*)(const double*, const double*, double*);
using F3 = void (*)(const double*, const double*, const double*, double*);
using F3x2 = void (*)(const double*, const double*, const double*, double*, double*);

// The generated C functions themselves, called without conversion.
struct Generated {
  std::shared_ptr<mbgen::generator::CompiledModel> compiled;
  F1 mass_matrix = nullptr;
  F2 bias = nullptr, coriolis = nullptr;
  F3 inverse_dynamics = nullptr, forward_dynamics = nullptr;
  F3x2 derivatives = nullptr;
};

// One model with every engine's workspace and a pool of random states (fixed seed) that the
// timing loops cycle through, so that no engine sees the same q twice in a row (KDL caches a
// joint's rotation while q stays the same).
struct Case {
  std::string name;
  mbgen::ResolvedModel resolved;
  std::unique_ptr<mbgen::NumericModel> numeric;
  std::unique_ptr<mbgen::TreeWorkspace> tree_ws;   // for the two forward dynamics timed apart
  std::unique_ptr<Generated> generated;   // null when not generated for this model
  std::unique_ptr<KdlDynamics> kdl;
#ifdef MBGEN_BENCH_MUJOCO
  std::unique_ptr<bench::MujocoEngine> mujoco;
#endif
  std::vector<State> states;
  std::vector<double> out, out2;
  // KDL buffers.
  KDL::JntArray zero, unit, kout, kout2;
  KDL::JntSpaceInertiaMatrix H;
  Eigen::MatrixXd M_tree;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;

  Case(std::string case_name, mbgen::ResolvedModel r)
      : name(std::move(case_name)), resolved(std::move(r)) {
    numeric = std::make_unique<mbgen::NumericModel>(resolved);
    tree_ws = std::make_unique<mbgen::TreeWorkspace>();
    kdl = std::make_unique<KdlDynamics>(resolved);
#ifdef MBGEN_BENCH_MUJOCO
    mujoco = std::make_unique<bench::MujocoEngine>(resolved);
#endif
    const int n = resolved.nv();
    const auto un = static_cast<unsigned>(n);
    out.assign(static_cast<std::size_t>(4 * n * n), 0.0);
    out2 = out;
    zero = KDL::JntArray(un);
    unit = KDL::JntArray(un);
    kout = KDL::JntArray(un);
    kout2 = KDL::JntArray(un);
    H = KDL::JntSpaceInertiaMatrix(un);
    M_tree = Eigen::MatrixXd::Zero(n, n);
    ldlt = Eigen::LDLT<Eigen::MatrixXd>(n);
    std::mt19937 rng(20240601);
    for (int k = 0; k < 64; ++k) {
      State s;
      auto draw = [&] {
        const Eigen::VectorXd v = mbgen::testing::random_vector(rng, n, 1.0);
        return std::vector<double>(v.data(), v.data() + n);
      };
      s.q = draw();
      s.qd = draw();
      s.qdd = draw();
      s.tau = draw();
      s.kq = s.kqd = s.kqdd = s.ktau = KDL::JntArray(un);
      for (int i = 0; i < n; ++i) {
        const auto j = static_cast<unsigned>(kdl->is_chain() ? i : kdl->tree_q_index()[i]);
        const auto u = static_cast<std::size_t>(i);
        s.kq(j) = s.q[u];
        s.kqd(j) = s.qd[u];
        s.kqdd(j) = s.qdd[u];
        s.ktau(j) = s.tau[u];
      }
#ifdef MBGEN_BENCH_MUJOCO
      s.mq = mujoco->to_mujoco(s.q);
      s.mqd = mujoco->to_mujoco(s.qd);
      s.mqdd = mujoco->to_mujoco(s.qdd);
      s.mtau = mujoco->to_mujoco(s.tau);
#endif
      states.push_back(std::move(s));
    }
  }
  int dof() const { return resolved.nv(); }
  const State& state(std::size_t k) const { return states[k % states.size()]; }

  void generate() {
    mbgen::generator::GenerateOptions options;
    options.command_line = "bench_dynamics";
    mbgen::generator::CompileOptions compile;
    compile.optimisation = "-O2";
    auto g = std::make_unique<Generated>();
    g->compiled = mbgen::generator::CompiledModel::build(resolved, options, compile);
    g->mass_matrix = reinterpret_cast<F1>(g->compiled->symbol("mass_matrix"));
    g->bias = reinterpret_cast<F2>(g->compiled->symbol("bias"));
    g->coriolis = reinterpret_cast<F2>(g->compiled->symbol("coriolis"));
    g->inverse_dynamics = reinterpret_cast<F3>(g->compiled->symbol("inverse_dynamics"));
    g->forward_dynamics = reinterpret_cast<F3>(g->compiled->symbol("forward_dynamics"));
    g->derivatives = reinterpret_cast<F3x2>(g->compiled->symbol("inverse_dynamics_derivatives"));
    generated = std::move(g);
  }
};

void check(int code, const char* what) {
  if (code < 0) throw std::runtime_error(std::string("KDL ") + what + " failed");
}

// KDL 1.5 has no tree mass matrix: column j is TreeIdSolver_RNE(q, 0, e_j) without gravity.
void kdl_tree_mass(Case& c, const State& s) {
  auto& solver = c.kdl->tree_solvers().id_no_gravity;
  const auto& none = c.kdl->tree_solvers().no_wrenches;
  for (unsigned j = 0; j < c.unit.rows(); ++j) {
    c.unit.data.setZero();
    c.unit(j) = 1.0;
    check(solver.CartToJnt(s.kq, c.zero, c.unit, none, c.kout), "TreeIdSolver_RNE");
    c.M_tree.col(j) = c.kout.data;
  }
}

using Body = std::function<void(Case&, const State&)>;

void run(benchmark::State& st, Case& c, const Body& body) {
  std::size_t k = 0;
  try {
    for (auto _ : st) {
      body(c, c.state(k++));
      benchmark::DoNotOptimize(c.out.data());
      benchmark::ClobberMemory();
    }
  } catch (const std::exception& e) {
    st.SkipWithError(e.what());
    return;
  }
  st.counters["dof"] = c.dof();
}

using Add = std::function<void(const std::string&, const std::string&, const std::string&,
                               Body)>;

void register_numeric(const Add& add) {
  add("mass_matrix", "numeric", "CRBA (world frame)", [](Case& c, const State& s) {
    c.numeric->mass_matrix(s.q.data(), c.out.data());
  });
  add("bias", "numeric", "RNEA (q''=0)", [](Case& c, const State& s) {
    c.numeric->bias(s.q.data(), s.qd.data(), c.out.data());
  });
  add("inverse_dynamics", "numeric", "RNEA", [](Case& c, const State& s) {
    c.numeric->inverse_dynamics(s.q.data(), s.qd.data(), s.qdd.data(), c.out.data());
  });
  add("forward_dynamics", "numeric", "ABA or RNEA + CRBA + sparse LTDL",
      [](Case& c, const State& s) {
        c.numeric->forward_dynamics(s.q.data(), s.qd.data(), s.tau.data(), c.out.data());
      });
  // Both forward dynamics algorithms, whichever forward_dynamics chooses: the measurements
  // behind tree::prefers_articulated_body.
  add("forward_dynamics_aba", "numeric", "articulated-body algorithm", [](Case& c, const State& s) {
    mbgen::tree::forward_dynamics_aba(*c.numeric->model().tree, *c.tree_ws, s.q.data(),
                                      s.qd.data(), s.tau.data(), c.out.data());
  });
  add("forward_dynamics_ltdl", "numeric", "RNEA + CRBA + sparse LTDL", [](Case& c, const State& s) {
    mbgen::tree::forward_dynamics_ltdl(*c.numeric->model().tree, *c.tree_ws, s.q.data(),
                                       s.qd.data(), s.tau.data(), c.out.data());
  });
  add("coriolis_matrix", "numeric", "world-frame sweep", [](Case& c, const State& s) {
    c.numeric->coriolis(s.q.data(), s.qd.data(), c.out.data());
  });
  add("inverse_dynamics_derivatives", "numeric", "world-frame sweep",
      [](Case& c, const State& s) {
        c.numeric->inverse_dynamics_derivatives(s.q.data(), s.qd.data(), s.qdd.data(),
                                                c.out.data(), c.out2.data());
      });
}

void register_generated(const Add& add) {
  const std::string label = "generated C, -O2";
  add("mass_matrix", "generated", label, [](Case& c, const State& s) {
    c.generated->mass_matrix(s.q.data(), c.out.data());
  });
  add("bias", "generated", label, [](Case& c, const State& s) {
    c.generated->bias(s.q.data(), s.qd.data(), c.out.data());
  });
  add("inverse_dynamics", "generated", label, [](Case& c, const State& s) {
    c.generated->inverse_dynamics(s.q.data(), s.qd.data(), s.qdd.data(), c.out.data());
  });
  add("forward_dynamics", "generated", label, [](Case& c, const State& s) {
    c.generated->forward_dynamics(s.q.data(), s.qd.data(), s.tau.data(), c.out.data());
  });
  add("coriolis_matrix", "generated", label, [](Case& c, const State& s) {
    c.generated->coriolis(s.q.data(), s.qd.data(), c.out.data());
  });
  add("inverse_dynamics_derivatives", "generated", label, [](Case& c, const State& s) {
    c.generated->derivatives(s.q.data(), s.qd.data(), s.qdd.data(), c.out.data(),
                             c.out2.data());
  });
}

void register_kdl_chain(const Add& add) {
  add("mass_matrix", "kdl", "ChainDynParam::JntToMass", [](Case& c, const State& s) {
    check(c.kdl->chain_solvers().dyn_param.JntToMass(s.kq, c.H), "JntToMass");
    benchmark::DoNotOptimize(c.H.data.data());
  });
  add("bias", "kdl", "ChainDynParam::JntToCoriolis + JntToGravity",
      [](Case& c, const State& s) {
        auto& dyn = c.kdl->chain_solvers().dyn_param;
        check(dyn.JntToCoriolis(s.kq, s.kqd, c.kout), "JntToCoriolis");
        check(dyn.JntToGravity(s.kq, c.kout2), "JntToGravity");
        c.kout2.data += c.kout.data;
        benchmark::DoNotOptimize(c.kout2.data.data());
      });
  add("inverse_dynamics", "kdl", "ChainIdSolver_RNE", [](Case& c, const State& s) {
    auto& cs = c.kdl->chain_solvers();
    check(cs.id.CartToJnt(s.kq, s.kqd, s.kqdd, cs.no_wrenches, c.kout), "ChainIdSolver_RNE");
    benchmark::DoNotOptimize(c.kout.data.data());
  });
  add("forward_dynamics", "kdl", "ChainFdSolver_RNE", [](Case& c, const State& s) {
    auto& cs = c.kdl->chain_solvers();
    check(cs.fd.CartToJnt(s.kq, s.kqd, s.ktau, cs.no_wrenches, c.kout), "ChainFdSolver_RNE");
    benchmark::DoNotOptimize(c.kout.data.data());
  });
}

void register_kdl_tree(const Add& add) {
  add("mass_matrix", "kdl", "n x TreeIdSolver_RNE (no tree mass matrix in KDL 1.5)",
      [](Case& c, const State& s) {
        kdl_tree_mass(c, s);
        benchmark::DoNotOptimize(c.M_tree.data());
      });
  add("bias", "kdl", "TreeIdSolver_RNE (q''=0)", [](Case& c, const State& s) {
    auto& ts = c.kdl->tree_solvers();
    check(ts.id.CartToJnt(s.kq, s.kqd, c.zero, ts.no_wrenches, c.kout), "TreeIdSolver_RNE");
    benchmark::DoNotOptimize(c.kout.data.data());
  });
  add("inverse_dynamics", "kdl", "TreeIdSolver_RNE", [](Case& c, const State& s) {
    auto& ts = c.kdl->tree_solvers();
    check(ts.id.CartToJnt(s.kq, s.kqd, s.kqdd, ts.no_wrenches, c.kout), "TreeIdSolver_RNE");
    benchmark::DoNotOptimize(c.kout.data.data());
  });
  add("forward_dynamics", "kdl",
      "M^-1 (tau - b): n x TreeIdSolver_RNE for M, TreeIdSolver_RNE for b, Eigen LDLT",
      [](Case& c, const State& s) {
        kdl_tree_mass(c, s);
        auto& ts = c.kdl->tree_solvers();
        check(ts.id.CartToJnt(s.kq, s.kqd, c.zero, ts.no_wrenches, c.kout), "TreeIdSolver_RNE");
        c.kout.data = s.ktau.data - c.kout.data;
        c.ldlt.compute(c.M_tree);
        c.kout2.data = c.ldlt.solve(c.kout.data);
        benchmark::DoNotOptimize(c.kout2.data.data());
      });
}

#ifdef MBGEN_BENCH_MUJOCO
void register_mujoco(const Add& add) {
  add("mass_matrix", "mujoco", "mj_kinematics, mj_comPos, mj_crb, mj_fullM",
      [](Case& c, const State& s) { benchmark::DoNotOptimize(c.mujoco->mass_matrix(s.mq.data())); });
  add("bias", "mujoco", "mj_kinematics, mj_comPos, mj_comVel, mj_rne (no q'')",
      [](Case& c, const State& s) {
        benchmark::DoNotOptimize(c.mujoco->bias(s.mq.data(), s.mqd.data()));
      });
  add("inverse_dynamics", "mujoco", "mj_kinematics, mj_comPos, mj_comVel, mj_rne",
      [](Case& c, const State& s) {
        benchmark::DoNotOptimize(
            c.mujoco->inverse_dynamics(s.mq.data(), s.mqd.data(), s.mqdd.data()));
      });
  add("forward_dynamics", "mujoco", "M's and b's stages, mj_factorM, mj_solveM",
      [](Case& c, const State& s) {
        benchmark::DoNotOptimize(
            c.mujoco->forward_dynamics(s.mq.data(), s.mqd.data(), s.mtau.data()));
      });
}
#endif

void register_case(Case& c) {
  const Add add = [&c](const std::string& function, const std::string& engine,
                       const std::string& label, Body body) {
    benchmark::RegisterBenchmark((function + "/" + engine + "/" + c.name).c_str(),
                                 [&c, body, label](benchmark::State& st) {
                                   st.SetLabel(label);
                                   run(st, c, body);
                                 });
  };
  register_numeric(add);
  if (c.generated) register_generated(add);
  if (c.kdl->is_chain()) {
    register_kdl_chain(add);
  } else {
    register_kdl_tree(add);
  }
#ifdef MBGEN_BENCH_MUJOCO
  register_mujoco(add);
#endif
}

double relative_difference(const std::vector<double>& a, const Eigen::MatrixXd& b_matrix) {
  const Eigen::MatrixXd b = b_matrix;
  double worst = 0.0, scale = 1.0;
  for (Eigen::Index i = 0; i < b.size(); ++i) scale = std::max(scale, std::abs(b.data()[i]));
  for (Eigen::Index i = 0; i < b.size(); ++i)
    worst = std::max(worst, std::abs(a[static_cast<std::size_t>(i)] - b.data()[i]));
  return worst / scale;
}

// Before timing anything, make sure every engine computes the same thing on this model: the
// numeric runtime against KDL (M, b, ID) and against the generated code (all six functions).
bool engines_agree(Case& c) {
  const State& s = c.state(0);
  const int n = c.dof();
  const double tol = 1e-9;
  std::vector<double> a(static_cast<std::size_t>(n * n)), b(a.size()), d(a.size());
  const Eigen::Map<const Eigen::VectorXd> q(s.q.data(), n), qd(s.qd.data(), n),
      qdd(s.qdd.data(), n);
  std::vector<std::pair<std::string, double>> errors;
  c.numeric->mass_matrix(s.q.data(), a.data());
  errors.emplace_back("M vs KDL", relative_difference(a, c.kdl->mass_matrix(q)));
  c.numeric->bias(s.q.data(), s.qd.data(), a.data());
  errors.emplace_back("bias vs KDL", relative_difference(a, c.kdl->bias(q, qd)));
  c.numeric->inverse_dynamics(s.q.data(), s.qd.data(), s.qdd.data(), a.data());
  errors.emplace_back("ID vs KDL", relative_difference(a, c.kdl->inverse_dynamics(q, qd, qdd)));
#ifdef MBGEN_BENCH_MUJOCO
  c.numeric->mass_matrix(s.q.data(), a.data());
  errors.emplace_back("M vs MuJoCo", relative_difference(a, c.mujoco->mass_matrix_in_q_order(s.q)));
  c.numeric->bias(s.q.data(), s.qd.data(), a.data());
  errors.emplace_back("bias vs MuJoCo", relative_difference(a, c.mujoco->bias_in_q_order(s.q, s.qd)));
#endif
  if (c.generated) {
    const Generated& g = *c.generated;
    auto both = [&](const char* what, auto numeric, auto generated, std::size_t size) {
      numeric(a.data());
      generated(b.data());
      double worst = 0.0, scale = 1.0;
      for (std::size_t i = 0; i < size; ++i) scale = std::max(scale, std::abs(b[i]));
      for (std::size_t i = 0; i < size; ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
      errors.emplace_back(what, worst / scale);
    };
    const auto nn = static_cast<std::size_t>(n * n), n1 = static_cast<std::size_t>(n);
    both("M vs generated", [&](double* o) { c.numeric->mass_matrix(s.q.data(), o); },
         [&](double* o) { g.mass_matrix(s.q.data(), o); }, nn);
    both("bias vs generated", [&](double* o) { c.numeric->bias(s.q.data(), s.qd.data(), o); },
         [&](double* o) { g.bias(s.q.data(), s.qd.data(), o); }, n1);
    both("C vs generated", [&](double* o) { c.numeric->coriolis(s.q.data(), s.qd.data(), o); },
         [&](double* o) { g.coriolis(s.q.data(), s.qd.data(), o); }, nn);
    both("FD vs generated",
         [&](double* o) { c.numeric->forward_dynamics(s.q.data(), s.qd.data(), s.tau.data(), o); },
         [&](double* o) { g.forward_dynamics(s.q.data(), s.qd.data(), s.tau.data(), o); }, n1);
    both("dID/dq vs generated",
         [&](double* o) {
           c.numeric->inverse_dynamics_derivatives(s.q.data(), s.qd.data(), s.qdd.data(), o,
                                                   d.data());
         },
         [&](double* o) { g.derivatives(s.q.data(), s.qd.data(), s.qdd.data(), o, d.data()); },
         nn);
  }
  bool ok = true;
  for (const auto& [what, error] : errors) {
    if (error > tol) {
      std::fprintf(stderr, "bench_dynamics: %s: %s differs by %.3g (relative)\n",
                   c.name.c_str(), what.c_str(), error);
      ok = false;
    }
  }
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("kdl", "orocos KDL 1.5 (Debian liborocos-kdl-dev)");
#ifdef MBGEN_BENCH_MUJOCO
  benchmark::AddCustomContext("mujoco", std::string("MuJoCo ") + mj_versionString() +
                                            " (Debian libmujoco-dev)");
#endif

  std::vector<std::unique_ptr<Case>> cases;
  int status = 0;
  auto add_case = [&](const std::string& name, const std::function<mbgen::ResolvedModel()>& make,
                      bool generate) {
    try {
      cases.push_back(std::make_unique<Case>(name, make()));
      if (generate) cases.back()->generate();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_dynamics: cannot set up %s: %s\n", name.c_str(), e.what());
      status = 2;
    }
  };
  for (int n : {5, 12, 24}) {
    const std::string name = "snake" + std::to_string(n);
    add_case(name, [&] { return mbgen::load_model_text(snake_topology(n), name + ".json"); },
             true);
  }
  add_case("quadruped", [] {
    return mbgen::load_model_file(std::string(MBGEN_SOURCE_DIR) +
                                  "/examples/topologies/quadruped.json");
  }, true);
  // Random trees (tests/support/random_models.hpp): generic axes, prismatic joints, joints
  // listed breadth-first. Their generated code is too large to be worth compiling.
  for (int n : {12, 24}) {
    add_case("tree" + std::to_string(n), [n] {
      mbgen::testing::RandomTreeOptions options;
      options.dof = n;
      return mbgen::testing::random_tree(7000u + static_cast<unsigned>(n), options);
    }, false);
  }
  for (auto& c : cases) {
    if (!engines_agree(*c)) status = 3;
    register_case(*c);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return status;
}
