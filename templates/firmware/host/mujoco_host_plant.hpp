// The host build's other plant (cmake -DMBGEN_FW_PLANT=mujoco, host/mujoco.cmake): the firmware
// against MuJoCo, a physics engine no one here wrote, on the organism's MJCF. host/<prefix>.xml
// (fixed base, no ground: the RK4 plant's physics) unless --mjcf names another, such as
// host/<prefix>_ground.xml (floating base on the ground) or any `mbgen export`. The same
// MujocoOrganism (mujoco_organism.hpp) as `mbgen simulate --plant mujoco`.
#ifndef MBGEN_MUJOCO_HOST_PLANT_HPP
#define MBGEN_MUJOCO_HOST_PLANT_HPP

#include <string>

/// Takes the plant's own options (--mjcf FILE); false for any other option.
bool host_plant_option(const std::string& option, const std::string& value);
/// Loads the MJCF and starts it at the joints (q, qd) with the plant step dt; q, qd read back.
/// Exits with a message when MuJoCo refuses the file.
void host_plant_start(double dt, double* q, double* qd);
/// Holds tau for `substeps` plant steps; q, qd: the joints after them. False once MuJoCo's
/// state is not finite (the run has diverged).
bool host_plant_advance(const double* tau, long substeps, double* q, double* qd);
/// A disturbance: adds delta to a joint's position; q, qd read back.
void host_plant_displace(int joint, double delta, double* q, double* qd);

#endif
