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

/// A joint that arrived at a reconfiguration eases into its pattern (docs/reconfiguration.md):
/// q = s p, with s(u) = 10 u^3 - 15 u^4 + 6 u^5, u = (t - t_start) / duration in [0, 1], so
/// that q, qd and qdd all start at 0 (the joint arrives at rest at 0) and equal the pattern's
/// p, pd, pdd from t_start + duration on. Applied in place to the pattern's values.
template <typename Scalar>
void ramp_in(double t_start, double duration, double t, Scalar& q, Scalar& qd, Scalar& qdd) {
  if (!(t < t_start + duration)) return;
  double u = (t - t_start) / duration;
  if (u < 0.0) u = 0.0;
  const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  const double ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration;
  const double dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration);
  const Scalar p = q, pd = qd, pdd = qdd;
  q = Scalar(s) * p;
  qd = Scalar(s) * pd + Scalar(ds) * p;
  qdd = Scalar(s) * pdd + Scalar(2.0 * ds) * pd + Scalar(dds) * p;
}

}  // namespace control
}  // namespace mbgen
