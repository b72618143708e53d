// `mbgen profile`: what each emitted function costs, on the host and on the two module
// processors (docs/profile.md has the method, the cost tables and their sources).
//
// Per function (mass_matrix, bias, coriolis, inverse_dynamics_derivatives, forward_dynamics,
// ekf_predict, ekf_correct, control_step):
// - operation counts: the generator's own for the generated functions; for the EKF and the
//   control step, counted by running the control code on CountingScalar (op_counting.hpp) with
//   the generated functions it calls charged at their counts;
// - host ns per call, generated code (CompiledModel, double) against the numeric runtime: the
//   median over batches of the mean time per call in a batch;
// - Blackfin BF561 cycles: the Blackfin-target counts (DSP library, Cholesky) times a table of
//   emulated floating-point costs; Cortex-M4F cycles: instruction counts from QEMU when the
//   toolchain and the emulator are there, else the portable counts times an FPU cost table;
// - the control rate each allows, and for the control step a verdict against the goals.
#pragma once

#include "mbgen/generator/c_printer.hpp"
#include "mbgen/profile/op_counting.hpp"
#include "mbgen/topology/resolved_model.hpp"
#include "mbgen/simulation/simulation.hpp"
#include "mbgen/targets/cortex_m4.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mbgen::profile {

/// Cycles per operation on one processor. `memory` is an allowance per arithmetic operation
/// (add, mul, div, trig, sqrt) for the loads and stores around it; `loop` a further allowance
/// per arithmetic operation of loop code (the EKF, the control step: index arithmetic, loop
/// counters and branches), which the straight-line generated functions do not have.
struct CostTable {
  std::string name;       // e.g. "BF561 emulated IEEE float"
  double add = 0, mul = 0, div = 0, trig = 0, sqrt = 0, compare = 0, neg = 0;
  double memory = 0, loop = 0;
};

/// The Blackfin BF561 (no FPU: every float operation is a call into the emulation library).
CostTable blackfin_cost_table(Scalar scalar);
/// The table's uncertainty: the lowest and the highest figure each cost may plausibly take
/// (docs/profile.md gives the reasons); the central table is blackfin_cost_table.
std::pair<CostTable, CostTable> blackfin_cost_range(Scalar scalar);
/// The Cortex-M4F (single-precision FPU; double is emulated in software).
CostTable cortex_m4_cost_table(Scalar scalar);
/// Sum over operations of count x cost, plus the memory allowance per arithmetic operation,
/// plus the loop allowance per arithmetic operation if `loop_code`.
double estimated_cycles(const OperationTally& ops, const CostTable& table, bool loop_code);

/// The profiled functions, in report order: the five generated ones, the EKF's prediction and
/// correction and the control step, then the same three with the dense filter of the first
/// version (control/ekf_dense.hpp), for comparison.
const std::vector<std::string>& profiled_function_names();

enum class EmulatorUse { Auto, Off, Required };

struct ProfileOptions {
  Scalar scalar = Scalar::Float;     // the scalar the targets run (cost tables, QEMU build)
  int repeat = 11;                   // batches per host timing (the median is reported)
  double batch_seconds = 0.02;       // length of one batch
  double cortex_m4_mhz = 168.0;      // STM32F4-class
  double blackfin_mhz = 600.0;       // BF561
  EmulatorUse emulator = EmulatorUse::Auto;
  control::StrategyKind controller = control::kComputedTorque;
  control::EstimatorKind estimator = control::kEkfEstimator;
  double control_dt = 1e-3;          // s, the EKF's prediction step
  double bandwidth = 20.0, damping = 1.0;   // default gains (control/strategies.hpp)
  double noise_variance = 0.0;       // the sensors' (rad^2): the EKF's R, sensor preset
  sim::EkfPreset ekf_preset = sim::EkfPreset::Sensor;
  std::uint64_t seed = 1;            // the profiled state
  // --reconfigure-to: the topology file of the profiled organism and of the shape it changes
  // to (both empty: no reconfiguration is profiled; it needs QEMU, docs/profile.md).
  std::string topology_file, reconfigure_to;
  std::string compile_cache_dir;     // CompiledModel's cache (empty: its default)
  std::string work_dir;              // the QEMU build's folder (empty: a temporary one)
};

struct FunctionProfile {
  std::string name;
  bool loop_code = false;          // the EKF and the control step (CostTable::loop applies)
  OperationTally ops;              // portable target: what the host and the Cortex-M4F run
  OperationTally blackfin_ops;     // Blackfin target: DSP library products, Cholesky solves
  double host_generated_ns = 0, host_numeric_ns = 0;
  double blackfin_cycles = 0, cortex_m4_cycles = 0;
  double blackfin_cycles_low = 0, blackfin_cycles_high = 0;   // blackfin_cost_range's tables
  std::string cortex_m4_source;    // "qemu" or "cost-table"
  long cortex_m4_instructions = -1;   // QEMU's count, when cortex_m4_source == "qemu"
  // From QEMU's trace (cortex_m4_source == "qemu"): the instructions it saw, their cycles by
  // the Cortex-M4 TRM (cortex_m4_cycles, with the range of the manual's figures), the mix.
  long cortex_m4_trace_instructions = -1;
  double cortex_m4_cycles_low = 0, cortex_m4_cycles_high = 0;
  std::map<std::string, long> cortex_m4_mix;
  long cortex_m4_taken_branches = 0;
  double cortex_m4_table_cycles = 0;  // the cost table's estimate, for comparison
  // QEMU's count for the numeric fallback's function of the same name (the firmware folder's
  // mbgen_numeric.h at the same state); -1 without QEMU and for the EKF and the control step,
  // which run on the generated model.
  long cortex_m4_numeric_instructions = -1;
  double blackfin_hz = 0, cortex_m4_hz = 0;   // clock / cycles
};

/// Whether the control step fits a processor's goal rate, and if not, what would.
struct GoalVerdict {
  std::string processor;           // "cortex_m4" or "blackfin"
  double goal_hz = 0, clock_mhz = 0, cycles = 0, rate_hz = 0;
  bool fits = false;
  double required_mhz = 0;         // the clock at which the whole step fits the goal
  // The EKF's prediction spread over k samples (its covariance propagation is the dominant
  // cost): the smallest k that fits, with the cycles per sample then; empty if none does or
  // no EKF runs or the step already fits.
  std::optional<int> predict_every;
  double cycles_with_predict_every = 0;
  double rest_cycles = 0;          // the step without the prediction (the floor over k)
  // If spreading the prediction cannot fit: the whole EKF (prediction and correction) run
  // once every k samples with its work spread across them, the law every sample.
  std::optional<int> ekf_every;
  double cycles_with_ekf_every = 0;
  std::string text;                // the verdict line
};

/// One measured call of the reconfiguration image (QEMU: -icount's instructions, the trace's
/// instructions weighted by the Cortex-M4 manual's cycle counts).
struct MeasuredCall {
  std::string name;
  long instructions = 0;
  double cycles = 0, cycles_low = 0, cycles_high = 0;
};

/// A reconfiguration on the Cortex-M4F (profile --reconfigure-to, docs/profile.md): the cycles
/// from the event (a descriptor of the new shape arrives) to the first control step with the
/// new model, by stage, the control step on each model, and the bad descriptors refused.
struct ReconfigurationProfile {
  std::string from, to;                 // file names
  int dof_before = 0, dof_after = 0;
  std::string model = "numeric";        // the new shape's model
  // decode, resolve, match_joints, build_model, gain_design, reconfigure, first_step
  std::vector<MeasuredCall> stages;
  MeasuredCall event;                   // the whole event in one bracket, on a copy
  double clock_mhz = 0, event_ms = 0, budget_ms = 10;
  bool fits = false;
  // The control step: the organism's generated model, its numeric fallback, and the new
  // shape's numeric model (the second step after the event).
  MeasuredCall step_generated, step_numeric, step_new_numeric;
  // The robustness image: every bad descriptor's case, and how many were refused with an error
  // code and left the controller's torque exactly unchanged.
  std::vector<targets::RobustnessCase> cases;
  int refused = 0, torque_unchanged = 0;
};

struct Profile {
  std::string topology;            // file name or model name
  std::string model_name;
  int dof = 0;
  Scalar scalar = Scalar::Float;
  std::string controller, estimator;
  double cortex_m4_mhz = 0, blackfin_mhz = 0;
  CostTable blackfin_table, cortex_m4_table;
  std::string cortex_m4_source;    // "qemu" or "cost-table"
  std::string emulator_note;       // why the cost table was used, or the QEMU run's facts
  std::vector<FunctionProfile> functions;   // profiled_function_names() order
  std::vector<GoalVerdict> goals;           // cortex_m4, blackfin
  // The profiled trajectory (the gait, else the sine) against the effort limits
  // (simulation/feasibility.hpp): per joint, and the warning lines if it is not feasible.
  std::string trajectory;
  std::vector<double> required_torque, effort;
  bool feasible = true;
  std::string feasibility_warning;
  std::optional<ReconfigurationProfile> reconfiguration;   // with --reconfigure-to
};

/// Thrown when --emulator was asked for and the toolchain or QEMU cannot be used.
class EmulatorUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Profiles `model`. `topology_label` names it in the report (the file name).
Profile run_profile(const ResolvedModel& model, const std::string& topology_label,
                    const ProfileOptions& options);

/// The report as one JSON object (required keys first, docs/profile.md lists the rest).
std::string profile_json(const Profile& profile);
/// The report as a readable table with the verdict lines.
std::string profile_text(const Profile& profile);

}  // namespace mbgen::profile
