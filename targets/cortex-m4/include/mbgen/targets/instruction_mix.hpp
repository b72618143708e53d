// Cortex-M4F cycles from the instructions a profile image executes on QEMU, weighted by the
// cycle counts of the Cortex-M4 Technical Reference Manual (docs/targets.md has the table and
// its sources). QEMU counts instructions, not cycles, and Debian's QEMU 7.2 has no TCG plugins;
// its execution trace (-d in_asm,exec,nochain) names every translated block's instructions and
// every block executed, in order. Mapped to the image's disassembly (arm-none-eabi-objdump),
// that gives the dynamic mix of each measured call (the profile image brackets each call with
// mbgen_mix_begin and mbgen_mix_end, targets/cortex-m4/board/profile.c) and whether each
// block's closing branch was taken (the next block does not start where it ends).
#pragma once

#include "mbgen/targets/cortex_m4.hpp"

#include <map>
#include <string>
#include <vector>

namespace mbgen::targets {

/// One instruction's cycles on the Cortex-M4, as low / central / high figures where the manual
/// gives a range. `taken` is added when it is a branch that was taken (the pipeline refill P,
/// 1 to 3 cycles), `pipelined` replaces `cycles` for a single load or store that follows
/// another one in the same block (the manual: neighbouring loads and stores pipeline their
/// address and data phases).
struct InstructionCost {
  std::string kind;            // the mix class: "alu", "load", "fp_mac", ... (docs/targets.md)
  double cycles[3] = {1, 1, 1};
  double taken[3] = {0, 0, 0};
  bool single_memory = false;  // LDR/STR/VLDR/VSTR of one register
  bool branch = false;         // may be taken (B, BL, BX, CBZ, POP {pc}, ...)
};

/// The cost of one instruction from its disassembly (GNU mnemonic and operands).
InstructionCost instruction_cost(const std::string& mnemonic, const std::string& operands);

/// What one measured call executed.
struct InstructionMix {
  long instructions = 0;
  long taken_branches = 0;
  long pipelined_memory = 0;              // single loads/stores after another one
  std::map<std::string, long> kinds;      // instructions per class
  double cycles = 0, cycles_low = 0, cycles_high = 0;
};

/// The mix of one profile-image run: per measured call, by the names the image printed, the
/// bracket's own cost ("overhead") already subtracted.
struct CortexM4Mix {
  std::map<std::string, InstructionMix> functions;
  long trace_blocks = 0;   // block executions read from the trace
};

/// Runs the profile image `elf` on QEMU with its execution trace (a temporary file in
/// `work_dir`, removed afterwards) and weighs each measured call's instructions.
/// Throws std::runtime_error if the run or the trace fails.
CortexM4Mix instruction_mix_on_qemu(const ArmToolchain& toolchain, const std::string& elf,
                                    const std::string& work_dir, int timeout_seconds = 600);

/// The same from a trace and the image's output already at hand (tests): `disassembly` is
/// arm-none-eabi-objdump -d of the image, `symbols` its nm output, `trace` the path of the
/// QEMU log, `output` what the image printed.
CortexM4Mix instruction_mix_from_trace(const std::string& disassembly, const std::string& symbols,
                                       const std::string& trace, const std::string& output);

}  // namespace mbgen::targets
