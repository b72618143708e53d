// The host build: runs the firmware (mbgen_fw_organism_step, through the HAL) against the plant
// and writes the CSV of `mbgen simulate` (docs/control.md, simulation-output.md). It reproduces
// sim::simulate's loop step for step, with the simulator's own code for the plant (the verbatim
// copies in mbgen/plant/): the same initial state, software limits after every RK4 step and
// after a disturbance, disturbances at the first sample at or after their time, the same
// measurement noise, the torque held between samples. The plant is RK4 of the double-precision
// generated forward dynamics (mbgen_plant.h).
//
//   <prefix>_host [--duration S] [--dt S] [--noise VAR] [--seed N]
//                 [--disturbance T:JOINT:RAD]... [--csv FILE]
//                 [--mjcf FILE]   (built with -DMBGEN_FW_PLANT=mujoco: host/mujoco_host_plant.hpp)
#include "mbgen_config.hpp"
#include "mbgen_firmware.h"
#include "mbgen_hal.h"
#include "mbgen_plant.h"
#include "mbgen/control/trajectory_table.hpp"
#include "mbgen/plant/gaussian_noise.hpp"
#include "mbgen/plant/joint_limits.hpp"
#include "mbgen/plant/rk4.hpp"
#ifdef MBGEN_FW_MUJOCO
#include "mujoco_host_plant.hpp"   // -DMBGEN_FW_PLANT=mujoco: MuJoCo is the plant
#endif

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

struct Disturbance {
  double t = 0.0;
  int joint = 0;
  double delta = 0.0;
};

// The plant's view of the HAL: what the sensors read at this sample, what the actuators got.
double g_measured[n];
double g_applied[n];

void apply_limits(double* q, double* qd) {
  mbgen::plant::apply_joint_limits(n, mbgen_config::kLower, mbgen_config::kUpper, q, qd);
}

[[noreturn]] void usage(const std::string& message) {
  std::fprintf(stderr, "%s\nusage: host [--duration S] [--dt S] [--noise VAR] [--seed N] "
                       "[--disturbance T:JOINT:RAD]... [--csv FILE]\n", message.c_str());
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
  std::string csv_path;
  long substeps = 1;   // plant steps per firmware sample
  long samples = 0;    // firmware samples after the first
};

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
  apply_limits(q, qd);
}

std::string csv_header() {
  std::string out = "t";
  char cell[64];
  for (int i = 0; i < n; ++i) {
    std::snprintf(cell, sizeof cell, ",q_des_%d,q_%d,qd_%d,y_%d,q_est_%d,qd_est_%d,tau_%d", i, i,
                  i, i, i, i, i);
    out += cell;
  }
  return out + '\n';
}

// One CSV row: what the firmware used and did at t, beside the plant's true state.
void append_row(double t, const double* q, const double* qd, std::string& out) {
  char cell[64];
  std::snprintf(cell, sizeof cell, "%.12g", t);
  out += cell;
  const mbgen_scalar* q_des = mbgen_fw_desired_q();
  const mbgen_scalar* q_est = mbgen_fw_estimated_q();
  const mbgen_scalar* qd_est = mbgen_fw_estimated_qd();
  for (int i = 0; i < n; ++i) {
    const double row[7] = {static_cast<double>(q_des[i]), q[i], qd[i], g_measured[i],
                           static_cast<double>(q_est[i]), static_cast<double>(qd_est[i]),
                           g_applied[i]};
    for (double v : row) {
      std::snprintf(cell, sizeof cell, ",%.12g", v);
      out += cell;
    }
  }
  out += '\n';
}

// The closed loop, sample by sample, as sim::simulate runs it; appends the CSV rows to `out`.
// False if the plant state became non-finite (the run stops there).
bool run_loop(const Options& o, std::string& out) {
  const double control_dt = mbgen_fw_sample_time();
  double q[n], qd[n];
  initial_state(q, qd);
#ifdef MBGEN_FW_MUJOCO
  host_plant_start(o.dt, q, qd);
#endif
  std::vector<bool> applied(o.disturbances.size(), false);
  mbgen::plant::GaussianNoise noise(o.seed);
  const double sigma = std::sqrt(o.noise_variance);
  const long rows = o.samples + 1;
  for (long k = 0; k < rows; ++k) {
    const double t = static_cast<double>(k) * control_dt;
    for (std::size_t d = 0; d < o.disturbances.size(); ++d) {
      if (applied[d] || o.disturbances[d].t > t + 1e-9 * control_dt) continue;
      applied[d] = true;
#ifdef MBGEN_FW_MUJOCO
      host_plant_displace(o.disturbances[d].joint, o.disturbances[d].delta, q, qd);
      continue;
#endif
      q[o.disturbances[d].joint] += o.disturbances[d].delta;
      apply_limits(q, qd);
    }
    for (int i = 0; i < n; ++i) g_measured[i] = sigma > 0.0 ? q[i] + sigma * noise.next() : q[i];
    mbgen_hal_wait_for_tick();
    mbgen_fw_organism_step();
    append_row(t, q, qd, out);
    if (k + 1 == rows) break;
#ifdef MBGEN_FW_MUJOCO
    if (!host_plant_advance(g_applied, o.substeps, q, qd)) return false;
#else
    for (long s = 0; s < o.substeps; ++s) {
      mbgen::plant::rk4_step<n>(mbgen_plant_forward_dynamics, n, o.dt, g_applied, q, qd);
      apply_limits(q, qd);
    }
#endif
    bool finite = true;
    for (int i = 0; i < n; ++i)
      finite = finite && std::isfinite(q[i]) && std::isfinite(qd[i]) && std::isfinite(g_applied[i]);
    if (!finite) return false;
  }
  return true;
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
  std::string out = csv_header();
  const bool finite = run_loop(options, out);
  if (!write_output(out, options.csv_path)) return 1;
  if (!finite) std::fprintf(stderr, "the plant state became non-finite; the run stopped\n");
  return 0;
}
