// An organism in MuJoCo, seen through its joints (docs/plant.md): load an exported MJCF or URDF
// from text, set and read the joint state in the order of q, apply the joint torques, step, and
// watch the base. C++11 over MuJoCo's C API and the standard library only: mbgen's MuJoCo plant
// (mujoco_plant.hpp) and the firmware folder's host build (templates/firmware/host/) both
// compile this one file.
#ifndef MBGEN_PLANT_MUJOCO_ORGANISM_HPP
#define MBGEN_PLANT_MUJOCO_ORGANISM_HPP

#include <mujoco/mujoco.h>

#include <string>
#include <vector>

namespace mbgen {
namespace plant {

/// Compiles MJCF or URDF text through MuJoCo's virtual file system; `file_name` (ending in .xml
/// or .urdf) names it in MuJoCo's messages. Returns null and sets `error` on failure.
mjModel* load_mujoco_text(const std::string& text, const std::string& file_name,
                          std::string& error);

/// What ties the organism's joints to the model (the export's names, mbgen/export/layout.hpp).
struct OrganismNames {
  std::vector<std::string> joints;   // per q index; "" for the joint the free base replaced
  std::string base_body;             // the base body (free with a floating base); "": the
                                     // body of the free joint, else the world
  std::string base_geom;             // the base module's box ("" if none: the body's frame)
  double replaced_axis[3] = {0, 0, 1};   // world axis of the replaced joint, at q = 0
};

class MujocoOrganism {
 public:
  MujocoOrganism() {}
  ~MujocoOrganism();
  MujocoOrganism(const MujocoOrganism&) = delete;
  MujocoOrganism& operator=(const MujocoOrganism&) = delete;

  /// Takes ownership of `model`. Returns false and sets `error` when a name is not found.
  bool init(mjModel* model, const OrganismNames& names, std::string& error);

  int dof() const { return static_cast<int>(qpos_adr_.size()); }
  const mjModel* model() const { return m_; }
  mjData* data() const { return d_; }
  bool floating() const { return free_qpos_ >= 0; }

  /// Software limits (per q index, may be +-HUGE_VAL) as MuJoCo's joint limits, in place of
  /// the model's range (which stays where a side has no software limit: the mechanical stop):
  /// constraint forces, as a mechanical stop would push (docs/plant.md);
  /// and the effort limits as the motors' control ranges (HUGE_VAL: unlimited), so that the
  /// motors apply what the controller asked for, as on the numeric plant.
  void set_limits(const double* lower, const double* upper, const double* effort);
  /// The joints at q, qd, everything else at the model's home pose and at rest; a floating
  /// organism is then lifted (or lowered) until its lowest point touches the ground plane.
  void reset(const double* q, const double* qd);
  /// One MuJoCo step (the model's timestep) with the joint torques tau held.
  void step(const double* tau);
  void read(double* q, double* qd) const;
  /// Adds delta to a joint's position (a disturbance).
  void displace(int joint, double delta);
  /// False once the state is not finite or MuJoCo met a bad number (it then resets its state
  /// and warns, on standard error): the run has diverged.
  bool finite() const;

  /// The base module's centre (world), its tilt (rad) from its home orientation, and whether
  /// the top face of its box is within 1 mm of the ground.
  void base_position(double p[3]) const;
  double base_tilt() const;
  bool base_top_on_ground() const;
  /// Height along the ground's normal (against gravity) of a world point.
  double height(const double p[3]) const;

 private:
  void lift_to_ground();
  void base_frame(double p[3], double R[9]) const;

  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  // Per q index, -1 for the replaced joint: MuJoCo joint, its addresses, its motor.
  std::vector<int> joint_, qpos_adr_, dof_adr_, actuator_;
  std::vector<double> mechanical_;   // the model's range per q index (lower, upper), +-HUGE_VAL
  int free_qpos_ = -1, free_dof_ = -1;   // the free joint's addresses, -1 for a fixed base
  int base_body_ = 0, base_geom_ = -1;
  int replaced_ = -1;                    // q index of the replaced joint
  double axis_[3] = {0, 0, 1};
  double up_[3] = {0, 0, 1};
  double home_up_[3] = {0, 0, 1};        // the base's z axis at the home pose
  mutable double replaced_angle_ = 0.0;  // unwrapped, for continuity across half turns
};

}  // namespace plant
}  // namespace mbgen

#endif
