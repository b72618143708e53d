// `mbgen firmware`: one self-contained firmware folder for a topology (docs/firmware.md): the
// generated model, the controller and numeric runtime headers verbatim, the control step, HAL and
// numeric fallback of
// templates/firmware/, the numbers of the scenario (mbgen_config.hpp), a host build against the
// plant, its own CMakeLists.txt and README.
#pragma once

#include "mbgen/generator/emit.hpp"
#include "mbgen/topology/resolved_model.hpp"
#include "mbgen/simulation/simulation.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mbgen::firmware {

/// A topology of the folder's model registry (docs/firmware.md, "The model registry"): its
/// resolved model and its canonical topology hash (descriptor_hash.hpp, from its descriptor).
struct RegisteredTopology {
  ResolvedModel model;
  std::uint64_t hash = 0;
};

struct FirmwareOptions {
  generator::Scalar scalar = generator::Scalar::Float;   // the embedded default
  generator::Target target = generator::Target::Portable;
  /// The controller's scenario: controller, estimator, trajectory, control_dt (the firmware's
  /// sample time), gains, limits, EKF covariances. Plant-side fields (duration, dt, noise,
  /// disturbances) are the host build's command-line options instead.
  sim::Scenario scenario;
  std::string command_line;               // how to regenerate, for the banners
  /// The main topology's canonical hash; 0 when it has no descriptor (a resolved-model file):
  /// it is then not in the registry.
  std::uint64_t hash = 0;
  /// The main topology's binary descriptor (docs/descriptor.md), empty without one: the
  /// firmware checks a reconfiguration against it (mbgen_fw_reconfigure).
  std::vector<std::uint8_t> descriptor;
  /// The other topologies with generated code in the folder (`--also`), in the given order.
  std::vector<RegisteredTopology> also;
};

struct FirmwareFile {
  std::string path;                       // relative to the folder, e.g. "model/snake5_model.hpp"
  std::string text;
};

struct FirmwareSources {
  std::string prefix;                     // c_identifier(model name)
  std::vector<FirmwareFile> files;        // sorted by path
};

/// Everything in memory. The controller's configuration comes from sim::controller_setup with
/// the numeric runtime as the controller's model, as in `mbgen simulate`. Throws
/// sim::ScenarioError for a bad scenario (or a trajectory without a table form).
FirmwareSources generate_firmware(const ResolvedModel& model, const FirmwareOptions& options);

/// Writes every file under `dir` (folders created as needed), all or nothing
/// (support/output_files.hpp): on a failure at any file, `dir` is left exactly as it was; other
/// files in `dir` are never touched. Returns the written paths. Throws std::runtime_error naming
/// the file.
std::vector<std::string> write_firmware(const FirmwareSources& sources, const std::string& dir);

/// The numeric fallback's files alone (part of generate_firmware's output, docs/firmware.md):
/// numeric/mbgen/dynamics/tree/*.hpp, the descriptor decoder in numeric/mbgen/topology/,
/// src/mbgen_numeric.h, src/mbgen_numeric.cpp, the joint table src/mbgen_numeric_joints.hpp and
/// the built-in module library src/mbgen_module_library.hpp, in options.scalar. Only the scalar and the command line
/// of `options` are read.
std::vector<FirmwareFile> numeric_fallback_files(const ResolvedModel& model,
                                                 const FirmwareOptions& options);

/// The text of mbgen_config.hpp alone (part of generate_firmware's output), for the controller's
/// generated model `code`.
std::string firmware_config(const ResolvedModel& model, const FirmwareOptions& options,
                            const generator::GeneratedCode& code);

/// Compiled in by CMake (firmware/CMakeLists.txt): the folder's skeleton, templates/firmware/**
/// by relative path; the board support, targets/cortex-m4/board/** as targets/cortex-m4/**;
/// the controller headers, runtime/include/mbgen/control/*.hpp, the numeric runtime's,
/// runtime/include/mbgen/dynamics/tree/*.hpp, the descriptor decoder's,
/// runtime/include/mbgen/topology/descriptor{,_library,_resolve,_hash}.hpp, and the plant's,
/// runtime/include/mbgen/plant/*.hpp, by file name; the MuJoCo organism of plant/ (mujoco_organism.hpp, .cpp) by file name.
const std::map<std::string, std::string>& embedded_skeleton_files();
const std::map<std::string, std::string>& embedded_board_files();
const std::map<std::string, std::string>& embedded_control_headers();
const std::map<std::string, std::string>& embedded_tree_headers();
const std::map<std::string, std::string>& embedded_descriptor_headers();
const std::map<std::string, std::string>& embedded_plant_headers();
const std::map<std::string, std::string>& embedded_mujoco_organism_files();

/// The host build's MuJoCo plant files (docs/plant.md): the organism's MJCF, fixed base
/// (host/<prefix>.xml) and floating on the ground (host/<prefix>_ground.xml), the names that
/// tie its joints to q (host/mbgen_mujoco.hpp) and the MuJoCo organism's source. `banner`
/// heads the generated header.
std::vector<FirmwareFile> mujoco_plant_files(const ResolvedModel& model,
                                             const std::string& prefix,
                                             const std::string& banner);

}  // namespace mbgen::firmware
