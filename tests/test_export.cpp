// The exports without a physics engine: urdfdom's check_urdf accepts every URDF (examples, random
// trees, floating bases, wheels, hostile names), the text is deterministic and carries what the
// model says (limits, efforts, masses), names from the input are escaped, and `mbgen export`
// refuses what it cannot write with exit 2 and writes nothing.
#include "mbgen/export/mjcf.hpp"
#include "mbgen/export/urdf.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/examples.hpp"
#include "support/process.hpp"
#include "support/random_models.hpp"
#include "support/renamed.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace mbgen {
namespace {

namespace fs = std::filesystem;
using exporter::ExportOptions;
using testing::describe;
using testing::run_program;

const std::string kSource = MBGEN_SOURCE_DIR;

// Module ids that XML cannot carry as they are: quotes, markup, an ampersand, a control
// character, and two ids that differ only in it (so sanitising must keep names unique).
const char* kHostileTopology = R"({
  "name": "a<b>&\"c'",
  "base": { "module": "m\"0", "position": [0, 0, 0.05] },
  "modules": [
    { "id": "m\"0", "type": "backbone" },
    { "id": "<m1>&amp;", "type": "backbone", "parent": "m\"0", "parent_dock": "front" },
    { "id": "m~2", "type": "scout", "parent": "<m1>&amp;", "parent_dock": "front" },
    { "id": "m_2", "type": "scout", "parent": "m~2", "parent_dock": "front" },
    { "id": "-->", "type": "backbone", "parent": "m_2", "parent_dock": "left", "locked": true }
  ]
})";

// The readers refuse the control character; a model built in code may still carry it.
ResolvedModel hostile_model() {
  return testing::with_module_renamed(load_model_text(kHostileTopology, "hostile.json"), "m~2",
                                      "m\t2");
}

bool check_urdf(const std::string& text, const std::string& label) {
  const testing::TempDir dir("urdf");
  const fs::path file = dir / "robot.urdf";
  testing::write_text(file, text);
  const testing::RunResult r = run_program({"check_urdf", file.string()});
  EXPECT_EQ(r.code, 0) << label << ": " << describe(r) << "\n" << text;
  return r.code == 0;
}

std::vector<testing::NamedModel> every_model() {
  std::vector<testing::NamedModel> models = testing::example_models();
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    testing::RandomTreeOptions o;
    o.dof = 2 + static_cast<int>(seed);
    o.chain = seed % 3 == 0;
    o.massless_bodies = seed % 2 == 0;
    models.push_back({"random tree " + std::to_string(seed), testing::random_tree(seed, o)});
  }
  models.push_back({"hostile names", hostile_model()});
  return models;
}

TEST(ExportTest, CheckUrdfAcceptsEveryUrdf) {
  for (const auto& [label, model] : every_model()) {
    check_urdf(exporter::urdf_text(model), label);
    if (model.modules.empty()) continue;
    ExportOptions o;
    o.floating_base = true;
    o.wheels = true;
    check_urdf(exporter::urdf_text(model, o), label + " (floating, wheels)");
  }
}

TEST(ExportTest, TextIsDeterministic) {
  for (const auto& [label, model] : every_model()) {
    ExportOptions o;
    o.ground = !model.modules.empty();
    o.floating_base = o.wheels = o.ground;
    EXPECT_EQ(exporter::mjcf_text(model, o), exporter::mjcf_text(model, o)) << label;
    EXPECT_EQ(exporter::urdf_text(model), exporter::urdf_text(model)) << label;
    // A model read back from its own resolved-model text exports the same joints and bodies.
    if (model.modules.empty()) {
      const ResolvedModel again = load_model_text(to_json_text(model), label);
      EXPECT_EQ(exporter::mjcf_text(again), exporter::mjcf_text(model)) << label;
    }
  }
}

TEST(ExportTest, NamesFromTheInputAreEscapedAndKeptUnique) {
  const ResolvedModel model = hostile_model();
  const exporter::ExportLayout layout = exporter::export_layout(model, {});
  EXPECT_EQ(layout.module_names[0], "m\"0");
  EXPECT_EQ(layout.module_names[2], "m_2");     // the tab became '_'
  EXPECT_EQ(layout.module_names[3], "m_2_2");   // and the real "m_2" moved aside
  for (const std::string& text : {exporter::mjcf_text(model), exporter::urdf_text(model)}) {
    EXPECT_EQ(text.find("m\"0"), std::string::npos);
    EXPECT_NE(text.find("m&quot;0"), std::string::npos);
    EXPECT_NE(text.find("&lt;m1&gt;&amp;amp;"), std::string::npos);
    EXPECT_EQ(text.find('\t'), std::string::npos);
    EXPECT_EQ(text.find("-->\""), std::string::npos);   // "-->" would end a comment
  }
}

TEST(ExportTest, UrdfCarriesTheLimitsEffortAndInertialsOfTheModel) {
  const ResolvedModel model = load_model_file(kSource + "/examples/topologies/snake5.json");
  const std::string urdf = exporter::urdf_text(model);
  // Five revolute joints with the backbone's mechanical range and effort.
  std::size_t count = 0;
  for (std::size_t at = urdf.find("type=\"revolute\""); at != std::string::npos;
       at = urdf.find("type=\"revolute\"", at + 1))
    ++count;
  EXPECT_EQ(count, 5u);
  EXPECT_NE(urdf.find("<limit lower=\"-1.5707963267948966\" upper=\"1.5707963267948966\" "
                      "effort=\"1.5\""),
            std::string::npos);
  EXPECT_NE(urdf.find("<mass value=\"0.5\"/>"), std::string::npos);
  const std::string mjcf = exporter::mjcf_text(model);
  EXPECT_NE(mjcf.find("ctrlrange=\"-1.5 1.5\""), std::string::npos);
  EXPECT_NE(mjcf.find("range=\"-1.5707963267948966 1.5707963267948966\""), std::string::npos);
}

TEST(ExportTest, FloatingBaseWithoutAFixedModuleFloatsTheBaseModule) {
  // The snake's base module has a joint to the world; a free organism has nothing for it to
  // push against, so the free joint replaces it.
  const ResolvedModel snake = load_model_file(kSource + "/examples/topologies/snake5.json");
  ExportOptions o;
  o.floating_base = true;
  const exporter::ExportLayout layout = exporter::export_layout(snake, o);
  EXPECT_EQ(layout.replaced_joint, 0);
  EXPECT_EQ(layout.bodies[0].name, "m0");
  EXPECT_EQ(layout.joint_names[0], "");
  // The quadruped's torso is locked: it is the free body and every joint stays.
  const ResolvedModel quadruped = load_model_file(kSource + "/examples/topologies/quadruped.json");
  const exporter::ExportLayout q = exporter::export_layout(quadruped, o);
  EXPECT_EQ(q.replaced_joint, -1);
  EXPECT_EQ(q.bodies[0].name, "torso");
  EXPECT_DOUBLE_EQ(q.bodies[0].inertia.mass, 0.5);
}

class ExportCliTest : public ::testing::Test {
 protected:
  testing::RunResult mbgen(const std::vector<std::string>& args) {
    std::vector<std::string> command = {MBGEN_EXE};
    command.insert(command.end(), args.begin(), args.end());
    return run_program(command);
  }
  testing::TempDir dir_{"export-cli"};
};

TEST_F(ExportCliTest, WritesTheFileItIsAskedFor) {
  const fs::path out = dir_ / "snake.urdf";
  const auto r = mbgen({"export", kSource + "/examples/topologies/snake5.json", "--format",
                        "urdf", "-o", out.string()});
  ASSERT_EQ(r.code, 0) << describe(r);
  const ResolvedModel model = load_model_file(kSource + "/examples/topologies/snake5.json");
  EXPECT_EQ(testing::read_text(out), exporter::urdf_text(model));
  const auto printed = mbgen({"export", kSource + "/examples/topologies/snake5.json", "--format",
                              "mjcf", "--floating-base", "--ground", "--friction", "0.3"});
  ASSERT_EQ(printed.code, 0) << describe(printed);
  ExportOptions o;
  o.floating_base = o.ground = true;
  o.friction = 0.3;
  EXPECT_EQ(printed.out, exporter::mjcf_text(model, o));
}

TEST_F(ExportCliTest, RefusesWhatItCannotWriteAndWritesNothing) {
  const fs::path out = dir_ / "out.urdf";
  const std::string snake = kSource + "/examples/topologies/snake5.json";
  const std::vector<std::vector<std::string>> bad = {
      {"export", snake, "--format", "urdf", "--ground", "-o", out.string()},
      {"export", snake, "--format", "sdf", "-o", out.string()},
      {"export", snake, "--format", "mjcf", "--friction", "-1", "-o", out.string()},
      {"export", kSource + "/tests/data/topologies/bad/two_bad_modules.json", "--format", "mjcf",
       "-o", out.string()},
      {"export", (dir_ / "missing.json").string(), "--format", "mjcf", "-o", out.string()}};
  for (const auto& args : bad) {
    const auto r = mbgen(args);
    EXPECT_EQ(r.code, 2) << args[3] << ": " << describe(r);
    EXPECT_FALSE(r.err.empty());
    EXPECT_FALSE(fs::exists(out)) << args[3];
  }
  // Two joints to the world and nothing fixed to it: no body to float.
  ResolvedModel two_roots = testing::random_tree(3, {});
  two_roots.joints[1].parent = -1;
  const fs::path model = dir_ / "two_roots.json";
  testing::write_text(model, to_json_text(two_roots));
  const auto r = mbgen({"export", model.string(), "--format", "mjcf", "--floating-base", "-o",
                        out.string()});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("floating base needs a body"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace mbgen
