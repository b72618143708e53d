// The controller models of a run that stands for a firmware with a model registry
// (sim::registry_controller_models, docs/reconfiguration.md): each registry entry is built once
// per run however often the organism returns to its topology, a topology outside the registry
// gets the numeric runtime. The chain of examples/reconfiguration/ docks its branch (a T),
// undocks it and docks it again.
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/simulation/controller_registry.hpp"
#include "mbgen/simulation/simulation.hpp"
#include "mbgen/simulation/trajectory.hpp"
#include "mbgen/topology/model_io.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

namespace mbgen {
namespace {

std::shared_ptr<const ResolvedModel> load(const std::string& file) {
  return std::make_shared<const ResolvedModel>(
      load_model_file(std::string(MBGEN_SOURCE_DIR) + "/examples/reconfiguration/" + file));
}

// A builder that counts its calls per entry and makes the entry's numeric model, labelled as
// the entry it was built for.
struct CountingBuilder {
  std::vector<int> calls;
  sim::RegistryModelBuilder builder() {
    return [this](const ResolvedModel& entry, int index) {
      ++calls.at(static_cast<std::size_t>(index));
      auto model = std::make_shared<const NumericModel>(entry);
      sim::ControllerModelChoice choice;
      choice.model = control::ModelRef<double>(*model);
      choice.kind = "entry " + std::to_string(index);
      choice.owner = model;
      return choice;
    };
  }
};

// chain -> T -> chain -> T, at 1, 2 and 3 s, with the chain's own controller model to start.
sim::SimulationResult dock_undock_dock(const sim::ControllerModelSource& models) {
  const auto chain = load("chain4.json");
  const auto branch = load("chain4_branch.json");
  sim::Scenario s;
  s.duration = 4.0;
  s.trajectory = sim::sine_trajectory(chain->nv(), 0.3, 0.5, 0.4);
  s.reconfigurations = {{1.0, branch}, {2.0, chain}, {3.0, branch}};
  s.controller_models = models;
  const NumericModel numeric(*chain);
  return sim::simulate(*chain, numeric, s);
}

TEST(ControllerRegistryTest, EachKnownTopologyIsBuiltOncePerRun) {
  CountingBuilder counter;
  counter.calls = {0, 0};
  const sim::SimulationResult r = dock_undock_dock(sim::registry_controller_models(
      {load("chain4.json"), load("chain4_branch.json")}, counter.builder()));
  ASSERT_EQ(r.reconfigurations.size(), 3u);
  EXPECT_EQ(r.reconfigurations[0].model, "entry 1");
  EXPECT_EQ(r.reconfigurations[1].model, "entry 0");
  EXPECT_EQ(r.reconfigurations[2].model, "entry 1");   // the T again: not built again
  EXPECT_EQ(counter.calls, (std::vector<int>{1, 1}));
  // The chain's joints persist through every event (the first columns); the branch's columns
  // are NaN while it is undocked.
  const int persisting = load("chain4.json")->nv();
  EXPECT_TRUE(r.q.leftCols(persisting).allFinite());
  EXPECT_LT(r.q.leftCols(persisting).cwiseAbs().maxCoeff(), 1.0);   // tracking a 0.3 rad sine
}

TEST(ControllerRegistryTest, ATopologyOutsideTheRegistryGetsTheNumericRuntime) {
  CountingBuilder counter;
  counter.calls = {0};
  const sim::SimulationResult r = dock_undock_dock(
      sim::registry_controller_models({load("chain4.json")}, counter.builder()));
  ASSERT_EQ(r.reconfigurations.size(), 3u);
  EXPECT_EQ(r.reconfigurations[0].model, "numeric");
  EXPECT_EQ(r.reconfigurations[1].model, "entry 0");
  EXPECT_EQ(r.reconfigurations[2].model, "numeric");
  EXPECT_EQ(counter.calls, (std::vector<int>{1}));
}

// The copies of one source (a Scenario is copied into every segment) share what was built.
TEST(ControllerRegistryTest, CopiesOfTheSourceShareTheBuiltModels) {
  CountingBuilder counter;
  counter.calls = {0, 0};
  const sim::ControllerModelSource source = sim::registry_controller_models(
      {load("chain4.json"), load("chain4_branch.json")}, counter.builder());
  const sim::ControllerModelSource copy = source;
  const auto branch = load("chain4_branch.json");
  const sim::ControllerModelChoice first = source(*branch);
  const sim::ControllerModelChoice second = copy(*branch);
  EXPECT_EQ(first.owner, second.owner);
  EXPECT_EQ(counter.calls, (std::vector<int>{0, 1}));
}

}  // namespace
}  // namespace mbgen
