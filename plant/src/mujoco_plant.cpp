// MuJoCo as the simulator's plant (mujoco_plant.hpp, docs/plant.md).
#include "mbgen/plant/mujoco_plant.hpp"

#include "mbgen/export/mjcf.hpp"
#include "mbgen/plant/joint_limits.hpp"
#include "mbgen/simulation/trajectory.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace mbgen::plant {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFallTilt = 60.0 * kPi / 180.0;

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{:.17g}", v);
}

mjtIntegrator mujoco_integrator(Integrator integrator) {
  switch (integrator) {
    case Integrator::Euler: return mjINT_EULER;
    case Integrator::Rk4: return mjINT_RK4;
    case Integrator::Implicit: return mjINT_IMPLICIT;
  }
  return mjINT_RK4;
}

OrganismNames organism_names(const ResolvedModel& model, const exporter::ExportLayout& layout) {
  OrganismNames names;
  names.joints = layout.joint_names;
  if (layout.floating) names.base_body = layout.bodies[0].name;
  for (std::size_t i = 0; i < model.modules.size(); ++i) {
    if (model.modules[i].parent.empty() && model.modules[i].size.minCoeff() > 0.0)
      names.base_geom = layout.module_names[i];
  }
  if (layout.replaced_joint >= 0) {
    const Eigen::Vector3d& a = model.joints[static_cast<std::size_t>(layout.replaced_joint)].axis;
    for (int k = 0; k < 3; ++k) names.replaced_axis[k] = a(k);
  }
  return names;
}

}  // namespace

const char* to_string(Integrator integrator) {
  switch (integrator) {
    case Integrator::Euler: return "euler";
    case Integrator::Rk4: return "rk4";
    case Integrator::Implicit: return "implicit";
  }
  return "?";
}

double BaseTrack::distance() const {
  // In the ground plane: the path's x, y (the ground's normal is z for every example; the
  // samples are world x, y).
  return std::hypot(end.x() - start.x(), end.y() - start.y());
}

MujocoPlant::MujocoPlant(const ResolvedModel& model, const MujocoPlantOptions& options)
    : options_(options), layout_(exporter::export_layout(model, options.model)),
      mjcf_(exporter::mjcf_text(model, options.model)) {
  std::string error;
  mjModel* m = load_mujoco_text(mjcf_, "organism.xml", error);
  if (!m) throw std::runtime_error(error);
  if (!organism_.init(m, organism_names(model, layout_), error)) throw std::runtime_error(error);
  for (const std::string& name : layout_.module_names) {
    const int g = mj_name2id(m, mjOBJ_GEOM, name.c_str());
    if (g >= 0) module_geoms_.push_back(g);
  }
}

Eigen::Vector3d MujocoPlant::up() const {
  const Eigen::Vector3d g(organism_.model()->opt.gravity[0], organism_.model()->opt.gravity[1],
                          organism_.model()->opt.gravity[2]);
  return g.norm() > 0.0 ? Eigen::Vector3d(-g.normalized()) : Eigen::Vector3d::UnitZ();
}

void MujocoPlant::read(Eigen::VectorXd& q, Eigen::VectorXd& qd) const {
  organism_.read(q.data(), qd.data());
  if (!organism_.finite()) {
    q.setConstant(std::nan(""));   // the simulator stops a run whose plant is not finite
    qd.setConstant(std::nan(""));
  }
}

void MujocoPlant::start(const sim::detail::Setup& setup, const sim::Scenario& scenario,
                        Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  mjModel* m = const_cast<mjModel*>(organism_.model());
  m->opt.timestep = scenario.dt;
  m->opt.integrator = mujoco_integrator(options_.integrator);
  substeps_ = setup.substeps;
  duration_ = scenario.duration;
  control_dt_ = scenario.control_dt;
  cycles_ = 0.0;
  if (scenario.trajectory) {
    if (const auto table = scenario.trajectory->table()) {
      double omega = 0.0;
      for (double w : table->omega) omega = std::max(omega, std::abs(w));
      cycles_ = duration_ * omega / (2.0 * kPi);
    }
  }
  organism_.set_limits(setup.lower.data(), setup.upper.data(), setup.effort.data());
  // Inside the limits to begin with, as the numeric plant starts.
  plant::apply_joint_limits(setup.n, setup.lower.data(), setup.upper.data(), q.data(), qd.data());
  organism_.reset(q.data(), qd.data());
  read(q, qd);
  base_ = BaseTrack();
  snapshots_.clear();
  samples_seen_ = 0;
}

void MujocoPlant::advance(const double* tau, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  for (long s = 0; s < substeps_ && organism_.finite(); ++s) organism_.step(tau);
  read(q, qd);
}

void MujocoPlant::displace(int joint, double delta, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  organism_.displace(joint, delta);
  read(q, qd);
}

Snapshot MujocoPlant::snapshot(double t) const {
  Snapshot s;
  s.t = t;
  const mjModel* m = organism_.model();
  const mjData* d = organism_.data();
  for (int g : module_geoms_) {
    s.centre.emplace_back(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = d->geom_xmat[9 * g + 3 * r + c];
    s.axes.push_back(R);
    s.size.push_back(2.0 * Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1],
                                           m->geom_size[3 * g + 2]));
  }
  return s;
}

void MujocoPlant::sample(double t) {
  if (!organism_.finite()) return;
  double p[3];
  organism_.base_position(p);
  const Eigen::Vector3d position(p[0], p[1], p[2]);
  const double height = organism_.height(p), tilt = organism_.base_tilt();
  if (samples_seen_ == 0) base_.start = position;
  base_.end = position;
  base_.min_height = std::min(base_.min_height, height);
  base_.max_height = std::max(base_.max_height, height);
  base_.min_tilt = std::min(base_.min_tilt, tilt);
  base_.max_tilt = std::max(base_.max_tilt, tilt);
  if (tilt > kFallTilt || organism_.base_top_on_ground()) base_.fell = true;
  const double eps = 1e-9 * control_dt_;
  const double next_path = static_cast<double>(base_.path.size()) * options_.path_interval;
  if (t >= next_path - eps || t >= duration_ - eps) base_.path.emplace_back(t, p[0], p[1]);
  const int wanted = std::max(2, options_.snapshots);
  const double next_snapshot =
      duration_ * static_cast<double>(snapshots_.size()) / static_cast<double>(wanted - 1);
  if (static_cast<int>(snapshots_.size()) < wanted && t >= next_snapshot - eps)
    snapshots_.push_back(snapshot(t));
  ++samples_seen_;
}

std::string MujocoPlant::json_members() const {
  std::string path = "[";
  for (std::size_t k = 0; k < base_.path.size(); ++k) {
    const Eigen::Vector3d& s = base_.path[k];
    path += fmt::format("{}[{}, {}, {}]", k ? ", " : "", number(s(0)), number(s(1)), number(s(2)));
  }
  path += "]";
  std::string out;
  out += ",\n  \"plant\": \"mujoco\"";
  out += fmt::format(",\n  \"integrator\": \"{}\"", to_string(options_.integrator));
  out += fmt::format(",\n  \"floating_base\": {}", options_.model.floating_base ? "true" : "false");
  out += fmt::format(",\n  \"ground\": {}", options_.model.ground ? "true" : "false");
  out += fmt::format(",\n  \"friction\": {}", number(options_.model.friction));
  out += fmt::format(",\n  \"wheels\": {}", options_.model.wheels ? "true" : "false");
  out += ",\n  \"base_xy\": " + path;
  out += fmt::format(",\n  \"distance\": {}", number(base_.distance()));
  if (cycles_ > 0.0)
    out += fmt::format(",\n  \"distance_per_cycle\": {}", number(base_.distance() / cycles_));
  out += fmt::format(",\n  \"base_height\": {{ \"min\": {}, \"max\": {} }}",
                     number(base_.min_height), number(base_.max_height));
  out += fmt::format(",\n  \"base_tilt\": {{ \"min\": {}, \"max\": {} }}", number(base_.min_tilt),
                     number(base_.max_tilt));
  out += fmt::format(",\n  \"fell\": {}", base_.fell ? "true" : "false");
  return out;
}

std::string MujocoPlant::summary() const {
  std::string out = fmt::format(
      "\n  plant: MuJoCo ({} at the plant step), {} base, {}{}\n", to_string(options_.integrator),
      options_.model.floating_base ? "floating" : "fixed",
      options_.model.ground ? fmt::format("on the ground (friction {})", options_.model.friction)
                            : std::string("no ground"),
      options_.model.wheels ? ", passive wheels" : "");
  out += fmt::format("  base: travelled {:.4f} m", base_.distance());
  if (cycles_ > 0.0)
    out += fmt::format(" ({:.4f} m per cycle over {:.3g} cycles)", base_.distance() / cycles_, cycles_);
  out += fmt::format(", height {:.4f} .. {:.4f} m, tilt {:.2f} .. {:.2f} deg{}\n",
                     base_.min_height, base_.max_height, base_.min_tilt * 180.0 / kPi,
                     base_.max_tilt * 180.0 / kPi, base_.fell ? ", FELL" : "");
  return out;
}

namespace {

class HeldJoint : public sim::Trajectory {
 public:
  HeldJoint(std::shared_ptr<const sim::Trajectory> base, int joint)
      : base_(std::move(base)), joint_(joint) {
    const int n = base_->dof();
    std::vector<double> q(static_cast<std::size_t>(3 * n));
    base_->evaluate(0.0, q.data(), q.data() + n, q.data() + 2 * n);
    start_ = q[static_cast<std::size_t>(joint)];
  }
  std::string name() const override { return base_->name(); }
  int dof() const override { return base_->dof(); }
  void evaluate(double t, double* q, double* qd, double* qdd) const override {
    base_->evaluate(t, q, qd, qdd);
    q[joint_] = start_;
    qd[joint_] = qdd[joint_] = 0.0;
  }
  Eigen::VectorXd operating_point() const override {
    Eigen::VectorXd q_s = base_->operating_point();
    q_s(joint_) = start_;
    return q_s;
  }
  void initial_state(Eigen::VectorXd& q, Eigen::VectorXd& qd) const override {
    base_->initial_state(q, qd);
    qd(joint_) = 0.0;
  }
  std::optional<sim::TrajectoryTable> table() const override {
    std::optional<sim::TrajectoryTable> t = base_->table();
    if (!t || t->t_step != 0.0) return std::nullopt;
    const auto j = static_cast<std::size_t>(joint_);
    t->amplitude[j] = 0.0;
    t->step[j] = start_;
    return t;
  }

 private:
  std::shared_ptr<const sim::Trajectory> base_;
  int joint_;
  double start_ = 0.0;
};

}  // namespace

std::shared_ptr<sim::Trajectory> hold_joint(std::shared_ptr<const sim::Trajectory> trajectory,
                                            int joint) {
  return std::make_shared<HeldJoint>(std::move(trajectory), joint);
}

}  // namespace mbgen::plant
