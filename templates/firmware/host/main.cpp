// The host build: runs the firmware (mbgen_fw_organism_step, through the HAL) against the plant
// and writes the CSV of `mbgen simulate` (docs/control.md, simulation-output.md). It reproduces
// sim::simulate's loop step for step: the same initial state, software limits after every RK4
// step and after a disturbance, disturbances at the first sample at or after their time,
// measurement noise from std::mt19937_64 and the same Box-Muller code, the torque held between
// samples. The plant is RK4 of the double-precision generated forward dynamics (mbgen_plant.h).
//
//   <prefix>_host [--duration S] [--dt S] [--noise VAR] [--seed N]
//                 [--disturbance T:JOINT:RAD]... [--csv FILE]
//                 [--mjcf FILE]   (built with -DMBGEN_FW_PLANT=mujoco: host/mujoco_host_plant.hpp)
#include "mbgen_config.hpp"
#include "mbgen_firmware.h"
#include "mbgen_hal.h"
#include "mbgen_plant.h"
#ifdef MBGEN_FW_MUJOCO
#include "mujoco_host_plant.hpp"   // -DMBGEN_FW_PLANT=mujoco: MuJoCo is the plant
#endif

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

const int n = MBGEN_FW_DOF;
const double kPi = 3.14159265358979323846;

// N(0, 1) draws exactly as sim::GaussianNoise (runtime/src/simulation/plant.cpp).
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : engine_(seed) {}
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = uniform(), u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * kPi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * kPi * u2);
  }

 private:
  double uniform() {   // 53 random bits, offset by half a unit: never 0, never 1
    return (static_cast<double>(engine_() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

struct Disturbance {
  double t = 0.0;
  int joint = 0;
  double delta = 0.0;
};

// The plant's view of the HAL: what the sensors read at this sample, what the actuators got.
double g_measured[n];
double g_applied[n];

void apply_limits(double* q, double* qd) {
  for (int i = 0; i < n; ++i) {
    const double upper = mbgen_config::kUpper[i], lower = mbgen_config::kLower[i];
    if (q[i] >= upper) {
      q[i] = upper;
      if (qd[i] > 0.0) qd[i] = 0.0;
    } else if (q[i] <= lower) {
      q[i] = lower;
      if (qd[i] < 0.0) qd[i] = 0.0;
    }
  }
}

// One RK4 step, the same stages as sim::detail::rk4_step.
void rk4_step(double h, const double* tau, double* q, double* qd) {
  double a1[n], a2[n], a3[n], a4[n], qs[n], vs[n], v2[n], v3[n], v4[n];
  mbgen_plant_forward_dynamics(q, qd, tau, a1);
  for (int i = 0; i < n; ++i) {
    qs[i] = q[i] + h / 2 * qd[i];
    vs[i] = qd[i] + h / 2 * a1[i];
    v2[i] = vs[i];
  }
  mbgen_plant_forward_dynamics(qs, vs, tau, a2);
  for (int i = 0; i < n; ++i) {
    qs[i] = q[i] + h / 2 * v2[i];
    vs[i] = qd[i] + h / 2 * a2[i];
    v3[i] = vs[i];
  }
  mbgen_plant_forward_dynamics(qs, vs, tau, a3);
  for (int i = 0; i < n; ++i) {
    qs[i] = q[i] + h * v3[i];
    vs[i] = qd[i] + h * a3[i];
    v4[i] = vs[i];
  }
  mbgen_plant_forward_dynamics(qs, vs, tau, a4);
  for (int i = 0; i < n; ++i) {
    q[i] += h / 6 * (qd[i] + 2 * v2[i] + 2 * v3[i] + v4[i]);
    qd[i] += h / 6 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
  }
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
  double duration = 2.0, dt = 1e-3, noise_variance = 0.0;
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
  for (int i = 0; i < n; ++i) {
    q[i] = qd[i] = 0.0;
    if (mbgen_config::kTrajectoryStartsAtRest) continue;
    const double a = mbgen_config::kTrajectoryAmplitude[i], w = mbgen_config::kTrajectoryOmega[i];
    q[i] = 0.0 >= mbgen_config::kTrajectoryStepTime ? mbgen_config::kTrajectoryStep[i] : 0.0;
    if (a == 0.0) continue;
    const double angle = w * 0.0 + mbgen_config::kTrajectoryPhase[i];
    q[i] += a * std::sin(angle);
    qd[i] = a * w * std::cos(angle);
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
  GaussianNoise noise(o.seed);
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
      rk4_step(o.dt, g_applied, q, qd);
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
