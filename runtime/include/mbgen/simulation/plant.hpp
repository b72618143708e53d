// The simulated plant: the numeric runtime integrated by RK4 at a fixed step, the software joint
// limits after every step and after a disturbance, and the measurement noise. Those three are
// the freestanding headers of mbgen/plant/, which the firmware folder's host build runs too.
#pragma once

#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/plant/gaussian_noise.hpp"
#include "mbgen/simulation/scenario.hpp"

#include <Eigen/Core>

namespace mbgen::sim {

class SimulatedPlant {
 public:
  /// At the trajectory's initial state, put inside the limits.
  SimulatedPlant(const ResolvedModel& model, const detail::Setup& setup,
                 const Scenario& scenario);

  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qd() const { return qd_; }
  bool finite() const { return q_.allFinite() && qd_.allFinite(); }

  /// Adds delta to the joint's position, then applies the limits.
  void disturb(int joint, double delta);
  /// What the sensors read: y = q + N(0, variance), one draw per joint in order.
  void measure(double* y);
  /// One controller sample: the plant steps in it, tau held.
  void advance(const double* tau);

 private:
  void apply_limits();

  NumericModel dynamics_;
  Eigen::VectorXd lower_, upper_;
  double dt_;
  long substeps_;
  plant::GaussianNoise noise_;
  double sigma_;
  Eigen::VectorXd q_, qd_;
};

}  // namespace mbgen::sim
