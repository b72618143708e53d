// The step, sine and gait trajectories, and the legs the gait finds.
#include "mbgen/simulation/trajectory.hpp"

#include "mbgen/control/trajectory_table.hpp"
#include "mbgen/dynamics/model.hpp"   // tree_joint_specs

#include <cmath>
#include <limits>

namespace mbgen::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

void Trajectory::initial_state(Eigen::VectorXd& q, Eigen::VectorXd& qd) const {
  const int n = dof();
  Eigen::VectorXd qdd(n);
  q.resize(n);
  qd.resize(n);
  evaluate(0.0, q.data(), qd.data(), qdd.data());
}

void evaluate_table(const TrajectoryTable& table, double t, double* q, double* qd,
                    double* qdd) {
  for (std::size_t i = 0; i < table.step.size(); ++i) {
    control::evaluate_trajectory_joint(table.step[i], table.amplitude[i], table.omega[i],
                                       table.phase[i], table.t_step, t, q[i], qd[i], qdd[i]);
  }
}

namespace {

TrajectoryTable zero_table(int n) {
  TrajectoryTable t;
  const auto size = static_cast<std::size_t>(n);
  t.step.assign(size, 0.0);
  t.amplitude.assign(size, 0.0);
  t.omega.assign(size, 0.0);
  t.phase.assign(size, 0.0);
  return t;
}

// The pattern of a trajectory of `kind` from its own table, no joint ramping in.
Pattern make_pattern(const char* kind, const TrajectoryTable& rows, double amplitude, double omega,
                     double phase, double knee_offset) {
  Pattern p;
  p.kind = kind;
  p.amplitude = amplitude;
  p.omega = omega;
  p.phase = phase;
  p.knee_offset = knee_offset;
  p.rows = rows;
  p.ramp_start.assign(rows.step.size(), -std::numeric_limits<double>::infinity());
  return p;
}

class StepTrajectory : public Trajectory {
 public:
  StepTrajectory(int n, double amplitude, double t_step)
      : n_(n), amplitude_(amplitude), t_step_(t_step) {}
  std::string name() const override { return "step"; }
  int dof() const override { return n_; }
  void evaluate(double t, double* q, double* qd, double* qdd) const override {
    for (int i = 0; i < n_; ++i) {
      q[i] = t >= t_step_ ? amplitude_ : 0.0;
      qd[i] = qdd[i] = 0.0;
    }
  }
  Eigen::VectorXd operating_point() const override {
    return Eigen::VectorXd::Constant(n_, amplitude_);
  }
  void initial_state(Eigen::VectorXd& q, Eigen::VectorXd& qd) const override {
    q = Eigen::VectorXd::Zero(n_);
    qd = Eigen::VectorXd::Zero(n_);
  }
  std::optional<TrajectoryTable> table() const override {
    TrajectoryTable t = zero_table(n_);
    t.step.assign(static_cast<std::size_t>(n_), amplitude_);
    t.t_step = t_step_;
    t.start_at_rest = true;
    return t;
  }
  std::optional<Pattern> pattern() const override {
    return make_pattern("step", *table(), amplitude_, 0.0, 0.0, 0.0);
  }

 private:
  int n_;
  double amplitude_, t_step_;
};

class SineTrajectory : public Trajectory {
 public:
  SineTrajectory(int n, double amplitude, double frequency, double phase)
      : n_(n), amplitude_(amplitude), omega_(2 * kPi * frequency), phase_(phase) {}
  std::string name() const override { return "sine"; }
  int dof() const override { return n_; }
  void evaluate(double t, double* q, double* qd, double* qdd) const override {
    for (int i = 0; i < n_; ++i) {
      const double a = omega_ * t - i * phase_;
      q[i] = amplitude_ * std::sin(a);
      qd[i] = amplitude_ * omega_ * std::cos(a);
      qdd[i] = -amplitude_ * omega_ * omega_ * std::sin(a);
    }
  }
  Eigen::VectorXd operating_point() const override { return Eigen::VectorXd::Zero(n_); }
  std::optional<TrajectoryTable> table() const override {
    TrajectoryTable t = zero_table(n_);
    for (int i = 0; i < n_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      t.amplitude[k] = amplitude_;
      t.omega[k] = omega_;
      t.phase[k] = -(i * phase_);
    }
    return t;
  }
  std::optional<Pattern> pattern() const override {
    return make_pattern("sine", *table(), amplitude_, omega_, phase_, 0.0);
  }

 private:
  int n_;
  double amplitude_, omega_, phase_;
};

class GaitTrajectory : public Trajectory {
 public:
  GaitTrajectory(int n, std::vector<Leg> legs, double amplitude, double frequency, double phase,
                 double knee_offset)
      : n_(n), legs_(std::move(legs)), amplitude_(amplitude), omega_(2 * kPi * frequency),
        phase_(phase), knee_offset_(knee_offset) {}
  std::string name() const override { return "gait"; }
  int dof() const override { return n_; }
  void evaluate(double t, double* q, double* qd, double* qdd) const override {
    for (int i = 0; i < n_; ++i) q[i] = qd[i] = qdd[i] = 0.0;
    auto set = [&](int joint, double sign, double angle) {
      const double a = sign * amplitude_;
      q[joint] = a * std::sin(angle);
      qd[joint] = a * omega_ * std::cos(angle);
      qdd[joint] = -a * omega_ * omega_ * std::sin(angle);
    };
    for (const Leg& leg : legs_) {
      const double base = omega_ * t + leg.group * kPi;
      set(leg.hip, leg.hip_sign, base);
      set(leg.knee, leg.knee_sign, base + phase_);
      q[leg.knee] -= leg.knee_sign * knee_offset_;
    }
  }
  Eigen::VectorXd operating_point() const override {
    Eigen::VectorXd q_s = Eigen::VectorXd::Zero(n_);
    for (const Leg& leg : legs_) q_s(leg.knee) = -leg.knee_sign * knee_offset_;
    return q_s;
  }
  std::optional<TrajectoryTable> table() const override {
    TrajectoryTable t = zero_table(n_);
    auto set = [&](int joint, double sign, double phase) {
      const auto k = static_cast<std::size_t>(joint);
      t.amplitude[k] = sign * amplitude_;
      t.omega[k] = omega_;
      t.phase[k] = phase;
    };
    for (const Leg& leg : legs_) {
      set(leg.hip, leg.hip_sign, leg.group * kPi);
      set(leg.knee, leg.knee_sign, leg.group * kPi + phase_);
      t.step[static_cast<std::size_t>(leg.knee)] = -leg.knee_sign * knee_offset_;   // from t = 0
    }
    return t;
  }
  std::optional<Pattern> pattern() const override {
    return make_pattern("gait", *table(), amplitude_, omega_, phase_, knee_offset_);
  }

 private:
  int n_;
  std::vector<Leg> legs_;
  double amplitude_, omega_, phase_, knee_offset_;
};

// A pattern's table with its joints' ramp-in (after a reconfiguration).
class PatternTrajectory : public Trajectory {
 public:
  explicit PatternTrajectory(Pattern pattern) : p_(std::move(pattern)) {}
  std::string name() const override { return p_.kind; }
  int dof() const override { return static_cast<int>(p_.rows.step.size()); }
  void evaluate(double t, double* q, double* qd, double* qdd) const override {
    evaluate_table(p_.rows, t, q, qd, qdd);
    for (std::size_t i = 0; i < p_.ramp_start.size(); ++i)
      control::ramp_in(p_.ramp_start[i], p_.ramp_duration, t, q[i], qd[i], qdd[i]);
  }
  Eigen::VectorXd operating_point() const override {
    return Eigen::Map<const Eigen::VectorXd>(p_.rows.step.data(), dof());
  }
  std::optional<Pattern> pattern() const override { return p_; }

 private:
  Pattern p_;
};

}  // namespace

std::shared_ptr<Trajectory> pattern_trajectory(Pattern pattern) {
  return std::make_shared<PatternTrajectory>(std::move(pattern));
}

TrajectoryDefaults trajectory_defaults(const std::string& trajectory) {
  TrajectoryDefaults d;
  if (trajectory == "sine") {
    d.frequency = 0.25;
    d.phase = kPi / 4;
  } else if (trajectory == "gait") {
    d.phase = kPi / 2;
  }
  return d;
}

std::shared_ptr<Trajectory> step_trajectory(int n, double amplitude, double t_step) {
  return std::make_shared<StepTrajectory>(n, amplitude, t_step);
}

std::shared_ptr<Trajectory> sine_trajectory(int n, double amplitude, double frequency,
                                            double phase) {
  return std::make_shared<SineTrajectory>(n, amplitude, frequency, phase);
}

std::vector<Leg> find_legs(const ResolvedModel& model) {
  // The freestanding rule (control/reshape.hpp), which the firmware runs on a new shape.
  const std::vector<tree::JointSpec> joints = tree_joint_specs(model);
  const double gravity[3] = {model.gravity.x(), model.gravity.y(), model.gravity.z()};
  std::vector<Leg> legs(joints.size());
  const int count = control::find_legs(joints.data(), static_cast<int>(joints.size()), gravity,
                                       legs.data());
  legs.resize(static_cast<std::size_t>(count));
  return legs;
}

std::shared_ptr<Trajectory> gait_trajectory(const ResolvedModel& model, double amplitude,
                                            double frequency, double phase, double knee_offset) {
  std::vector<Leg> legs = find_legs(model);
  if (legs.empty()) {
    throw ScenarioError("the gait trajectory needs legs (a joint with a horizontal axis whose "
                        "parent joint has a vertical axis), and " + model.name + " has none");
  }
  return std::make_shared<GaitTrajectory>(model.nv(), std::move(legs), amplitude, frequency,
                                          phase, knee_offset);
}

}  // namespace mbgen::sim
