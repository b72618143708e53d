// MuJoCo as the closed loop's plant (docs/plant.md): the organism's MJCF export
// (mbgen/export/mjcf.hpp) stepped by MuJoCo at the scenario's dt, the controller's torques on its
// motors, its joint angles back to the controller. It also watches the base (path, height, tilt,
// a fall) and keeps snapshots of the modules for the pictures (views.hpp).
#pragma once

#include "mbgen/export/layout.hpp"
#include "mbgen/plant/mujoco_organism.hpp"
#include "mbgen/simulation/controller_setup.hpp"
#include "mbgen/simulation/plant_interface.hpp"
#include "mbgen/simulation/trajectory.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace mbgen::plant {

enum class Integrator { Euler, Rk4, Implicit };   // MuJoCo's mjINT_EULER, mjINT_RK4, mjINT_IMPLICIT

const char* to_string(Integrator integrator);        // "euler", "rk4", "implicit"

struct MujocoPlantOptions {
  exporter::ExportOptions model;   // floating base, ground, friction, wheels
  Integrator integrator = Integrator::Rk4;
  int snapshots = 6;               // module poses kept for the pictures, evenly over the run
  double path_interval = 0.05;     // s between the base_xy samples of the JSON
};

/// One picture's worth of the organism: every module box at one time.
struct Snapshot {
  double t = 0.0;
  std::vector<Eigen::Vector3d> centre;   // per module with a box, world
  std::vector<Eigen::Matrix3d> axes;     // its rotation, world
  std::vector<Eigen::Vector3d> size;     // its edge lengths
};

struct BaseTrack {
  std::vector<Eigen::Vector3d> path;      // [t, x, y], every path_interval
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), end = Eigen::Vector3d::Zero();  // world
  double min_height = HUGE_VAL, max_height = -HUGE_VAL;   // of the base module's centre
  double min_tilt = HUGE_VAL, max_tilt = -HUGE_VAL;       // rad, from its home orientation
  bool fell = false;   // tilted past 60 degrees, or the top of its box touched the ground
  double distance() const;   // start to end, in the ground plane
};

class MujocoPlant : public sim::Plant {
 public:
  /// Exports `model` (options.model) and loads it. Throws std::invalid_argument when the model
  /// cannot be exported that way, std::runtime_error when MuJoCo refuses it.
  MujocoPlant(const ResolvedModel& model, const MujocoPlantOptions& options);

  void start(const sim::detail::Setup& setup, const sim::Scenario& scenario, Eigen::VectorXd& q,
             Eigen::VectorXd& qd) override;
  void advance(const double* tau, Eigen::VectorXd& q, Eigen::VectorXd& qd) override;
  void displace(int joint, double delta, Eigen::VectorXd& q, Eigen::VectorXd& qd) override;
  void sample(double t) override;
  std::string json_members() const override;
  std::string summary() const override;

  const BaseTrack& base() const { return base_; }
  const std::vector<Snapshot>& snapshots() const { return snapshots_; }
  const MujocoPlantOptions& options() const { return options_; }
  const MujocoOrganism& organism() const { return organism_; }
  const std::string& mjcf() const { return mjcf_; }
  Eigen::Vector3d up() const;
  /// Gait cycles in the run (duration x the trajectory's frequency), 0 if it has none.
  double cycles() const { return cycles_; }
  /// The joint that the free base replaced (no motor can act on it), -1 if none.
  int passive_joint() const { return layout_.replaced_joint; }

 private:
  void read(Eigen::VectorXd& q, Eigen::VectorXd& qd) const;
  Snapshot snapshot(double t) const;

  MujocoPlantOptions options_;
  exporter::ExportLayout layout_;
  std::string mjcf_;
  MujocoOrganism organism_;
  std::vector<int> module_geoms_;   // MuJoCo geom ids of the module boxes
  long substeps_ = 1;
  double duration_ = 0.0, control_dt_ = 0.0, cycles_ = 0.0;
  long samples_seen_ = 0;
  BaseTrack base_;
  std::vector<Snapshot> snapshots_;
};

/// `trajectory` with `joint` held where it starts (its desired velocity and acceleration 0): the
/// setpoint of a passive joint, which no controller can move (docs/plant.md).
std::shared_ptr<sim::Trajectory> hold_joint(std::shared_ptr<const sim::Trajectory> trajectory,
                                            int joint);

/// A passive joint in the scenario: its effort limit 0 (the controller's torque, and so the
/// estimator's prediction, is what the plant applies: none), and the row and column of every
/// gain zero (its error drives no other joint). Gains not given take the defaults of
/// sim::controller_setup (which `controller_model` evaluates).
template <typename ControllerModel>
void leave_joint_uncontrolled(const ResolvedModel& model, const ControllerModel& controller_model,
                              int joint, sim::Scenario& scenario) {
  const sim::ControllerSetup c = sim::controller_setup(model, controller_model, scenario);
  scenario.effort = sim::detail::prepare(model, scenario).effort;
  scenario.effort(joint) = 0.0;
  scenario.effort_limits = true;
  auto zero = [joint](Eigen::MatrixXd m) {
    m.row(joint).setZero();
    m.col(joint).setZero();
    return m;
  };
  scenario.Kp = zero(c.Kp);
  scenario.Kd = zero(c.Kd);
  scenario.Ki = zero(c.Ki);
}

}  // namespace mbgen::plant
