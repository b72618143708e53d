#include "mbgen/profile/profile.hpp"

#include "mbgen/design/control_design.hpp"
#include "mbgen/generator/compiled_model.hpp"
#include "mbgen/targets/cortex_m4.hpp"
#include "mbgen/targets/instruction_mix.hpp"
#include "mbgen/generator/emit.hpp"
#include "mbgen/firmware/firmware.hpp"
#include "mbgen/dynamics/numeric_model.hpp"

#include "profile_counting.hpp"
#include "profile_reconfiguration.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <tuple>
#include <utility>

namespace mbgen::profile {

using namespace mbgen::firmware;
using namespace mbgen::targets;

ControlCounts count_control_portable(const ResolvedModel& model, const FunctionCosts& costs,
                                     const ControlSetup& setup) {
  return count_control_impl<sim::kMaxDof>(model, costs, setup);
}

// ---- Cost tables (docs/profile.md gives the reasoning and the sources). ----------------------

CostTable blackfin_cost_table(Scalar scalar) {
  CostTable t;
  if (scalar == Scalar::Float) {
    t.name = "BF561, IEEE float emulated in software";
    t.add = 80;       // alignment and renormalisation shifts around an integer add
    t.mul = 70;       // the figure
    t.div = 250;      // the figure
    t.sqrt = 350;     // a digit recurrence like the divide's, over more steps
    t.trig = 1250;    // range reduction + degree-9 polynomial: 9 mul, 6 add, 2 conversions
    t.compare = 20;   // integer compares of sign, exponent and mantissa, plus the call
    t.neg = 2;        // flip the sign bit, inline
    t.loop = 3;       // index arithmetic and branches, one cycle each (hardware loops aside)
  } else {
    t.name = "BF561, IEEE double (-double-size-64) emulated in software";
    t.add = 180;
    t.mul = 200;      // 53-bit mantissas: four 32x32 partial products on 16-bit multipliers
    t.div = 650;
    t.sqrt = 900;
    t.trig = 3500;
    t.compare = 30;
    t.neg = 2;
    t.loop = 3;
  }
  return t;
}

std::pair<CostTable, CostTable> blackfin_cost_range(Scalar scalar) {
  CostTable low = blackfin_cost_table(scalar), high = low;
  // The multiply and divide within 15 %; the reasoned figures from their shortest path
  // (aligned operands, no renormalisation; hardware loops without overhead) to their longest.
  const double reasoned_low = 0.7, reasoned_high = 1.4;
  low.mul *= 0.85;
  high.mul *= 1.15;
  low.div *= 0.85;
  high.div *= 1.15;
  for (double CostTable::*figure : {&CostTable::add, &CostTable::sqrt, &CostTable::trig,
                                    &CostTable::compare}) {
    low.*figure *= reasoned_low;
    high.*figure *= reasoned_high;
  }
  low.loop = 1;
  high.loop = 4;
  return {low, high};
}

CostTable cortex_m4_cost_table(Scalar scalar) {
  CostTable t;
  if (scalar == Scalar::Float) {
    t.name = "Cortex-M4F FPv4-SP";
    t.add = 1;        // VADD.F32 / VSUB.F32
    t.mul = 1;        // VMUL.F32
    t.div = 14;       // VDIV.F32
    t.sqrt = 14;      // VSQRT.F32
    t.trig = 70;      // newlib sinf/cosf: small-argument reduction, ~12 FPU ops, call, branches
    t.compare = 2;    // VCMP + VMRS APSR_nzcv
    t.neg = 1;        // VNEG.F32
    t.memory = 1;     // about one VLDR/VSTR per operation (operands in arrays, spilled temps)
    t.loop = 3;       // index arithmetic, loop counter, branch (QEMU: 3.4 to 4.3 on the EKF)
  } else {
    t.name = "Cortex-M4F, double emulated in software (libgcc)";
    t.add = 60;
    t.mul = 55;
    t.div = 400;
    t.sqrt = 600;
    t.trig = 2500;
    t.compare = 25;
    t.neg = 2;
    t.memory = 2;     // two words per operand
    t.loop = 3;
  }
  return t;
}

double estimated_cycles(const OperationTally& o, const CostTable& t, bool loop_code) {
  const double arithmetic = static_cast<double>(o.ops.total());
  return static_cast<double>(o.ops.add) * t.add + static_cast<double>(o.ops.mul) * t.mul +
         static_cast<double>(o.ops.div) * t.div + static_cast<double>(o.ops.trig) * t.trig +
         static_cast<double>(o.ops.sqrt) * t.sqrt + static_cast<double>(o.compare) * t.compare +
         static_cast<double>(o.neg) * t.neg + arithmetic * (t.memory + (loop_code ? t.loop : 0));
}

// The generated functions a control step calls (function_registry.hpp), then the EKF's halves
// and the step itself.
constexpr FunctionId kProfiledModelFunctions[] = {
    FunctionId::kMassMatrix, FunctionId::kBias, FunctionId::kCoriolis,
    FunctionId::kInverseDynamicsDerivatives, FunctionId::kForwardDynamics};

const std::vector<std::string>& profiled_function_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> list;
    for (FunctionId f : kProfiledModelFunctions) list.push_back(function_name(f));
    for (const char* part : {"ekf_predict", "ekf_correct", "control_step", "ekf_predict_dense",
                             "ekf_correct_dense", "control_step_dense"}) list.push_back(part);
    return list;
  }();
  return names;
}

bool is_loop_code(const std::string& name) {
  return name.rfind("ekf_", 0) == 0 || name.rfind("control_step", 0) == 0;
}

// The profiled scenario: the controller of the options on the trajectory the examples run (the
// gait for a legged organism, else the sine wave along the joints, both at their defaults).
sim::Scenario profile_scenario(const ResolvedModel& model, const ProfileOptions& options,
                               control::EstimatorKind estimator) {
  sim::Scenario s;
  s.controller = options.controller;
  s.estimator = estimator;
  s.control_dt = options.control_dt;
  s.dt = options.control_dt;
  s.bandwidth = options.bandwidth;
  s.damping = options.damping;
  s.noise_variance = options.noise_variance;
  s.ekf_preset = options.ekf_preset;
  const bool legged = !sim::find_legs(model).empty();
  const sim::TrajectoryDefaults d = sim::trajectory_defaults(legged ? "gait" : "sine");
  s.trajectory = legged ? sim::gait_trajectory(model, d.amplitude, d.frequency, d.phase)
                        : sim::sine_trajectory(model.nv(), d.amplitude, d.frequency, d.phase);
  return s;
}

namespace {

constexpr double kCortexM4GoalHz = 1000.0;
constexpr double kBlackfinGoalHz = 100.0;
constexpr int kWarmupSamples = 3;   // the EKF has predicted and corrected before the profiled one

using Clock = std::chrono::steady_clock;

// Uniform in [lo, hi) from the top 53 bits: the same sequence with every standard library.
double uniform(std::mt19937_64& engine, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(engine() >> 11) * 0x1.0p-53;
}

// The profiled controller: sim::controller_setup's gains (at the trajectory's operating point),
// limits aside, and EKF covariances; a seeded pseudo-random state.
ControlSetup make_setup(const ResolvedModel& model, const NumericModel& numeric,
                        const ProfileOptions& options, control::EstimatorKind estimator) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  auto row_major = [](const Eigen::MatrixXd& m) {
    const RowMajor r = m;
    return std::vector<double>(r.data(), r.data() + r.size());
  };
  const sim::ControllerSetup c =
      sim::controller_setup(model, numeric, profile_scenario(model, options, estimator));
  ControlSetup s;
  const int n = c.n;
  s.n = n;
  s.strategy = c.strategy;
  s.estimator = c.estimator;
  s.h = c.h;
  s.Kp = row_major(c.Kp);
  s.Kd = row_major(c.Kd);
  s.Ki = row_major(c.Ki);
  s.K = row_major(c.K);
  s.u_s.assign(c.u_s.data(), c.u_s.data() + n);
  s.Q = row_major(c.Q);
  s.P0 = row_major(c.P0);
  s.R = row_major(c.R);
  s.coupling = c.coupling;
  // A state inside the joints' ranges, the desired motion near it, measurements that move.
  std::mt19937_64 engine(options.seed);
  std::vector<double> q0(static_cast<std::size_t>(n)), qd0(q0.size());
  for (int i = 0; i < n; ++i) {
    q0[static_cast<std::size_t>(i)] = uniform(engine, -0.4, 0.4);
    qd0[static_cast<std::size_t>(i)] = uniform(engine, -1.0, 1.0);
  }
  for (int k = 0; k <= kWarmupSamples; ++k) {
    std::vector<double> q_d(q0.size()), qd_d(q0.size()), qdd_d(q0.size()), y(q0.size());
    for (std::size_t i = 0; i < q0.size(); ++i) {
      const double t = k * s.h;
      y[i] = q0[i] + qd0[i] * t + uniform(engine, -1e-3, 1e-3);
      q_d[i] = q0[i] + qd0[i] * t + uniform(engine, -0.05, 0.05);
      qd_d[i] = qd0[i] + uniform(engine, -0.1, 0.1);
      qdd_d[i] = uniform(engine, -1.0, 1.0);
    }
    s.q_d.push_back(q_d);
    s.qd_d.push_back(qd_d);
    s.qdd_d.push_back(qdd_d);
    s.y.push_back(y);
  }
  return s;
}

// The counted rows by name: the control steps from `step` (the profiled estimator), the
// filters' halves from `ekf` (always with the EKF, so every row is there).
std::map<std::string, OperationTally> control_tallies(const ControlCounts& step,
                                                      const ControlCounts& ekf) {
  return {{"ekf_predict", ekf.ekf.predict},         {"ekf_correct", ekf.ekf.correct},
          {"control_step", step.ekf.control_step},   {"ekf_predict_dense", ekf.dense.predict},
          {"ekf_correct_dense", ekf.dense.correct}, {"control_step_dense", step.dense.control_step}};
}

// ---- Host timing. ----------------------------------------------------------------------------

volatile double g_sink;

// Calls per batch so that a batch of `body` takes about `batch_seconds`. (Bodies are template
// arguments, not std::function, so that no indirect call adds to a short function's time.)
template <typename Body>
long calls_per_batch(Body&& body, double batch_seconds) {
  long calls = 0;
  const auto start = Clock::now();
  double elapsed = 0.0;
  while (elapsed < 0.1 * batch_seconds || calls < 1) {   // a tenth of a batch calibrates
    body();
    ++calls;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return std::max(1L, static_cast<long>(static_cast<double>(calls) * batch_seconds / elapsed));
}

// Median over `batches` of the mean ns per call in a batch of about `batch_seconds`.
template <typename Body>
double median_ns(Body&& body, int batches, double batch_seconds) {
  const long calls = calls_per_batch(body, batch_seconds);
  std::vector<double> per_call;
  for (int b = 0; b < batches; ++b) {
    const auto start = Clock::now();
    for (long k = 0; k < calls; ++k) body();
    per_call.push_back(std::chrono::duration<double, std::nano>(Clock::now() - start).count() /
                       static_cast<double>(calls));
  }
  std::sort(per_call.begin(), per_call.end());
  return per_call[per_call.size() / 2];
}

// The same for a body that times two parts itself (ns each, through its arguments).
template <typename Body>
std::pair<double, double> median_pair_ns(Body&& body, int batches, double batch_seconds) {
  double a = 0.0, b = 0.0;
  const long calls = calls_per_batch([&] { body(a, b); }, batch_seconds);
  std::vector<double> first, second;
  for (int k = 0; k < batches; ++k) {
    double sum_a = 0.0, sum_b = 0.0;
    for (long c = 0; c < calls; ++c) {
      body(a, b);
      sum_a += a;
      sum_b += b;
    }
    first.push_back(sum_a / static_cast<double>(calls));
    second.push_back(sum_b / static_cast<double>(calls));
  }
  std::sort(first.begin(), first.end());
  std::sort(second.begin(), second.end());
  return {first[first.size() / 2], second[second.size() / 2]};
}

double elapsed_ns(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::nano>(b - a).count();
}

struct HostTimes {
  std::map<std::string, double> ns;
};

// Times one filter's prediction and correction and the control step with it on `model`, as
// ekf_predict<suffix>, ekf_correct<suffix>, control_step<suffix>.
template <typename Filter, typename Model>
void time_filter(const Model& m, const ControlSetup& s, const ControlSetup& ekf_setup,
                 const ProfileOptions& o, const std::string& suffix, HostTimes& out) {
  using ControlType = control::Control<Model, sim::kMaxDof, double, Filter>;
  const std::size_t last = s.y.size() - 1;
  std::vector<double> tau(static_cast<std::size_t>(s.n));
  auto warm = [&](const ControlSetup& setup) {
    auto c = std::make_unique<ControlType>();
    setup_control<sim::kMaxDof>(*c, m, setup);
    for (std::size_t k = 0; k < last; ++k)
      c->step(setup.q_d[k].data(), setup.qd_d[k].data(), setup.qdd_d[k].data(),
              setup.y[k].data(), tau.data());
    return c;
  };
  {
    // Predict and correct alternate, as in the loop, each timed on its own (so the covariance
    // stays bounded however many calls a batch makes).
    auto c = warm(ekf_setup);
    const double h = ekf_setup.h;
    const std::vector<double>& y = ekf_setup.y[last];
    const auto times = median_pair_ns([&](double& predict_ns, double& correct_ns) {
      const auto t0 = Clock::now();
      c->ekf().predict(m, c->tau(), c->terms(), h);
      const auto t1 = Clock::now();
      c->ekf().correct(y.data());
      const auto t2 = Clock::now();
      predict_ns = elapsed_ns(t0, t1);
      correct_ns = elapsed_ns(t1, t2);
      g_sink = c->ekf().q()[0];
    }, o.repeat, o.batch_seconds);
    out.ns["ekf_predict" + suffix] = times.first;
    out.ns["ekf_correct" + suffix] = times.second;
  }
  auto c = warm(s);
  out.ns["control_step" + suffix] = median_ns([&] {
    c->step(s.q_d[last].data(), s.qd_d[last].data(), s.qdd_d[last].data(), s.y[last].data(),
            tau.data());
    g_sink = tau[0];
  }, o.repeat, o.batch_seconds);
}

// Times the five generated functions, the EKF's two halves and the control step on `model`.
template <typename Model>
HostTimes time_host(const Model& m, const ControlSetup& s, const ControlSetup& ekf_setup,
                    const ProfileOptions& o) {
  HostTimes out;
  const int n = s.n;
  const std::size_t last = s.y.size() - 1;
  const std::vector<double>& q = s.y[last];
  const std::vector<double>& qd = s.qd_d[last];
  const std::vector<double>& x3 = s.qdd_d[last];
  std::vector<double> a(static_cast<std::size_t>(4 * n * n)), b(a.size());
  const int R = o.repeat;
  const double B = o.batch_seconds;
  out.ns[function_name(FunctionId::kMassMatrix)] = median_ns([&] {
    m.mass_matrix(q.data(), a.data());
    g_sink = a[0];
  }, R, B);
  out.ns[function_name(FunctionId::kBias)] = median_ns([&] {
    m.bias(q.data(), qd.data(), a.data());
    g_sink = a[0];
  }, R, B);
  out.ns[function_name(FunctionId::kCoriolis)] = median_ns([&] {
    m.coriolis(q.data(), qd.data(), a.data());
    g_sink = a[0];
  }, R, B);
  out.ns[function_name(FunctionId::kInverseDynamicsDerivatives)] = median_ns([&] {
    m.inverse_dynamics_derivatives(q.data(), qd.data(), x3.data(), a.data(), b.data());
    g_sink = a[0] + b[0];
  }, R, B);
  out.ns[function_name(FunctionId::kForwardDynamics)] = median_ns([&] {
    m.forward_dynamics(q.data(), qd.data(), x3.data(), a.data());
    g_sink = a[0];
  }, R, B);

  time_filter<control::Ekf<double, sim::kMaxDof>>(m, s, ekf_setup, o, "", out);
  time_filter<control::DenseEkf<double, sim::kMaxDof>>(m, s, ekf_setup, o, "_dense", out);
  return out;
}

// ---- The Cortex-M4F on QEMU. ------------------------------------------------------------------

struct QemuCounts {
  bool ok = false;
  std::map<std::string, long> instructions;      // -icount, per function
  std::map<std::string, InstructionMix> mix;     // the trace, weighted (instruction_mix.hpp)
  std::string note;   // what was measured, or why not
  std::string reason; // why not, alone (for --emulator's error)
  std::optional<ReconfigurationProfile> reconfiguration;   // with --reconfigure-to
};

// A folder for the firmware and its cross build: the given one (kept), else a temporary one
// (removed when done unless MBGEN_KEEP_PROFILE_DIR is set).
class WorkDir {
 public:
  explicit WorkDir(const std::string& given) {
    if (!given.empty()) {
      path_ = given;
      std::filesystem::create_directories(path_);
      return;
    }
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/mbgen_profile_XXXXXX";
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder");
    path_ = pattern;
    temporary_ = true;
  }
  ~WorkDir() {
    std::error_code ignored;
    if (temporary_ && !std::getenv("MBGEN_KEEP_PROFILE_DIR")) std::filesystem::remove_all(path_,
                                                                                       ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  bool temporary_ = false;
};

// The instruction counts and weighted mixes of both profile images (the dense filter's rows
// get the suffix _dense); every profiled function must have both.
void collect_qemu_counts(const CortexM4Build& build, const std::string& work_dir,
                         const CortexM4Profile& profile, QemuCounts& out) {
  const CortexM4Profile dense = profile_image_on_qemu(build.toolchain, build.profile_dense_elf);
  const CortexM4Mix mix = instruction_mix_on_qemu(build.toolchain, build.profile_elf, work_dir);
  const CortexM4Mix dense_mix =
      instruction_mix_on_qemu(build.toolchain, build.profile_dense_elf, work_dir);
  out.instructions = profile.instructions;
  out.mix = mix.functions;
  for (const char* name : {"ekf_predict", "ekf_correct", "control_step"}) {
    const std::string suffixed = std::string(name) + "_dense";
    if (dense.instructions.count(name)) out.instructions[suffixed] = dense.instructions.at(name);
    if (dense_mix.functions.count(name)) out.mix[suffixed] = dense_mix.functions.at(name);
  }
  for (const std::string& name : profiled_function_names()) {
    const auto found = out.instructions.find(name);
    if (found == out.instructions.end() || found->second <= 0 || !out.mix.count(name))
      throw std::runtime_error("the QEMU profile has no count for " + name);
  }
}

// Emits the portable firmware folder for the profiled controller (gait for a legged organism,
// else a sine wave along the joints: the trajectories the examples run), cross-builds it for the
// Cortex-M4F and runs its profile image on QEMU (cortex_m4.hpp, docs/targets.md).
QemuCounts qemu_counts(const ResolvedModel& model, const ProfileOptions& o) {
  QemuCounts out;
  ArmToolchain toolchain;
  try {
    toolchain = find_arm_toolchain();
    require_qemu(toolchain);
  } catch (const std::exception& e) {
    out.reason = e.what();
    out.note = "Cortex-M4F cycles from the cost table: " + out.reason;
    return out;
  }
  try {
    FirmwareOptions f;
    f.scalar = o.scalar;
    f.target = Target::Portable;
    f.command_line = "mbgen profile";
    f.scenario = profile_scenario(model, o, o.estimator);
    const sim::Scenario& s = f.scenario;
    const WorkDir dir(o.work_dir);
    const std::string firmware = (dir.path() / "firmware").string();
    const FirmwareSources folder = generate_firmware(model, f);
    write_firmware(folder, firmware);
    CortexM4Options build_options;
    if (!o.reconfigure_to.empty()) {   // the reconfiguration images in the same build
      build_options.reconfigure_input_dir = (dir.path() / "reconfigure-input").string();
      write_reconfigure_input(build_options.reconfigure_input_dir,
                              reconfigure_input(model, folder, o));
    }
    const CortexM4Build build =
        build_cortex_m4(firmware, (dir.path() / "build").string(), build_options);
    const CortexM4Profile profile = profile_on_qemu(build);
    collect_qemu_counts(build, dir.path().string(), profile, out);
    if (!o.reconfigure_to.empty())
      out.reconfiguration = measure_reconfiguration(build, dir.path().string(), o);
    out.ok = true;
    out.note = fmt::format(
        "Cortex-M4F: cycles from the instructions executed on QEMU mps2-an386 ({} trajectory), "
        "weighted by the Cortex-M4 TRM's cycle counts; instructions counted by -icount "
        "(calibration loop of {} instructions measured as {})",
        s.trajectory->name(), profile.check_known, profile.check_measured);
  } catch (const std::exception& e) {
    out.reason = std::string("the QEMU profile failed: ") + e.what();
    out.note = "Cortex-M4F cycles from the cost table: " + out.reason;
  }
  return out;
}

// ---- Verdicts. -------------------------------------------------------------------------------

std::string format_hz(double hz) {
  if (hz >= 1e4) return fmt::format("{:.1f} kHz", hz / 1e3);
  if (hz >= 100) return fmt::format("{:.0f} Hz", hz);
  return fmt::format("{:.1f} Hz", hz);
}

GoalVerdict verdict(const std::string& processor, const std::string& label, double goal_hz,
                    double clock_mhz, double step_cycles, double predict_cycles,
                    double correct_cycles, bool has_ekf) {
  GoalVerdict v;
  v.processor = processor;
  v.goal_hz = goal_hz;
  v.clock_mhz = clock_mhz;
  v.cycles = step_cycles;
  v.rate_hz = clock_mhz * 1e6 / step_cycles;
  v.fits = v.rate_hz >= goal_hz;
  v.required_mhz = step_cycles * goal_hz / 1e6;
  v.rest_cycles = has_ekf ? step_cycles - predict_cycles : step_cycles;
  const double budget = clock_mhz * 1e6 / goal_hz;
  std::string text = fmt::format("{} at {:g} MHz: control step {:.0f} cycles -> {}; goal {}: ",
                                 label, clock_mhz, step_cycles, format_hz(v.rate_hz),
                                 format_hz(goal_hz));
  // The smallest k >= 2 at which `rest` + `spread` / k fits the budget (none if rest does not).
  auto spread_over = [&](double rest, double spread) -> std::optional<int> {
    if (!(spread > 0) || rest >= budget) return std::nullopt;
    return std::max(2, static_cast<int>(std::ceil(spread / (budget - rest))));
  };
  if (v.fits) {
    text += fmt::format("fits ({:.0f} % of the sample's {:.0f} cycles)",
                        100.0 * step_cycles / budget, budget);
  } else {
    text += fmt::format("does NOT fit ({:.0f} % of the sample's {:.0f} cycles); it would at "
                        "{:.0f} MHz", 100.0 * step_cycles / budget, budget, v.required_mhz);
    if (has_ekf) v.predict_every = spread_over(v.rest_cycles, predict_cycles);
    if (v.predict_every) {
      const int k = *v.predict_every;
      v.cycles_with_predict_every = v.rest_cycles + predict_cycles / k;
      text += fmt::format(", or at {:g} MHz with the EKF's prediction made once every {} "
                          "samples (over {} h) and its work spread across them: {:.0f} cycles "
                          "per sample -> {}",
                          clock_mhz, k, k, v.cycles_with_predict_every,
                          format_hz(clock_mhz * 1e6 / v.cycles_with_predict_every));
    } else if (has_ekf) {
      const double ekf = predict_cycles + correct_cycles;
      const double law = step_cycles - ekf;
      v.ekf_every = spread_over(law, ekf);
      text += fmt::format("; without the EKF's prediction the step still takes {:.0f} cycles "
                          "({:.0f} MHz for the goal)",
                          v.rest_cycles, v.rest_cycles * goal_hz / 1e6);
      if (v.ekf_every) {
        const int k = *v.ekf_every;
        v.cycles_with_ekf_every = law + ekf / k;
        text += fmt::format("; at {:g} MHz the law runs at {} with the whole EKF (prediction "
                            "over {} h and correction) once every {} samples ({}), its work "
                            "spread across them: {:.0f} cycles per sample",
                            clock_mhz, format_hz(goal_hz), k, k, format_hz(goal_hz / k),
                            v.cycles_with_ekf_every);
      } else {
        text += fmt::format("; even without the EKF the step takes {:.0f} cycles ({:.0f} MHz "
                            "for the goal)", law, law * goal_hz / 1e6);
      }
    }
  }
  v.text = text;
  return v;
}

// ---- Output helpers. -------------------------------------------------------------------------

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  if (v == std::floor(v) && std::fabs(v) < 1e15) return fmt::format("{:.0f}", v);
  return fmt::format("{:.6g}", v);
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(c));
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string ops_json(const OperationTally& t, bool extra) {
  std::string s = fmt::format("{{\"add\": {}, \"mul\": {}, \"div\": {}, \"trig\": {}, \"sqrt\": {}",
                              t.ops.add, t.ops.mul, t.ops.div, t.ops.trig, t.ops.sqrt);
  if (extra) s += fmt::format(", \"compare\": {}, \"neg\": {}", t.compare, t.neg);
  return s + "}";
}

std::string table_json(const CostTable& t) {
  return fmt::format("{{\"name\": {}, \"add\": {}, \"mul\": {}, \"div\": {}, \"trig\": {}, "
                     "\"sqrt\": {}, \"compare\": {}, \"neg\": {}, \"memory\": {}, "
                     "\"loop\": {}}}",
                     json_string(t.name), num(t.add), num(t.mul), num(t.div), num(t.trig),
                     num(t.sqrt), num(t.compare), num(t.neg), num(t.memory), num(t.loop));
}

// What QEMU's trace gave: the instructions it saw, the cycles' range, taken branches, the mix.
std::string cortex_m4_trace_json(const FunctionProfile& f) {
  std::string mix;
  for (const auto& [kind, count] : f.cortex_m4_mix)
    mix += fmt::format("{}{}: {}", mix.empty() ? "" : ", ", json_string(kind), count);
  return fmt::format(", \"cortex_m4_cycles_range\": [{}, {}], \"cortex_m4_trace_instructions\": {}, "
                     "\"cortex_m4_taken_branches\": {}, \"cortex_m4_mix\": {{{}}}",
                     num(f.cortex_m4_cycles_low), num(f.cortex_m4_cycles_high),
                     f.cortex_m4_trace_instructions, f.cortex_m4_taken_branches, mix);
}

std::string goal_json(const GoalVerdict& v) {
  std::string s = fmt::format(
      "{{\"goal_hz\": {}, \"clock_mhz\": {}, \"cycles\": {}, \"rate_hz\": {}, \"fits\": {}, "
      "\"required_mhz\": {}, \"rest_cycles\": {}",
      num(v.goal_hz), num(v.clock_mhz), num(v.cycles), num(v.rate_hz), v.fits ? "true" : "false",
      num(v.required_mhz), num(v.rest_cycles));
  if (v.predict_every)
    s += fmt::format(", \"predict_every\": {}, \"cycles_with_predict_every\": {}",
                     *v.predict_every, num(v.cycles_with_predict_every));
  else
    s += ", \"predict_every\": null";
  if (v.ekf_every)
    s += fmt::format(", \"ekf_every\": {}, \"cycles_with_ekf_every\": {}", *v.ekf_every,
                     num(v.cycles_with_ekf_every));
  else
    s += ", \"ekf_every\": null";
  return s + fmt::format(", \"text\": {}}}", json_string(v.text));
}

}  // namespace

// The profiled scenario's trajectory against the effort limits, over one period.
void set_feasibility(const ResolvedModel& model, const ProfileOptions& options, Profile& p) {
  const sim::Scenario s = profile_scenario(model, options, options.estimator);
  const sim::Feasibility f = sim::check_feasibility(model, s);
  p.trajectory = s.trajectory->name();
  p.required_torque.assign(f.required_torque.data(),
                           f.required_torque.data() + f.required_torque.size());
  p.effort.assign(f.effort.data(), f.effort.data() + f.effort.size());
  p.feasible = f.feasible;
  p.feasibility_warning = sim::feasibility_warning(f, model);
}

// ---- The profile. --------------------------------------------------------------------------

namespace {

// The report's header: what is profiled and with which cost tables.
Profile profile_header(const ResolvedModel& model, const std::string& topology_label,
                       const ProfileOptions& options) {
  Profile p;
  p.topology = topology_label;
  p.model_name = model.name;
  p.scalar = options.scalar;
  p.controller = control::strategy_name(options.controller);
  p.estimator = control::estimator_name(options.estimator);
  p.cortex_m4_mhz = options.cortex_m4_mhz;
  p.blackfin_mhz = options.blackfin_mhz;
  p.blackfin_table = blackfin_cost_table(options.scalar);
  p.cortex_m4_table = cortex_m4_cost_table(options.scalar);
  return p;
}

// Operation counts: the generator's, portable (host, Cortex-M4F) and Blackfin target, and the
// control code's, counted on each. The EKF's two halves are counted with the EKF even when the
// profiled controller runs without it.
struct CodeCounts {
  FunctionCosts portable, blackfin;
  std::map<std::string, OperationTally> portable_control, blackfin_control;   // by row name
};

CodeCounts count_code(const ResolvedModel& model, const ProfileOptions& options,
                      const ControlSetup& setup, const ControlSetup& ekf_setup) {
  GenerateOptions portable;
  portable.scalar = options.scalar;
  portable.command_line = "mbgen profile";
  GenerateOptions blackfin = portable;
  blackfin.target = Target::Blackfin;
  CodeCounts c;
  c.portable = function_costs(generate(model, portable));
  c.blackfin = function_costs(generate(model, blackfin));
  c.portable_control = control_tallies(count_control_portable(model, c.portable, setup),
                                       count_control_portable(model, c.portable, ekf_setup));
  c.blackfin_control = control_tallies(count_control_blackfin(model, c.blackfin, setup),
                                       count_control_blackfin(model, c.blackfin, ekf_setup));
  return c;
}

// Host timing: the generated code compiled (double, -O2) against the numeric runtime.
std::pair<HostTimes, HostTimes> host_times(const ResolvedModel& model,
                                           const NumericModel& numeric,
                                           const ProfileOptions& options,
                                           const ControlSetup& setup,
                                           const ControlSetup& ekf_setup) {
  GenerateOptions host;
  host.scalar = Scalar::Double;
  host.command_line = "mbgen profile";
  CompileOptions compile;
  compile.optimisation = "-O2";
  compile.cache_dir = options.compile_cache_dir;
  const auto compiled = CompiledModel::build(model, host, compile);
  const HostTimes generated_ns = time_host(*compiled, setup, ekf_setup, options);
  const HostTimes numeric_ns = time_host(numeric, setup, ekf_setup, options);
  return {generated_ns, numeric_ns};
}

// The counts of one profiled function, for the portable and the Blackfin target.
std::pair<OperationTally, OperationTally> function_ops(const std::string& name,
                                                       const CodeCounts& c) {
  if (c.portable_control.count(name))
    return {c.portable_control.at(name), c.blackfin_control.at(name)};
  OperationTally portable, blackfin;
  portable.ops = c.portable.at(name);
  blackfin.ops = c.blackfin.at(name);
  return {portable, blackfin};
}

// One row of the report: counts, host times, cycles on each processor and the rates they allow.
FunctionProfile profile_function(const std::string& name, const Profile& p, const CodeCounts& c,
                                 const std::pair<HostTimes, HostTimes>& host,
                                 const QemuCounts& qemu, const ProfileOptions& options) {
  FunctionProfile f;
  f.name = name;
  std::tie(f.ops, f.blackfin_ops) = function_ops(name, c);
  f.host_generated_ns = host.first.ns.at(name);
  f.host_numeric_ns = host.second.ns.at(name);
  f.loop_code = is_loop_code(name);
  f.blackfin_cycles = estimated_cycles(f.blackfin_ops, p.blackfin_table, f.loop_code);
  const auto [low, high] = blackfin_cost_range(p.scalar);
  f.blackfin_cycles_low = std::round(estimated_cycles(f.blackfin_ops, low, f.loop_code));
  f.blackfin_cycles_high = std::round(estimated_cycles(f.blackfin_ops, high, f.loop_code));
  f.cortex_m4_table_cycles = estimated_cycles(f.ops, p.cortex_m4_table, f.loop_code);
  f.cortex_m4_cycles = f.cortex_m4_table_cycles;
  if (qemu.ok) {
    const InstructionMix& mix = qemu.mix.at(name);
    f.cortex_m4_instructions = qemu.instructions.at(name);
    f.cortex_m4_trace_instructions = mix.instructions;
    f.cortex_m4_cycles = mix.cycles;
    f.cortex_m4_cycles_low = mix.cycles_low;
    f.cortex_m4_cycles_high = mix.cycles_high;
    f.cortex_m4_mix = mix.kinds;
    f.cortex_m4_taken_branches = mix.taken_branches;
    const auto numeric = qemu.instructions.find("numeric_" + name);
    if (numeric != qemu.instructions.end()) f.cortex_m4_numeric_instructions = numeric->second;
  }
  f.cortex_m4_source = p.cortex_m4_source;
  f.blackfin_hz = options.blackfin_mhz * 1e6 / f.blackfin_cycles;
  f.cortex_m4_hz = options.cortex_m4_mhz * 1e6 / f.cortex_m4_cycles;
  return f;
}

// The control step against each processor's goal rate.
void add_goals(Profile& p, const ProfileOptions& options) {
  auto find = [&](const std::string& name) -> const FunctionProfile& {
    for (const FunctionProfile& f : p.functions)
      if (f.name == name) return f;
    throw std::logic_error("profile: no " + name);
  };
  const bool ekf = options.estimator == control::kEkfEstimator;
  const FunctionProfile& step = find("control_step");
  const FunctionProfile& predict = find("ekf_predict");
  const FunctionProfile& correct = find("ekf_correct");
  p.goals.push_back(verdict("cortex_m4", "Cortex-M4F", kCortexM4GoalHz, options.cortex_m4_mhz,
                            step.cortex_m4_cycles, predict.cortex_m4_cycles,
                            correct.cortex_m4_cycles, ekf));
  p.goals.push_back(verdict("blackfin", "Blackfin BF561", kBlackfinGoalHz, options.blackfin_mhz,
                            step.blackfin_cycles, predict.blackfin_cycles,
                            correct.blackfin_cycles, ekf));
  GoalVerdict& blackfin = p.goals.back();
  blackfin.text += fmt::format(" [the cost table's range: {:.0f} to {:.0f} cycles, {:.0f} to "
                               "{:.0f} % of the sample]",
                               step.blackfin_cycles_low, step.blackfin_cycles_high,
                               100.0 * step.blackfin_cycles_low * kBlackfinGoalHz /
                                   (options.blackfin_mhz * 1e6),
                               100.0 * step.blackfin_cycles_high * kBlackfinGoalHz /
                                   (options.blackfin_mhz * 1e6));
}

}  // namespace

Profile run_profile(const ResolvedModel& model, const std::string& topology_label,
                    const ProfileOptions& options) {
  if (options.repeat < 1) throw std::invalid_argument("--repeat must be at least 1");
  const bool reconfiguration = !options.reconfigure_to.empty();
  if (reconfiguration) check_reconfiguration_options(options);
  Profile p = profile_header(model, topology_label, options);
  const NumericModel numeric(model);
  p.dof = numeric.nv();
  if (p.dof < 1) throw std::invalid_argument("the model has no joints to control");
  if (p.dof > sim::kMaxDof)
    throw std::invalid_argument(fmt::format("the profile's controller holds at most {} joints",
                                            sim::kMaxDof));

  const ControlSetup setup = make_setup(model, numeric, options, options.estimator);
  const ControlSetup ekf_setup = make_setup(model, numeric, options, control::kEkfEstimator);
  const CodeCounts counts = count_code(model, options, setup, ekf_setup);
  const auto host = host_times(model, numeric, options, setup, ekf_setup);

  QemuCounts qemu;
  if (options.emulator == EmulatorUse::Off) {
    qemu.note = "Cortex-M4F cycles from the cost table (--no-emulator)";
  } else {
    qemu = qemu_counts(model, options);
    if (!qemu.ok && (options.emulator == EmulatorUse::Required || reconfiguration))
      throw EmulatorUnavailable(qemu.reason);
  }
  p.reconfiguration = qemu.reconfiguration;
  p.cortex_m4_source = qemu.ok ? "qemu" : "cost-table";
  p.emulator_note = qemu.note;

  for (const std::string& name : profiled_function_names())
    p.functions.push_back(profile_function(name, p, counts, host, qemu, options));
  add_goals(p, options);
  set_feasibility(model, options, p);
  return p;
}

std::string profile_json(const Profile& p) {
  std::string s = fmt::format("{{\"topology\": {}, \"functions\": [", json_string(p.topology));
  for (std::size_t i = 0; i < p.functions.size(); ++i) {
    const FunctionProfile& f = p.functions[i];
    s += i ? ",\n  " : "\n  ";
    s += fmt::format(
        "{{\"name\": {}, \"ops\": {}, \"host_ns\": {{\"generated\": {}, \"numeric\": {}}}, "
        "\"blackfin_cycles\": {}, \"cortex_m4_cycles\": {}, \"other_ops\": {{\"compare\": {}, "
        "\"neg\": {}}}, \"blackfin_ops\": {}, \"blackfin_hz\": {}, \"cortex_m4_hz\": {}, "
        "\"cortex_m4_source\": {}, \"loop_code\": {}",
        json_string(f.name), ops_json(f.ops, false), num(f.host_generated_ns),
        num(f.host_numeric_ns), num(f.blackfin_cycles), num(f.cortex_m4_cycles), f.ops.compare,
        f.ops.neg, ops_json(f.blackfin_ops, true), num(f.blackfin_hz), num(f.cortex_m4_hz),
        json_string(f.cortex_m4_source), f.loop_code ? "true" : "false");
    s += fmt::format(", \"blackfin_cycles_range\": [{}, {}]", num(f.blackfin_cycles_low),
                     num(f.blackfin_cycles_high));
    s += fmt::format(", \"cortex_m4_cost_table_cycles\": {}", num(f.cortex_m4_table_cycles));
    if (f.cortex_m4_instructions >= 0)
      s += fmt::format(", \"cortex_m4_instructions\": {}", f.cortex_m4_instructions);
    s += fmt::format(", \"cortex_m4_cycles_numeric\": {}",
                     f.cortex_m4_numeric_instructions >= 0
                         ? std::to_string(f.cortex_m4_numeric_instructions) : "null");
    if (f.cortex_m4_trace_instructions >= 0) s += cortex_m4_trace_json(f);
    s += "}";
  }
  s += "\n],\n";
  s += fmt::format("\"model\": {}, \"dof\": {}, \"scalar\": {}, \"controller\": {}, "
                   "\"estimator\": {},\n",
                   json_string(p.model_name), p.dof, json_string(scalar_name(p.scalar)),
                   json_string(p.controller), json_string(p.estimator));
  s += fmt::format("\"clocks_mhz\": {{\"cortex_m4\": {}, \"blackfin\": {}}},\n",
                   num(p.cortex_m4_mhz), num(p.blackfin_mhz));
  s += fmt::format("\"cost_tables\": {{\"blackfin\": {},\n  \"cortex_m4\": {}}},\n",
                   table_json(p.blackfin_table), table_json(p.cortex_m4_table));
  s += fmt::format("\"cortex_m4_source\": {}, \"emulator_note\": {},\n",
                   json_string(p.cortex_m4_source), json_string(p.emulator_note));
  std::string required;
  for (double t : p.required_torque) required += (required.empty() ? "" : ", ") + num(t);
  s += fmt::format("\"trajectory\": {}, \"required_torque\": [{}], \"feasible\": {},\n",
                   json_string(p.trajectory), required, p.feasible ? "true" : "false");
  s += "\"goal\": {";
  for (std::size_t i = 0; i < p.goals.size(); ++i)
    s += fmt::format("{}\n  {}: {}", i ? "," : "", json_string(p.goals[i].processor),
                     goal_json(p.goals[i]));
  s += "}";
  if (p.reconfiguration) s += ",\n\"reconfiguration\": " + reconfiguration_json(*p.reconfiguration);
  s += "}\n";
  return s;
}

std::string profile_text(const Profile& p) {
  std::string s = fmt::format(
      "Profile of {} ({}, {} joints): scalar {}, controller {}, estimator {}\n",
      p.topology, p.model_name, p.dof, scalar_name(p.scalar), p.controller, p.estimator);
  s += fmt::format("Blackfin BF561 at {:g} MHz: {} (cost table). Cortex-M4F at {:g} MHz: {}.\n",
                   p.blackfin_mhz, p.blackfin_table.name, p.cortex_m4_mhz,
                   p.cortex_m4_source == "qemu" ? "QEMU instruction counts"
                                                : p.cortex_m4_table.name + " (cost table)");
  if (!p.emulator_note.empty()) s += "  (" + p.emulator_note + ")\n";
  s += "\n";
  s += fmt::format("{:<29} {:>7} {:>7} {:>5} {:>4} {:>4} {:>5} | {:>9} {:>9} | {:>10} {:>9} | "
                   "{:>9} {:>9} {:>9}\n",
                   "function", "add", "mul", "div", "trig", "sqrt", "cmp", "host gen", "numeric",
                   "BF561 cyc", "BF561", "M4F cyc", "M4F", "M4F num");
  s += fmt::format("{:<29} {:>7} {:>7} {:>5} {:>4} {:>4} {:>5} | {:>9} {:>9} | {:>10} {:>9} | "
                   "{:>9} {:>9} {:>9}\n",
                   "", "", "", "", "", "", "", "[ns]", "[ns]", "", "[rate]", "", "[rate]", "[cyc]");
  for (const FunctionProfile& f : p.functions) {
    s += fmt::format("{:<29} {:>7} {:>7} {:>5} {:>4} {:>4} {:>5} | {:>9.0f} {:>9.0f} | "
                     "{:>10.0f} {:>9} | {:>9.0f} {:>9} {:>9}\n",
                     f.name, f.ops.ops.add, f.ops.ops.mul, f.ops.ops.div, f.ops.ops.trig,
                     f.ops.ops.sqrt, f.ops.compare, f.host_generated_ns, f.host_numeric_ns,
                     f.blackfin_cycles, format_hz(f.blackfin_hz), f.cortex_m4_cycles,
                     format_hz(f.cortex_m4_hz),
                     f.cortex_m4_numeric_instructions >= 0
                         ? std::to_string(f.cortex_m4_numeric_instructions) : "-");
  }
  s += "\nOperation counts are the portable target's (host, Cortex-M4F); BF561 cycles use the "
       "Blackfin target's\n(DSP library products, Cholesky solves). Rates are clock / cycles.\n\n";
  for (const GoalVerdict& v : p.goals) s += "Verdict: " + v.text + "\n";
  s += fmt::format("\nThe profiled {} trajectory is {}feasible: its inverse dynamics needs at most "
                   "{:.0f} % of a joint's effort limit.\n",
                   p.trajectory, p.feasible ? "" : "NOT ", [&] {
                     double worst = 0;
                     for (std::size_t i = 0; i < p.required_torque.size(); ++i)
                       worst = std::max(worst, p.required_torque[i] / p.effort[i]);
                     return worst;
                   }() * 100.0);
  if (p.reconfiguration) s += reconfiguration_text(*p.reconfiguration);
  return s;
}

}  // namespace mbgen::profile
