// MuJoCo 2.2.2 (Debian's libmujoco-dev) as a benchmark engine: the model is the MJCF that
// `mbgen export` writes (mbgen/export/mjcf.hpp), loaded through the plant's loader, and each
// function is the shortest chain of MuJoCo's pipeline stages that computes it (no collision,
// constraints, sensors or passive forces, which mj_forward would add):
//   M     mj_kinematics, mj_comPos, mj_crb (sparse qM), mj_fullM (dense, like the others)
//   b     mj_kinematics, mj_comPos, mj_comVel, mj_rne(flg_acc = 0)
//   ID    the same with mj_rne(flg_acc = 1) at qacc = q''
//   FD    M's stages, mj_factorM, b's stages, mj_solveM(tau - b)
// Inputs are copied into mjData in MuJoCo's dof order (the joints found by their export names)
// and the results stay in that order; the check before timing maps them back.
#pragma once

#include "mbgen/export/layout.hpp"
#include "mbgen/export/mjcf.hpp"
#include "mbgen/plant/mujoco_organism.hpp"

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace bench {

class MujocoEngine {
 public:
  explicit MujocoEngine(const mbgen::ResolvedModel& model) {
    std::string error;
    m_.reset(mbgen::plant::load_mujoco_text(mbgen::exporter::mjcf_text(model),
                                            model.name + ".xml", error));
    if (!m_) throw std::runtime_error(error);
    d_.reset(mj_makeData(m_.get()));
    const int n = model.nv();
    if (m_->nv != n || m_->nq != n)   // a fixed base: hinges and slides only, qpos = dof order
      throw std::runtime_error("the MuJoCo model has another number of degrees of freedom");
    const mbgen::exporter::ExportLayout layout = mbgen::exporter::export_layout(model, {});
    for (int i = 0; i < n; ++i) {
      const std::string& name = layout.joint_names[static_cast<std::size_t>(i)];
      const int j = mj_name2id(m_.get(), mjOBJ_JOINT, name.c_str());
      if (j < 0) throw std::runtime_error("no MuJoCo joint " + name);
      dof_.push_back(m_->jnt_dofadr[j]);
    }
    dense_.assign(static_cast<std::size_t>(n * n), 0.0);
    force_.assign(static_cast<std::size_t>(n), 0.0);
  }

  /// x (order of q) in MuJoCo's dof order.
  std::vector<double> to_mujoco(const std::vector<double>& x) const {
    std::vector<double> r(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) r[static_cast<std::size_t>(dof_[i])] = x[i];
    return r;
  }

  const double* mass_matrix(const double* q) {
    set(d_->qpos, q);
    position_stages();
    mj_fullM(m_.get(), dense_.data(), d_->qM);
    return dense_.data();
  }
  const double* bias(const double* q, const double* qd) {
    set(d_->qpos, q);
    set(d_->qvel, qd);
    mj_kinematics(m_.get(), d_.get());
    mj_comPos(m_.get(), d_.get());
    mj_comVel(m_.get(), d_.get());
    mj_rne(m_.get(), d_.get(), 0, d_->qfrc_bias);
    return d_->qfrc_bias;
  }
  const double* inverse_dynamics(const double* q, const double* qd, const double* qdd) {
    set(d_->qpos, q);
    set(d_->qvel, qd);
    set(d_->qacc, qdd);
    mj_kinematics(m_.get(), d_.get());
    mj_comPos(m_.get(), d_.get());
    mj_comVel(m_.get(), d_.get());
    mj_rne(m_.get(), d_.get(), 1, force_.data());
    return force_.data();
  }
  const double* forward_dynamics(const double* q, const double* qd, const double* tau) {
    set(d_->qpos, q);
    set(d_->qvel, qd);
    position_stages();
    mj_factorM(m_.get(), d_.get());
    mj_comVel(m_.get(), d_.get());
    mj_rne(m_.get(), d_.get(), 0, d_->qfrc_bias);
    for (int i = 0; i < m_->nv; ++i)
      force_[static_cast<std::size_t>(i)] = tau[i] - d_->qfrc_bias[i];
    mj_solveM(m_.get(), d_.get(), d_->qacc, force_.data(), 1);
    return d_->qacc;
  }

  /// M and b at (q, q') in the order of q, for the agreement check.
  Eigen::MatrixXd mass_matrix_in_q_order(const std::vector<double>& q) {
    const double* M = mass_matrix(to_mujoco(q).data());
    const int n = m_->nv;
    Eigen::MatrixXd r(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) r(a, b) = M[dof(a) * n + dof(b)];
    return r;
  }
  Eigen::VectorXd bias_in_q_order(const std::vector<double>& q, const std::vector<double>& qd) {
    const double* b = bias(to_mujoco(q).data(), to_mujoco(qd).data());
    Eigen::VectorXd r(m_->nv);
    for (int a = 0; a < m_->nv; ++a) r(a) = b[dof(a)];
    return r;
  }

 private:
  struct ModelDeleter {
    void operator()(mjModel* m) const { mj_deleteModel(m); }
  };
  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };

  int dof(int i) const { return dof_[static_cast<std::size_t>(i)]; }
  void set(mjtNum* to, const double* from) const {
    for (int i = 0; i < m_->nv; ++i) to[i] = from[i];
  }
  void position_stages() {
    mj_kinematics(m_.get(), d_.get());
    mj_comPos(m_.get(), d_.get());
    mj_crb(m_.get(), d_.get());
  }

  std::unique_ptr<mjModel, ModelDeleter> m_;
  std::unique_ptr<mjData, DataDeleter> d_;
  std::vector<int> dof_;   // per q index: its MuJoCo dof
  std::vector<double> dense_, force_;
};

}  // namespace bench
