// A closed-loop scenario as data: which controller and estimator, the trajectory, time steps,
// disturbances, noise, gains, covariances and limits, and the checks that make it runnable
// (detail::prepare). The controller's capacity in the simulator is kMaxDof.
#pragma once

#include "mbgen/control/control.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace mbgen::sim {

/// The controller's capacity in the simulator (degrees of freedom).
constexpr int kMaxDof = 32;
/// The most plant steps one run may take (duration / dt: 2e7 is 20 000 s at 1 ms, about a
/// minute of work for a 12-joint organism) and the most values it records per CSV column block
/// (samples x joints; the result holds eight such matrices): work and memory stay bounded.
constexpr double kMaxPlantSteps = 2e7;
constexpr double kMaxRecordedValues = 4e6;

/// Where the EKF's covariances come from (docs/control.md): `Sensor`, R from the sensor's noise
/// variance and Q from the filter's bandwidth; `Original`, the original experiments' values.
enum class EkfPreset { Sensor, Original };

const char* to_string(EkfPreset preset);        // "sensor", "original"
std::optional<EkfPreset> parse_ekf_preset(const std::string& name);

/// A bad scenario (a joint index out of range, a step that does not divide the sample time...).
class ScenarioError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct Disturbance {
  double t = 0.0;       // s
  int joint = 0;        // index in q
  double delta = 0.0;   // rad (or m), added to the true position
};

class Trajectory;   // trajectory.hpp
class Plant;        // plant_interface.hpp

/// At time t (s) the organism becomes `model`, a topology whose modules keep their ids
/// (docs/reconfiguration.md).
struct ReconfigurationEvent {
  double t = 0.0;
  std::shared_ptr<const ResolvedModel> model;
};

/// The model the controller runs for a topology from a reconfiguration on.
struct ControllerModelChoice {
  control::ModelRef<double> model;
  std::string kind = "numeric";        // "numeric" or "generated": the JSON's `model`
  std::shared_ptr<const void> owner;   // keeps the model alive for the run
};
using ControllerModelSource = std::function<ControllerModelChoice(const ResolvedModel&)>;

struct Scenario {
  // The names of both (control::strategy_name, control::estimator_name) are those of the CLI.
  control::StrategyKind controller = control::kComputedTorque;
  control::EstimatorKind estimator = control::kNoEstimator;
  std::shared_ptr<const Trajectory> trajectory;
  double duration = 2.0;       // s
  double dt = 1e-3;            // plant step (s)
  double control_dt = 1e-3;    // controller sample time (s), an integer multiple of dt
  std::vector<Disturbance> disturbances;
  double noise_variance = 0.0;             // rad^2: the sensors' noise (plant and EKF's R)
  std::uint64_t seed = 1;
  // Gains from the model (control/strategies.hpp default_gains) unless given (n x n each).
  double bandwidth = 20.0;     // rad/s
  double damping = 1.0;
  // With noise_aware_bandwidth, `bandwidth` is the ceiling and the design takes the largest
  // bandwidth up to it whose predicted torque noise keeps within each joint's effort margin
  // (control/noise_bandwidth.hpp), where that rule applies: the EKF with the sensor preset,
  // noise, a law it covers, and neither gains nor covariance matrices given. `mbgen simulate`
  // and `mbgen firmware` set it unless --bandwidth is given.
  bool noise_aware_bandwidth = false;
  Eigen::MatrixXd Kp, Kd, Ki;
  // The plant carries loads the controller's fixed-base model lacks (`mbgen simulate --plant
  // mujoco --ground`): the default gains and the EKF's Q take the load rule
  // (control/load_rule.hpp, docs/control.md "Loads the model lacks") where neither is given.
  bool unmodelled_loads = false;
  bool anti_windup = true;
  // The EKF's covariances: from the preset (and for `Sensor` the noise variance and the
  // filter's bandwidth, 0 for kEkfBandwidthRatio x bandwidth) unless given; W and V (identity
  // when empty) are folded in, the filter gets W Q W^T and V R V^T.
  EkfPreset ekf_preset = EkfPreset::Sensor;
  double ekf_bandwidth = 0.0;  // rad/s
  Eigen::MatrixXd ekf_Q, ekf_R, ekf_W, ekf_V, ekf_P0;
  // Limits: empty vectors take the model's (software limits +-45 deg where it has none; effort
  // unlimited where it has none). Set the flags false to disable them.
  Eigen::VectorXd lower, upper, effort;
  bool joint_limits = true;
  bool effort_limits = true;
  // The plant; empty: the numeric runtime by RK4 (NumericPlant). A plant keeps state: one run
  // at a time.
  std::shared_ptr<Plant> plant;
  // Changes of topology during the run, in time order (docs/reconfiguration.md), and the model
  // the controller takes for each new topology (empty: the numeric runtime). Gains, limits and
  // covariances given above as matrices or vectors are sized for one topology: with events they
  // must be left empty (each topology's come from its model and the settings above).
  std::vector<ReconfigurationEvent> reconfigurations;
  ControllerModelSource controller_models;
};

namespace detail {
struct Setup {
  int n = 0;
  long samples = 0;       // controller steps after t = 0
  long substeps = 0;      // plant steps per controller sample
  Eigen::VectorXd lower, upper, effort;
};
Setup prepare(const ResolvedModel& model, const Scenario& scenario);
void copy_covariance(const Eigen::MatrixXd& from, int size, const char* what, double* to);
}  // namespace detail

}  // namespace mbgen::sim
