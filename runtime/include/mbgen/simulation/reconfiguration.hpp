// Reconfiguration while running (docs/reconfiguration.md): the organism docks or undocks
// modules at given times and the simulator switches the plant, the controller and the
// trajectory to the new topology. Here: the events, the checks that a topology can follow
// another, which joints persist, the topology lookup, the rule for the plant's state and the
// rebuilt trajectory. The loop itself is simulation.hpp's.
#pragma once

#include "mbgen/control/reshape.hpp"
#include "mbgen/simulation/scenario.hpp"   // ReconfigurationEvent
#include "mbgen/simulation/trajectory.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace mbgen::sim {

/// How long a joint that arrives takes to ease into its pattern (control::ramp_in), s
/// (control/reshape.hpp: the one rule for the simulator and the firmware).
const double kRampInDuration = control::kRampInDuration;

/// Why `to` cannot follow `from` as a reconfiguration, or empty: both must be topologies (not
/// resolved-model files) with the same base module and gravity, and a module in both must be
/// docked the same way in both (same type, parent, docks, rotation, lock): a reconfiguration
/// docks and undocks modules, it does not move them. control::organism_change is the rule (the
/// firmware's too); this names the reason.
std::string reconfiguration_problem(const ResolvedModel& from, const ResolvedModel& to);

/// Per joint of `to`: the index of the joint of the same module in `from`, or -1 (a joint
/// whose module docked). Joints are matched by name (the module id); control/reshape.hpp's
/// rule, the firmware's too.
std::vector<int> previous_joint_indices(const ResolvedModel& from, const ResolvedModel& to);

/// Whether two resolved models are one topology: the lookup of the model registry
/// (known_topology) goes through this one function.
bool same_topology(const ResolvedModel& a, const ResolvedModel& b);

/// The index in `known` of the topology `model` is, or -1.
int known_topology(const std::vector<const ResolvedModel*>& known, const ResolvedModel& model);

/// The plant's state at the instant of change: a persisting joint keeps q and qd, a docking
/// module's joint arrives at rest at q = 0 relative to its dock, an undocked subtree's joints
/// are dropped. q, qd are the old joints' on entry and the new joints' on return
/// (control::carry_plant_state, the firmware's host build's too).
void carry_plant_state(const std::vector<int>& previous_index, Eigen::VectorXd& q,
                       Eigen::VectorXd& qd);

/// The trajectory for the new shape from the one before (its pattern()): persisting joints
/// keep their rows, so their desired motion goes on unchanged; a joint that arrived at
/// t_event ramps into its pattern's row over kRampInDuration: the sine's row of its parent
/// joint one phase further along the chain, the gait's row of a new leg (find_legs on the new
/// shape, group relative to the new hips' centre), else held at 0 (control::
/// reshape_trajectory_rows, the firmware's rule too). Throws ScenarioError for a trajectory
/// without a pattern.
std::shared_ptr<Trajectory> reshape_trajectory(const Trajectory& previous, const ResolvedModel& to,
                                               const std::vector<int>& previous_index,
                                               double t_event);

}  // namespace mbgen::sim
