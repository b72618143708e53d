// Random organisms of built-in modules, as topology documents, for property tests of
// everything that takes a topology (the descriptor, docs/descriptor.md). The joint-level random
// trees of random_models.hpp have arbitrary axes and inertias that no module organism has.
#pragma once

#include <nlohmann/json.hpp>

#include <random>

namespace mbgen::testing {

/// A random organism of `modules` built-in modules (fewer if the docks run out): each module
/// docks at a random free dock of a random earlier module, with a random own dock and rotation
/// (in degrees, any multiple of 90 within +-720), some locked, the base anywhere in any
/// orientation, gravity anywhere. Some fold back onto themselves (two modules in one place),
/// which the resolver refuses.
nlohmann::json random_topology(std::mt19937& rng, int modules);

}  // namespace mbgen::testing
