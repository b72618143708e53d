// The desired trajectory in table form (docs/control.md): per joint i,
//
//   q_i(t) = (t >= t_step ? step_i : 0) + amplitude_i sin(omega_i t + phase_i),
//
// with qd and qdd its derivatives (the step contributes none). The simulator (sim::evaluate_table,
// the table form of its step, sine and gait trajectories) and the firmware's control step (the
// table in mbgen_config.hpp) evaluate it with this one function.
// Time and angle stay in double, so that a float build keeps its accuracy over long runs; the
// angle is reduced to one turn before it is rounded to a float. C++11, freestanding.
#pragma once

#include <math.h>

namespace mbgen {
namespace control {

namespace trajectory_detail {
inline float table_sin(float x) { return sinf(x); }
inline double table_sin(double x) { return sin(x); }
inline float table_cos(float x) { return cosf(x); }
inline double table_cos(double x) { return cos(x); }
}  // namespace trajectory_detail

/// Joint i's q, qd, qdd at time t from its entries of the table (step_i, amplitude_i,
/// omega_i in rad/s, phase_i in rad) and the step's time t_step (s). The callers loop over the
/// joints (in the firmware over the constant kDof, so that the compiler folds the table in).
template <typename Scalar>
void evaluate_trajectory_joint(double step, double amplitude, double omega, double phase,
                               double t_step, double t, Scalar& q, Scalar& qd, Scalar& qdd) {
  const double two_pi = 6.283185307179586476925286766559;
  // Computed in locals and stored at the end: the outputs may be globals that the calls to
  // sin and cos could see, and the firmware's code stays as small as it was.
  Scalar q_t = t >= t_step ? Scalar(step) : Scalar(0);
  Scalar qd_t = Scalar(0), qdd_t = Scalar(0);
  if (amplitude != 0.0) {
    double angle = omega * t + phase;
    if (sizeof(Scalar) < sizeof(double)) angle = fmod(angle, two_pi);
    const Scalar a = Scalar(amplitude), w = Scalar(omega);
    const Scalar s = trajectory_detail::table_sin(Scalar(angle));
    const Scalar c = trajectory_detail::table_cos(Scalar(angle));
    q_t += a * s;
    qd_t = a * w * c;
    qdd_t = -a * w * w * s;
  }
  q = q_t;
  qd = qd_t;
  qdd = qdd_t;
}

}  // namespace control
}  // namespace mbgen
