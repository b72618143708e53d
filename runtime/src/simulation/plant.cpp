// The plant step, the joint limits and the measurement noise.
#include "mbgen/simulation/plant.hpp"
#include "mbgen/simulation/plant_interface.hpp"

#include <cmath>

namespace mbgen::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

namespace detail {

void apply_limits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, double* q,
                  double* qd, int n) {
  for (int i = 0; i < n; ++i) {
    if (q[i] >= upper(i)) {
      q[i] = upper(i);
      if (qd[i] > 0.0) qd[i] = 0.0;
    } else if (q[i] <= lower(i)) {
      q[i] = lower(i);
      if (qd[i] < 0.0) qd[i] = 0.0;
    }
  }
}

void rk4_step(const NumericModel& plant, double h, const double* tau, Eigen::VectorXd& q,
              Eigen::VectorXd& qd) {
  const int n = static_cast<int>(q.size());
  Eigen::VectorXd a1(n), a2(n), a3(n), a4(n), qs(n), vs(n);
  plant.forward_dynamics(q.data(), qd.data(), tau, a1.data());
  qs = q + h / 2 * qd;
  vs = qd + h / 2 * a1;
  const Eigen::VectorXd v2 = vs;
  plant.forward_dynamics(qs.data(), vs.data(), tau, a2.data());
  qs = q + h / 2 * v2;
  vs = qd + h / 2 * a2;
  const Eigen::VectorXd v3 = vs;
  plant.forward_dynamics(qs.data(), vs.data(), tau, a3.data());
  qs = q + h * v3;
  vs = qd + h * a3;
  const Eigen::VectorXd v4 = vs;
  plant.forward_dynamics(qs.data(), vs.data(), tau, a4.data());
  q += h / 6 * (qd + 2 * v2 + 2 * v3 + v4);
  qd += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
}
}  // namespace detail

void NumericPlant::start(const detail::Setup& setup, const Scenario& scenario, Eigen::VectorXd& q,
                         Eigen::VectorXd& qd) {
  lower_ = setup.lower;
  upper_ = setup.upper;
  dt_ = scenario.dt;
  substeps_ = setup.substeps;
  detail::apply_limits(lower_, upper_, q.data(), qd.data(), static_cast<int>(q.size()));
}

void NumericPlant::advance(const double* tau, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  for (long s = 0; s < substeps_; ++s) {
    detail::rk4_step(model_, dt_, tau, q, qd);
    detail::apply_limits(lower_, upper_, q.data(), qd.data(), static_cast<int>(q.size()));
  }
}

void NumericPlant::displace(int joint, double delta, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  q(joint) += delta;
  detail::apply_limits(lower_, upper_, q.data(), qd.data(), static_cast<int>(q.size()));
}

double GaussianNoise::uniform() {
  // 53 random bits, offset by half a unit: never 0, never 1.
  return (static_cast<double>(engine_() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

double GaussianNoise::next() {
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

}  // namespace mbgen::sim
