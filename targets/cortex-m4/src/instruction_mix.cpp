// Cortex-M4F cycles from QEMU's execution trace of a profile image (instruction_mix.hpp).
#include "mbgen/targets/instruction_mix.hpp"

#include "mbgen/support/process.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace mbgen::targets {
namespace {

namespace fs = std::filesystem;

constexpr int kLow = 0, kMid = 1, kHigh = 2;

bool is_condition(const std::string& s) {
  static const char* const kConditions[] = {"eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl",
                                            "vs", "vc", "hi", "ls", "ge", "lt", "gt", "le", "al"};
  for (const char* c : kConditions)
    if (s == c) return true;
  return false;
}

// `mnemonic` (without its .w/.n/.f32 suffix) is `base` with an optional flag-setting s and an
// optional condition: "beq" is b, "addseq" add, "bls" b (not bl).
bool has_base(const std::string& mnemonic, const std::string& base) {
  if (mnemonic.compare(0, base.size(), base) != 0) return false;
  std::string rest = mnemonic.substr(base.size());
  if (!rest.empty() && rest[0] == 's' && rest.size() != 2) rest = rest.substr(1);
  return rest.empty() || is_condition(rest) || rest == "s";
}

// Registers in an operand's {...} list, single-precision words (a d register is two).
int register_words(const std::string& operands) {
  const auto open = operands.find('{'), close = operands.find('}');
  if (open == std::string::npos || close == std::string::npos) return 1;
  std::stringstream items(operands.substr(open + 1, close - open - 1));
  std::string item;
  int words = 0;
  while (std::getline(items, item, ',')) {
    item.erase(0, item.find_first_not_of(' '));
    const int width = !item.empty() && item[0] == 'd' ? 2 : 1;
    const auto dash = item.find('-');
    if (dash == std::string::npos) {
      words += width;
      continue;
    }
    const int first = std::stoi(item.substr(1, dash - 1));
    const int last = std::stoi(item.substr(dash + 2));
    words += width * (last - first + 1);
  }
  return std::max(words, 1);
}

void set(InstructionCost& c, const std::string& kind, double low, double mid, double high) {
  c.kind = kind;
  c.cycles[kLow] = low;
  c.cycles[kMid] = mid;
  c.cycles[kHigh] = high;
}

// The pipeline refill of a taken branch, P = 1 to 3 cycles.
void set_taken(InstructionCost& c, double extra = 0) {
  c.branch = true;
  c.taken[kLow] = 1 + extra;
  c.taken[kMid] = 2 + extra;
  c.taken[kHigh] = 3 + extra;
}

bool writes_pc(const std::string& operands) {
  return operands.compare(0, 3, "pc,") == 0 || operands.find("pc}") != std::string::npos;
}

// The floating-point instructions (FPv4-SP), mnemonic without its type suffix.
bool fpu_cost(const std::string& m, const std::string& operands, InstructionCost& c) {
  if (m[0] != 'v') return false;
  auto any = [&](std::initializer_list<const char*> bases) {
    for (const char* b : bases)
      if (has_base(m, b)) return true;
    return false;
  };
  if (any({"vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"})) {
    set(c, "fp_mac", 3, 3, 3);
  } else if (any({"vdiv", "vsqrt"})) {
    set(c, "fp_div_sqrt", 14, 14, 14);
  } else if (any({"vadd", "vsub", "vmul", "vnmul", "vabs", "vneg"})) {
    set(c, "fp_arith", 1, 1, 1);
  } else if (any({"vldr", "vstr"})) {
    const bool store = m[1] == 's';
    const bool wide = operands.compare(0, 1, "d") == 0;
    if (wide) {
      set(c, store ? "fp_store" : "fp_load", 3, 3, 3);
    } else {
      set(c, store ? "fp_store" : "fp_load", store ? 1 : 2, 2, 2);
      c.single_memory = true;
    }
  } else if (any({"vldmia", "vldmdb", "vldm", "vstmia", "vstmdb", "vstm", "vpush", "vpop"})) {
    const double n = register_words(operands);
    set(c, "fp_load_store_multiple", 1 + n, 1 + n, 1 + n);
  } else if (has_base(m, "vmov")) {
    int core = 0;   // two core registers move two words: 2 cycles
    std::stringstream items(operands);
    std::string item;
    while (std::getline(items, item, ',')) {
      item.erase(0, item.find_first_not_of(' '));
      if (!item.empty() && (item[0] == 'r' || item == "ip" || item == "lr" || item == "fp" ||
                            item == "sl" || item == "sb"))
        ++core;
    }
    set(c, "fp_move", 1, core >= 2 ? 2 : 1, core >= 2 ? 2 : 1);
  } else {
    set(c, "fp_other", 1, 1, 1);   // vcmp, vcvt, vmrs, vmsr
  }
  return true;
}

// Loads and stores of the integer core.
bool memory_cost(const std::string& m, const std::string& operands, InstructionCost& c) {
  if (has_base(m, "ldrd") || has_base(m, "strd")) {
    set(c, m[0] == 'l' ? "load" : "store", 3, 3, 3);
    return true;
  }
  for (const char* base : {"ldmia", "ldmdb", "ldmfd", "ldm", "stmia", "stmdb", "stmea", "stm",
                           "push", "pop"}) {
    if (!has_base(m, base)) continue;
    const double n = register_words(operands);
    set(c, "load_store_multiple", 1 + n, 1 + n, 1 + n);
    if ((m[0] == 'l' || m[0] == 'p') && m != "push" && writes_pc(operands)) set_taken(c);
    if (c.branch) c.kind = "branch";
    return true;
  }
  for (const char* base : {"ldrsb", "ldrsh", "ldrex", "ldrb", "ldrh", "ldr"}) {
    if (!has_base(m, base)) continue;
    set(c, "load", 2, 2, 2);
    c.single_memory = true;
    if (writes_pc(operands)) {
      set_taken(c, 1);
      c.kind = "branch";
    }
    return true;
  }
  for (const char* base : {"strex", "strb", "strh", "str"}) {
    if (!has_base(m, base)) continue;
    set(c, "store", 1, 2, 2);   // into the write buffer: 1 (docs/targets.md)
    c.single_memory = true;
    return true;
  }
  return false;
}

}  // namespace

InstructionCost instruction_cost(const std::string& mnemonic, const std::string& operands) {
  InstructionCost c;
  set(c, "alu", 1, 1, 1);
  std::string m = mnemonic.substr(0, mnemonic.find('.'));
  if (m.empty()) return c;
  if (fpu_cost(m, operands, c) || memory_cost(m, operands, c)) return c;
  if (m.size() <= 5 && m.compare(0, 2, "it") == 0 &&
      m.find_first_not_of("te", 2) == std::string::npos) {
    set(c, "it", 0, 1, 1);   // folded onto the instruction before it, or one cycle
  } else if (has_base(m, "sdiv") || has_base(m, "udiv")) {
    set(c, "divide", 2, 7, 12);
  } else if (has_base(m, "mul") || has_base(m, "mla") || has_base(m, "mls") ||
             has_base(m, "smull") || has_base(m, "umull") || has_base(m, "smlal") ||
             has_base(m, "umlal")) {
    set(c, "multiply", 1, 1, 1);
  } else if (has_base(m, "tbb") || has_base(m, "tbh")) {
    set(c, "branch", 2, 2, 2);
    set_taken(c);
  } else if (has_base(m, "cbz") || has_base(m, "cbnz") || has_base(m, "blx") ||
             has_base(m, "bx") || has_base(m, "bl") || has_base(m, "b")) {
    set(c, "branch", 1, 1, 1);
    set_taken(c);
  } else if ((has_base(m, "mov") || has_base(m, "add")) && writes_pc(operands)) {
    set(c, "branch", 1, 1, 1);
    set_taken(c);
  }
  return c;
}

namespace {

// One instruction of the image: where the next one starts and what it costs.
struct Instruction {
  std::uint32_t next = 0;
  InstructionCost cost;
};

// arm-none-eabi-objdump -d lines: "   262dc:\t4684      \tmov\tip, r0".
std::unordered_map<std::uint32_t, Instruction> parse_disassembly(const std::string& text) {
  std::unordered_map<std::uint32_t, Instruction> out;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string> fields;
    std::stringstream parts(line);
    std::string field;
    while (std::getline(parts, field, '\t')) fields.push_back(field);
    if (fields.size() < 3 || fields[0].empty() || fields[0].back() != ':') continue;
    const std::string address = fields[0].substr(0, fields[0].size() - 1);
    if (address.find_first_not_of(" 0123456789abcdef") != std::string::npos) continue;
    std::string bytes = fields[1];
    bytes.erase(std::remove(bytes.begin(), bytes.end(), ' '), bytes.end());
    if (bytes.empty() || fields[2].empty() || fields[2][0] == '.') continue;   // data
    const std::uint32_t at = static_cast<std::uint32_t>(std::stoul(address, nullptr, 16));
    Instruction i;
    i.next = at + static_cast<std::uint32_t>(bytes.size() / 2);
    i.cost = instruction_cost(fields[2], fields.size() > 3 ? fields[3] : "");
    out[at] = i;
  }
  return out;
}

std::uint32_t symbol_address(const std::string& nm, const std::string& name) {
  std::istringstream lines(nm);
  std::string address, type, symbol;
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    if (fields >> address >> type >> symbol && symbol == name)
      return static_cast<std::uint32_t>(std::stoul(address, nullptr, 16)) & ~1u;
  }
  throw std::runtime_error("the profile image has no symbol " + name);
}

// A translated block: its instructions' costs, in order, and where it falls through. `once`
// is one execution with the closing branch not taken (pipelining of neighbouring loads and
// stores is within the block); `taken` what a taken closing branch adds.
struct Block {
  std::uint32_t start = 0, end = 0;
  std::vector<const Instruction*> instructions;
  InstructionMix once;
  double taken[3] = {0, 0, 0};
  bool branch = false;
};

// The measured calls' names in the order the image printed them ("<name> <count>" lines).
std::vector<std::string> measured_names(const std::string& output) {
  std::vector<std::string> names;
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    std::string name, count, more;
    if (!(fields >> name >> count) || (fields >> more)) continue;
    if (name == "checksum" || name == "done") continue;
    if (count.find_first_not_of("-0123456789") != std::string::npos) continue;
    names.push_back(name);
  }
  return names;
}

void weigh(Block& b) {
  InstructionMix& mix = b.once;
  bool after_load = false, after_memory = false;
  for (const Instruction* i : b.instructions) {
    const InstructionCost& c = i->cost;
    ++mix.instructions;
    ++mix.kinds[c.kind];
    double low = c.cycles[kLow], mid = c.cycles[kMid], high = c.cycles[kHigh];
    if (c.single_memory) {
      // After a load, the next single load or store saves a cycle; the low figure also
      // pipelines after a store.
      if (after_load) {
        mid = 1;
        ++mix.pipelined_memory;
      }
      if (after_memory) low = 1;
    }
    after_load = c.single_memory && (c.kind == "load" || c.kind == "fp_load");
    after_memory = c.single_memory;
    mix.cycles_low += low;
    mix.cycles += mid;
    mix.cycles_high += high;
  }
  const InstructionCost& last = b.instructions.back()->cost;
  b.branch = last.branch;
  for (int k = 0; k < 3; ++k) b.taken[k] = last.taken[k];
}

// What the blocks executed `executed[i]` times, `taken[i]` of them with the branch taken, ran.
InstructionMix tally(const std::vector<Block>& blocks, const std::vector<long>& executed,
                     const std::vector<long>& taken) {
  InstructionMix mix;
  for (std::size_t i = 0; i < executed.size(); ++i) {
    const long n = executed[i];
    if (n == 0) continue;
    const InstructionMix& once = blocks[i].once;
    mix.instructions += n * once.instructions;
    mix.pipelined_memory += n * once.pipelined_memory;
    for (const auto& [kind, count] : once.kinds) mix.kinds[kind] += n * count;
    mix.taken_branches += taken[i];
    const double t = static_cast<double>(taken[i]), e = static_cast<double>(n);
    mix.cycles_low += e * once.cycles_low + t * blocks[i].taken[kLow];
    mix.cycles += e * once.cycles + t * blocks[i].taken[kMid];
    mix.cycles_high += e * once.cycles_high + t * blocks[i].taken[kHigh];
  }
  return mix;
}

InstructionMix difference(InstructionMix a, const InstructionMix& b) {
  a.instructions -= b.instructions;
  a.taken_branches -= b.taken_branches;
  a.pipelined_memory -= b.pipelined_memory;
  for (const auto& [kind, count] : b.kinds) a.kinds[kind] -= count;
  a.cycles -= b.cycles;
  a.cycles_low -= b.cycles_low;
  a.cycles_high -= b.cycles_high;
  return a;
}

// "0x00000044:  4821  ldr ..." -> 0x44; "Trace 0: 0x7f.. [00800408/0000004e/...] sym" -> the
// host pointer and the guest pc.
bool parse_in_asm_address(const std::string& line, std::uint32_t& address) {
  if (line.size() < 11 || line.compare(0, 2, "0x") != 0 || line[10] != ':') return false;
  address = static_cast<std::uint32_t>(std::stoul(line.substr(2, 8), nullptr, 16));
  return true;
}

bool parse_trace_line(const std::string& line, std::string& host, std::uint32_t& pc) {
  if (line.compare(0, 6, "Trace ") != 0) return false;
  const auto colon = line.find(": ");
  const auto open = line.find('[');
  if (colon == std::string::npos || open == std::string::npos) return false;
  host = line.substr(colon + 2, open - colon - 3);
  const auto slash = line.find('/', open);
  if (slash == std::string::npos) return false;
  pc = static_cast<std::uint32_t>(std::stoul(line.substr(slash + 1, 8), nullptr, 16));
  return true;
}

}  // namespace

CortexM4Mix instruction_mix_from_trace(const std::string& disassembly, const std::string& symbols,
                                       const std::string& trace, const std::string& output) {
  const auto image = parse_disassembly(disassembly);
  const std::uint32_t begin = symbol_address(symbols, "mbgen_mix_begin");
  const std::uint32_t end = symbol_address(symbols, "mbgen_mix_end");
  const std::vector<std::string> names = measured_names(output);

  std::ifstream in(trace);
  if (!in) throw std::runtime_error("cannot read the QEMU trace " + trace);
  std::vector<Block> blocks;
  std::unordered_map<std::string, std::size_t> block_of_host;
  Block pending;
  bool reading_block = false, has_pending = false, inside = false;
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::size_t previous = kNone;
  std::vector<long> executed, taken;
  std::vector<InstructionMix> windows;
  CortexM4Mix result;
  std::string line, host;
  std::uint32_t address = 0, pc = 0;
  while (std::getline(in, line)) {
    if (line.compare(0, 3, "IN:") == 0) {
      pending = Block();
      reading_block = has_pending = true;
      continue;
    }
    if (reading_block && parse_in_asm_address(line, address)) {
      const auto found = image.find(address);
      if (found == image.end())
        throw std::runtime_error(fmt::format("QEMU ran an instruction at 0x{:x} that the "
                                             "image's disassembly does not have", address));
      if (pending.instructions.empty()) pending.start = address;
      pending.instructions.push_back(&found->second);
      pending.end = found->second.next;
      continue;
    }
    reading_block = false;
    if (!parse_trace_line(line, host, pc)) continue;
    if (has_pending && !pending.instructions.empty() && pending.start == pc) {
      weigh(pending);   // the block just translated is the one that runs now
      block_of_host[host] = blocks.size();
      blocks.push_back(pending);
      executed.push_back(0);
      taken.push_back(0);
      has_pending = false;
    }
    const auto found = block_of_host.find(host);
    if (found == block_of_host.end() || blocks[found->second].start != pc)
      throw std::runtime_error(fmt::format("the QEMU trace runs a block at 0x{:x} that it did "
                                           "not translate", pc));
    ++result.trace_blocks;
    // The previous block counts now that its successor shows whether its branch was taken.
    if (previous != kNone && inside) {
      ++executed[previous];
      if (blocks[previous].branch && pc != blocks[previous].end) ++taken[previous];
    }
    previous = found->second;
    if (pc == begin) {
      inside = true;
      std::fill(executed.begin(), executed.end(), 0);
      std::fill(taken.begin(), taken.end(), 0);
      previous = kNone;   // mbgen_mix_begin's own block is the bracket's
    } else if (pc == end && inside) {
      inside = false;
      windows.push_back(tally(blocks, executed, taken));
    }
  }
  if (windows.size() != names.size() || names.empty() || names[0] != "overhead")
    throw std::runtime_error(fmt::format("the QEMU trace has {} measured calls, the image "
                                         "printed {} (the first must be \"overhead\")",
                                         windows.size(), names.size()));
  for (std::size_t i = 1; i < names.size(); ++i)
    result.functions[names[i]] = difference(windows[i], windows[0]);
  return result;
}

CortexM4Mix instruction_mix_on_qemu(const ArmToolchain& toolchain, const std::string& elf,
                                    const std::string& work_dir, int timeout_seconds) {
  require_qemu(toolchain);
  const std::string output = scratch_file(work_dir, "mbgen_mix_output");
  const std::string trace = scratch_file(work_dir, "mbgen_mix_trace");
  std::vector<std::string> command = qemu_command(toolchain, elf, output);
  // No -icount here: the trace needs no clock, and translated blocks keep their full length.
  const auto icount = std::find(command.begin(), command.end(), "-icount");
  if (icount != command.end()) command.erase(icount, icount + 2);
  command.insert(command.end() - 2, {"-d", "in_asm,exec,nochain", "-D", trace});
  auto cleanup = [&] {
    std::error_code ignored;
    fs::remove(output, ignored);
    fs::remove(trace, ignored);
  };
  try {
    const ToolRun run = run_tool(command, "", timeout_seconds);
    if (run.timed_out || run.exit_code != 0)
      throw std::runtime_error(fmt::format("{} failed under QEMU's trace (exit {}{}):\n{}{}", elf,
                                           run.exit_code, run.timed_out ? ", timed out" : "",
                                           read_text_file(output), run.err));
    const ToolRun dis = run_tool({toolchain.objdump, "-d", elf}, "", 120);
    const ToolRun nm = run_tool({toolchain.nm, elf}, "", 60);
    if (dis.exit_code != 0 || nm.exit_code != 0)
      throw std::runtime_error("cannot disassemble " + elf + ": " + dis.err + nm.err);
    CortexM4Mix mix = instruction_mix_from_trace(dis.out, nm.out, trace, read_text_file(output));
    cleanup();
    return mix;
  } catch (...) {
    cleanup();
    throw;
  }
}

}  // namespace mbgen::targets
