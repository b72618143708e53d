// Cortex-M4F cross build, image checks and QEMU runs of a firmware folder (cortex_m4.hpp).
#include "mbgen/targets/cortex_m4.hpp"

#include "mbgen/support/process.hpp"

#include <fmt/format.h>

#include <cxxabi.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mbgen::targets {
namespace {

namespace fs = std::filesystem;

ToolRun run_process(const std::vector<std::string>& argv, const fs::path& cwd,
                    int timeout_seconds) {
  return run_tool(argv, cwd.string(), timeout_seconds);
}

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string text;
  for (size_t i = 0; i < parts.size(); ++i) text += (i ? separator : "") + parts[i];
  return text;
}

// Runs a tool and throws with its output unless it exits 0 in time.
std::string run_checked(const std::vector<std::string>& argv, const fs::path& cwd,
                        int timeout_seconds, const std::string& what) {
  const ToolRun r = run_process(argv, cwd, timeout_seconds);
  if (r.timed_out) {
    throw std::runtime_error(fmt::format("{} timed out after {} s: {}", what, timeout_seconds,
                                         join(argv, " ")));
  }
  if (r.exit_code != 0) {
    throw std::runtime_error(fmt::format("{} failed (exit {}): {}\n{}{}", what, r.exit_code,
                                         join(argv, " "), r.out, r.err));
  }
  return r.out;
}

// A readable name: demangled, and a local function's "<file>:" qualifier (how the .ci files keep
// static functions of different objects apart) cut to the file's name.
std::string demangle(const std::string& name) {
  std::string file, symbol = name;
  if (const size_t colon = name.rfind(':'); colon != std::string::npos) {
    file = fs::path(name.substr(0, colon)).filename().string() + ": ";
    symbol = name.substr(colon + 1);
  }
  int status = 0;
  char* text = abi::__cxa_demangle(symbol.c_str(), nullptr, nullptr, &status);
  if (status != 0 || !text) return file + symbol;
  std::string result = file + text;
  std::free(text);
  return result;
}

const char* const kCpuFlags[] = {"-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard",
                                 "-mthumb"};

}  // namespace

// ---- Toolchain --------------------------------------------------------------------------

ArmToolchain find_arm_toolchain() {
  ArmToolchain t;
  t.gcc = find_program("arm-none-eabi-gcc");
  t.gxx = find_program("arm-none-eabi-g++");
  t.size = find_program("arm-none-eabi-size");
  t.objdump = find_program("arm-none-eabi-objdump");
  t.nm = find_program("arm-none-eabi-nm");
  if (t.gcc.empty() || t.gxx.empty() || t.size.empty() || t.objdump.empty() || t.nm.empty()) {
    throw std::runtime_error(
        "the Arm cross toolchain (arm-none-eabi-gcc, -g++, -size, -objdump, -nm) is not on PATH: "
        "install the Debian package gcc-arm-none-eabi");
  }
  // newlib-nano for this CPU: the driver prints the bare name when it cannot find the file.
  std::vector<std::string> probe = {t.gcc};
  for (const char* flag : kCpuFlags) probe.push_back(flag);
  probe.push_back("-print-file-name=libc_nano.a");
  const ToolRun r = run_process(probe, {}, 60);
  std::string library = r.out;
  library.erase(library.find_last_not_of("\r\n") + 1);
  if (r.exit_code != 0 || !fs::path(library).is_absolute() || !fs::exists(library)) {
    throw std::runtime_error(
        "newlib-nano for the Cortex-M4F (libc_nano.a) is missing: install the Debian package "
        "libnewlib-arm-none-eabi");
  }
  t.qemu = find_program("qemu-system-arm");
  return t;
}

void require_qemu(const ArmToolchain& toolchain) {
  if (toolchain.qemu.empty()) {
    throw std::runtime_error(
        "qemu-system-arm is not on PATH: install the Debian package qemu-system-arm");
  }
}

// ---- Call graph and stack ---------------------------------------------------------------

namespace {

// Registers in a push/pop/vpush list: "r4, r5, lr" or "d8-d15" (d registers count 8 bytes).
long register_list_bytes(const std::string& list) {
  long bytes = 0;
  static const std::regex item(R"(([rsd])(\d+)(?:\s*-\s*[rsd](\d+))?|\b(lr|pc|sl|fp|ip|sb)\b)");
  for (auto it = std::sregex_iterator(list.begin(), list.end(), item);
       it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    if (m[4].matched) {
      bytes += 4;
      continue;
    }
    const long first = std::stol(m[2]);
    const long last = m[3].matched ? std::stol(m[3]) : first;
    bytes += (last - first + 1) * (m[1] == "d" ? 8 : 4);
  }
  return bytes;
}

}  // namespace

// What the linked image says about the functions the .ci files do not define (those linked
// from libraries): its symbols, and per function label its frame and calls from the
// disassembly.
struct CallGraph::Image {
  struct Function {
    long frame = 0;
    bool dynamic = false, indirect = false;
    std::vector<std::string> callees;
  };
  std::map<std::string, std::uint64_t> address_of;   // symbol -> address (aliases share one)
  std::map<std::uint64_t, std::string> label_at;     // address -> disassembly label
  std::map<std::string, Function> functions;         // by disassembly label

  static Image read(const ArmToolchain& toolchain, const std::string& elf);
  void read_symbols(const ArmToolchain& toolchain, const std::string& elf);
  void read_disassembly(const ArmToolchain& toolchain, const std::string& elf);
  void read_instruction(const std::string& line, const std::string& current, Function& f) const;
};

CallGraph::Image CallGraph::Image::read(const ArmToolchain& toolchain, const std::string& elf) {
  Image image;
  image.read_symbols(toolchain, elf);
  image.read_disassembly(toolchain, elf);
  return image;
}

void CallGraph::Image::read_symbols(const ArmToolchain& toolchain, const std::string& elf) {
  const std::string nm = run_checked({toolchain.nm, elf}, {}, 120, "arm-none-eabi-nm");
  std::istringstream lines(nm);
  std::string line;
  static const std::regex sym_re(R"(^([0-9a-f]+) [TtWw] (\S+)$)");
  while (std::getline(lines, line)) {
    std::smatch m;
    if (std::regex_match(line, m, sym_re)) address_of[m[2]] = std::stoull(m[1], nullptr, 16);
  }
}

void CallGraph::Image::read_disassembly(const ArmToolchain& toolchain, const std::string& elf) {
  const std::string text = run_checked({toolchain.objdump, "-d", "--no-show-raw-insn", elf},
                                       {}, 300, "arm-none-eabi-objdump");
  std::istringstream lines(text);
  std::string line, current;
  static const std::regex head_re(R"(^([0-9a-f]+) <([^>]+)>:$)");
  while (std::getline(lines, line)) {
    std::smatch m;
    if (std::regex_match(line, m, head_re)) {
      current = m[2];
      label_at[std::stoull(m[1], nullptr, 16)] = current;
      functions[current];
      continue;
    }
    if (current.empty() || line.empty()) continue;
    read_instruction(line, current, functions[current]);
  }
}

// One disassembled instruction of function `current`: what it adds to the frame, whom it calls.
void CallGraph::Image::read_instruction(const std::string& line, const std::string& current,
                                        Function& f) const {
  static const std::regex push_re(R"(\s(?:push(?:\.w)?|stmdb(?:\.w)?\s+sp!,)\s*\{([^}]*)\})");
  static const std::regex vpush_re(R"(\s(?:vpush|vstmdb\s+sp!,)\s*\{([^}]*)\})");
  static const std::regex sub_sp_re(R"(\ssub(?:w|\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+))");
  // sp lowered by a register amount: a frame sized at run time (restoring sp from a frame
  // pointer, mov sp, r7, is not).
  static const std::regex sp_write_re(R"(\ssub\S*\s+sp,\s*(?:sp,\s*)?r\d)");
  // bl/blx to a symbol, or a branch into another function (a tail call).
  static const std::regex call_re(
      R"(\s(bl|blx|b[a-z]*(?:\.w|\.n)?)\s+[0-9a-f]+ <([^>+]+)(\+0x[0-9a-f]+)?>)");
  static const std::regex indirect_re(R"(\s(?:blx\s+r\d+|bx\s+r\d+|mov\s+pc,))");
  std::smatch m;
  if (std::regex_search(line, m, push_re) || std::regex_search(line, m, vpush_re)) {
    f.frame += register_list_bytes(m[1]);
  } else if (std::regex_search(line, m, sub_sp_re)) {
    f.frame += std::stol(m[1]);
  } else if (std::regex_search(line, m, sp_write_re)) {
    f.dynamic = true;
  }
  if (std::regex_search(line, m, call_re)) {
    const std::string target = m[2];
    const bool is_call = m[1] == "bl" || m[1] == "blx";
    if ((is_call || target != current) &&
        std::find(f.callees.begin(), f.callees.end(), target) == f.callees.end()) {
      f.callees.push_back(target);
    }
  } else if (std::regex_search(line, m, indirect_re) && line.find("bx\tlr") ==
             std::string::npos && line.find("bx lr") == std::string::npos) {
    f.indirect = true;
  }
}

// The .ci files: a node per function (defined ones carry "<n> bytes (<qualifier>)"), an edge
// per call site. COMDAT functions appear in several objects: keep the largest frame.
void CallGraph::read_ci(const std::string& file) {
  static const std::regex node_re(R"re(^node: \{ title: "([^"]+)" label: "([^"]*)")re");
  static const std::regex edge_re(
      R"re(^edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)")re");
  static const std::regex bytes_re(R"re((\d+) bytes \(([a-z,]+)\))re");
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, node_re)) {
      std::smatch b;
      const std::string label = m[2];
      if (!std::regex_search(label, b, bytes_re)) continue;   // declared only
      Node& node = nodes_[m[1]];
      node.frame = std::max(node.frame, std::stol(b[1]));
      node.known = true;
      node.origin = "ci";
      if (b[2] == "dynamic") node.dynamic = true;   // "dynamic,bounded" is an upper bound
    } else if (std::regex_search(line, m, edge_re)) {
      Node& node = nodes_[m[1]];
      if (m[2] == "__indirect_call") {
        node.indirect = true;
      } else if (std::find(node.callees.begin(), node.callees.end(), std::string(m[2])) ==
                 node.callees.end()) {
        node.callees.push_back(m[2]);
      }
    }
  }
}

// Library functions reached from the .ci graph (by a symbol name or an alias): their frames
// and calls from the disassembly, transitively.
void CallGraph::add_library_functions(const Image& image) {
  std::vector<std::string> pending;
  for (const auto& [name, node] : nodes_) {
    for (const std::string& callee : node.callees) pending.push_back(callee);
  }
  std::set<std::string> visited;
  while (!pending.empty()) {
    const std::string name = pending.back();
    pending.pop_back();
    if (!visited.insert(name).second) continue;
    auto existing = nodes_.find(name);
    if (existing != nodes_.end() && existing->second.known) continue;
    std::string label = name;
    const auto address = image.address_of.find(name);
    if (address != image.address_of.end()) {
      const auto at = image.label_at.find(address->second);
      if (at != image.label_at.end()) label = at->second;
    }
    const auto d = image.functions.find(label);
    if (d == image.functions.end()) continue;   // not in the image: stays unknown
    Node& node = nodes_[name];
    node.frame = d->second.frame;
    node.known = true;
    node.origin = "disassembly";
    node.dynamic = d->second.dynamic;
    node.indirect = d->second.indirect;
    for (const std::string& callee : d->second.callees) {
      if (std::find(node.callees.begin(), node.callees.end(), callee) == node.callees.end()) {
        node.callees.push_back(callee);
      }
      pending.push_back(callee);
    }
  }
}

CallGraph CallGraph::load(const ArmToolchain& toolchain, const std::vector<std::string>& ci_files,
                          const std::string& elf) {
  CallGraph graph;
  for (const std::string& file : ci_files) graph.read_ci(file);
  graph.add_library_functions(Image::read(toolchain, elf));
  return graph;
}

StackReport CallGraph::worst_stack(const std::string& root) const {
  StackReport report;
  report.root = root;
  // Depth-first with memo; a node on the current path seen again is a recursion.
  std::map<std::string, long> memo;
  std::map<std::string, std::string> next_on_path;
  std::vector<std::string> stack;
  std::set<std::string> on_stack;
  std::set<std::string> problems;

  std::function<long(const std::string&)> depth = [&](const std::string& name) -> long {
    if (const auto m = memo.find(name); m != memo.end()) return m->second;
    if (on_stack.count(name)) {
      if (report.cycle.empty()) {
        auto from = std::find(stack.begin(), stack.end(), name);
        for (auto it = from; it != stack.end(); ++it) report.cycle.push_back(demangle(*it));
        report.cycle.push_back(demangle(name));
      }
      return 0;
    }
    const auto n = nodes_.find(name);
    if (n == nodes_.end() || !n->second.known) {
      problems.insert("no stack information for " + demangle(name) +
                      " (not compiled with -fstack-usage and not in the image)");
      memo[name] = 0;
      return 0;
    }
    const Node& node = n->second;
    if (node.dynamic) problems.insert("dynamic stack frame in " + demangle(name));
    if (node.indirect) problems.insert("indirect call (function pointer) in " + demangle(name));
    stack.push_back(name);
    on_stack.insert(name);
    long worst = 0;
    std::string worst_callee;
    for (const std::string& callee : node.callees) {
      const long d = depth(callee);
      if (d > worst || worst_callee.empty()) {
        worst = d;
        worst_callee = callee;
      }
    }
    on_stack.erase(name);
    stack.pop_back();
    if (!worst_callee.empty()) next_on_path[name] = worst_callee;
    memo[name] = node.frame + worst;
    return node.frame + worst;
  };

  if (!has_function(root)) {
    report.problems.push_back("function " + root + " is not in the call graph");
    return report;
  }
  report.bytes = depth(root);
  std::set<std::string> seen;
  for (std::string name = root; !name.empty() && seen.insert(name).second;) {
    report.path.push_back(demangle(name));
    const auto node = nodes_.find(name);
    report.frames.push_back(node == nodes_.end() ? 0 : node->second.frame);
    report.sources.push_back(node == nodes_.end() ? "" : node->second.origin);
    const auto next = next_on_path.find(name);
    name = next == next_on_path.end() ? std::string() : next->second;
  }
  if (!report.cycle.empty()) {
    problems.insert("recursion: " + join(report.cycle, " -> "));
  }
  report.problems.assign(problems.begin(), problems.end());
  report.bounded = report.problems.empty();
  return report;
}

// ---- Image checks -----------------------------------------------------------------------

std::vector<std::string> allocation_symbols(const ArmToolchain& toolchain,
                                            const std::string& elf) {
  const std::string nm = run_checked({toolchain.nm, elf}, {}, 120, "arm-none-eabi-nm");
  static const std::set<std::string> names = {
      "malloc",   "free",     "calloc",   "realloc",  "memalign", "aligned_alloc",
      "posix_memalign", "valloc", "pvalloc", "_malloc_r", "_free_r", "_calloc_r",
      "_realloc_r", "_memalign_r", "_sbrk",  "sbrk",     "_sbrk_r"};
  static const std::regex line_re(R"(^(?:[0-9a-f]+)?\s+[A-Za-z]\s+(\S+)$)");
  std::set<std::string> found;
  std::istringstream lines(nm);
  std::string line;
  while (std::getline(lines, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, line_re)) continue;
    const std::string name = m[1];
    const bool operator_new_delete = name.rfind("_Znw", 0) == 0 || name.rfind("_Zna", 0) == 0 ||
                                     name.rfind("_Zdl", 0) == 0 || name.rfind("_Zda", 0) == 0;
    if (names.count(name) || operator_new_delete) found.insert(name);
  }
  return {found.begin(), found.end()};
}

SectionSizes section_sizes(const ArmToolchain& toolchain, const std::string& elf) {
  const std::string out = run_checked({toolchain.size, elf}, {}, 60, "arm-none-eabi-size");
  static const std::regex row_re(R"(\n\s*(\d+)\s+(\d+)\s+(\d+)\s)");
  std::smatch m;
  if (!std::regex_search(out, m, row_re)) {
    throw std::runtime_error("cannot read the output of arm-none-eabi-size: " + out);
  }
  SectionSizes sizes;
  sizes.text = std::stol(m[1]);
  sizes.data = std::stol(m[2]);
  sizes.bss = std::stol(m[3]);
  return sizes;
}

// ---- Build ------------------------------------------------------------------------------

namespace {

// The .ci files of the objects of the given CMake targets (their CMakeFiles/<target>.dir).
std::vector<std::string> ci_files_of(const fs::path& build_dir,
                                     const std::vector<std::string>& targets) {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(build_dir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".ci") continue;
    const std::string path = entry.path().string();
    for (const std::string& target : targets) {
      if (path.find("/CMakeFiles/" + target + ".dir/") != std::string::npos) {
        files.push_back(path);
        break;
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string model_prefix(const fs::path& firmware_dir) {
  std::vector<std::string> prefixes;
  if (fs::is_directory(firmware_dir / "model")) {
    for (const auto& entry : fs::directory_iterator(firmware_dir / "model")) {
      const std::string name = entry.path().filename().string();
      const std::string suffix = "_dynamics.h";
      if (name.size() > suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        prefixes.push_back(name.substr(0, name.size() - suffix.size()));
      }
    }
  }
  if (prefixes.size() != 1) {
    throw std::runtime_error(firmware_dir.string() +
                             ": not a firmware folder (expected one model/<prefix>_dynamics.h)");
  }
  return prefixes[0];
}

}  // namespace

// The numeric fallback's image: its allocation symbols and the stack of each entry point.
static void analyse_numeric_check(CortexM4Build& build) {
  build.numeric_allocations = allocation_symbols(build.toolchain, build.numeric_check_elf);
  const CallGraph graph = CallGraph::load(
      build.toolchain, ci_files_of(build.build_dir, {"mbgen_firmware", "mbgen_numeric_check"}),
      build.numeric_check_elf);
  for (const char* entry : {"mbgen_numeric_init", "mbgen_numeric_mass_matrix",
                            "mbgen_numeric_bias", "mbgen_numeric_coriolis",
                            "mbgen_numeric_inverse_dynamics",
                            "mbgen_numeric_inverse_dynamics_derivatives",
                            "mbgen_numeric_forward_dynamics"})
    build.numeric_stacks.push_back(graph.worst_stack(entry));
}

CortexM4Build build_cortex_m4(const std::string& firmware_dir, const std::string& build_dir,
                              const CortexM4Options& options) {
  CortexM4Build build;
  build.toolchain = find_arm_toolchain();
  const fs::path folder = fs::absolute(firmware_dir);
  const fs::path board = folder / "targets" / "cortex-m4";
  if (!fs::exists(board / "arm-none-eabi.cmake")) {
    throw std::runtime_error(folder.string() + ": no targets/cortex-m4 board support");
  }
  build.firmware_dir = folder.string();
  build.build_dir = fs::absolute(build_dir).string();
  build.prefix = model_prefix(folder);

  std::vector<std::string> configure = {
      "cmake", "-S", folder.string(), "-B", build.build_dir,
      "-DCMAKE_TOOLCHAIN_FILE=" + (board / "arm-none-eabi.cmake").string(),
      "-DMBGEN_BOARD=cortex-m4", "-DCMAKE_BUILD_TYPE=MinSizeRel",
      // The stack analysis reads the compiler's .ci side outputs, which a compiler cache
      // (CMAKE_<LANG>_COMPILER_LAUNCHER from the environment) does not restore on a hit.
      "-DCMAKE_C_COMPILER_LAUNCHER=", "-DCMAKE_CXX_COMPILER_LAUNCHER="};
  if (!options.replay_input_dir.empty()) {
    configure.push_back("-DMBGEN_REPLAY_INPUT_DIR=" +
                        fs::absolute(options.replay_input_dir).string());
  }
  if (!options.reconfigure_input_dir.empty()) {
    configure.push_back("-DMBGEN_RECONFIGURE_INPUT_DIR=" +
                        fs::absolute(options.reconfigure_input_dir).string());
  }
  run_checked(configure, {}, options.timeout_seconds, "configuring the Cortex-M4 build");
  run_checked({"cmake", "--build", build.build_dir, "-j2"}, {}, options.timeout_seconds,
              "building for the Cortex-M4");

  const fs::path images = fs::path(build.build_dir) / "targets" / "cortex-m4";
  build.firmware_elf = (images / (build.prefix + "_firmware.elf")).string();
  build.profile_elf = (images / "profile.elf").string();
  build.numeric_check_elf = (images / "numeric_check.elf").string();
  build.profile_dense_elf = (images / "profile_dense.elf").string();
  if (!options.replay_input_dir.empty()) build.replay_elf = (images / "replay.elf").string();
  if (!options.reconfigure_input_dir.empty()) {
    build.reconfigure_elf = (images / "reconfigure.elf").string();
    build.reconfigure_robustness_elf = (images / "reconfigure_robustness.elf").string();
  }
  for (const std::string& elf : {build.firmware_elf, build.profile_elf, build.numeric_check_elf,
                                 build.profile_dense_elf, build.replay_elf,
                                 build.reconfigure_elf, build.reconfigure_robustness_elf}) {
    if (!elf.empty() && !fs::exists(elf)) throw std::runtime_error("the build made no " + elf);
  }

  build.sizes = section_sizes(build.toolchain, build.firmware_elf);
  build.allocations = allocation_symbols(build.toolchain, build.firmware_elf);
  const CallGraph graph = CallGraph::load(
      build.toolchain,
      ci_files_of(build.build_dir, {"mbgen_firmware", build.prefix + "_firmware"}),
      build.firmware_elf);
  build.organism_step_stack = graph.worst_stack("mbgen_fw_organism_step");
  build.control_step_stack = graph.worst_stack("mbgen_fw_control_step");
  build.main_stack = graph.worst_stack("main");
  analyse_numeric_check(build);
  return build;
}

// ---- QEMU -------------------------------------------------------------------------------

std::vector<std::string> qemu_command(const ArmToolchain& toolchain, const std::string& elf,
                                      const std::string& output_file, int icount_shift) {
  // Semihosting output into a file (not the console QEMU shares with its monitor).
  return {toolchain.qemu.empty() ? "qemu-system-arm" : toolchain.qemu,
          "-M", "mps2-an386", "-nographic", "-monitor", "none", "-serial", "none",
          "-chardev", "file,id=mbgen_semihosting,path=" + output_file,
          "-semihosting-config", "enable=on,target=native,chardev=mbgen_semihosting",
          "-icount", fmt::format("shift={}", icount_shift), "-kernel", elf};
}

QemuRun run_on_qemu(const ArmToolchain& toolchain, const std::string& elf, int timeout_seconds,
                    int icount_shift) {
  require_qemu(toolchain);
  const fs::path output = scratch_file(fs::temp_directory_path().string(), "mbgen_qemu");
  const ToolRun r =
      run_process(qemu_command(toolchain, elf, output.string(), icount_shift), {},
                  timeout_seconds);
  QemuRun run;
  run.exit_code = r.exit_code;
  run.timed_out = r.timed_out;
  run.output = read_text_file(output.string());
  run.log = r.out + r.err;
  fs::remove(output);
  return run;
}

namespace {

QemuRun run_checked_on_qemu(const ArmToolchain& toolchain, const std::string& elf,
                            int timeout_seconds) {
  const QemuRun run = run_on_qemu(toolchain, elf, timeout_seconds);
  if (run.timed_out) {
    throw std::runtime_error(fmt::format("{} did not finish on QEMU within {} s; output:\n{}",
                                         elf, timeout_seconds, run.output));
  }
  if (run.exit_code != 0) {
    throw std::runtime_error(fmt::format("{} failed on QEMU (exit {}):\n{}{}", elf,
                                         run.exit_code, run.output, run.log));
  }
  return run;
}

}  // namespace

std::map<std::string, std::vector<double>> numeric_check_on_qemu(const ArmToolchain& toolchain,
                                                                 const std::string& elf,
                                                                 int timeout_seconds) {
  const QemuRun run = run_checked_on_qemu(toolchain, elf, timeout_seconds);
  std::map<std::string, std::vector<double>> results;
  std::istringstream lines(run.output);
  std::string line;
  bool done = false;
  static const std::regex entry_re(R"(^([a-z_]+) (\d+) ([0-9a-f]{8}|[0-9a-f]{16})$)");
  while (std::getline(lines, line)) {
    std::smatch m;
    if (line == "done") {
      done = true;
    } else if (std::regex_match(line, m, entry_re)) {
      std::vector<double>& values = results[m[1]];
      if (std::stoul(m[2]) != values.size())
        throw std::runtime_error("numeric_check.elf: entries out of order: " + line);
      const std::uint64_t bits = std::stoull(m[3], nullptr, 16);
      if (m[3].length() == 16) {
        double x;
        std::memcpy(&x, &bits, sizeof x);
        values.push_back(x);
      } else {
        const std::uint32_t bits32 = static_cast<std::uint32_t>(bits);
        float x;
        std::memcpy(&x, &bits32, sizeof x);
        values.push_back(x);
      }
    }
  }
  if (!done) throw std::runtime_error("numeric_check.elf output is incomplete:\n" + run.output);
  return results;
}

CortexM4Profile profile_on_qemu(const CortexM4Build& build, int timeout_seconds) {
  return profile_image_on_qemu(build.toolchain, build.profile_elf, timeout_seconds);
}

CortexM4Profile profile_image_on_qemu(const ArmToolchain& toolchain, const std::string& elf,
                                      int timeout_seconds) {
  const QemuRun run = run_checked_on_qemu(toolchain, elf, timeout_seconds);
  CortexM4Profile profile;
  std::istringstream lines(run.output);
  std::string line;
  bool done = false;
  static const std::regex count_re(R"(^([a-z_]+) (-?\d+)$)");
  static const std::regex ticks_re(R"(^calibration ticks_per_1000_instructions (\d+)$)");
  static const std::regex check_re(R"(^calibration check_known (\d+) check_measured (\d+)$)");
  static const std::regex stack_re(R"(^stack control_step (\d+)( overflow)?$)");
  while (std::getline(lines, line)) {
    std::smatch m;
    if (line == "done") {
      done = true;
    } else if (std::regex_match(line, m, ticks_re)) {
      profile.ticks_per_1000_instructions = std::stol(m[1]);
    } else if (std::regex_match(line, m, check_re)) {
      profile.check_known = std::stol(m[1]);
      profile.check_measured = std::stol(m[2]);
    } else if (std::regex_match(line, m, stack_re)) {
      if (m[2].matched) {
        throw std::runtime_error("profile.elf: the control step used more stack than painted");
      }
      profile.control_step_stack_bytes = std::stol(m[1]);
    } else if (std::regex_match(line, m, count_re) && m[1] != "checksum") {
      profile.instructions[m[1]] = std::stol(m[2]);
    }
  }
  if (!done) throw std::runtime_error("profile.elf output is incomplete:\n" + run.output);
  return profile;
}

// ---- Replay -----------------------------------------------------------------------------

void write_replay_input(const std::string& dir, const std::vector<std::vector<double>>& y,
                        int dof) {
  std::string text = fmt::format(
      "/* Generated replay input: the measured hinge angles of {} samples (rad), one row per\n"
      "   sample k = 0, 1, ... Rounded to mbgen_scalar by the compiler. */\n"
      "#ifndef MBGEN_REPLAY_INPUT_H\n#define MBGEN_REPLAY_INPUT_H\n\n"
      "#include \"mbgen_firmware.h\"\n\n#define MBGEN_REPLAY_STEPS {}\n\n"
      "static const mbgen_scalar mbgen_replay_y[MBGEN_REPLAY_STEPS][MBGEN_FW_DOF] = {{\n",
      y.size(), y.size());
  for (const std::vector<double>& row : y) {
    if (static_cast<int>(row.size()) != dof) {
      throw std::invalid_argument(fmt::format("replay input row has {} entries, expected {}",
                                              row.size(), dof));
    }
    text += "    {";
    for (int i = 0; i < dof; ++i) text += fmt::format("{}{:.17g}", i ? ", " : "", row[i]);
    text += "},\n";
  }
  text += "};\n\n#endif\n";
  fs::create_directories(dir);
  const fs::path target = fs::path(dir) / "replay_input.h";
  const fs::path temporary = fs::path(dir) / "replay_input.h.tmp";
  {
    std::ofstream out(temporary, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
  }
  fs::rename(temporary, target);
}

std::vector<std::vector<double>> parse_replay_output(const std::string& text) {
  std::vector<std::vector<double>> torques;
  std::istringstream lines(text);
  std::string line;
  long done_steps = -1;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string kind;
    words >> kind;
    if (kind == "done") {
      words >> done_steps;
      continue;
    }
    if (kind != "tau") continue;
    long k = -1;
    words >> k;
    if (k != static_cast<long>(torques.size())) {
      throw std::runtime_error("replay output out of order at: " + line);
    }
    std::vector<double> row;
    std::string hex;
    while (words >> hex) {
      const std::uint64_t bits = std::stoull(hex, nullptr, 16);
      if (hex.size() == 8) {
        const auto word = static_cast<std::uint32_t>(bits);
        float value;
        std::memcpy(&value, &word, sizeof value);
        row.push_back(value);
      } else if (hex.size() == 16) {
        double value;
        std::memcpy(&value, &bits, sizeof value);
        row.push_back(value);
      } else {
        throw std::runtime_error("replay output: bad number " + hex);
      }
    }
    torques.push_back(row);
  }
  if (done_steps < 0 || done_steps != static_cast<long>(torques.size())) {
    throw std::runtime_error("replay output is incomplete:\n" + text.substr(0, 2000));
  }
  return torques;
}

std::vector<std::vector<double>> replay_on_qemu(const CortexM4Build& build, int timeout_seconds) {
  if (build.replay_elf.empty()) {
    throw std::runtime_error("the Cortex-M4 build has no replay image (no replay input given)");
  }
  return parse_replay_output(
      run_checked_on_qemu(build.toolchain, build.replay_elf, timeout_seconds).output);
}

std::vector<std::vector<double>> replay_on_host(const std::string& firmware_dir,
                                                const std::string& build_dir,
                                                const std::string& replay_input_dir,
                                                const std::string& optimisation,
                                                int timeout_seconds) {
  const fs::path folder = fs::absolute(firmware_dir);
  const fs::path source = folder / "targets" / "cortex-m4" / "host-replay";
  const std::string build = fs::absolute(build_dir).string();
  run_checked({"cmake", "-S", source.string(), "-B", build, "-DCMAKE_BUILD_TYPE=None",
               "-DCMAKE_C_FLAGS=" + optimisation, "-DCMAKE_CXX_FLAGS=" + optimisation,
               "-DMBGEN_REPLAY_INPUT_DIR=" + fs::absolute(replay_input_dir).string()},
              {}, timeout_seconds, "configuring the host replay");
  run_checked({"cmake", "--build", build, "--target", "replay_host", "-j2"}, {},
              timeout_seconds, "building the host replay");
  const std::string out = run_checked({(fs::path(build) / "replay_host").string()}, {},
                                      timeout_seconds, "the host replay");
  return parse_replay_output(out);
}

}  // namespace mbgen::targets
