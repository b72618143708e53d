// Cross building an emitted firmware folder (`mbgen firmware`) for an Arm Cortex-M4F with its
// board support (targets/cortex-m4), checking what the linked image may not contain (allocation,
// recursion, unbounded stack), and running its test images on QEMU's MPS2 AN386 model: replay
// (torques from a recorded measurement sequence) and profile (instruction counts). Used by the
// profile command and the tests; docs/targets.md describes the method and its limits.
#pragma once

#include "mbgen/support/process.hpp"   // run_tool, ToolRun

#include <map>
#include <string>
#include <vector>

namespace mbgen::targets {

/// The programs a Cortex-M4 build and run needs, found on PATH.
struct ArmToolchain {
  std::string gcc, gxx, size, objdump, nm;   // arm-none-eabi-*
  std::string qemu;                          // qemu-system-arm; empty if not installed
};

/// Finds arm-none-eabi-gcc/g++/size/objdump/nm and checks that newlib-nano for the
/// Cortex-M4F (hard float) is installed; throws std::runtime_error naming the Debian package
/// (gcc-arm-none-eabi, libnewlib-arm-none-eabi) otherwise. QEMU is optional here:
/// require_qemu() throws (naming qemu-system-arm) when it is missing.
ArmToolchain find_arm_toolchain();
void require_qemu(const ArmToolchain& toolchain);

/// The worst stack depth from one function, summed along the call graph.
struct StackReport {
  std::string root;
  long bytes = 0;                    // worst depth (meaningful only when bounded)
  std::vector<std::string> path;     // the worst call path, root first (demangled names)
  std::vector<long> frames;          // each one's own frame (bytes); they sum to `bytes`
  std::vector<std::string> sources;  // where each frame size came from: "ci" or "disassembly"
  bool bounded = false;              // no cycle, no dynamic frame, no unknown or indirect callee
  std::vector<std::string> cycle;    // a recursion found (call cycle), empty if none
  std::vector<std::string> problems; // what made it unbounded, one line each
};

/// Per function stack use and calls of one linked image: the frames and edges of GCC's
/// -fcallgraph-info=su files (.ci, which carry the -fstack-usage numbers) of the image's own
/// objects, and for the functions linked from libraries (libm, libgcc, libc), which have no .ci,
/// the frames and calls read from the image's disassembly (push, vpush and sub sp in the body;
/// bl and tail-call branches).
class CallGraph {
 public:
  /// `ci_files`: the image's objects' .ci files; `elf`: the linked image.
  static CallGraph load(const ArmToolchain& toolchain, const std::vector<std::string>& ci_files,
                        const std::string& elf);
  StackReport worst_stack(const std::string& root) const;
  bool has_function(const std::string& name) const { return nodes_.count(name) != 0; }

 private:
  struct Node {
    long frame = 0;
    bool known = false;       // frame size known (from .ci or disassembly)
    bool dynamic = false;     // frame size depends on data (alloca, VLA)
    bool indirect = false;    // calls through a pointer
    std::string origin;       // "ci" or "disassembly"
    std::vector<std::string> callees;
  };
  struct Image;   // the linked image's symbols and disassembly (cortex_m4.cpp)
  void read_ci(const std::string& file);
  void add_library_functions(const Image& image);

  std::map<std::string, Node> nodes_;
};

/// An ELF's symbols that belong to dynamic allocation: malloc, free, calloc, realloc and their
/// newlib reentrant forms, sbrk, and every operator new and delete (_Znw*, _Zna*, _Zdl*, _Zda*),
/// whether defined or referenced. Empty means none.
std::vector<std::string> allocation_symbols(const ArmToolchain& toolchain,
                                            const std::string& elf);

struct SectionSizes {
  long text = 0, data = 0, bss = 0;   // arm-none-eabi-size (Berkeley): text includes rodata
};
SectionSizes section_sizes(const ArmToolchain& toolchain, const std::string& elf);

struct CortexM4Options {
  /// A directory holding replay_input.h (write_replay_input): builds replay.elf too.
  std::string replay_input_dir;
  /// A directory holding reconfigure_input.h (write_reconfigure_input): builds
  /// reconfigure.elf and reconfigure_robustness.elf too.
  std::string reconfigure_input_dir;
  /// Seconds allowed for configure and for build each.
  int timeout_seconds = 900;
};

struct CortexM4Build {
  ArmToolchain toolchain;
  std::string firmware_dir, build_dir, prefix;
  std::string firmware_elf, profile_elf, replay_elf;   // replay_elf empty without replay input
  std::string reconfigure_elf, reconfigure_robustness_elf;   // empty without their input
  std::string numeric_check_elf;                       // the numeric fallback at a fixed state
  std::string profile_dense_elf;   // profile.elf with the dense filter (control/ekf_dense.hpp)
  SectionSizes sizes;                                  // of firmware_elf
  // In firmware_elf. main's covers the whole image after start-up (the reset handler's indirect
  // calls of static constructors run before main, on a few bytes).
  StackReport organism_step_stack, control_step_stack, main_stack;
  std::vector<std::string> allocations;                // allocation_symbols(firmware_elf)
  // The numeric fallback (mbgen_numeric.h) in numeric_check_elf: the worst stack from each of
  // its functions, and the image's allocation symbols.
  std::vector<StackReport> numeric_stacks;
  std::vector<std::string> numeric_allocations;
};

/// Configures the folder with targets/cortex-m4/arm-none-eabi.cmake and -DMBGEN_BOARD=cortex-m4
/// in `build_dir`, builds its images and analyses the deliverable <prefix>_firmware.elf.
/// Throws std::runtime_error with the tool's output when a step fails.
CortexM4Build build_cortex_m4(const std::string& firmware_dir, const std::string& build_dir,
                              const CortexM4Options& options = {});

struct QemuRun {
  int exit_code = -1;
  bool timed_out = false;
  std::string output;   // what the image wrote over semihosting
  std::string log;      // QEMU's own stdout and stderr
};

/// The QEMU command line that runs `elf` on mps2-an386 with semihosting to `output_file` and
/// -icount shift=`icount_shift` (2^shift ns of virtual time per instruction).
std::vector<std::string> qemu_command(const ArmToolchain& toolchain, const std::string& elf,
                                      const std::string& output_file, int icount_shift = 8);
/// Runs an image under QEMU, killed after `timeout_seconds`.
QemuRun run_on_qemu(const ArmToolchain& toolchain, const std::string& elf,
                    int timeout_seconds = 60, int icount_shift = 8);

/// What profile.elf measured: instructions per call of mass_matrix, bias, coriolis,
/// inverse_dynamics_derivatives, forward_dynamics, ekf_predict, ekf_correct, control_step, and
/// the calibration (SysTick ticks per 1000 instructions; the check loop's known and measured
/// instruction counts); and the stack one control step used, measured by painting the stack.
struct CortexM4Profile {
  std::map<std::string, long> instructions;
  long ticks_per_1000_instructions = 0;
  long check_known = 0, check_measured = 0;
  long control_step_stack_bytes = -1;
};
CortexM4Profile profile_on_qemu(const CortexM4Build& build, int timeout_seconds = 120);
/// The same for another profile image of the build (profile_dense_elf).
CortexM4Profile profile_image_on_qemu(const ArmToolchain& toolchain, const std::string& elf,
                                      int timeout_seconds = 120);

/// What a numeric_check.elf (CortexM4Build::numeric_check_elf) printed: per result (mass_matrix, bias, inverse_dynamics,
/// forward_dynamics, coriolis, dtau_dq, dtau_dqd) its entries, exactly (read from their bits).
std::map<std::string, std::vector<double>> numeric_check_on_qemu(const ArmToolchain& toolchain,
                                                                 const std::string& elf,
                                                                 int timeout_seconds = 120);

/// What reconfigure.elf needs (targets/cortex-m4/board/reconfigure.cpp): the organism's shape
/// and the new one as topology descriptors (docs/descriptor.md), the folder's generated model,
/// the capacities, and the numbers of the gain design.
struct ReconfigureInput {
  std::string model_wrapper, model_class;   // model/<prefix>_model.hpp, mbgen_generated::<class>
  int max_dof = 0, max_modules = 0;         // the image's capacities
  std::vector<std::uint8_t> old_descriptor, new_descriptor;
  std::vector<std::uint8_t> too_many_modules;   // more modules than max_modules
  std::vector<std::uint8_t> too_many_joints;    // modules within max_modules, joints beyond max_dof
                                                // (empty when no such organism exists)
  int strategy = 0;                             // control::StrategyKind
  double sample_time = 0, bandwidth = 0, damping = 0;
  double ekf_bandwidth = 0, sensor_variance = 0;   // the sensor preset's w and r
  std::vector<double> old_operating_point, new_operating_point;   // the gains' q_s
};
/// Writes `dir`/reconfigure_input.h (all or nothing).
void write_reconfigure_input(const std::string& dir, const ReconfigureInput& input);

/// What reconfigure_robustness.elf printed: one case per bad descriptor (kind, index, the error
/// code the event returned, whether the controller's torque was exactly unchanged).
struct RobustnessCase {
  std::string kind;
  int index = 0, error = 0;
  bool torque_unchanged = false;
};
std::vector<RobustnessCase> robustness_on_qemu(const ArmToolchain& toolchain,
                                               const std::string& elf, int timeout_seconds = 300);

/// Writes `dir`/replay_input.h: MBGEN_REPLAY_STEPS and mbgen_replay_y[steps][MBGEN_FW_DOF], the
/// measured hinge angles per sample, printed with 17 significant digits (the compiler rounds them
/// to mbgen_scalar). Every row must have `dof` entries.
void write_replay_input(const std::string& dir, const std::vector<std::vector<double>>& y,
                        int dof);

/// Parses replay output ("tau <k> <hex>..." lines, the IEEE bits of float or double, then
/// "done <steps>") into torques per sample; throws if it is incomplete.
std::vector<std::vector<double>> parse_replay_output(const std::string& text);

/// Runs replay.elf on QEMU and returns its torques per sample.
std::vector<std::vector<double>> replay_on_qemu(const CortexM4Build& build,
                                                int timeout_seconds = 120);

/// Builds the same replay source for the host (targets/cortex-m4/host-replay, against the
/// folder's mbgen_firmware built with the host compiler at `optimisation`) in `build_dir`, runs
/// it and returns its torques per sample.
std::vector<std::vector<double>> replay_on_host(const std::string& firmware_dir,
                                                const std::string& build_dir,
                                                const std::string& replay_input_dir,
                                                const std::string& optimisation = "-O1",
                                                int timeout_seconds = 900);

}  // namespace mbgen::targets
