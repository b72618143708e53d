#include "support/random_topologies.hpp"

#include <set>
#include <string>
#include <vector>

namespace mbgen::testing {

using json = nlohmann::json;

nlohmann::json random_topology(std::mt19937& rng, int modules) {
  const std::vector<std::string> types = {"backbone", "scout"};
  const std::vector<std::string> docks = {"front", "rear", "left", "right"};
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> coin(0, 9);
  json doc;
  doc["name"] = "random";
  doc["gravity"] = {3 * u(rng), 3 * u(rng), -9.81 + u(rng)};
  doc["base"] = {{"module", "m0"},
                 {"position", {u(rng), u(rng), u(rng)}},
                 {"rpy", {3 * u(rng), 1.5 * u(rng), 3 * u(rng)}}};
  std::vector<std::set<std::string>> used(static_cast<std::size_t>(modules));
  json list = json::array();
  list.push_back({{"id", "m0"}, {"type", types[rng() % 2]}, {"locked", coin(rng) < 3}});
  for (int i = 1; i < modules; ++i) {
    int parent = 0;
    std::string parent_dock;
    for (int tries = 0; tries < 100 && parent_dock.empty(); ++tries) {
      parent = static_cast<int>(rng() % static_cast<unsigned>(i));
      const std::string dock = docks[rng() % 4];
      if (used[static_cast<std::size_t>(parent)].insert(dock).second) parent_dock = dock;
    }
    if (parent_dock.empty()) break;
    const std::string dock = docks[rng() % 4];
    used[static_cast<std::size_t>(i)].insert(dock);
    const int rotation = 90 * (static_cast<int>(rng() % 17) - 8);
    list.push_back({{"id", "m" + std::to_string(i)}, {"type", types[rng() % 2]},
                    {"parent", "m" + std::to_string(parent)}, {"parent_dock", parent_dock},
                    {"dock", dock}, {"rotation", rotation}, {"locked", coin(rng) < 2}});
  }
  doc["modules"] = list;
  return doc;
}

}  // namespace mbgen::testing
