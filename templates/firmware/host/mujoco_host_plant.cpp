// The host build's MuJoCo plant (mujoco_host_plant.hpp).
#include "mujoco_host_plant.hpp"

#include "mbgen_config.hpp"
#include "mbgen_mujoco.hpp"
#include "mujoco_organism.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

// The folder's own path, where host/<prefix>.xml lies (host/mujoco.cmake defines it).
#ifndef MBGEN_FW_SOURCE_DIR
#define MBGEN_FW_SOURCE_DIR "."
#endif

namespace {

std::string g_mjcf_path = std::string(MBGEN_FW_SOURCE_DIR) + "/" + mbgen_mujoco::kDefaultMjcf;
mbgen::plant::MujocoOrganism g_organism;

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "%s\n", message.c_str());
  std::exit(1);
}

void read_joints(double* q, double* qd) {
  g_organism.read(q, qd);
}

}  // namespace

bool host_plant_option(const std::string& option, const std::string& value) {
  if (option != "--mjcf") return false;
  g_mjcf_path = value;
  return true;
}

void host_plant_start(double dt, double* q, double* qd) {
  std::ifstream in(g_mjcf_path.c_str(), std::ios::binary);
  if (!in) fail("cannot read " + g_mjcf_path);
  std::ostringstream text;
  text << in.rdbuf();
  const bool urdf = g_mjcf_path.size() > 5 &&
                    g_mjcf_path.compare(g_mjcf_path.size() - 5, 5, ".urdf") == 0;
  std::string error;
  mjModel* m = mbgen::plant::load_mujoco_text(text.str(), urdf ? "organism.urdf" : "organism.xml",
                                              error);
  if (!m) fail(g_mjcf_path + ": " + error);
  mbgen::plant::OrganismNames names;
  for (int i = 0; i < mbgen_config::kDof; ++i) names.joints.push_back(mbgen_mujoco::kJointNames[i]);
  // A joint the MJCF does not have is the one its free base replaced (mbgen export
  // --floating-base): the organism reads the base's turn about that joint's axis instead.
  for (int i = 0; i < mbgen_config::kDof; ++i) {
    if (mj_name2id(m, mjOBJ_JOINT, names.joints[static_cast<std::size_t>(i)].c_str()) >= 0)
      continue;
    names.joints[static_cast<std::size_t>(i)].clear();
    for (int k = 0; k < 3; ++k) names.replaced_axis[k] = mbgen_mujoco::kJointAxes[i][k];
  }
  names.base_geom = mbgen_mujoco::kBaseGeom;
  if (!g_organism.init(m, names, error)) fail(g_mjcf_path + ": " + error);
  m->opt.timestep = dt;
  g_organism.set_limits(mbgen_config::kLower, mbgen_config::kUpper, mbgen_config::kEffort);
  g_organism.reset(q, qd);
  read_joints(q, qd);
}

bool host_plant_advance(const double* tau, long substeps, double* q, double* qd) {
  for (long s = 0; s < substeps && g_organism.finite(); ++s) g_organism.step(tau);
  read_joints(q, qd);
  return g_organism.finite();
}

void host_plant_displace(int joint, double delta, double* q, double* qd) {
  g_organism.displace(joint, delta);
  read_joints(q, qd);
}
