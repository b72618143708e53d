// The MJCF and URDF exports against MuJoCo, an engine no one here wrote: it loads every export of
// the examples and of random trees, and with a fixed base and no ground its mass matrix and bias
// (qM, qfrc_bias) agree with mbgen's numeric runtime (what `mbgen eval` prints) to 1e-9 at random
// states. Floating bases, the ground and wheels load with the degrees of freedom they should add.
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/export/mjcf.hpp"
#include "mbgen/export/urdf.hpp"
#include "mbgen/plant/mujoco_organism.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/compare.hpp"
#include "support/examples.hpp"
#include "support/process.hpp"
#include "support/random_models.hpp"
#include "support/renamed.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <memory>
#include <random>
#include <string>
#include <vector>

namespace mbgen {
namespace {

using exporter::ExportOptions;
using testing::agree;

constexpr double kTol = 1e-9;

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

MjModelPtr load(const std::string& text, const std::string& file_name) {
  std::string error;
  MjModelPtr m(plant::load_mujoco_text(text, file_name, error));
  EXPECT_TRUE(m) << error << "\n" << text;
  return m;
}

struct Terms {
  Eigen::MatrixXd M;
  Eigen::VectorXd bias;
};

// MuJoCo's M and bias at (q, qd), in the order of q: joints found by their names.
Terms mujoco_terms(const mjModel* m, const ResolvedModel& model, const Eigen::VectorXd& q,
                   const Eigen::VectorXd& qd) {
  const int n = model.nv();
  MjDataPtr d(mj_makeData(m));
  std::vector<int> dof(static_cast<std::size_t>(n));
  const exporter::ExportLayout layout = exporter::export_layout(model, {});
  for (int i = 0; i < n; ++i) {
    const std::string& name = layout.joint_names[static_cast<std::size_t>(i)];
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    EXPECT_GE(j, 0) << "no joint " << name;
    if (j < 0) return {};
    d->qpos[m->jnt_qposadr[j]] = q(i);
    d->qvel[m->jnt_dofadr[j]] = qd(i);
    dof[static_cast<std::size_t>(i)] = m->jnt_dofadr[j];
  }
  mj_forward(m, d.get());
  std::vector<mjtNum> dense(static_cast<std::size_t>(m->nv * m->nv));
  mj_fullM(m, dense.data(), d->qM);
  Terms t{Eigen::MatrixXd(n, n), Eigen::VectorXd(n)};
  for (int r = 0; r < n; ++r) {
    const int dr = dof[static_cast<std::size_t>(r)];
    t.bias(r) = d->qfrc_bias[dr];
    for (int c = 0; c < n; ++c)
      t.M(r, c) = dense[static_cast<std::size_t>(dr * m->nv + dof[static_cast<std::size_t>(c)])];
  }
  return t;
}

// The fixed-base, groundless export agrees with the numeric runtime at `states` random states.
void expect_same_dynamics(const ResolvedModel& model, const mjModel* m, const std::string& label,
                          int states, std::uint32_t seed) {
  ASSERT_EQ(m->nv, model.nv()) << label;
  const NumericModel numeric(model);
  const int n = model.nv();
  std::mt19937 rng(seed);
  for (int s = 0; s < states; ++s) {
    const Eigen::VectorXd q = testing::random_vector(rng, n, 1.0);
    const Eigen::VectorXd qd = testing::random_vector(rng, n, 2.0);
    Eigen::MatrixXd M(n, n);
    Eigen::VectorXd bias(n);
    numeric.mass_matrix(q.data(), M.data());   // symmetric: row- or column-major alike
    numeric.bias(q.data(), qd.data(), bias.data());
    const Terms t = mujoco_terms(m, model, q, qd);
    ASSERT_EQ(t.M.rows(), n) << label;
    EXPECT_TRUE(agree(t.M, M, kTol)) << label << " M at state " << s;
    EXPECT_TRUE(agree(t.bias, bias, kTol)) << label << " bias at state " << s;
  }
}

std::vector<testing::NamedModel> random_models() {
  std::vector<testing::NamedModel> models;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    testing::RandomTreeOptions o;
    o.dof = 3 + static_cast<int>(seed % 9);
    o.chain = seed % 4 == 0;
    models.push_back({"random tree " + std::to_string(seed), testing::random_tree(seed, o)});
  }
  return models;
}

TEST(ExportMujocoTest, MjcfOfEveryExampleAgreesWithTheRuntime) {
  for (const auto& [label, model] : testing::example_models()) {
    const MjModelPtr m = load(exporter::mjcf_text(model), label + ".xml");
    ASSERT_TRUE(m) << label;
    EXPECT_EQ(m->nu, model.nv()) << label;
    EXPECT_EQ(m->njnt, model.nv()) << label;
    std::size_t boxes = 0;
    for (const ModuleInfo& module : model.modules) boxes += module.size.minCoeff() > 0.0 ? 1 : 0;
    EXPECT_EQ(static_cast<std::size_t>(m->ngeom), boxes) << label;
    expect_same_dynamics(model, m.get(), label + " (MJCF)", 20, 7);
  }
}

TEST(ExportMujocoTest, MjcfOfRandomTreesAgreesWithTheRuntime) {
  for (const auto& [label, model] : random_models()) {
    const MjModelPtr m = load(exporter::mjcf_text(model), "tree.xml");
    ASSERT_TRUE(m) << label;
    expect_same_dynamics(model, m.get(), label + " (MJCF)", 10, 11);
  }
}

TEST(ExportMujocoTest, UrdfOfExamplesAndRandomTreesAgreesWithTheRuntime) {
  auto models = testing::example_models();
  for (auto& named : random_models()) models.push_back(std::move(named));
  for (const auto& [label, model] : models) {
    const MjModelPtr m = load(exporter::urdf_text(model), "robot.urdf");
    ASSERT_TRUE(m) << label;
    expect_same_dynamics(model, m.get(), label + " (URDF)", 10, 13);
  }
}

TEST(ExportMujocoTest, HostileNamesLoadAndAreFoundByTheirExportNames) {
  const char* topology = R"({
    "name": "a<b>&\"c'",
    "base": { "module": "m\"0", "position": [0, 0, 0.05] },
    "modules": [
      { "id": "m\"0", "type": "backbone" },
      { "id": "<m1>&amp;", "type": "backbone", "parent": "m\"0", "parent_dock": "front" },
      { "id": "m~2", "type": "scout", "parent": "<m1>&amp;", "parent_dock": "front" },
      { "id": "m_2", "type": "scout", "parent": "m~2", "parent_dock": "front" }
    ]
  })";
  // The readers refuse the tab; a model built in code may carry it.
  const ResolvedModel model = testing::with_module_renamed(
      load_model_text(topology, "hostile.json"), "m~2", "m\t2");
  for (const std::string file : {"hostile.xml", "hostile.urdf"}) {
    const std::string text = file == "hostile.xml" ? exporter::mjcf_text(model)
                                                   : exporter::urdf_text(model);
    const MjModelPtr m = load(text, file);
    ASSERT_TRUE(m) << file;
    expect_same_dynamics(model, m.get(), file, 3, 17);
  }
}

// MuJoCo's geom poses at the home pose are the modules' poses of the resolved model: the
// dynamics tests above cannot see a misplaced organism (M and bias do not change when the
// whole tree moves), this does. Floating, the free body starts where the file puts the base.
TEST(ExportMujocoTest, BoxesSitWhereTheModulesAre) {
  for (const auto& [label, model] : testing::example_models()) {
    for (bool floating : {false, true}) {
      ExportOptions o;
      o.floating_base = floating;
      const exporter::ExportLayout layout = exporter::export_layout(model, o);
      const MjModelPtr m = load(exporter::mjcf_text(model, o), label + ".xml");
      ASSERT_TRUE(m) << label;
      MjDataPtr d(mj_makeData(m.get()));
      mj_kinematics(m.get(), d.get());
      for (std::size_t i = 0; i < model.modules.size(); ++i) {
        const int g = mj_name2id(m.get(), mjOBJ_GEOM, layout.module_names[i].c_str());
        ASSERT_GE(g, 0) << label << " " << layout.module_names[i];
        const Eigen::Map<const Eigen::Vector3d> centre(d->geom_xpos + 3 * g);
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
        EXPECT_TRUE(agree(centre, model.modules[i].pose.topRightCorner<3, 1>(), 1e-12))
            << label << " " << model.modules[i].id << (floating ? " floating" : " fixed");
        EXPECT_TRUE(agree(R, model.modules[i].pose.topLeftCorner<3, 3>(), 1e-12))
            << label << " " << model.modules[i].id << (floating ? " floating" : " fixed");
      }
    }
  }
}

TEST(ExportMujocoTest, MassOfEveryMassiveBodyIsKept) {
  // The compiler's bounds (1e-12) must not touch a real body: MuJoCo's body masses are the
  // model's, body by body, found by name.
  const ResolvedModel model = load_model_file(std::string(MBGEN_SOURCE_DIR) +
                                              "/examples/topologies/quadruped.json");
  const MjModelPtr m = load(exporter::mjcf_text(model), "quadruped.xml");
  ASSERT_TRUE(m);
  for (const ResolvedJoint& joint : model.joints) {
    const int b = mj_name2id(m.get(), mjOBJ_BODY, joint.name.c_str());
    ASSERT_GE(b, 0) << joint.name;
    EXPECT_DOUBLE_EQ(m->body_mass[b], joint.body.mass) << joint.name;
  }
}

TEST(ExportMujocoTest, FloatingBaseGroundAndWheelsLoadWithTheirDegreesOfFreedom) {
  for (const auto& [label, model] : testing::example_models()) {
    if (model.modules.empty()) continue;
    ExportOptions o;
    o.floating_base = true;
    o.ground = true;
    const exporter::ExportLayout layout = exporter::export_layout(model, o);
    const int hinges = model.nv() - (layout.replaced_joint >= 0 ? 1 : 0);
    const MjModelPtr floating = load(exporter::mjcf_text(model, o), label + ".xml");
    ASSERT_TRUE(floating) << label;
    EXPECT_EQ(floating->nv, hinges + 6) << label;
    EXPECT_EQ(floating->nq, hinges + 7) << label;
    EXPECT_EQ(floating->nu, hinges) << label;
    // The whole organism floats: its mass is every module's.
    double modules_mass = 0.0, body_mass = 0.0;
    for (const ModuleInfo& module : model.modules) modules_mass += module.mass;
    for (int b = 1; b < floating->nbody; ++b) body_mass += floating->body_mass[b];
    EXPECT_NEAR(body_mass, modules_mass, 1e-9) << label;

    o.wheels = true;
    const exporter::ExportLayout wheeled = exporter::export_layout(model, o);
    const MjModelPtr wheels = load(exporter::mjcf_text(model, o), label + ".xml");
    ASSERT_TRUE(wheels) << label;
    EXPECT_EQ(wheels->nv, hinges + 6 + static_cast<int>(wheeled.wheels.size())) << label;
    EXPECT_EQ(wheels->nu, hinges) << label;   // the wheels are passive
  }
}

TEST(ExportMujocoTest, SnakeOnTheGroundGetsAWheelPairUnderEveryModule) {
  const ResolvedModel snake = load_model_file(std::string(MBGEN_SOURCE_DIR) +
                                              "/examples/topologies/snake5.json");
  ExportOptions o;
  o.floating_base = o.ground = o.wheels = true;
  EXPECT_EQ(exporter::export_layout(snake, o).wheels.size(), 5u);
  // The double pendulum hangs in the air: nothing touches the ground.
  const ResolvedModel pendulum = load_model_file(std::string(MBGEN_SOURCE_DIR) +
                                                 "/examples/topologies/pendulum2.json");
  EXPECT_TRUE(exporter::export_layout(pendulum, o).wheels.empty());
}

TEST(ExportMujocoTest, AgreesWithWhatMbgenEvalPrints) {
  // The claim as a user would check it: `mbgen eval --json` against MuJoCo from `mbgen export`.
  const std::string path = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/quadruped.json";
  const testing::TempDir dir("export");
  const testing::RunResult exported =
      testing::run_program({MBGEN_EXE, "export", path, "--format", "mjcf", "-o",
                            (dir / "quadruped.xml").string()});
  ASSERT_EQ(exported.code, 0) << testing::describe(exported);
  const ResolvedModel model = load_model_file(path);
  std::mt19937 rng(5);
  const Eigen::VectorXd q = testing::random_vector(rng, model.nv(), 0.7);
  const Eigen::VectorXd qd = testing::random_vector(rng, model.nv(), 1.5);
  auto list = [](const Eigen::VectorXd& v) {
    std::string s;
    for (int i = 0; i < v.size(); ++i) s += (i ? "," : "") + fmt::format("{:.17g}", v(i));
    return s;
  };
  const testing::RunResult eval =
      testing::run_program({MBGEN_EXE, "eval", path, "--q", list(q), "--qd", list(qd)});
  ASSERT_EQ(eval.code, 0) << testing::describe(eval);
  const nlohmann::json printed = nlohmann::json::parse(eval.out);
  const MjModelPtr m = load(testing::read_text(dir / "quadruped.xml"), "quadruped.xml");
  ASSERT_TRUE(m);
  const Terms t = mujoco_terms(m.get(), model, q, qd);
  const int n = model.nv();
  Eigen::MatrixXd M(n, n);
  Eigen::VectorXd bias(n);
  for (int r = 0; r < n; ++r) {
    bias(r) = printed["bias"][static_cast<std::size_t>(r)].get<double>();
    for (int c = 0; c < n; ++c)
      M(r, c) = printed["M"][static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  }
  EXPECT_TRUE(agree(t.M, M, kTol));
  EXPECT_TRUE(agree(t.bias, bias, kTol));
}

}  // namespace
}  // namespace mbgen
