// Desired trajectories with analytic derivatives: step, the snake's sine, the legged gait, and
// the table form (TrajectoryTable) in which the firmware evaluates them without the STL.
#pragma once

#include "mbgen/control/reshape.hpp"
#include "mbgen/simulation/scenario.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mbgen::sim {

/// A trajectory as numbers the firmware evaluates without the STL: per joint i,
/// q_i(t) = (t >= t_step ? step_i : 0) + amplitude_i sin(omega_i t + phase_i), with qd and qdd
/// its derivatives (the step contributes none). Step, sine and gait are all of this form.
/// evaluate_table and the firmware's control step evaluate it with the same function
/// (mbgen/control/trajectory_table.hpp).
struct TrajectoryTable {
  std::vector<double> step, amplitude, omega, phase;   // n entries each
  double t_step = 0.0;                                 // s
  bool start_at_rest = false;   // the plant starts at rest at 0 (a step), else on the trajectory
};

/// The table's q, qd, qdd at t (n = table.step.size() entries each).
void evaluate_table(const TrajectoryTable& table, double t, double* q, double* qd, double* qdd);

/// What a step, sine or gait trajectory is made of, so that it can be rebuilt for another shape
/// of the organism at a reconfiguration (reshape_trajectory, reconfiguration.hpp).
struct Pattern {
  std::string kind;          // "step", "sine" or "gait"
  double amplitude = 0.0;    // rad
  double omega = 0.0;        // rad/s
  double phase = 0.0;        // rad: between neighbouring joints (sine), hip to knee (gait)
  double knee_offset = 0.0;  // rad (gait)
  TrajectoryTable rows;      // per joint
  // Per joint, when its ramp-in (control::ramp_in over ramp_duration) starts: -inf for the
  // joints there from the start.
  std::vector<double> ramp_start;
  double ramp_duration = 0.0;   // s
};

/// A desired trajectory with analytic first and second derivatives.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual std::string name() const = 0;
  virtual int dof() const = 0;
  virtual void evaluate(double t, double* q, double* qd, double* qdd) const = 0;
  /// The operating point q_s at which gains are scaled and local stabilization is designed.
  virtual Eigen::VectorXd operating_point() const = 0;
  /// The plant's initial state: by default the desired state at t = 0 (tracking starts on the
  /// trajectory); a step starts at rest at zero.
  virtual void initial_state(Eigen::VectorXd& q, Eigen::VectorXd& qd) const;
  /// The same trajectory as a table, if it has that form (step, sine and gait do); evaluating
  /// the table gives evaluate()'s values to rounding.
  virtual std::optional<TrajectoryTable> table() const { return std::nullopt; }
  /// What it is made of, if it can be rebuilt for another shape (step, sine, gait and their
  /// rebuilt forms can).
  virtual std::optional<Pattern> pattern() const { return std::nullopt; }
};

/// The trajectory of a pattern: its table with the ramp-in of the joints that arrived (the
/// trajectory after a reconfiguration). name() is the pattern's kind; operating_point() is the
/// table's step (the knees' offset of the gait, the step's size, 0 for the sine).
std::shared_ptr<Trajectory> pattern_trajectory(Pattern pattern);

/// The default amplitude (rad), frequency (Hz) and phase (rad) of "step", "sine" and "gait":
/// motions the modules' actuators can follow on the examples (docs/control.md). The sine runs
/// at 0.25 Hz: at 1 Hz the snake5 example's first joint would need 4.1 N m of its 1.5 N m, and the
/// feedback on noisy sensors needs the rest of its range (docs/control.md).
struct TrajectoryDefaults {
  double amplitude = 0.3, frequency = 1.0, phase = 0.0;
};
TrajectoryDefaults trajectory_defaults(const std::string& trajectory);

/// q_d = amplitude for t >= t_step (0 before); the plant starts at rest at q = 0; q_s = amplitude.
std::shared_ptr<Trajectory> step_trajectory(int n, double amplitude, double t_step = 0.0);
/// Joint i: q_d = amplitude sin(2 pi f t - i phase), a wave from joint 0 outwards (the snake);
/// q_s = 0.
std::shared_ptr<Trajectory> sine_trajectory(int n, double amplitude, double frequency,
                                            double phase);
/// The walking gait of a legged organism (the quadruped example). A knee is a joint whose axis is
/// horizontal (perpendicular to gravity) and whose parent joint's axis is vertical: that parent
/// is its leg's hip. Legs are front/rear by the hip's world x and left/right by its world y
/// relative to the hips' centre; diagonal legs (front-left with rear-right) move together, the
/// other pair half a period later. In each leg q_hip = s_h A sin(w t + g pi) and
/// q_knee = s_k A sin(w t + g pi + phase), the signs chosen so that a positive hip value moves
/// the foot forward (+x) and a positive knee value lifts it. Every other joint is held at 0.
/// `knee_offset` (rad) shifts every knee by -s_k knee_offset: it presses the feet down, so
/// that on the ground the legs carry the torso; it is also the operating point of the knees.
/// Throws ScenarioError if the model has no legs.
std::shared_ptr<Trajectory> gait_trajectory(const ResolvedModel& model, double amplitude,
                                            double frequency, double phase,
                                            double knee_offset = 0.0);

/// The legs that gait_trajectory found: (hip, knee) joint indices, diagonal group 0 or 1 and
/// the signs, by control::find_legs (control/reshape.hpp, the firmware's rule too).
using Leg = control::Leg;
std::vector<Leg> find_legs(const ResolvedModel& model);
}  // namespace mbgen::sim
