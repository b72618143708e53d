// The organism in MuJoCo (mujoco_organism.hpp, docs/plant.md).
#include "mujoco_organism.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace mbgen {
namespace plant {

namespace {

const double kPi = 3.14159265358979323846;

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The lowest point of a geom along `up` (boxes, cylinders, spheres and capsules; a plane has
// none and gives +HUGE_VAL).
double geom_lowest(const mjModel* m, const mjData* d, int g, const double* up) {
  const double* p = d->geom_xpos + 3 * g;
  const double* R = d->geom_xmat + 9 * g;   // row-major: column k is the geom's axis k
  const double* s = m->geom_size + 3 * g;
  double along[3];   // |up . axis k|
  for (int k = 0; k < 3; ++k)
    along[k] = std::fabs(up[0] * R[k] + up[1] * R[3 + k] + up[2] * R[6 + k]);
  const double centre = dot3(p, up);
  switch (m->geom_type[g]) {
    case mjGEOM_BOX: return centre - (s[0] * along[0] + s[1] * along[1] + s[2] * along[2]);
    case mjGEOM_SPHERE: return centre - s[0];
    case mjGEOM_CAPSULE: return centre - s[0] - s[1] * along[2];
    case mjGEOM_CYLINDER: {
      const double across = std::sqrt(std::fmax(0.0, 1.0 - along[2] * along[2]));
      return centre - s[0] * across - s[1] * along[2];
    }
    default: return HUGE_VAL;
  }
}

// MuJoCo prints its warnings on standard output, where the simulator's JSON goes: send them to
// standard error instead.
void warn_on_stderr(const char* message) { std::fprintf(stderr, "MuJoCo: %s\n", message); }

}  // namespace

mjModel* load_mujoco_text(const std::string& text, const std::string& file_name,
                          std::string& error) {
  mju_user_warning = warn_on_stderr;
  mjVFS* vfs = new mjVFS;   // about 2 MB of fixed tables: not for the stack
  mj_defaultVFS(vfs);
  mjModel* model = nullptr;
  char message[1000] = "";
  if (mj_makeEmptyFileVFS(vfs, file_name.c_str(), static_cast<int>(text.size())) != 0) {
    error = "cannot hold " + file_name + " in MuJoCo's virtual file system";
  } else {
    const int f = mj_findFileVFS(vfs, file_name.c_str());
    std::memcpy(vfs->filedata[f], text.data(), text.size());
    model = mj_loadXML(file_name.c_str(), vfs, message, sizeof message);
    if (!model) error = file_name + ": MuJoCo refuses it: " + message;
  }
  mj_deleteVFS(vfs);
  delete vfs;
  return model;
}

MujocoOrganism::~MujocoOrganism() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

bool MujocoOrganism::init(mjModel* model, const OrganismNames& names, std::string& error) {
  m_ = model;
  d_ = mj_makeData(m_);
  const int n = static_cast<int>(names.joints.size());
  joint_.assign(n, -1);
  qpos_adr_.assign(n, -1);
  dof_adr_.assign(n, -1);
  actuator_.assign(n, -1);
  mechanical_.assign(2 * n, HUGE_VAL);
  for (int i = 0; i < n; ++i) mechanical_[2 * i] = -HUGE_VAL;
  for (int i = 0; i < n; ++i) {
    if (names.joints[i].empty()) {
      replaced_ = i;
      continue;
    }
    const int j = mj_name2id(m_, mjOBJ_JOINT, names.joints[i].c_str());
    if (j < 0) {
      error = "the model has no joint \"" + names.joints[i] + "\"";
      return false;
    }
    joint_[i] = j;
    if (m_->jnt_limited[j]) {
      mechanical_[2 * i] = m_->jnt_range[2 * j];
      mechanical_[2 * i + 1] = m_->jnt_range[2 * j + 1];
    }
    qpos_adr_[i] = m_->jnt_qposadr[j];
    dof_adr_[i] = m_->jnt_dofadr[j];
    for (int a = 0; a < m_->nu; ++a)
      if (m_->actuator_trntype[a] == mjTRN_JOINT && m_->actuator_trnid[2 * a] == j)
        actuator_[i] = a;
  }
  base_body_ = names.base_body.empty() ? 0 : mj_name2id(m_, mjOBJ_BODY, names.base_body.c_str());
  for (int j = 0; j < m_->njnt && names.base_body.empty(); ++j)
    if (m_->jnt_type[j] == mjJNT_FREE) base_body_ = m_->jnt_bodyid[j];   // the free body
  base_geom_ = names.base_geom.empty() ? -1 : mj_name2id(m_, mjOBJ_GEOM, names.base_geom.c_str());
  if (base_body_ < 0 || (!names.base_geom.empty() && base_geom_ < 0)) {
    error = "the model has no base body \"" + names.base_body + "\" or geom \"" +
            names.base_geom + "\"";
    return false;
  }
  for (int j = 0; j < m_->njnt; ++j) {
    if (m_->jnt_type[j] == mjJNT_FREE && m_->jnt_bodyid[j] == base_body_) {
      free_qpos_ = m_->jnt_qposadr[j];
      free_dof_ = m_->jnt_dofadr[j];
    }
  }
  const double g = mju_norm3(m_->opt.gravity);
  for (int k = 0; k < 3; ++k) {
    up_[k] = g > 0.0 ? -m_->opt.gravity[k] / g : (k == 2 ? 1.0 : 0.0);
    axis_[k] = names.replaced_axis[k];
  }
  mj_resetData(m_, d_);
  mj_kinematics(m_, d_);
  double p[3], R[9];
  base_frame(p, R);
  for (int k = 0; k < 3; ++k) home_up_[k] = R[3 * k + 2];
  return true;
}

void MujocoOrganism::set_limits(const double* lower, const double* upper, const double* effort) {
  for (int i = 0; i < dof(); ++i) {
    const int a = actuator_[i];
    if (a >= 0) {
      m_->actuator_ctrllimited[a] = std::isfinite(effort[i]) ? 1 : 0;
      m_->actuator_ctrlrange[2 * a] = std::isfinite(effort[i]) ? -effort[i] : -mjMAXVAL;
      m_->actuator_ctrlrange[2 * a + 1] = std::isfinite(effort[i]) ? effort[i] : mjMAXVAL;
    }
    if (joint_[i] < 0) continue;
    // A side without a software limit keeps the model's range: the mechanical stop.
    const double lo = std::isfinite(lower[i]) ? lower[i] : mechanical_[2 * i];
    const double hi = std::isfinite(upper[i]) ? upper[i] : mechanical_[2 * i + 1];
    const int j = joint_[i];
    m_->jnt_limited[j] = std::isfinite(lo) || std::isfinite(hi) ? 1 : 0;
    m_->jnt_range[2 * j] = std::isfinite(lo) ? lo : -mjMAXVAL;
    m_->jnt_range[2 * j + 1] = std::isfinite(hi) ? hi : mjMAXVAL;
  }
}

void MujocoOrganism::reset(const double* q, const double* qd) {
  mj_resetData(m_, d_);
  for (int i = 0; i < dof(); ++i) {
    if (qpos_adr_[i] >= 0) {
      d_->qpos[qpos_adr_[i]] = q[i];
      d_->qvel[dof_adr_[i]] = qd[i];
    } else if (free_qpos_ >= 0) {
      // The replaced joint turns the free base about its axis through the body's origin.
      mju_axisAngle2Quat(d_->qpos + free_qpos_ + 3, axis_, q[i]);
      // The axis is the same in the body's frame and the world's: the turn is about it.
      for (int k = 0; k < 3; ++k) d_->qvel[free_dof_ + 3 + k] = axis_[k] * qd[i];
      replaced_angle_ = q[i];
    }
  }
  if (free_qpos_ >= 0) lift_to_ground();
  mj_forward(m_, d_);
}

void MujocoOrganism::lift_to_ground() {
  mj_kinematics(m_, d_);
  double lowest = HUGE_VAL;
  for (int g = 0; g < m_->ngeom; ++g) {
    if (m_->geom_bodyid[g] == 0) continue;   // the ground and anything else fixed to the world
    const double h = geom_lowest(m_, d_, g, up_);
    if (h < lowest) lowest = h;
  }
  if (!(lowest < HUGE_VAL)) return;
  for (int k = 0; k < 3; ++k) d_->qpos[free_qpos_ + k] -= lowest * up_[k];
}

void MujocoOrganism::step(const double* tau) {
  for (int i = 0; i < dof(); ++i)
    if (actuator_[i] >= 0) d_->ctrl[actuator_[i]] = tau[i];
  mj_step(m_, d_);
}

void MujocoOrganism::read(double* q, double* qd) const {
  for (int i = 0; i < dof(); ++i) {
    if (qpos_adr_[i] >= 0) {
      q[i] = d_->qpos[qpos_adr_[i]];
      qd[i] = d_->qvel[dof_adr_[i]];
      continue;
    }
    if (free_qpos_ < 0) {
      q[i] = qd[i] = 0.0;
      continue;
    }
    // The twist of the base's rotation about the replaced joint's axis, unwrapped.
    const double* quat = d_->qpos + free_qpos_ + 3;
    const double twist = 2.0 * std::atan2(dot3(quat + 1, axis_), quat[0]);
    double angle = twist;
    while (angle - replaced_angle_ > kPi) angle -= 2.0 * kPi;
    while (angle - replaced_angle_ < -kPi) angle += 2.0 * kPi;
    replaced_angle_ = angle;
    double omega[3];   // the free joint's angular velocity is in the body's frame
    mju_rotVecQuat(omega, d_->qvel + free_dof_ + 3, quat);
    q[i] = angle;
    qd[i] = dot3(omega, axis_);
  }
}

void MujocoOrganism::displace(int i, double delta) {
  if (qpos_adr_[i] >= 0) {
    d_->qpos[qpos_adr_[i]] += delta;
  } else if (free_qpos_ >= 0) {
    double turn[4], turned[4];
    mju_axisAngle2Quat(turn, axis_, delta);
    mju_mulQuat(turned, turn, d_->qpos + free_qpos_ + 3);
    for (int k = 0; k < 4; ++k) d_->qpos[free_qpos_ + 3 + k] = turned[k];
  }
  mj_forward(m_, d_);
}

bool MujocoOrganism::finite() const {
  // MuJoCo resets the state when it meets a bad number and warns: such a run has diverged.
  const int bad[] = {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_BADCTRL};
  for (int w : bad)
    if (d_->warning[w].number > 0) return false;
  for (int k = 0; k < m_->nq; ++k)
    if (!std::isfinite(d_->qpos[k])) return false;
  for (int k = 0; k < m_->nv; ++k)
    if (!std::isfinite(d_->qvel[k])) return false;
  return true;
}

void MujocoOrganism::base_frame(double p[3], double R[9]) const {
  const double* pos = base_geom_ >= 0 ? d_->geom_xpos + 3 * base_geom_ : d_->xpos + 3 * base_body_;
  const double* mat = base_geom_ >= 0 ? d_->geom_xmat + 9 * base_geom_ : d_->xmat + 9 * base_body_;
  for (int k = 0; k < 3; ++k) p[k] = pos[k];
  for (int k = 0; k < 9; ++k) R[k] = mat[k];
}

void MujocoOrganism::base_position(double p[3]) const {
  double R[9];
  base_frame(p, R);
}

double MujocoOrganism::base_tilt() const {
  double p[3], R[9];
  base_frame(p, R);
  const double z[3] = {R[2], R[5], R[8]};
  return std::acos(std::fmax(-1.0, std::fmin(1.0, dot3(z, home_up_))));
}

bool MujocoOrganism::base_top_on_ground() const {
  if (base_geom_ < 0 || m_->geom_type[base_geom_] != mjGEOM_BOX) return false;
  double p[3], R[9];
  base_frame(p, R);
  const double* s = m_->geom_size + 3 * base_geom_;
  double lowest = HUGE_VAL;
  for (int corner = 0; corner < 4; ++corner) {
    const double local[3] = {(corner & 1) ? s[0] : -s[0], (corner & 2) ? s[1] : -s[1], s[2]};
    double world[3];
    for (int r = 0; r < 3; ++r)
      world[r] = p[r] + R[3 * r] * local[0] + R[3 * r + 1] * local[1] + R[3 * r + 2] * local[2];
    lowest = std::fmin(lowest, height(world));
  }
  return lowest < 1e-3;
}

double MujocoOrganism::height(const double p[3]) const { return dot3(p, up_); }

}  // namespace plant
}  // namespace mbgen
