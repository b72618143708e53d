// `mbgen profile --reconfigure-to` (profile_reconfiguration.cpp, docs/profile.md): the input of
// the board's reconfiguration images, what they measured, and the report's section.
#pragma once

#include "mbgen/firmware/firmware.hpp"
#include "mbgen/profile/profile.hpp"
#include "mbgen/targets/cortex_m4.hpp"

#include <string>

namespace mbgen::profile {

/// The profiled scenario (profile.cpp): the options' controller on the gait for a legged
/// organism, else the sine along the joints.
sim::Scenario profile_scenario(const ResolvedModel& model, const ProfileOptions& options,
                               control::EstimatorKind estimator);

/// Throws std::invalid_argument when the options cannot profile a reconfiguration (the EKF
/// with the sensor preset is the one the firmware designs at run time).
void check_reconfiguration_options(const ProfileOptions& options);

/// reconfigure_input.h's numbers for `model` (options.topology_file) changing to
/// options.reconfigure_to, with `folder` the model's firmware folder. Throws InputError for a
/// bad file.
targets::ReconfigureInput reconfigure_input(const ResolvedModel& model,
                                            const firmware::FirmwareSources& folder,
                                            const ProfileOptions& options);

/// Runs the build's two reconfiguration images on QEMU (the first also under the trace).
ReconfigurationProfile measure_reconfiguration(const targets::CortexM4Build& build,
                                               const std::string& work_dir,
                                               const ProfileOptions& options);

std::string reconfiguration_json(const ReconfigurationProfile& r);
std::string reconfiguration_text(const ReconfigurationProfile& r);

}  // namespace mbgen::profile
