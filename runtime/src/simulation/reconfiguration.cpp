// The events of a reconfiguring run: checks, joint correspondence, the topology lookup, the
// plant's state at the change and the rebuilt trajectory (reconfiguration.hpp).
#include "mbgen/simulation/reconfiguration.hpp"

#include "mbgen/simulation/scenario.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <map>

namespace mbgen::sim {

namespace {

const ModuleInfo* find_module(const ResolvedModel& model, const std::string& id) {
  for (const ModuleInfo& m : model.modules)
    if (m.id == id) return &m;
  return nullptr;
}

const ModuleInfo* base_module(const ResolvedModel& model) {
  for (const ModuleInfo& m : model.modules)
    if (m.parent.empty()) return &m;
  return nullptr;
}

// Why module `a` of the earlier topology is not docked as `b` of the later one, or empty.
std::string docking_difference(const ModuleInfo& a, const ModuleInfo& b) {
  if (a.type != b.type) return fmt::format("is a {} before and a {} after", a.type, b.type);
  if (a.parent != b.parent || a.parent_dock != b.parent_dock || a.dock != b.dock)
    return fmt::format("hangs from {}.{} by its {} dock before and from {}.{} by its {} dock "
                       "after", a.parent, a.parent_dock, a.dock, b.parent, b.parent_dock, b.dock);
  if (a.rotation_deg != b.rotation_deg || a.locked != b.locked)
    return "changes its rotation or lock";
  return "";
}

}  // namespace

std::string reconfiguration_problem(const ResolvedModel& from, const ResolvedModel& to) {
  if (from.modules.empty() || to.modules.empty())
    return "a reconfiguration needs topology files (their module ids), not resolved models";
  const ModuleInfo* base_from = base_module(from);
  const ModuleInfo* base_to = base_module(to);
  if (!base_from || !base_to || base_from->id != base_to->id)
    return fmt::format("its base module is \"{}\", the organism's is \"{}\": a reconfiguration "
                       "keeps the base", base_to ? base_to->id : "", base_from ? base_from->id : "");
  if (!from.gravity.isApprox(to.gravity, 0.0)) return "its gravity differs";
  for (const ModuleInfo& b : to.modules) {
    const ModuleInfo* a = find_module(from, b.id);
    if (!a) continue;
    const std::string why = docking_difference(*a, b);
    if (!why.empty())
      return fmt::format("module \"{}\" {}: a reconfiguration docks and undocks modules, it "
                         "does not move them", b.id, why);
  }
  return "";
}

std::vector<int> previous_joint_indices(const ResolvedModel& from, const ResolvedModel& to) {
  std::map<std::string, int> index;
  for (const ResolvedJoint& j : from.joints) index[j.name] = j.index;
  std::vector<int> previous;
  for (const ResolvedJoint& j : to.joints) {
    const auto it = index.find(j.name);
    previous.push_back(it == index.end() ? -1 : it->second);
  }
  return previous;
}

bool same_topology(const ResolvedModel& a, const ResolvedModel& b) {
  if (a.nv() != b.nv() || a.modules.size() != b.modules.size() || a.gravity != b.gravity)
    return false;
  for (const ModuleInfo& m : a.modules) {
    const ModuleInfo* other = find_module(b, m.id);
    if (!other || !docking_difference(m, *other).empty()) return false;
  }
  // The same modules docked the same way resolve to the same joints, but the joint order (the
  // generated code's q) follows the file: the order must agree too.
  for (int i = 0; i < a.nv(); ++i)
    if (a.joints[static_cast<std::size_t>(i)].name != b.joints[static_cast<std::size_t>(i)].name)
      return false;
  return true;
}

int known_topology(const std::vector<const ResolvedModel*>& known, const ResolvedModel& model) {
  for (std::size_t k = 0; k < known.size(); ++k)
    if (same_topology(*known[k], model)) return static_cast<int>(k);
  return -1;
}

void carry_plant_state(const std::vector<int>& previous_index, Eigen::VectorXd& q,
                       Eigen::VectorXd& qd) {
  const auto n = static_cast<Eigen::Index>(previous_index.size());
  Eigen::VectorXd q_new = Eigen::VectorXd::Zero(n), qd_new = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int p = previous_index[static_cast<std::size_t>(i)];
    if (p < 0) continue;
    q_new(i) = q(p);
    qd_new(i) = qd(p);
  }
  q = q_new;
  qd = qd_new;
}

namespace {

// Row i of a table set to (step, amplitude, omega, phase).
void set_row(TrajectoryTable& t, int i, double step, double amplitude, double omega,
             double phase) {
  const auto k = static_cast<std::size_t>(i);
  t.step[k] = step;
  t.amplitude[k] = amplitude;
  t.omega[k] = omega;
  t.phase[k] = phase;
}

// The pattern's rows for the joints that arrived (arrived[i]); the others are set already.
void new_rows(const Pattern& p, const ResolvedModel& to, const std::vector<bool>& arrived,
              TrajectoryTable& t) {
  const double pi = 3.14159265358979323846;
  if (p.kind == "sine") {
    // Parents come before children in q: a new joint follows its parent one phase later.
    for (const ResolvedJoint& j : to.joints) {
      if (!arrived[static_cast<std::size_t>(j.index)]) continue;
      const double phase =
          j.parent < 0 ? 0.0 : t.phase[static_cast<std::size_t>(j.parent)] - p.phase;
      set_row(t, j.index, 0.0, p.amplitude, p.omega, phase);
    }
  } else if (p.kind == "gait") {
    for (const Leg& leg : find_legs(to)) {
      if (!arrived[static_cast<std::size_t>(leg.hip)] ||
          !arrived[static_cast<std::size_t>(leg.knee)])
        continue;
      set_row(t, leg.hip, 0.0, leg.hip_sign * p.amplitude, p.omega, leg.group * pi);
      set_row(t, leg.knee, -leg.knee_sign * p.knee_offset, leg.knee_sign * p.amplitude, p.omega,
              leg.group * pi + p.phase);
    }
  }   // a step holds new joints at 0
}

}  // namespace

std::shared_ptr<Trajectory> reshape_trajectory(const Trajectory& previous, const ResolvedModel& to,
                                               const std::vector<int>& previous_index,
                                               double t_event) {
  const std::optional<Pattern> before = previous.pattern();
  if (!before)
    throw ScenarioError("the " + previous.name() + " trajectory cannot be rebuilt for another "
                        "shape (step, sine and gait can)");
  Pattern p = *before;
  const auto n = previous_index.size();
  TrajectoryTable& t = p.rows;
  const TrajectoryTable old = before->rows;
  for (std::vector<double>* column : {&t.step, &t.amplitude, &t.omega, &t.phase})
    column->assign(n, 0.0);
  p.ramp_start.assign(n, -std::numeric_limits<double>::infinity());
  std::vector<bool> arrived(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const int k = previous_index[i];
    if (k < 0) {
      arrived[i] = true;
      p.ramp_start[i] = t_event;
      continue;
    }
    const auto j = static_cast<std::size_t>(k);
    set_row(t, static_cast<int>(i), old.step[j], old.amplitude[j], old.omega[j], old.phase[j]);
    p.ramp_start[i] = before->ramp_start[j];
  }
  p.ramp_duration = kRampInDuration;
  new_rows(p, to, arrived, t);
  return pattern_trajectory(std::move(p));
}

}  // namespace mbgen::sim
