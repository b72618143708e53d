// The closed loop (simulation.hpp): one controller over a model handle, the plant, the
// trajectory, and the switches of topology at the run's reconfigurations
// (docs/reconfiguration.md).
#include "mbgen/simulation/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

namespace mbgen::sim {

namespace {

using ControlType = control::Control<control::ModelRef<double>, kMaxDof, double>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One topology's stretch of the run.
struct Segment {
  std::shared_ptr<const ResolvedModel> model;
  Scenario scenario;                 // the run's, with this shape's trajectory
  detail::Setup setup;
  ControllerSetup config;
  ControllerModelChoice controller;
  std::vector<int> previous_index;   // per joint: its index in the segment before, or -1
  std::vector<int> column;           // per joint: its column of the result
  long first_sample = 0;
};

// The settings sized for one topology, which a run with reconfigurations cannot carry over.
void refuse_sized_settings(const Scenario& s) {
  const bool sized = s.Kp.size() || s.Kd.size() || s.Ki.size() || s.ekf_Q.size() ||
                     s.ekf_R.size() || s.ekf_W.size() || s.ekf_V.size() || s.ekf_P0.size() ||
                     s.lower.size() || s.upper.size() || s.effort.size();
  if (sized)
    throw ScenarioError("gains, limits and EKF covariances given per joint are sized for one "
                        "topology: with reconfigurations they come from each topology's model");
}

ControllerModelChoice numeric_controller(const ResolvedModel& model) {
  auto numeric = std::make_shared<const NumericModel>(model);
  ControllerModelChoice c;
  c.model = control::ModelRef<double>(*numeric);
  c.kind = "numeric";
  c.owner = numeric;
  return c;
}

// The sample at which an event at t takes effect: the first at or after t.
long event_sample(double t, const Scenario& s) {
  return static_cast<long>(std::ceil(t / s.control_dt - 1e-9));
}

// The segment after `previous` for `event`; new joints get the column of their module if it
// was docked before, else a new one (names: the module ids).
Segment next_segment(const Segment& previous, const ReconfigurationEvent& event,
                     const Scenario& base, std::vector<std::string>& columns) {
  const std::string at = fmt::format("the reconfiguration at t = {} s", event.t);
  if (!event.model) throw ScenarioError(at + " has no topology");
  if (!std::isfinite(event.t) || !(event.t > 0.0) || event.t > base.duration)
    throw ScenarioError(fmt::format("{} is not within the run (0 < t <= {} s)", at,
                                    base.duration));
  Segment s;
  s.model = event.model;
  s.first_sample = event_sample(event.t, base);
  if (s.first_sample <= previous.first_sample)
    throw ScenarioError(at + " comes before, or in the same controller sample as, the one "
                        "before it: list events in time order, one sample apart at least");
  const std::string problem = reconfiguration_problem(*previous.model, *s.model);
  if (!problem.empty()) throw ScenarioError(at + ": " + problem);
  s.previous_index = previous_joint_indices(*previous.model, *s.model);
  s.scenario = base;
  s.scenario.disturbances.clear();
  // The run's bandwidths carry over: the module re-derives the gains at them and cannot rerun
  // the noise-aware rule, which needs the new shape's required torque (docs/reconfiguration.md).
  s.scenario.noise_aware_bandwidth = false;
  s.scenario.bandwidth = previous.config.bandwidth;
  s.scenario.ekf_bandwidth = previous.config.ekf_bandwidth;
  s.scenario.trajectory = reshape_trajectory(*previous.scenario.trajectory, *s.model,
                                             s.previous_index, event.t);
  s.setup = detail::prepare(*s.model, s.scenario);
  s.controller = base.controller_models ? base.controller_models(*s.model)
                                        : numeric_controller(*s.model);
  if (!s.controller.model.bound() || s.controller.model.nv() != s.model->nv())
    throw ScenarioError(at + ": no controller model of the new topology's size");
  s.config = controller_setup(*s.model, s.controller.model, s.scenario);
  for (const ResolvedJoint& j : s.model->joints) {
    const int p = s.previous_index[static_cast<std::size_t>(j.index)];
    if (p >= 0) {
      s.column.push_back(previous.column[static_cast<std::size_t>(p)]);
      continue;
    }
    const auto it = std::find(columns.begin(), columns.end(), j.name);
    s.column.push_back(static_cast<int>(it - columns.begin()));
    if (it == columns.end()) columns.push_back(j.name);
  }
  return s;
}

// The first segment, then one per event; `columns` receives the result's column names.
std::vector<Segment> plan_run(const ResolvedModel& model,
                              const control::ModelRef<double>& controller_model,
                              const Scenario& scenario, std::vector<std::string>& columns) {
  std::vector<Segment> segments(1);
  Segment& first = segments[0];
  first.model = std::shared_ptr<const ResolvedModel>(&model, [](const ResolvedModel*) {});
  first.scenario = scenario;
  first.setup = detail::prepare(model, scenario);
  first.controller.model = controller_model;
  first.config = controller_setup(model, controller_model, scenario);
  for (const ResolvedJoint& joint : model.joints) {
    columns.push_back(joint.name);
    first.column.push_back(joint.index);
  }
  if (scenario.reconfigurations.empty()) return segments;
  refuse_sized_settings(scenario);
  for (const Disturbance& d : scenario.disturbances)
    if (d.t >= scenario.reconfigurations.front().t)
      throw ScenarioError("with reconfigurations, disturbances must come before the first one "
                          "(their joint indices are the first topology's)");
  for (const ReconfigurationEvent& event : scenario.reconfigurations)
    segments.push_back(next_segment(segments.back(), event, scenario, columns));
  return segments;
}

// Switches the controller to segment s, y being the first measurement of the new plant.
void reconfigure_controller(ControlType& controller, const Segment& s, const double* y) {
  const ControllerSetup& c = s.config;
  auto gains = std::make_unique<control::Gains<double, kMaxDof>>();
  set_gains(*gains, c);
  const RowMajor Q = c.Q, P0 = c.P0, R = c.R;
  control::Reconfiguration<double, kMaxDof> change;
  change.previous_index = s.previous_index.data();
  change.lower = c.lower.data();
  change.upper = c.upper.data();
  change.effort = c.effort.data();
  change.gains = gains.get();
  change.coupling = c.coupling.data();
  change.Q = Q.data();
  change.P0 = P0.data();
  change.R = R.data();
  if (!controller.reconfigure(s.controller.model, change, y))
    throw ScenarioError("the controller refused the reconfiguration to " + s.model->name);
}

ReconfigurationRecord record_of(const Segment& before, const Segment& after, long k, double t) {
  ReconfigurationRecord r;
  r.t = t;
  r.sample = k;
  r.from = before.model->name;
  r.to = after.model->name;
  r.model = after.controller.kind;
  r.dof_before = before.model->nv();
  r.dof_after = after.model->nv();
  r.bandwidth = after.config.bandwidth;
  r.ekf_bandwidth = after.config.ekf_bandwidth;
  for (std::size_t i = 0; i < after.previous_index.size(); ++i)
    if (after.previous_index[i] >= 0) r.persisting.push_back(after.column[i]);
  return r;
}

// The run's limits and feasibility per column: each topology's trajectory checked over the
// whole run, the largest torque it needs kept per joint.
void set_limits_and_feasibility(const std::vector<Segment>& segments, int columns,
                                SimulationResult& r) {
  const double inf = std::numeric_limits<double>::infinity();
  r.lower = Eigen::VectorXd::Constant(columns, -inf);
  r.upper = Eigen::VectorXd::Constant(columns, inf);
  r.effort = Eigen::VectorXd::Constant(columns, inf);
  r.feasibility.required_torque = Eigen::VectorXd::Zero(columns);
  r.feasibility.effort = r.effort;
  for (const Segment& s : segments) {
    const Scenario& sc = s.scenario;
    const Feasibility f =
        check_feasibility(*s.model, *sc.trajectory, s.setup.effort, sc.duration, sc.control_dt);
    r.feasibility.feasible = r.feasibility.feasible && f.feasible;
    r.feasibility.horizon = f.horizon;
    for (std::size_t i = 0; i < s.column.size(); ++i) {
      const int c = s.column[i];
      const auto j = static_cast<Eigen::Index>(i);
      r.lower(c) = s.setup.lower(j);
      r.upper(c) = s.setup.upper(j);
      r.effort(c) = s.setup.effort(j);
      r.feasibility.effort(c) = f.effort(j);
      r.feasibility.required_torque(c) =
          std::max(r.feasibility.required_torque(c), f.required_torque(j));
    }
  }
}

// The matrices of the result for `rows` samples, NaN until a joint's value is written.
void allocate(SimulationResult& r, long rows, int columns) {
  for (Eigen::MatrixXd* m : {&r.q_des, &r.qd_des, &r.q, &r.qd, &r.y, &r.q_est, &r.qd_est, &r.tau})
    m->setConstant(rows, columns, std::numeric_limits<double>::quiet_NaN());
  r.t.reserve(static_cast<std::size_t>(rows));
}

struct SampleValues {
  const Eigen::VectorXd *q_d, *qd_d, *q, *qd, *y, *tau;
  const double *q_est, *qd_est;
};

void record(SimulationResult& r, long k, const std::vector<int>& column, const SampleValues& v) {
  for (std::size_t i = 0; i < column.size(); ++i) {
    const auto j = static_cast<Eigen::Index>(i);
    const int c = column[i];
    r.q_des(k, c) = (*v.q_d)(j);
    r.qd_des(k, c) = (*v.qd_d)(j);
    r.q(k, c) = (*v.q)(j);
    r.qd(k, c) = (*v.qd)(j);
    r.y(k, c) = (*v.y)(j);
    r.q_est(k, c) = v.q_est[i];
    r.qd_est(k, c) = v.qd_est[i];
    r.tau(k, c) = (*v.tau)(j);
  }
}

// The disturbances due at t (first topology's joint indices, before any event).
void apply_disturbances(const Scenario& scenario, double t, std::vector<bool>& applied,
                        Plant& plant, Eigen::VectorXd& q, Eigen::VectorXd& qd,
                        SimulationResult& r) {
  for (std::size_t d = 0; d < scenario.disturbances.size(); ++d) {
    const Disturbance& dist = scenario.disturbances[d];
    if (applied[d] || dist.t > t + 1e-9 * scenario.control_dt) continue;
    applied[d] = true;
    plant.displace(dist.joint, dist.delta, q, qd);
    r.disturbances_applied.push_back({t, dist.joint, dist.delta});
  }
}

}  // namespace

SimulationResult simulate(const ResolvedModel& model,
                          const control::ModelRef<double>& controller_model,
                          const Scenario& scenario) {
  SimulationResult r;
  const std::vector<Segment> segments = plan_run(model, controller_model, scenario, r.joint_names);
  const Segment* segment = &segments[0];
  const int columns = static_cast<int>(r.joint_names.size());
  set_limits_and_feasibility(segments, columns, r);
  std::unique_ptr<NumericPlant> numeric_plant;
  if (!scenario.plant) numeric_plant = std::make_unique<NumericPlant>(model);
  Plant& plant = scenario.plant ? *scenario.plant : *numeric_plant;

  auto controller = std::make_unique<ControlType>();
  if (!configure_controller(*controller, controller_model, segment->config))
    throw ScenarioError("the controller cannot be set up for this model (too many joints?)");
  r.Kp = segment->config.Kp;
  r.Kd = segment->config.Kd;
  r.Ki = segment->config.Ki;
  r.K = segment->config.K;
  r.local = segment->config.local;
  r.bandwidth = segment->config.bandwidth;
  r.ekf_bandwidth = segment->config.ekf_bandwidth;
  for (const control::LoadRuleJoint& joint : segment->config.load_rule)
    r.joint_bandwidth.push_back(joint.bandwidth);

  const long rows = segment->setup.samples + 1;
  allocate(r, rows, columns);
  int n = segment->setup.n;
  Eigen::VectorXd q(n), qd(n), q_d(n), qd_d(n), qdd_d(n), y(n), tau(n);
  scenario.trajectory->initial_state(q, qd);
  plant.start(segment->setup, scenario, q, qd);
  std::vector<bool> applied(scenario.disturbances.size(), false);
  mbgen::plant::GaussianNoise noise(scenario.seed);
  const double sigma = std::sqrt(scenario.noise_variance);
  for (long k = 0; k < rows; ++k) {
    const double t = static_cast<double>(k) * scenario.control_dt;
    const bool switching = segment + 1 < segments.data() + segments.size() &&
                           segment[1].first_sample == k;
    if (switching) {
      r.reconfigurations.push_back(record_of(segment[0], segment[1], k, t));
      ++segment;
      n = segment->setup.n;
      carry_plant_state(segment->previous_index, q, qd);
      plant.switch_topology(*segment->model, segment->setup, q, qd);
      for (Eigen::VectorXd* v : {&q_d, &qd_d, &qdd_d, &y, &tau}) v->resize(n);
    }
    apply_disturbances(scenario, t, applied, plant, q, qd, r);
    segment->scenario.trajectory->evaluate(t, q_d.data(), qd_d.data(), qdd_d.data());
    for (int i = 0; i < n; ++i) y(i) = sigma > 0.0 ? q(i) + sigma * noise.next() : q(i);
    if (switching) reconfigure_controller(*controller, *segment, y.data());
    controller->step(q_d.data(), qd_d.data(), qdd_d.data(), y.data(), tau.data());

    r.t.push_back(t);
    record(r, k, segment->column,
           {&q_d, &qd_d, &q, &qd, &y, &tau, controller->q(), controller->qd()});
    plant.sample(t);
    if (k + 1 == rows) break;
    plant.advance(tau.data(), q, qd);
    if (!q.allFinite() || !qd.allFinite() || !tau.allFinite()) {
      r.diverged = true;
      for (Eigen::MatrixXd* m :
           {&r.q_des, &r.qd_des, &r.q, &r.qd, &r.y, &r.q_est, &r.qd_est, &r.tau})
        m->conservativeResize(k + 1, columns);
      break;
    }
  }
  return r;
}

SimulationResult simulate(const ResolvedModel& model, const Scenario& scenario) {
  const NumericModel controller_model(model);
  return simulate(model, controller_model, scenario);
}

}  // namespace mbgen::sim
