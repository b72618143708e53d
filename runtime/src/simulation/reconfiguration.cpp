// The events of a reconfiguring run: checks, joint correspondence, the topology lookup, the
// plant's state at the change and the rebuilt trajectory (reconfiguration.hpp).
#include "mbgen/simulation/reconfiguration.hpp"

#include "mbgen/control/reshape.hpp"
#include "mbgen/dynamics/model.hpp"
#include "mbgen/simulation/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace mbgen::sim {

namespace {

// A resolved model as the organism rule reads it (control::organism_change): type and dock
// names numbered by one table shared by the two shapes compared.
class ModelShape {
 public:
  ModelShape(const ResolvedModel& model, std::vector<std::string>& names)
      : model_(model), names_(names) {}
  int modules() const { return static_cast<int>(model_.modules.size()); }
  const double* gravity() const { return model_.gravity.data(); }
  control::Docking module(int m) const {
    const ModuleInfo& x = model_.modules[static_cast<std::size_t>(m)];
    return {x.id.c_str(), x.parent.c_str(), number(x.type), number(x.parent_dock),
            number(x.dock), x.rotation_deg, x.locked};
  }

 private:
  int number(const std::string& name) const {
    const auto at = std::find(names_.begin(), names_.end(), name);
    if (at != names_.end()) return static_cast<int>(at - names_.begin());
    names_.push_back(name);
    return static_cast<int>(names_.size()) - 1;
  }
  const ResolvedModel& model_;
  std::vector<std::string>& names_;
};

control::OrganismCheck organism_change(const ResolvedModel& from, const ResolvedModel& to) {
  std::vector<std::string> names;
  return control::organism_change(ModelShape(from, names), ModelShape(to, names));
}

const ModuleInfo* find_module(const ResolvedModel& model, const std::string& id) {
  for (const ModuleInfo& m : model.modules)
    if (m.id == id) return &m;
  return nullptr;
}

// Why module `b` of the later topology is not docked as in the earlier one, in words.
std::string docking_difference(control::OrganismChange change, const ModuleInfo& a,
                               const ModuleInfo& b) {
  if (change == control::kOtherType)
    return fmt::format("is a {} before and a {} after", a.type, b.type);
  if (change == control::kOtherDocking)
    return fmt::format("hangs from {}.{} by its {} dock before and from {}.{} by its {} dock "
                       "after", a.parent, a.parent_dock, a.dock, b.parent, b.parent_dock, b.dock);
  return "changes its rotation or lock";
}

std::string base_id(const ResolvedModel& model) {
  for (const ModuleInfo& m : model.modules)
    if (m.parent.empty()) return m.id;
  return "";
}

}  // namespace

std::string reconfiguration_problem(const ResolvedModel& from, const ResolvedModel& to) {
  if (from.modules.empty() || to.modules.empty())
    return "a reconfiguration needs topology files (their module ids), not resolved models";
  const control::OrganismCheck check = organism_change(from, to);
  switch (check.change) {
    case control::kSameOrganism: return "";
    case control::kOtherBase:
      return fmt::format("its base module is \"{}\", the organism's is \"{}\": a "
                         "reconfiguration keeps the base", base_id(to), base_id(from));
    case control::kOtherGravity: return "its gravity differs";
    default: break;
  }
  const ModuleInfo& b = to.modules[static_cast<std::size_t>(check.module)];
  const std::string why = docking_difference(check.change, *find_module(from, b.id), b);
  return fmt::format("module \"{}\" {}: a reconfiguration docks and undocks modules, it does "
                     "not move them", b.id, why);
}

std::vector<int> previous_joint_indices(const ResolvedModel& from, const ResolvedModel& to) {
  std::vector<const char*> before, after;
  for (const ResolvedJoint& j : from.joints) before.push_back(j.name.c_str());
  for (const ResolvedJoint& j : to.joints) after.push_back(j.name.c_str());
  std::vector<int> previous(after.size());
  control::previous_joint_indices(before.data(), static_cast<int>(before.size()), after.data(),
                                  static_cast<int>(after.size()), previous.data());
  return previous;
}

bool same_topology(const ResolvedModel& a, const ResolvedModel& b) {
  if (a.nv() != b.nv() || a.modules.size() != b.modules.size()) return false;
  const control::OrganismCheck check = organism_change(a, b);
  if (check.change != control::kSameOrganism ||
      check.persisting != static_cast<int>(b.modules.size()))
    return false;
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
  Eigen::VectorXd q_new(n), qd_new(n);
  control::carry_plant_state(previous_index.data(), static_cast<int>(n), q.data(), qd.data(),
                             q_new.data(), qd_new.data());
  q = q_new;
  qd = qd_new;
}

namespace {

control::PatternShape pattern_shape(const Pattern& p) {
  control::PatternShape shape{control::kStepPattern, p.amplitude, p.omega, p.phase,
                              p.knee_offset};
  if (p.kind == "sine") shape.kind = control::kSinePattern;
  if (p.kind == "gait") shape.kind = control::kGaitPattern;
  return shape;
}

}  // namespace

std::shared_ptr<Trajectory> reshape_trajectory(const Trajectory& previous, const ResolvedModel& to,
                                               const std::vector<int>& previous_index,
                                               double t_event) {
  const std::optional<Pattern> before = previous.pattern();
  if (!before)
    throw ScenarioError("the " + previous.name() + " trajectory cannot be rebuilt for another "
                        "shape (step, sine and gait can)");
  // The rows through the freestanding rule (control/reshape.hpp), the firmware's too.
  using Rows = control::TrajectoryRows<kMaxDof>;
  auto rows_before = std::make_unique<Rows>(), rows_after = std::make_unique<Rows>();
  const TrajectoryTable& old = before->rows;
  rows_before->n = static_cast<int>(old.step.size());
  for (int i = 0; i < rows_before->n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    rows_before->step[i] = old.step[k];
    rows_before->amplitude[i] = old.amplitude[k];
    rows_before->omega[i] = old.omega[k];
    rows_before->phase[i] = old.phase[k];
    rows_before->ramp_start[i] = before->ramp_start[k];
  }
  const std::vector<tree::JointSpec> joints = tree_joint_specs(to);
  const double gravity[3] = {to.gravity.x(), to.gravity.y(), to.gravity.z()};
  if (!control::reshape_trajectory_rows(pattern_shape(*before), *rows_before, joints.data(),
                                        to.nv(), gravity, previous_index.data(), t_event,
                                        *rows_after))
    throw ScenarioError("the trajectory cannot be rebuilt for " + to.name);
  Pattern p = *before;
  const auto n = static_cast<std::size_t>(rows_after->n);
  p.rows.step.assign(rows_after->step, rows_after->step + n);
  p.rows.amplitude.assign(rows_after->amplitude, rows_after->amplitude + n);
  p.rows.omega.assign(rows_after->omega, rows_after->omega + n);
  p.rows.phase.assign(rows_after->phase, rows_after->phase + n);
  p.ramp_start.assign(rows_after->ramp_start, rows_after->ramp_start + n);
  p.ramp_duration = control::kRampInDuration;
  return pattern_trajectory(std::move(p));
}

}  // namespace mbgen::sim
