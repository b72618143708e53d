// The controller models of a run that stands for a firmware with a model registry: generated
// code for a list of topologies, looked up by the topology the organism becomes at each
// reconfiguration (docs/reconfiguration.md, docs/cli.md `simulate --also`).
#pragma once

#include "mbgen/simulation/scenario.hpp"

#include <functional>
#include <memory>
#include <vector>

namespace mbgen::sim {

/// Makes the controller model of registry entry `index` (its topology `entry`).
using RegistryModelBuilder =
    std::function<ControllerModelChoice(const ResolvedModel& entry, int index)>;

/// A ControllerModelSource for the registry `known`: a topology among them (known_topology)
/// gets the model `build` makes for its entry, made at its first visit and reused at every
/// later one, so each entry is built once per run however often the organism returns to it;
/// any other topology gets the numeric runtime, as a firmware without its code would.
ControllerModelSource registry_controller_models(
    std::vector<std::shared_ptr<const ResolvedModel>> known, RegistryModelBuilder build);

}  // namespace mbgen::sim
