// Topology files and resolved-model files: every refusal of docs/topology.md names
// the file and the JSON path; good files resolve to values derived by hand from the mating
// formula T_world<-childdock = T_world<-parentdock R_x(rotation) R_z(180 deg).
#include "mbgen/support/edit_distance.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/random_models.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <random>
#include <set>

namespace {

using mbgen::InputError;
using mbgen::JointType;
using mbgen::ResolvedModel;
using nlohmann::json;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-12;
// Nominal built-in numbers (docs/modules.md): edge, masses, cube inertia m a^2 / 6.
constexpr double kEdge = 0.1;
constexpr double kBackboneMass = 0.5;
constexpr double kScoutMass = 0.6;
const double kBackboneI = kBackboneMass * kEdge * kEdge / 6.0;

std::string data_file(const std::string& name) {
  return std::string(MBGEN_TEST_DATA) + "/topologies/" + name;
}
std::string example_file(const std::string& name) {
  return std::string(MBGEN_SOURCE_DIR) + "/examples/" + name;
}

/// The snake of topology.md: n backbones docked front to rear along +x, base centre at z = 0.05.
json snake(int n) {
  json doc = {{"name", "snake"},
              {"gravity", {0.0, 0.0, -9.81}},
              {"base", {{"module", "m0"}, {"position", {0.0, 0.0, 0.05}}, {"rpy", {0, 0, 0}}}},
              {"modules", json::array()}};
  for (int i = 0; i < n; ++i) {
    json m = {{"id", "m" + std::to_string(i)}, {"type", "backbone"}};
    if (i > 0) {
      m["parent"] = "m" + std::to_string(i - 1);
      m["parent_dock"] = "front";
    }
    doc["modules"].push_back(m);
  }
  return doc;
}

ResolvedModel load(const json& doc, const std::string& label = "t.json") {
  return mbgen::load_model_text(doc.dump(), label);
}

/// Direction in which a positive velocity of `joint` moves the point c: axis x (c - point).
Vector3d motion_of(const mbgen::ResolvedJoint& joint, const Vector3d& c) {
  return joint.axis.cross(c - joint.point).normalized();
}

/// Succeeds if loading `text` throws InputError with a message that starts with `prefix`
/// (the label and the JSON path) and contains every one of `words`.
::testing::AssertionResult refuses_text(const std::string& text, const std::string& prefix,
                                        const std::vector<std::string>& words,
                                        const std::string& label = "t.json") {
  try {
    mbgen::load_model_text(text, label);
  } catch (const InputError& e) {
    for (const std::string& m : e.messages()) {
      if (m.rfind(prefix, 0) != 0) continue;
      bool all = true;
      for (const std::string& w : words) all = all && m.find(w) != std::string::npos;
      if (all) return ::testing::AssertionSuccess();
    }
    auto failure = ::testing::AssertionFailure();
    failure << "no message starts with \"" << prefix << "\" and contains all the words; got:";
    for (const std::string& m : e.messages()) failure << "\n  " << m;
    return failure;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw something else: " << e.what();
  }
  return ::testing::AssertionFailure() << "accepted";
}

::testing::AssertionResult refuses(const json& doc, const std::string& prefix,
                                   const std::vector<std::string>& words) {
  return refuses_text(doc.dump(), prefix, words);
}

json backbone_type() {
  return json::parse(mbgen::builtin_module_library_json())["module_types"]["backbone"];
}

void expect_near(const Vector3d& actual, const Vector3d& expected, double tol = kTol) {
  EXPECT_LT((actual - expected).norm(), tol) << "actual " << actual.transpose() << ", expected "
                                             << expected.transpose();
}
void expect_near(const Matrix3d& actual, const Matrix3d& expected, double tol = kTol) {
  EXPECT_LT((actual - expected).norm(), tol) << "actual\n" << actual << "\nexpected\n"
                                             << expected;
}

// ---------------------------------------------------------------------------------------------
// The edit distance behind every "did you mean" (a topology's keys here, the command line's
// commands in test_cli). Expected values counted by hand: the fewest single-byte insertions,
// deletions and substitutions.

TEST(EditDistance, CountsInsertionsDeletionsAndSubstitutions) {
  using mbgen::edit_distance;
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);             // three insertions
  EXPECT_EQ(edit_distance("abc", ""), 3u);             // three deletions
  EXPECT_EQ(edit_distance("position", "position"), 0u);
  EXPECT_EQ(edit_distance("postion", "position"), 1u);   // insert 'i'
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);     // k->s, e->i, insert g
  EXPECT_EQ(edit_distance("sitting", "kitten"), 3u);     // and back
  EXPECT_EQ(edit_distance("flaw", "lawn"), 2u);          // delete f, insert n
  EXPECT_EQ(edit_distance("simualte", "simulate"), 2u);  // a swap is two substitutions
  EXPECT_EQ(edit_distance("abc", "xyz"), 3u);            // substitutions only
  EXPECT_EQ(edit_distance("intention", "execution"), 5u);
}

// ---------------------------------------------------------------------------------------------
// Refusals of topology files, one per item of topology.md's list.

TEST(TopologyRefusal, UnknownTopLevelKeyNamesTheKey) {
  json doc = snake(2);
  doc["colour"] = "red";
  EXPECT_TRUE(refuses(doc, "t.json: colour: ", {"unknown key", "modules"}));
}

TEST(TopologyRefusal, UnknownBaseKeySuggestsTheCloseOne) {
  json doc = snake(2);
  doc["base"]["postion"] = {0, 0, 0};
  EXPECT_TRUE(refuses(doc, "t.json: base.postion: ", {"unknown key", "did you mean \"position\""}));
}

TEST(TopologyRefusal, UnknownModuleKeyIsATypoThatMustNotPass) {
  json doc = snake(3);
  doc["modules"][2]["parnet"] = "m1";
  EXPECT_TRUE(refuses(doc, "t.json: modules[2].parnet: ",
                      {"unknown key", "did you mean \"parent\""}));
}

TEST(TopologyRefusal, UnknownModuleTypeKey) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"colour", "blue"}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.colour: ", {"unknown key"}));
}

TEST(TopologyRefusal, UnknownJointKey) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"joint", {{"efort", 2.0}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.joint.efort: ",
                      {"unknown key", "did you mean \"effort\""}));
}

TEST(TopologyRefusal, UnknownDockKey) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"docks", {{"front", {{"normall", {1, 0, 0}}}}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.docks.front.normall: ",
                      {"unknown key", "did you mean \"normal\""}));
}

TEST(TopologyRefusal, DuplicateIdNamesTheFirstHolder) {
  json doc = snake(3);
  doc["modules"][2]["id"] = "m1";
  EXPECT_TRUE(refuses(doc, "t.json: modules[2].id: ", {"duplicate id \"m1\"", "modules[1]"}));
}

TEST(TopologyRefusal, UnknownParent) {
  json doc = snake(3);
  doc["modules"][2]["parent"] = "m7";
  EXPECT_TRUE(refuses(doc, "t.json: modules[2].parent: ", {"no module has id \"m7\""}));
}

TEST(TopologyRefusal, ParentListedAfterItsChild) {
  json doc = snake(3);
  doc["modules"][1]["parent"] = "m2";
  EXPECT_TRUE(refuses(doc, "t.json: modules[1].parent: ",
                      {"\"m2\" is listed after \"m1\"", "modules[2]", "before its children"}));
}

TEST(TopologyRefusal, ModuleThatIsItsOwnParent) {
  json doc = snake(3);
  doc["modules"][2]["parent"] = "m2";
  EXPECT_TRUE(refuses(doc, "t.json: modules[2].parent: ", {"its own parent"}));
}

TEST(TopologyRefusal, MissingDockGivesTheSpecMessageWordForWord) {
  const std::string path = data_file("bad/snake.json");
  try {
    mbgen::load_model_file(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    ASSERT_EQ(e.messages().size(), 1u);
    EXPECT_EQ(e.messages()[0], path + ": modules[3].parent_dock: module \"m2\" has no dock "
                                      "\"top\"; its docks are front, rear, left, right");
  }
}

TEST(TopologyRefusal, OwnMatingDockThatDoesNotExist) {
  json doc = snake(2);
  doc["modules"][1]["dock"] = "bottom";
  EXPECT_TRUE(refuses(doc, "t.json: modules[1].dock: ",
                      {"module \"m1\"", "no dock \"bottom\"",
                       "its docks are front, rear, left, right"}));
}

TEST(TopologyRefusal, ParentDockUsedByTwoChildren) {
  json doc = snake(2);
  doc["modules"].push_back({{"id", "m2"}, {"type", "backbone"}, {"parent", "m0"},
                            {"parent_dock", "front"}});
  EXPECT_TRUE(refuses(doc, "t.json: modules[2].parent_dock: ",
                      {"dock \"front\" of module \"m0\" is already taken", "\"m1\""}));
}

TEST(TopologyRefusal, ParentDockThatIsTheParentsOwnMatingDock) {
  json doc = snake(2);
  // m1 mates with m0 through its rear dock; a child cannot use it as well.
  doc["modules"].push_back({{"id", "m2"}, {"type", "backbone"}, {"parent", "m1"},
                            {"parent_dock", "rear"}});
  EXPECT_TRUE(refuses(doc, "t.json: modules[2].parent_dock: ",
                      {"dock \"rear\" of module \"m1\" is already taken", "its own parent"}));
}

TEST(TopologyRefusal, SecondBase) {
  json doc = snake(2);
  doc["modules"].push_back({{"id", "loose"}, {"type", "backbone"}});
  EXPECT_TRUE(refuses(doc, "t.json: modules[2]: ", {"\"loose\" has no parent", "second base"}));
}

TEST(TopologyRefusal, NoBaseAtAll) {
  json doc = snake(2);
  doc.erase("base");
  EXPECT_TRUE(refuses(doc, "t.json: base: ", {"missing"}));
}

TEST(TopologyRefusal, BaseModuleMissing) {
  json doc = snake(2);
  doc["base"].erase("module");
  EXPECT_TRUE(refuses(doc, "t.json: base.module: ", {"missing"}));
}

TEST(TopologyRefusal, BaseModuleNotListed) {
  json doc = snake(2);
  doc["base"]["module"] = "m9";
  EXPECT_TRUE(refuses(doc, "t.json: base.module: ",
                      {"no module has id \"m9\"", "the modules are m0, m1"}));
}

TEST(TopologyRefusal, BaseModuleWithAParent) {
  json doc = snake(2);
  doc["base"]["module"] = "m1";
  EXPECT_TRUE(refuses(doc, "t.json: modules[1].parent: ", {"is the base", "no parent"}));
}

TEST(TopologyRefusal, BaseModuleWithDockingFields) {
  json doc = snake(2);
  doc["modules"][0]["rotation"] = 90;
  EXPECT_TRUE(refuses(doc, "t.json: modules[0].rotation: ", {"base module \"m0\"", "rotation"}));
}

TEST(TopologyRefusal, UnknownModuleTypeSuggestsTheKnownOne) {
  json doc = snake(2);
  doc["modules"][1]["type"] = "backbon";
  EXPECT_TRUE(refuses(doc, "t.json: modules[1].type: ",
                      {"unknown module type \"backbon\"", "did you mean \"backbone\"",
                       "backbone, scout"}));
}

TEST(TopologyRefusal, ZeroJointAxis) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"joint", {{"axis", {0, 0, 0}}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.joint.axis: ",
                      {"joint axis must not be zero"}));
}

TEST(TopologyRefusal, ZeroDockNormal) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"docks", {{"front", {{"normal", {0, 0, 0}}}}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.docks.front.normal: ",
                      {"normal must not be zero"}));
}

TEST(TopologyRefusal, ZeroDockUp) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"docks", {{"left", {{"up", {0, 0, 0}}}}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.docks.left.up: ",
                      {"up vector must not be zero"}));
}

TEST(TopologyRefusal, DockUpNotPerpendicularToNormal) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"docks", {{"front", {{"up", {1, 0, 1}}}}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.docks.front.up: ",
                      {"perpendicular to the normal", "45 degrees"}));
}

TEST(TopologyRefusal, NegativeMass) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"mass", -0.5}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.mass: ",
                      {"must not be negative", "-0.5"}));
}

TEST(TopologyRefusal, InertiaNotSymmetric) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {
      {"inertia", {{1e-3, 1e-4, 0}, {0, 1e-3, 0}, {0, 0, 1e-3}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.inertia: ", {"not symmetric"}));
}

TEST(TopologyRefusal, InertiaNotPositiveSemiDefinite) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"inertia", {{1e-3, 0, 0}, {0, 1e-3, 0}, {0, 0, -1e-4}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.inertia: ",
                      {"not positive semi-definite"}));
}

TEST(TopologyRefusal, InertiaBreakingTheTriangleInequality) {
  json doc = snake(2);
  // Principal moments 1, 1, 3: 1 + 1 < 3, no rigid body has them.
  doc["module_types"]["backbone"] = {{"inertia", {{1e-3, 0, 0}, {0, 1e-3, 0}, {0, 0, 3e-3}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.inertia: ", {"triangle inequality"}));
}

TEST(TopologyRefusal, InertiaTriangleInequalityIsCheckedOnPrincipalMoments) {
  // diag(1, 1, 3) turned by 45 degrees about x: the entries look harmless, the moments do not.
  const double c = std::sqrt(0.5);
  Matrix3d R;
  R << 1, 0, 0, 0, c, -c, 0, c, c;
  const Matrix3d I = R * Vector3d(1e-3, 1e-3, 3e-3).asDiagonal() * R.transpose();
  json doc = snake(2);
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({I(r, 0), I(r, 1), I(r, 2)});
  doc["module_types"]["backbone"] = {{"inertia", rows}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.inertia: ", {"triangle inequality"}));
}

TEST(TopologyRefusal, NegativeBoxSize) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"inertia", {{"box", {0.1, -0.1, 0.1}}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.inertia.box[1]: ",
                      {"must not be negative"}));
}

TEST(TopologyRefusal, LimitsWithLowerAboveUpper) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"joint", {{"limits", {0.5, -0.5}}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.joint.limits: ", {"lo > hi"}));
}

TEST(TopologyRefusal, MechanicalLimitsWithLowerAboveUpper) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"joint", {{"mechanical_limits", {1.0, -1.0}}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.joint.mechanical_limits: ",
                      {"lo > hi"}));
}

TEST(TopologyRefusal, SoftwareLimitsBeyondMechanicalLimits) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"joint", {{"limits", {-2.0, 2.0}}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.joint.limits: ",
                      {"beyond the mechanical limits"}));
}

TEST(TopologyRefusal, NegativeEffort) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"joint", {{"effort", -1.0}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.joint.effort: ",
                      {"must not be negative"}));
}

TEST(TopologyRefusal, UnknownJointType) {
  json doc = snake(2);
  doc["module_types"]["backbone"] = {{"joint", {{"type", "hinge"}}}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.joint.type: ",
                      {"unknown joint type \"hinge\"", "revolute", "prismatic"}));
}

TEST(TopologyRefusal, NewTypeWithoutMassOrJoint) {
  json doc = snake(2);
  doc["module_types"]["blob"] = {{"inertia", {{"box", {0.1, 0.1, 0.1}}}},
                                 {"docks", json::object()}};
  EXPECT_TRUE(refuses(doc, "t.json: module_types.blob.mass: ", {"missing"}));
  EXPECT_TRUE(refuses(doc, "t.json: module_types.blob.joint: ", {"missing"}));
}

TEST(TopologyRefusal, TwoModulesWhoseCentresCoincide) {
  // A square of four backbones turning left at each step brings m4 back onto m0.
  const std::string path = data_file("bad/overlap.json");
  try {
    mbgen::load_model_file(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    ASSERT_EQ(e.messages().size(), 1u);
    EXPECT_EQ(e.messages()[0].rfind(path + ": modules[4]: ", 0), 0u) << e.messages()[0];
    EXPECT_NE(e.messages()[0].find("\"m4\" would overlap module \"m0\""), std::string::npos);
    EXPECT_NE(e.messages()[0].find("q = 0"), std::string::npos);
  }
}

TEST(TopologyRefusal, NonFiniteNumberInTheTextNamesItsPath) {
  // nlohmann refuses 1e999 while parsing; the reader still names where it was.
  std::string text = snake(2).dump();
  const std::string from = "0.05]";
  text.replace(text.find(from), from.size(), "1e999]");
  EXPECT_TRUE(refuses_text(text, "t.json: base.position[2]: ", {"not a finite number"}));
  std::string in_module = snake(2).dump();
  const std::string key = "\"parent_dock\":\"front\"";
  in_module.replace(in_module.find(key), key.size(), key + ",\"rotation\":-1e999");
  EXPECT_TRUE(refuses_text(in_module, "t.json: modules[1].rotation: ", {"not a finite number"}));
}

TEST(TopologyRefusal, NonFiniteNumberInABuiltDocument) {
  json doc = snake(2);
  doc["base"]["position"][0] = std::numeric_limits<double>::quiet_NaN();
  doc["gravity"][2] = std::numeric_limits<double>::infinity();
  try {
    mbgen::resolve_topology(doc, "t.json");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    ASSERT_EQ(e.messages().size(), 2u);
    EXPECT_EQ(e.messages()[0].rfind("t.json: gravity[2]: not a finite number", 0), 0u);
    EXPECT_EQ(e.messages()[1].rfind("t.json: base.position[0]: not a finite number", 0), 0u);
  }
}

TEST(TopologyRefusal, WrongJsonTypes) {
  json doc = snake(3);
  doc["modules"][1]["locked"] = "yes";
  doc["modules"][2]["rotation"] = "90";
  doc["module_types"]["backbone"] = {{"mass", "heavy"}};
  doc["gravity"] = {0, 0};
  EXPECT_TRUE(refuses(doc, "t.json: modules[1].locked: ", {"expected true or false"}));
  EXPECT_TRUE(refuses(doc, "t.json: modules[2].rotation: ", {"expected a number",
                                                             "the string \"90\""}));
  EXPECT_TRUE(refuses(doc, "t.json: module_types.backbone.mass: ", {"expected a number"}));
  EXPECT_TRUE(refuses(doc, "t.json: gravity: ", {"expected an array of 3 numbers"}));
  json ids = snake(2);
  ids["modules"][1]["id"] = 1;
  EXPECT_TRUE(refuses(ids, "t.json: modules[1].id: ", {"expected a string"}));
}

TEST(TopologyRefusal, NotJsonGivesLineAndColumn) {
  const std::string path = data_file("bad/not_json.json");
  try {
    mbgen::load_model_file(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    ASSERT_EQ(e.messages().size(), 1u);
    // Line 4 is `  "modules": []`, after a line that lacks its comma: the parser stops at the
    // end of the unexpected string "modules", column 11.
    EXPECT_EQ(e.messages()[0].rfind(path + ": line 4, column 11: not valid JSON: ", 0), 0u)
        << e.messages()[0];
  }
  EXPECT_TRUE(refuses_text("", "t.json: line 1, column 1: not valid JSON: ", {}));
}

TEST(TopologyRefusal, DuplicateKeyInAnObject) {
  const std::string text = R"({"name": "a", "base": {"module": "m0"},
    "modules": [{"id": "m0", "type": "backbone", "type": "scout"}]})";
  EXPECT_TRUE(refuses_text(text, "t.json: modules[0].type: ", {"key given twice"}));
}

TEST(TopologyRefusal, TopLevelThatIsNotAnObject) {
  EXPECT_TRUE(refuses_text("[1, 2]", "t.json: ", {"top level", "got an array"}));
}

TEST(TopologyRefusal, ModulesMissingOrEmpty) {
  json doc = snake(1);
  doc["modules"] = json::array();
  EXPECT_TRUE(refuses(doc, "t.json: modules: ", {"at least one module"}));
  doc.erase("modules");
  EXPECT_TRUE(refuses(doc, "t.json: modules: ", {"missing"}));
}

TEST(TopologyRefusal, ParentWithoutParentDock) {
  json doc = snake(2);
  doc["modules"][1].erase("parent_dock");
  EXPECT_TRUE(refuses(doc, "t.json: modules[1].parent_dock: ",
                      {"missing", "its docks are front, rear, left, right"}));
}

TEST(TopologyRefusal, BuiltinCubeRotationThatIsNotAQuarterTurn) {
  json doc = snake(2);
  doc["modules"][1]["rotation"] = 45;
  EXPECT_TRUE(refuses(doc, "t.json: modules[1].rotation: ",
                      {"\"backbone\"", "multiples of 90 degrees", "45"}));
}

TEST(TopologyRefusal, UserTypeOnABuiltinDockIsStillHeldToQuarterTurns) {
  json doc = snake(1);
  doc["module_types"]["cube"] = backbone_type();
  doc["modules"].push_back({{"id", "m1"}, {"type", "cube"}, {"parent", "m0"},
                            {"parent_dock", "front"}, {"rotation", 30}});
  EXPECT_TRUE(refuses(doc, "t.json: modules[1].rotation: ",
                      {"\"backbone\"", "multiples of 90 degrees"}));
}

TEST(TopologyRefusal, MissingFileSaysCannotOpen) {
  const std::string path = data_file("no/such/file.json");
  try {
    mbgen::load_model_file(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    ASSERT_EQ(e.messages().size(), 1u);
    EXPECT_EQ(e.messages()[0], path + ": cannot open: No such file or directory");
  }
  try {
    mbgen::load_model_file(data_file("bad"));
    FAIL() << "accepted a directory";
  } catch (const InputError& e) {
    EXPECT_EQ(e.messages()[0].rfind(data_file("bad") + ": cannot open: ", 0), 0u);
  }
}

TEST(TopologyRefusal, IndependentErrorsAreAllReported) {
  const std::string path = data_file("bad/two_bad_modules.json");
  try {
    mbgen::load_model_file(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    ASSERT_EQ(e.messages().size(), 2u);
    EXPECT_EQ(e.messages()[0], path + ": modules[1].parent_dock: module \"m0\" has no dock "
                                      "\"frnot\" (did you mean \"front\"?); its docks are front, "
                                      "rear, left, right");
    EXPECT_EQ(e.messages()[1].rfind(path + ": modules[2].rotation: ", 0), 0u);
    // what() holds them all, one per line, for a caller that prints only that.
    EXPECT_EQ(std::string(e.what()), e.messages()[0] + "\n" + e.messages()[1]);
  }
}

TEST(TopologyRefusal, LabelIsThePathAsGiven) {
  const std::string relative = std::string(MBGEN_TEST_DATA) + "/topologies/../topologies/bad/"
                               "snake.json";
  try {
    mbgen::load_model_file(relative);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.messages()[0].rfind(relative + ": modules[3].parent_dock: ", 0), 0u);
  }
}

// ---------------------------------------------------------------------------------------------
// Refusals of resolved-model files (model-json.md).

json pendulum_model() {
  return json::parse(mbgen::to_json(mbgen::testing::double_pendulum(1, 1, 1, 1)).dump());
}

TEST(ResolvedModelRefusal, FloatingBase) {
  json doc = pendulum_model();
  doc["base"]["floating"] = true;
  EXPECT_TRUE(refuses(doc, "t.json: base.floating: ", {"floating bases are not supported"}));
}

TEST(ResolvedModelRefusal, ParentThatDoesNotComeFirst) {
  json doc = pendulum_model();
  doc["joints"][1]["parent"] = 1;
  EXPECT_TRUE(refuses(doc, "t.json: joints[1].parent: ", {"is 1", "before its child"}));
  doc["joints"][1]["parent"] = -2;
  EXPECT_TRUE(refuses(doc, "t.json: joints[1].parent: ", {"is -2"}));
  doc["joints"][1]["parent"] = 0.5;
  EXPECT_TRUE(refuses(doc, "t.json: joints[1].parent: ", {"expected an integer"}));
}

TEST(ResolvedModelRefusal, IndexThatIsNotItsPosition) {
  json doc = pendulum_model();
  doc["joints"][1]["index"] = 3;
  EXPECT_TRUE(refuses(doc, "t.json: joints[1].index: ", {"is 3", "position 1"}));
}

TEST(ResolvedModelRefusal, ZeroAxisNegativeMassBadInertiaAndLimits) {
  json doc = pendulum_model();
  doc["joints"][0]["axis"] = {0, 0, 0};
  doc["joints"][0]["body"]["mass"] = -1.0;
  doc["joints"][1]["body"]["inertia"] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 5}};
  doc["joints"][1]["limits"] = {1.0, 0.0};
  EXPECT_TRUE(refuses(doc, "t.json: joints[0].axis: ", {"must not be zero"}));
  EXPECT_TRUE(refuses(doc, "t.json: joints[0].body.mass: ", {"must not be negative"}));
  EXPECT_TRUE(refuses(doc, "t.json: joints[1].body.inertia: ", {"triangle inequality"}));
  EXPECT_TRUE(refuses(doc, "t.json: joints[1].limits: ", {"lo > hi"}));
}

TEST(ResolvedModelRefusal, UnknownKeysEverywhere) {
  json doc = pendulum_model();
  doc["colour"] = 1;
  doc["base"]["fixed"] = true;
  doc["joints"][0]["axsi"] = {0, 1, 0};
  doc["joints"][1]["body"]["mas"] = 1.0;
  EXPECT_TRUE(refuses(doc, "t.json: colour: ", {"unknown key"}));
  EXPECT_TRUE(refuses(doc, "t.json: base.fixed: ", {"unknown key"}));
  EXPECT_TRUE(refuses(doc, "t.json: joints[0].axsi: ", {"unknown key", "\"axis\""}));
  EXPECT_TRUE(refuses(doc, "t.json: joints[1].body.mas: ", {"unknown key", "\"mass\""}));
}

TEST(ResolvedModelRefusal, NonFiniteAndWrongTypes) {
  std::string text = pendulum_model().dump();
  const std::string from = "\"mass\":1.0";
  text.replace(text.find(from), from.size(), "\"mass\":1e999");
  EXPECT_TRUE(refuses_text(text, "t.json: joints[0].body.mass: ", {"not a finite number"}));
  json doc = pendulum_model();
  doc["joints"][0]["type"] = "screw";
  doc["joints"][1]["point"] = "origin";
  doc["joints"][1].erase("body");
  EXPECT_TRUE(refuses(doc, "t.json: joints[0].type: ", {"unknown joint type \"screw\""}));
  EXPECT_TRUE(refuses(doc, "t.json: joints[1].point: ", {"expected an array of 3 numbers"}));
  EXPECT_TRUE(refuses(doc, "t.json: joints[1].body: ", {"missing"}));
}

// ---------------------------------------------------------------------------------------------
// Good topologies resolve to hand-derived values.

TEST(TopologyResolution, StraightChainJointPointsAreOneEdgeApartAlongX) {
  const ResolvedModel model = mbgen::load_model_file(data_file("good/snake3.json"));
  ASSERT_EQ(model.nv(), 3);
  EXPECT_EQ(model.name, "snake3");
  for (int k = 0; k < 3; ++k) {
    const auto& joint = model.joints[static_cast<std::size_t>(k)];
    EXPECT_EQ(joint.index, k);
    EXPECT_EQ(joint.parent, k - 1);
    EXPECT_EQ(joint.type, JointType::Revolute);
    expect_near(joint.axis, Vector3d::UnitZ());
    // The joint sits on the module's rear face: x = 0.1 k - 0.05.
    expect_near(joint.point, Vector3d(kEdge * k - 0.05, 0.0, 0.05));
    expect_near(joint.body.com, Vector3d(kEdge * k, 0.0, 0.05));
    EXPECT_DOUBLE_EQ(joint.body.mass, kBackboneMass);
    expect_near(joint.body.inertia, kBackboneI * Matrix3d::Identity());
  }
}

TEST(TopologyResolution, DockDefaultsToRearAndRotationToZero) {
  json explicit_doc = snake(3);
  for (int i = 1; i < 3; ++i) {
    explicit_doc["modules"][static_cast<std::size_t>(i)]["dock"] = "rear";
    explicit_doc["modules"][static_cast<std::size_t>(i)]["rotation"] = 0;
  }
  const ResolvedModel a = load(snake(3)), b = load(explicit_doc);
  ASSERT_EQ(a.nv(), b.nv());
  for (std::size_t k = 0; k < a.joints.size(); ++k) {
    EXPECT_EQ(a.joints[k].axis, b.joints[k].axis);
    EXPECT_EQ(a.joints[k].point, b.joints[k].point);
    EXPECT_EQ(a.modules[k].pose, b.modules[k].pose);
  }
  EXPECT_EQ(a.modules[1].dock, "rear");
  EXPECT_EQ(a.modules[1].rotation_deg, 0.0);
}

TEST(TopologyResolution, Rotation90TurnsTheChildJointAxisHorizontal) {
  // T_parent<-child = T_front R_x(90) R_z(180) T_rear^-1 = (R_x(90), [0.1, 0, 0]): the child's
  // local z becomes R_x(90) z = -y; its rear-face point stays on the x axis.
  json doc = snake(3);
  doc["modules"][1]["rotation"] = 90;
  const ResolvedModel model = load(doc);
  expect_near(model.joints[1].axis, -Vector3d::UnitY());
  expect_near(model.joints[1].point, Vector3d(0.05, 0.0, 0.05));
  // The grandchild, docked at rotation 0, keeps its parent's orientation.
  expect_near(model.joints[2].axis, -Vector3d::UnitY());
  expect_near(model.joints[2].point, Vector3d(0.15, 0.0, 0.05));
  Matrix3d Rx90;
  Rx90 << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  expect_near(Matrix3d(model.modules[1].pose.topLeftCorner<3, 3>()), Rx90);
  // Quarter turns are exact, not merely close.
  EXPECT_EQ(model.joints[1].axis, Vector3d(0.0, -1.0, 0.0));

  doc["modules"][1]["rotation"] = -90;
  expect_near(load(doc).joints[1].axis, Vector3d::UnitY());
  doc["modules"][1]["rotation"] = 180;
  expect_near(load(doc).joints[1].axis, -Vector3d::UnitZ());
  doc["modules"][1]["rotation"] = 450;
  expect_near(load(doc).joints[1].axis, -Vector3d::UnitY());
}

TEST(TopologyResolution, UserTypeAcceptsAnyRotation) {
  json doc = snake(1);
  doc["module_types"]["hub"] = backbone_type();      // same cube, not built-in: any angle
  doc["base"]["module"] = "h0";
  doc["modules"] = {{{"id", "h0"}, {"type", "hub"}},
                    {{"id", "h1"}, {"type", "hub"}, {"parent", "h0"}, {"parent_dock", "front"},
                     {"rotation", 30}}};
  const ResolvedModel model = load(doc);
  // R_x(30) z = (0, -sin 30, cos 30).
  expect_near(model.joints[1].axis, Vector3d(0.0, -0.5, std::sqrt(3.0) / 2.0));
  expect_near(model.joints[1].body.com, Vector3d(0.1, 0.0, 0.05));
}

TEST(TopologyResolution, BaseRpyIsAppliedAsRzRyRx) {
  // R = R_z(pi/2) R_x(pi/2): local z -> R_x: -y -> R_z: +x; local x -> +y; (R_x R_z would send
  // z to -y instead).
  json doc = snake(1);
  doc["base"]["position"] = {1.0, 2.0, 3.0};
  doc["base"]["rpy"] = {kPi / 2, 0.0, kPi / 2};
  const ResolvedModel model = load(doc);
  expect_near(model.joints[0].axis, Vector3d::UnitX());
  // The rear face centre (-0.05, 0, 0) goes to -0.05 y.
  expect_near(model.joints[0].point, Vector3d(1.0, 1.95, 3.0));
  expect_near(Vector3d(model.modules[0].pose.block<3, 1>(0, 0)), Vector3d::UnitY());
  expect_near(Vector3d(model.modules[0].pose.block<3, 1>(0, 3)), Vector3d(1.0, 2.0, 3.0));

  // Pitch alone: R_y(pi/2) sends local x to -z and local z to +x.
  doc["base"]["rpy"] = {0.0, kPi / 2, 0.0};
  const ResolvedModel pitched = load(doc);
  expect_near(Vector3d(pitched.modules[0].pose.block<3, 1>(0, 0)), -Vector3d::UnitZ());
  EXPECT_EQ(pitched.joints[0].axis, Vector3d::UnitX());   // cos(pi/2) noise removed

  // A general rpy against the product of the three elementary rotations, built by hand.
  const double r = 0.3, p = -0.7, y = 1.1;
  doc["base"]["rpy"] = {r, p, y};
  Matrix3d Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r);
  Ry << std::cos(p), 0, std::sin(p), 0, 1, 0, -std::sin(p), 0, std::cos(p);
  Rz << std::cos(y), -std::sin(y), 0, std::sin(y), std::cos(y), 0, 0, 0, 1;
  expect_near(Matrix3d(load(doc).modules[0].pose.topLeftCorner<3, 3>()), Rz * Ry * Rx);
}

TEST(TopologyResolution, LockedModuleIsLumpedIntoItsParentsBody) {
  json doc = snake(2);
  doc["modules"][1]["locked"] = true;
  const ResolvedModel model = load(doc);
  ASSERT_EQ(model.nv(), 1);
  const auto& body = model.joints[0].body;
  // Two 0.5 kg cubes centred at x = 0 and x = 0.1: com midway, parallel-axis terms
  // m d^2 = 0.5 * 0.05^2 each about y and z.
  EXPECT_DOUBLE_EQ(body.mass, 2 * kBackboneMass);
  expect_near(body.com, Vector3d(0.05, 0.0, 0.05));
  const double shift = 2 * kBackboneMass * 0.05 * 0.05;
  expect_near(body.inertia,
              Vector3d(2 * kBackboneI, 2 * kBackboneI + shift, 2 * kBackboneI + shift)
                  .asDiagonal()
                  .toDenseMatrix());
  EXPECT_EQ(model.modules[1].joint, -1);
  EXPECT_EQ(model.modules[1].body_joint, 0);
  EXPECT_TRUE(model.modules[1].locked);
}

TEST(TopologyResolution, LockedBaseIsHeldByTheWorldAndNotCountedInTheMass) {
  json doc = snake(3);
  doc["modules"][0]["locked"] = true;
  doc["modules"][1]["locked"] = true;
  const ResolvedModel model = load(doc);
  ASSERT_EQ(model.nv(), 1);
  EXPECT_EQ(model.joints[0].name, "m2");
  EXPECT_EQ(model.joints[0].parent, -1);
  EXPECT_DOUBLE_EQ(model.total_mass(), kBackboneMass);
  EXPECT_EQ(model.modules[0].body_joint, -1);
  EXPECT_EQ(model.modules[1].body_joint, -1);
}

TEST(TopologyResolution, QOrderFollowsModulesSkippingLockedOnes) {
  json doc = snake(5);
  doc["modules"][1]["locked"] = true;
  doc["modules"][3]["locked"] = true;
  const ResolvedModel model = load(doc);
  ASSERT_EQ(model.nv(), 3);
  EXPECT_EQ(model.joints[0].name, "m0");
  EXPECT_EQ(model.joints[1].name, "m2");
  EXPECT_EQ(model.joints[2].name, "m4");
  // Parent = nearest unlocked ancestor.
  EXPECT_EQ(model.joints[1].parent, 0);
  EXPECT_EQ(model.joints[2].parent, 1);
  const int expected_joint[] = {0, -1, 1, -1, 2};
  const int expected_body[] = {0, 0, 1, 1, 2};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(model.modules[static_cast<std::size_t>(i)].joint, expected_joint[i]) << i;
    EXPECT_EQ(model.modules[static_cast<std::size_t>(i)].body_joint, expected_body[i]) << i;
  }
  EXPECT_DOUBLE_EQ(model.joints[1].body.mass, 2 * kBackboneMass);
}

TEST(TopologyResolution, PartialOverrideOfABuiltinTypeKeepsItsOtherFields) {
  const ResolvedModel model = mbgen::load_model_file(data_file("good/custom_types.json"));
  ASSERT_EQ(model.nv(), 2);
  const auto& root = model.joints[0];
  EXPECT_DOUBLE_EQ(root.body.mass, 1.0);
  // The box inertia follows the overridden mass: 1.0 * 0.1^2 / 6.
  expect_near(root.body.inertia, (1.0 * kEdge * kEdge / 6.0) * Matrix3d::Identity());
  ASSERT_TRUE(root.effort.has_value());
  EXPECT_DOUBLE_EQ(*root.effort, 2.5);
  ASSERT_TRUE(root.limits.has_value());
  EXPECT_DOUBLE_EQ((*root.limits)[1], kPi / 4);
  ASSERT_TRUE(root.mechanical_limits.has_value());
  EXPECT_DOUBLE_EQ((*root.mechanical_limits)[1], kPi / 2);
  expect_near(root.axis, Vector3d::UnitZ());
}

TEST(TopologyResolution, NewTypeInModuleTypes) {
  const ResolvedModel model = mbgen::load_model_file(data_file("good/custom_types.json"));
  const auto& tip = model.joints[1];
  EXPECT_EQ(tip.type, JointType::Prismatic);
  EXPECT_EQ(tip.parent, 0);
  // Axis [2, 0, 0] normalised; the slider's rear dock (at x = -0.1) mates the root's front face
  // (x = 0.05), so its centre is at x = 0.15 and its com at 0.16.
  expect_near(tip.axis, Vector3d::UnitX());
  expect_near(tip.body.com, Vector3d(0.16, 0.0, 0.05));
  EXPECT_DOUBLE_EQ(tip.body.mass, 2.0);
  // Uniform box 0.2 x 0.1 x 0.05: m/12 (b^2 + c^2), m/12 (a^2 + c^2), m/12 (a^2 + b^2).
  const double m = 2.0;
  const Matrix3d box = Vector3d(m / 12 * (0.01 + 0.0025), m / 12 * (0.04 + 0.0025),
                                m / 12 * (0.04 + 0.01))
                           .asDiagonal();
  expect_near(tip.body.inertia, box);
  ASSERT_TRUE(tip.limits.has_value());
  EXPECT_EQ((*tip.limits)[0], 0.0);
  EXPECT_EQ((*tip.limits)[1], 0.1);
  EXPECT_FALSE(tip.mechanical_limits.has_value());
  EXPECT_FALSE(tip.effort.has_value());
}

TEST(TopologyResolution, OverrideCanAddADock) {
  // A "top" dock on the backbone: frame x = (0,0,1), z = (1,0,0), y = z x x = (0,-1,0). The
  // child's pose relative to its parent is (D, D (0.05, 0, 0) + (0, 0, 0.05)) = (D, (0,0,0.1)):
  // it stands on top with its joint axis D z = (1, 0, 0).
  json doc = snake(1);
  doc["module_types"]["backbone"] = {
      {"docks", {{"top", {{"position", {0, 0, 0.05}}, {"normal", {0, 0, 1}}, {"up", {1, 0, 0}}}}}}};
  doc["modules"].push_back({{"id", "m1"}, {"type", "backbone"}, {"parent", "m0"},
                            {"parent_dock", "top"}});
  const ResolvedModel model = load(doc);
  expect_near(model.joints[1].axis, Vector3d::UnitX());
  expect_near(model.joints[1].point, Vector3d(0.0, 0.0, 0.1));
  expect_near(model.joints[1].body.com, Vector3d(0.0, 0.0, 0.15));
}

TEST(TopologyResolution, MatrixInertiaIsRotatedIntoWorldAxes) {
  json doc = snake(1);
  doc["module_types"]["backbone"] = {{"inertia", {{1e-3, 0, 0}, {0, 2e-3, 0}, {0, 0, 2.5e-3}}}};
  doc["base"]["rpy"] = {0.0, 0.0, kPi / 2};   // local x -> world y
  const Matrix3d I = load(doc).joints[0].body.inertia;
  expect_near(I, Vector3d(2e-3, 1e-3, 2.5e-3).asDiagonal().toDenseMatrix());
}

TEST(TopologyResolution, ScoutHasItsBatteryLow) {
  json doc = snake(1);
  doc["modules"][0]["type"] = "scout";
  const ResolvedModel model = load(doc);
  EXPECT_DOUBLE_EQ(model.joints[0].body.mass, kScoutMass);
  expect_near(model.joints[0].body.com, Vector3d(0.0, 0.0, 0.04));
  expect_near(model.joints[0].body.inertia,
              (kScoutMass * kEdge * kEdge / 6.0) * Matrix3d::Identity());
  EXPECT_DOUBLE_EQ(*model.joints[0].effort, 1.0);
}

TEST(TopologyResolution, BuiltinJointLimitsAndEffort) {
  const ResolvedModel model = load(snake(1));   // a reference into a temporary would dangle
  const auto& joint = model.joints[0];
  ASSERT_TRUE(joint.limits && joint.mechanical_limits && joint.effort);
  EXPECT_DOUBLE_EQ((*joint.limits)[0], -kPi / 4);
  EXPECT_DOUBLE_EQ((*joint.limits)[1], kPi / 4);
  EXPECT_DOUBLE_EQ((*joint.mechanical_limits)[0], -kPi / 2);
  EXPECT_DOUBLE_EQ((*joint.mechanical_limits)[1], kPi / 2);
  EXPECT_DOUBLE_EQ(*joint.effort, 1.5);
}

TEST(TopologyResolution, ModuleInfoDescribesEveryModule) {
  json doc = snake(3);
  doc["modules"][2]["rotation"] = 90;
  doc["modules"][2]["dock"] = "rear";
  doc["modules"][2]["type"] = "scout";
  const ResolvedModel model = load(doc);
  ASSERT_EQ(model.modules.size(), 3u);
  const auto& m0 = model.modules[0];
  EXPECT_EQ(m0.id, "m0");
  EXPECT_EQ(m0.type, "backbone");
  EXPECT_EQ(m0.parent, "");
  EXPECT_EQ(m0.parent_dock, "");
  EXPECT_EQ(m0.dock, "");
  const auto& m2 = model.modules[2];
  EXPECT_EQ(m2.id, "m2");
  EXPECT_EQ(m2.type, "scout");
  EXPECT_EQ(m2.parent, "m1");
  EXPECT_EQ(m2.parent_dock, "front");
  EXPECT_EQ(m2.dock, "rear");
  EXPECT_EQ(m2.rotation_deg, 90.0);
  EXPECT_FALSE(m2.locked);
  EXPECT_EQ(m2.joint, 2);
  EXPECT_EQ(m2.body_joint, 2);
  EXPECT_DOUBLE_EQ(m2.mass, kScoutMass);
  expect_near(Vector3d(m2.pose.block<3, 1>(0, 3)), Vector3d(0.2, 0.0, 0.05));
  EXPECT_EQ(m2.pose.row(3), Eigen::RowVector4d(0, 0, 0, 1));
}

TEST(TopologyResolution, NameAndGravityDefaults) {
  json doc = snake(1);
  doc.erase("name");
  doc.erase("gravity");
  const ResolvedModel model = load(doc, "some/dir/walker.json");
  EXPECT_EQ(model.name, "walker");
  EXPECT_EQ(model.gravity, Vector3d(0.0, 0.0, -9.81));
}

TEST(TopologyResolution, TotalMassSumsTheMovingBodies) {
  json doc = snake(4);
  doc["modules"][3]["type"] = "scout";
  EXPECT_DOUBLE_EQ(load(doc).total_mass(), 3 * kBackboneMass + kScoutMass);
}

// ---------------------------------------------------------------------------------------------
// The built-in library and the examples.

TEST(BuiltinLibrary, HoldsBackboneAndScoutWithTheFieldsOfTheSpec) {
  const json library = json::parse(mbgen::builtin_module_library_json());
  ASSERT_EQ(library.size(), 1u);
  const json& types = library.at("module_types");
  ASSERT_EQ(types.size(), 2u);
  for (const char* name : {"backbone", "scout"}) {
    const json& type = types.at(name);
    std::set<std::string> keys;
    for (auto it = type.begin(); it != type.end(); ++it) keys.insert(it.key());
    EXPECT_EQ(keys, (std::set<std::string>{"mass", "com", "inertia", "joint", "docks"})) << name;
    // Face centres of a 0.1 m cube, outward normals, up = +z.
    const json& docks = type.at("docks");
    ASSERT_EQ(docks.size(), 4u);
    EXPECT_EQ(docks.at("front").at("position"), json({0.05, 0.0, 0.0}));
    EXPECT_EQ(docks.at("rear").at("normal"), json({-1.0, 0.0, 0.0}));
    EXPECT_EQ(docks.at("left").at("position"), json({0.0, 0.05, 0.0}));
    EXPECT_EQ(docks.at("right").at("normal"), json({0.0, -1.0, 0.0}));
    for (const char* d : {"front", "rear", "left", "right"})
      EXPECT_EQ(docks.at(d).at("up"), json({0.0, 0.0, 1.0}));
    EXPECT_EQ(type.at("joint").at("point"), json({-0.05, 0.0, 0.0}));
  }
}

TEST(Examples, Pendulum2HangsStraightDownWithTwoHorizontalJoints) {
  const ResolvedModel model = mbgen::load_model_file(example_file("topologies/pendulum2.json"));
  ASSERT_EQ(model.nv(), 2);
  EXPECT_EQ(model.joints[0].parent, -1);
  EXPECT_EQ(model.joints[1].parent, 0);
  // Base pitch pi/2: local z -> world +x (the joint axes), local x -> world -z (down the chain).
  // The mount's centre is at z = 1.0, its front face at 0.95; each module is 0.1 further down.
  for (int k = 0; k < 2; ++k) {
    const auto& joint = model.joints[static_cast<std::size_t>(k)];
    expect_near(joint.axis, Vector3d::UnitX());
    expect_near(joint.point, Vector3d(0.0, 0.0, 0.95 - kEdge * k));
    expect_near(joint.body.com, Vector3d(0.0, 0.0, 0.9 - kEdge * k));
    // Gravity lies in the swing plane (perpendicular to the axis).
    EXPECT_NEAR(joint.axis.dot(model.gravity), 0.0, kTol);
  }
  // A positive q swings the chain towards +y (docs/examples.md).
  expect_near(motion_of(model.joints[0], model.joints[1].body.com), Vector3d::UnitY());
  EXPECT_DOUBLE_EQ(model.total_mass(), 2 * kBackboneMass);   // the locked mount is the world's
}

TEST(Examples, Snake5HasFiveVerticalJointsAlongX) {
  const ResolvedModel model = mbgen::load_model_file(example_file("topologies/snake5.json"));
  ASSERT_EQ(model.nv(), 5);
  for (int k = 0; k < 5; ++k) {
    const auto& joint = model.joints[static_cast<std::size_t>(k)];
    EXPECT_EQ(joint.parent, k - 1);
    expect_near(joint.axis, Vector3d::UnitZ());
    expect_near(joint.point, Vector3d(kEdge * k - 0.05, 0.0, 0.05));
  }
  // A positive q swings the head (m4) towards +y.
  expect_near(motion_of(model.joints[0], model.joints[4].body.com), Vector3d::UnitY());
}

TEST(Examples, QuadrupedHasTwelveDofWithVerticalHipsAndHorizontalKnees) {
  const ResolvedModel model = mbgen::load_model_file(example_file("topologies/quadruped.json"));
  ASSERT_EQ(model.nv(), 12);
  EXPECT_DOUBLE_EQ(model.total_mass(), 12 * kBackboneMass);
  auto joint = [&](const std::string& name) -> const mbgen::ResolvedJoint& {
    for (const auto& j : model.joints)
      if (j.name == name) return j;
    throw std::runtime_error("no joint " + name);
  };
  // The spine, listed first: two modules in front of the locked torso, two behind it.
  EXPECT_EQ(joint("spine_f1").parent, -1);
  EXPECT_EQ(joint("spine_f2").parent, joint("spine_f1").index);
  EXPECT_EQ(joint("spine_r1").parent, -1);
  EXPECT_EQ(joint("spine_r2").parent, joint("spine_r1").index);
  expect_near(joint("spine_r2").point, Vector3d(-0.15, 0.0, 0.05));
  for (const std::string leg : {"fl", "fr", "rl", "rr"}) {
    const auto& hip = joint(leg + "_hip");
    const auto& knee = joint(leg + "_knee");
    EXPECT_EQ(hip.parent, joint(leg[0] == 'f' ? "spine_f2" : "spine_r2").index) << leg;
    EXPECT_EQ(knee.parent, hip.index) << leg;
    // The hip swings the leg forward and back about the vertical; the knee lifts it about a
    // horizontal axis perpendicular to the leg, which points sideways (+-y).
    expect_near(hip.axis, Vector3d::UnitZ());
    const Vector3d leg_direction = (knee.body.com - hip.point).normalized();
    const double side = leg[1] == 'l' ? 1.0 : -1.0;
    expect_near(leg_direction, Vector3d(0.0, side, 0.0));
    EXPECT_NEAR(knee.axis.z(), 0.0, kTol) << leg;
    EXPECT_NEAR(knee.axis.dot(leg_direction), 0.0, kTol) << leg;
    EXPECT_NEAR(knee.axis.dot(hip.axis), 0.0, kTol) << leg;
    EXPECT_NEAR(std::abs(hip.point.y()), 0.05, kTol) << leg;
    EXPECT_NEAR(std::abs(knee.point.y()), 0.15, kTol) << leg;
    // Positive q: a knee lifts its leg; a hip swings a left leg back and a right leg forward.
    expect_near(motion_of(knee, knee.body.com), Vector3d::UnitZ());
    expect_near(motion_of(hip, knee.body.com), Vector3d(-side, 0.0, 0.0));
  }
}

TEST(Examples, DoublePendulumModelIsTheTextbookOne) {
  const ResolvedModel model = mbgen::load_model_file(example_file("models/double_pendulum.json"));
  const ResolvedModel textbook = mbgen::testing::double_pendulum(1.0, 1.0, 1.0, 1.0);
  EXPECT_TRUE(model.modules.empty());
  ASSERT_EQ(model.nv(), textbook.nv());
  EXPECT_EQ(model.gravity, textbook.gravity);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto &a = model.joints[k], &b = textbook.joints[k];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.parent, b.parent);
    EXPECT_EQ(a.axis, b.axis);
    EXPECT_EQ(a.point, b.point);
    EXPECT_EQ(a.body.mass, b.body.mass);
    EXPECT_EQ(a.body.com, b.body.com);
    EXPECT_EQ(a.body.inertia, b.body.inertia);
    EXPECT_FALSE(a.limits.has_value());
  }
  // A positive q swings the rods towards -x.
  expect_near(motion_of(model.joints[0], model.joints[0].body.com), -Vector3d::UnitX());
}

// ---------------------------------------------------------------------------------------------
// Writing the resolved model.

void expect_same(const ResolvedModel& a, const ResolvedModel& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.gravity, b.gravity);
  ASSERT_EQ(a.nv(), b.nv());
  for (std::size_t k = 0; k < a.joints.size(); ++k) {
    const auto &x = a.joints[k], &y = b.joints[k];
    EXPECT_EQ(x.index, y.index);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.type, y.type);
    EXPECT_EQ(x.axis, y.axis) << k;
    EXPECT_EQ(x.point, y.point) << k;
    EXPECT_EQ(x.limits, y.limits);
    EXPECT_EQ(x.mechanical_limits, y.mechanical_limits);
    EXPECT_EQ(x.effort, y.effort);
    EXPECT_EQ(x.body.mass, y.body.mass);
    EXPECT_EQ(x.body.com, y.body.com) << k;
    EXPECT_EQ(x.body.inertia, y.body.inertia) << k;
  }
}

TEST(ModelJson, ToJsonRoundTripsTheExamplesExactly) {
  for (const char* name : {"topologies/pendulum2.json", "topologies/snake5.json",
                           "topologies/quadruped.json", "models/double_pendulum.json"}) {
    SCOPED_TRACE(name);
    const ResolvedModel model = mbgen::load_model_file(example_file(name));
    expect_same(mbgen::load_model_text(mbgen::to_json(model).dump(2), "out.json"), model);
  }
}

TEST(ModelJson, ToJsonRoundTripsRandomTreesExactly) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    mbgen::testing::RandomTreeOptions options;
    options.dof = 1 + static_cast<int>(seed % 9);
    ResolvedModel model = mbgen::testing::random_tree(seed, options);
    model.name = "random";
    if (seed % 2 == 0) {
      model.joints[0].limits = std::array<double, 2>{-0.1 * seed, 0.3};
      model.joints[0].mechanical_limits = std::array<double, 2>{-10.0, 10.0};
      model.joints[0].effort = 0.7 * seed;
    }
    SCOPED_TRACE(seed);
    expect_same(mbgen::load_model_text(mbgen::to_json(model).dump(), "out.json"), model);
  }
}

TEST(ModelJson, ToJsonWritesExactlyTheFieldsOfTheFormat) {
  ResolvedModel model = mbgen::testing::double_pendulum(1, 1, 1, 1);
  model.joints[1].limits = std::array<double, 2>{-1.0, 1.0};
  const json out = mbgen::to_json(model);
  auto keys = [](const json& object) {
    std::set<std::string> k;
    for (auto it = object.begin(); it != object.end(); ++it) k.insert(it.key());
    return k;
  };
  EXPECT_EQ(keys(out), (std::set<std::string>{"name", "gravity", "base", "joints"}));
  EXPECT_EQ(out.at("base"), json({{"floating", false}}));
  EXPECT_EQ(out.at("gravity"), json({0.0, 0.0, -9.81}));
  const std::set<std::string> core = {"index", "name", "parent", "type", "axis", "point", "body"};
  EXPECT_EQ(keys(out.at("joints")[0]), core);   // no limits: none written
  std::set<std::string> with_limits = core;
  with_limits.insert("limits");
  EXPECT_EQ(keys(out.at("joints")[1]), with_limits);
  EXPECT_EQ(keys(out.at("joints")[1].at("body")),
            (std::set<std::string>{"mass", "com", "inertia"}));
  EXPECT_EQ(out.at("joints")[1].at("parent"), 0);
  EXPECT_EQ(out.at("joints")[1].at("type"), "revolute");
  EXPECT_EQ(out.at("joints")[1].at("point"), json({0.0, 0.0, -1.0}));
  EXPECT_EQ(out.at("joints")[1].at("limits"), json({-1.0, 1.0}));
  // A built-in module carries the mbgen extensions.
  const json snake_out = mbgen::to_json(load(snake(1)));
  EXPECT_EQ(snake_out.at("joints")[0].at("effort"), 1.5);
  EXPECT_TRUE(snake_out.at("joints")[0].contains("mechanical_limits"));
  EXPECT_EQ(std::string(mbgen::to_string(JointType::Prismatic)), "prismatic");
}

// ---------------------------------------------------------------------------------------------
// Robustness: whatever the input, the reader answers with a model or an InputError.

/// Every value's JSON pointer in `doc`.
void collect_pointers(const json& doc, const json::json_pointer& at,
                      std::vector<json::json_pointer>& out) {
  out.push_back(at);
  if (doc.is_object()) {
    for (auto it = doc.begin(); it != doc.end(); ++it)
      collect_pointers(it.value(), at / it.key(), out);
  } else if (doc.is_array()) {
    for (std::size_t i = 0; i < doc.size(); ++i) collect_pointers(doc[i], at / i, out);
  }
}

/// Succeeds if loading gives a model, or an InputError whose messages are single lines that
/// start with the label and report no internal error.
::testing::AssertionResult answers_cleanly(const std::function<void()>& load_it,
                                           const std::string& label) {
  try {
    load_it();
  } catch (const InputError& e) {
    if (e.messages().empty()) return ::testing::AssertionFailure() << "no messages";
    for (const std::string& m : e.messages()) {
      if (m.rfind(label + ": ", 0) != 0 || m.find('\n') != std::string::npos ||
          m.find("internal error") != std::string::npos)
        return ::testing::AssertionFailure() << "bad message: " << m;
    }
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw " << e.what();
  } catch (...) {
    return ::testing::AssertionFailure() << "threw a non-exception";
  }
  return ::testing::AssertionSuccess();
}

TEST(Robustness, MutatedDocumentsGiveAModelOrAnInputError) {
  std::mt19937 rng(20240607);
  std::vector<json> seeds;
  for (const char* name : {"topologies/pendulum2.json", "topologies/quadruped.json",
                           "models/double_pendulum.json"}) {
    std::ifstream in(example_file(name));
    seeds.push_back(json::parse(in));
  }
  {
    std::ifstream in(data_file("good/custom_types.json"));
    seeds.push_back(json::parse(in));
  }
  const std::vector<json> replacements = {
      nullptr, "x", "front", "m0", -1, 0, 1, 90, 45.5, 1e300, -1e-300, true, json::array(),
      json::object(), json({0, 0, 0}), json({1, 2}), json({{"box", {0.1, 0.1, 0.1}}}),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()};
  for (int trial = 0; trial < 3000; ++trial) {
    json doc = seeds[static_cast<std::size_t>(trial) % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      std::vector<json::json_pointer> pointers;
      collect_pointers(doc, json::json_pointer(), pointers);
      const auto& at = pointers[rng() % pointers.size()];
      if (rng() % 4 == 0 && !at.empty()) {
        // Delete the value.
        json& parent = doc[at.parent_pointer()];
        if (parent.is_object())
          parent.erase(at.back());
        else if (parent.is_array() && !parent.empty())
          parent.erase(parent.begin() + static_cast<long>(rng() % parent.size()));
      } else {
        doc[at] = replacements[rng() % replacements.size()];
      }
    }
    ASSERT_TRUE(answers_cleanly([&] { mbgen::resolve_topology(doc, "m.json"); }, "m.json"))
        << doc.dump();
    ASSERT_TRUE(answers_cleanly([&] { mbgen::parse_resolved_model(doc, "m.json"); }, "m.json"))
        << doc.dump();
  }
}

TEST(Robustness, CorruptedTextGivesAModelOrAnInputError) {
  std::ifstream in(example_file("topologies/quadruped.json"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  // Every prefix: truncated files.
  for (std::size_t n = 0; n < text.size(); n += 7) {
    ASSERT_TRUE(answers_cleanly([&] { mbgen::load_model_text(text.substr(0, n), "c.json"); },
                                "c.json"))
        << n;
  }
  // Random byte edits, including bytes that are not UTF-8 and control characters.
  std::mt19937 rng(7);
  const std::string alphabet = "{}[]:,\"0123456789.eE+-nulltruefalse \n\t\\\x01\xff";
  for (int trial = 0; trial < 2000; ++trial) {
    std::string t = text;
    for (int e = 0; e < 3; ++e) t[rng() % t.size()] = alphabet[rng() % alphabet.size()];
    ASSERT_TRUE(answers_cleanly([&] { mbgen::load_model_text(t, "c.json"); }, "c.json")) << t;
  }
}

}  // namespace
