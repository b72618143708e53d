// The host build: runs the firmware (mbgen_fw_organism_step, through the HAL) against the plant
// and writes the CSV of `mbgen simulate` (docs/control.md, simulation-output.md). It reproduces
// sim::simulate's loop step for step, with the simulator's own code for the plant (the verbatim
// copies in mbgen/plant/): the same initial state, software limits after every RK4 step and
// after a disturbance, disturbances at the first sample at or after their time, the same
// measurement noise, the torque held between samples. The plant is RK4 of the double-precision
// generated forward dynamics (mbgen_plant.h). At a reconfiguration (--reconfigure T:FILE.bin,
// a descriptor of `mbgen describe X.json --descriptor FILE.bin`) the firmware gets the
// descriptor (mbgen_fw_reconfigure) and the plant switches as the simulator's does
// (reconfiguration_events.hpp); the CSV then has a column block per module id, as
// `mbgen simulate --reconfigure T:X.json` writes it.
//
//   <prefix>_host [--duration S] [--dt S] [--noise VAR] [--seed N]
//                 [--disturbance T:JOINT:RAD]... [--reconfigure T:FILE.bin]... [--csv FILE]
//                 [--mjcf FILE]   (built with -DMBGEN_FW_PLANT=mujoco: host/mujoco_host_plant.hpp)
#include "mbgen_config.hpp"
#include "mbgen_firmware.h"
#include "mbgen_hal.h"
#include "mbgen_plant.h"
#include "reconfiguration_events.hpp"
#include "mbgen/control/trajectory_table.hpp"
#include "mbgen/plant/gaussian_noise.hpp"
#include "mbgen/plant/joint_limits.hpp"
#include "mbgen/plant/rk4.hpp"
#ifdef MBGEN_FW_MUJOCO
#include "mujoco_host_plant.hpp"   // -DMBGEN_FW_PLANT=mujoco: MuJoCo is the plant
#endif

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

const int n = MBGEN_FW_DOF;
const int kMaxDof = MBGEN_FW_MAX_DOF;

struct Disturbance {
  double t = 0.0;
  int joint = 0;
  double delta = 0.0;
};

// The plant's view of the HAL: what the sensors read at this sample, what the actuators got
// (the current shape's joints).
double g_measured[kMaxDof];
double g_applied[kMaxDof];

[[noreturn]] void usage(const std::string& message) {
  std::fprintf(stderr, "%s\nusage: host [--duration S] [--dt S] [--noise VAR] [--seed N] "
                       "[--disturbance T:JOINT:RAD]... [--reconfigure T:FILE.bin]... "
                       "[--csv FILE]\n", message.c_str());
  std::exit(2);
}

double parse_number(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(v))
    usage(option + ": \"" + text + "\" is not a number");
  return v;
}

Disturbance parse_disturbance(const std::string& text) {
  const std::size_t first = text.find(':');
  const std::size_t second = first == std::string::npos ? first : text.find(':', first + 1);
  if (second == std::string::npos || text.find(':', second + 1) != std::string::npos)
    usage("--disturbance: \"" + text + "\" is not t:joint:rad (e.g. 0.55:0:-0.15)");
  Disturbance d;
  d.t = parse_number("--disturbance (time)", text.substr(0, first));
  d.delta = parse_number("--disturbance (size)", text.substr(second + 1));
  const std::string joint = text.substr(first + 1, second - first - 1);
  bool digits = !joint.empty();
  for (char c : joint) digits = digits && c >= '0' && c <= '9';
  d.joint = -1;
  if (digits && joint.size() < 9) {
    d.joint = std::atoi(joint.c_str());
  } else {
    for (int i = 0; i < n; ++i)
      if (joint == mbgen_config::kJointNames[i]) d.joint = i;
  }
  if (d.joint < 0 || d.joint >= n)
    usage("--disturbance: \"" + text + "\": no joint \"" + joint + "\"");
  return d;
}

// --reconfigure T:FILE.bin, its descriptor read and resolved (host::read_event).
host::Event parse_event(const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos || colon + 1 == text.size())
    usage("--reconfigure: \"" + text + "\" is not t:FILE.bin (e.g. 1:snake6.bin)");
  host::Event e;
  e.t = parse_number("--reconfigure (time)", text.substr(0, colon));
  e.path = text.substr(colon + 1);
  const std::string problem = host::read_event(e);
  if (!problem.empty()) usage("--reconfigure: " + problem);
  return e;
}

}  // namespace

// The HAL's hardware side, played by the plant (strong definitions over the weak defaults).
extern "C" mbgen_scalar mbgen_hal_read_hinge_angle(int module) {
  const int joint = mbgen_fw_module_joint(module);
  return joint >= 0 ? static_cast<mbgen_scalar>(g_measured[joint]) : mbgen_scalar(0);
}

extern "C" void mbgen_hal_set_joint_torque(int module, mbgen_scalar torque) {
  const int joint = mbgen_fw_module_joint(module);
  if (joint >= 0) g_applied[joint] = static_cast<double>(torque);
}

namespace {

struct Options {
  double duration = 2.0, dt = 1e-3;
  double noise_variance = mbgen_config::kNoiseVariance;   // the sensors the EKF is built for
  std::uint64_t seed = 1;
  std::vector<Disturbance> disturbances;
  std::vector<host::Event> events;
  std::string csv_path;
  long substeps = 1;   // plant steps per firmware sample
  long samples = 0;    // firmware samples after the first
};

// The events as `mbgen simulate` takes them: within the run, in time order a sample apart,
// after every disturbance (whose joints are the first shape's); not with MuJoCo as the plant.
void check_events(Options& o, double control_dt) {
  long last = 0;
  for (host::Event& e : o.events) {
    if (!(e.t > 0.0) || e.t > o.duration)
      usage("--reconfigure: " + e.path + " is not within the run (0 < t <= duration)");
    e.sample = static_cast<long>(std::ceil(e.t / control_dt - 1e-9));
    if (e.sample <= last)
      usage("--reconfigure: " + e.path + " comes before, or in the same sample as, the one "
            "before it");
    last = e.sample;
  }
  for (const Disturbance& d : o.disturbances)
    if (!o.events.empty() && d.t >= o.events.front().t)
      usage("--disturbance: with reconfigurations, disturbances come before the first one");
#ifdef MBGEN_FW_MUJOCO
  if (!o.events.empty()) usage("--reconfigure: the MuJoCo plant cannot change its organism");
#endif
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string option = argv[a];
    if (option == "--help" || option == "-h") usage("Runs the firmware against the plant.");
    if (a + 1 >= argc) usage(option + ": a value is missing");
    const std::string value = argv[++a];
    if (option == "--duration") o.duration = parse_number(option, value);
    else if (option == "--dt") o.dt = parse_number(option, value);
    else if (option == "--noise") o.noise_variance = parse_number(option, value);
    else if (option == "--seed") o.seed = std::strtoull(value.c_str(), nullptr, 10);
    else if (option == "--disturbance") o.disturbances.push_back(parse_disturbance(value));
    else if (option == "--reconfigure") o.events.push_back(parse_event(value));
    else if (option == "--csv") o.csv_path = value;
#ifdef MBGEN_FW_MUJOCO
    else if (host_plant_option(option, value)) {}
#endif
    else usage("unknown option " + option);
  }
  const double control_dt = mbgen_fw_sample_time();
  if (!(o.duration > 0.0)) usage("--duration must be positive");
  if (!(o.dt > 0.0)) usage("--dt must be positive");
  if (!(o.noise_variance >= 0.0)) usage("--noise is a variance: it must be >= 0");
  const double ratio = control_dt / o.dt;
  o.substeps = std::lround(ratio);
  if (o.substeps < 1 || std::abs(ratio - static_cast<double>(o.substeps)) > 1e-9 * ratio)
    usage("the firmware's sample time must be an integer multiple of --dt");
  o.samples = std::lround(o.duration / control_dt);
  if (o.samples < 1) usage("the duration is shorter than one sample");
  check_events(o, control_dt);
  return o;
}

// The initial state: at rest at zero for a step, else on the trajectory at t = 0.
void initial_state(double* q, double* qd) {
  for (int i = 0; i < n; ++i) q[i] = qd[i] = 0.0;
  if (!mbgen_config::kTrajectoryStartsAtRest) {
    for (int i = 0; i < n; ++i) {
      double qdd = 0.0;
      mbgen::control::evaluate_trajectory_joint(
          mbgen_config::kTrajectoryStep[i], mbgen_config::kTrajectoryAmplitude[i],
          mbgen_config::kTrajectoryOmega[i], mbgen_config::kTrajectoryPhase[i],
          mbgen_config::kTrajectoryStepTime, 0.0, q[i], qd[i], qdd);
    }
  }
  mbgen::plant::apply_joint_limits(n, mbgen_config::kLower, mbgen_config::kUpper, q, qd);
}

// The CSV's column blocks: one per joint of the folder's shape, then, with reconfigurations,
// one per module id where it first docks (its old block again if it docks again), as
// `mbgen simulate` makes them (docs/reconfiguration.md, "Output across events").
std::vector<std::string> csv_columns(const Options& o) {
  std::vector<std::string> columns;
  for (int i = 0; i < n; ++i) columns.push_back(mbgen_config::kJointNames[i]);
  for (const host::Event& e : o.events)
    for (const std::string& id : e.ids)
      if (std::find(columns.begin(), columns.end(), id) == columns.end()) columns.push_back(id);
  return columns;
}

// Blocks named by index without reconfigurations, by module id with them.
std::string csv_header(const std::vector<std::string>& columns, bool by_id) {
  std::string out = "t";
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::string key = by_id ? columns[c] : std::to_string(c);
    for (const char* name : {"q_des_", "q_", "qd_", "y_", "q_est_", "qd_est_", "tau_"})
      out += std::string(",") + name + key;
  }
  return out + '\n';
}

// Each joint's column block of the current shape.
std::vector<int> column_of_joints(const host::Plant& plant,
                                  const std::vector<std::string>& columns) {
  std::vector<int> column;
  for (const std::string& id : plant.ids)
    column.push_back(static_cast<int>(std::find(columns.begin(), columns.end(), id) -
                                      columns.begin()));
  return column;
}

// One CSV row: what the firmware used and did at t, beside the plant's true state; the cells
// of a joint absent now are empty.
void append_row(double t, const host::Plant& plant, const std::vector<int>& column,
                std::size_t columns, std::string& out) {
  char cell[64];
  std::snprintf(cell, sizeof cell, "%.12g", t);
  out += cell;
  std::vector<std::string> blocks(columns, ",,,,,,,");
  const mbgen_scalar* q_des = mbgen_fw_desired_q();
  const mbgen_scalar* q_est = mbgen_fw_estimated_q();
  const mbgen_scalar* qd_est = mbgen_fw_estimated_qd();
  for (int i = 0; i < plant.n; ++i) {
    const double row[7] = {static_cast<double>(q_des[i]), plant.q[i], plant.qd[i],
                           g_measured[i], static_cast<double>(q_est[i]),
                           static_cast<double>(qd_est[i]), g_applied[i]};
    std::string& block = blocks[static_cast<std::size_t>(column[static_cast<std::size_t>(i)])];
    block.clear();
    for (double v : row) {
      std::snprintf(cell, sizeof cell, ",%.12g", v);
      block += cell;
    }
  }
  for (const std::string& block : blocks) out += block;
  out += '\n';
}

enum RunEnd { kFinished, kDiverged, kRefused };

// Event e at its sample: the firmware takes the descriptor, the plant switches shape.
bool reconfigure(const host::Event& e, host::Plant& plant) {
  const int error = mbgen_fw_reconfigure(e.bytes.data(), static_cast<unsigned>(e.bytes.size()));
  if (error != 0) {
    std::fprintf(stderr, "the firmware refused the reconfiguration at t = %g s to %s: error %d\n",
                 e.t, e.path.c_str(), error);
    return false;
  }
  if (!plant.switch_to(e)) {
    std::fprintf(stderr, "%s: the plant's model cannot be built\n", e.path.c_str());
    return false;
  }
  // Which path the firmware runs now (mbgen simulate's JSON "model").
  const int entry = mbgen_fw_model_entry();
  std::fprintf(stderr, "t = %g s: %s, %d joints, model %s%s%s\n", e.t, e.path.c_str(),
               mbgen_fw_dof(), entry == MBGEN_FW_NUMERIC_MODEL ? "numeric" : "generated",
               entry == MBGEN_FW_NUMERIC_MODEL ? "" : " ",
               entry == MBGEN_FW_NUMERIC_MODEL ? "" : mbgen_fw_registry_name(entry));
  return true;
}

// The disturbances due at t (the first shape's joints, before any event).
void disturb(const Options& o, double t, std::vector<bool>& applied, host::Plant& plant) {
  for (std::size_t d = 0; d < o.disturbances.size(); ++d) {
    if (applied[d] || o.disturbances[d].t > t + 1e-9 * mbgen_fw_sample_time()) continue;
    applied[d] = true;
#ifdef MBGEN_FW_MUJOCO
    host_plant_displace(o.disturbances[d].joint, o.disturbances[d].delta, plant.q, plant.qd);
    continue;
#endif
    plant.q[o.disturbances[d].joint] += o.disturbances[d].delta;
    mbgen::plant::apply_joint_limits(plant.n, plant.lower, plant.upper, plant.q, plant.qd);
  }
}

// The plant over one sample with the torque held; false once its state is not finite.
bool advance(const Options& o, host::Plant& plant) {
#ifdef MBGEN_FW_MUJOCO
  if (!host_plant_advance(g_applied, o.substeps, plant.q, plant.qd)) return false;
#else
  const auto dynamics = [&plant](const double* q, const double* qd, const double* tau,
                                 double* qdd) { plant.forward_dynamics(q, qd, tau, qdd); };
  for (long s = 0; s < o.substeps; ++s) {
    mbgen::plant::rk4_step<kMaxDof>(dynamics, plant.n, o.dt, g_applied, plant.q, plant.qd);
    mbgen::plant::apply_joint_limits(plant.n, plant.lower, plant.upper, plant.q, plant.qd);
  }
#endif
  bool finite = true;
  for (int i = 0; i < plant.n; ++i)
    finite = finite && std::isfinite(plant.q[i]) && std::isfinite(plant.qd[i]) &&
             std::isfinite(g_applied[i]);
  return finite;
}

// The closed loop, sample by sample, as sim::simulate runs it; appends the CSV rows to `out`.
RunEnd run_loop(const Options& o, const std::vector<std::string>& columns, std::string& out) {
  const double control_dt = mbgen_fw_sample_time();
  host::Plant plant;
  initial_state(plant.q, plant.qd);
#ifdef MBGEN_FW_MUJOCO
  host_plant_start(o.dt, plant.q, plant.qd);
#endif
  std::vector<int> column = column_of_joints(plant, columns);
  std::vector<bool> applied(o.disturbances.size(), false);
  std::size_t next_event = 0;
  mbgen::plant::GaussianNoise noise(o.seed);
  const double sigma = std::sqrt(o.noise_variance);
  const long rows = o.samples + 1;
  for (long k = 0; k < rows; ++k) {
    const double t = static_cast<double>(k) * control_dt;
    if (next_event < o.events.size() && o.events[next_event].sample == k) {
      if (!reconfigure(o.events[next_event++], plant)) return kRefused;
      column = column_of_joints(plant, columns);
    }
    disturb(o, t, applied, plant);
    for (int i = 0; i < plant.n; ++i)
      g_measured[i] = sigma > 0.0 ? plant.q[i] + sigma * noise.next() : plant.q[i];
    mbgen_hal_wait_for_tick();
    mbgen_fw_organism_step();
    append_row(t, plant, column, columns.size(), out);
    if (k + 1 == rows) break;
    if (!advance(o, plant)) return kDiverged;
  }
  return kFinished;
}

// To stdout, or to a temporary name renamed into place: a reader never sees half a file.
bool write_output(const std::string& text, const std::string& csv_path) {
  if (csv_path.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return true;
  }
  const std::string temporary = csv_path + ".tmp";
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  bool ok = file && std::fwrite(text.data(), 1, text.size(), file) == text.size();
  if (file) ok = std::fclose(file) == 0 && ok;
  if (!ok || std::rename(temporary.c_str(), csv_path.c_str()) != 0) {
    std::remove(temporary.c_str());
    std::fprintf(stderr, "cannot write %s\n", csv_path.c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse_options(argc, argv);
  if (mbgen_fw_init() != 0) {
    std::fprintf(stderr, "the firmware's controller cannot be set up\n");
    return 1;
  }
  const std::vector<std::string> columns = csv_columns(options);
  std::string out = csv_header(columns, !options.events.empty());
  const RunEnd end = run_loop(options, columns, out);
  if (end == kRefused) return 1;   // nothing written
  if (!write_output(out, options.csv_path)) return 1;
  if (end == kDiverged) std::fprintf(stderr, "the plant state became non-finite; the run stopped\n");
  return 0;
}
