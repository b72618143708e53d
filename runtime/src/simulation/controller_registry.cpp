#include "mbgen/simulation/controller_registry.hpp"

#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/reconfiguration.hpp"

#include <optional>
#include <utility>

namespace mbgen::sim {

namespace {

// What the copies of one source share: the registry and, per entry, the model once built.
struct Registry {
  std::vector<std::shared_ptr<const ResolvedModel>> known;
  std::vector<const ResolvedModel*> lookup;   // known, as known_topology takes it
  std::vector<std::optional<ControllerModelChoice>> built;
  RegistryModelBuilder build;
};

ControllerModelChoice numeric_choice(const ResolvedModel& target) {
  auto numeric = std::make_shared<const NumericModel>(target);
  ControllerModelChoice choice;
  choice.model = control::ModelRef<double>(*numeric);
  choice.owner = numeric;
  return choice;
}

}  // namespace

ControllerModelSource registry_controller_models(
    std::vector<std::shared_ptr<const ResolvedModel>> known, RegistryModelBuilder build) {
  auto registry = std::make_shared<Registry>();
  registry->known = std::move(known);
  for (const auto& m : registry->known) registry->lookup.push_back(m.get());
  registry->built.resize(registry->known.size());
  registry->build = std::move(build);
  return [registry](const ResolvedModel& target) {
    const int index = known_topology(registry->lookup, target);
    if (index < 0) return numeric_choice(target);
    auto& slot = registry->built[static_cast<std::size_t>(index)];
    if (!slot) slot = registry->build(*registry->known[static_cast<std::size_t>(index)], index);
    return *slot;
  };
}

}  // namespace mbgen::sim
