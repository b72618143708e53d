// libFuzzer target: the freestanding descriptor decoder and resolver (docs/descriptor.md). Each
// input is decoded as it is, and again with its size field and checksum made right, so that the
// checks behind the checksum see arbitrary bytes. Contract: refused with a known error code, or
// accepted, hashed, and then resolved or refused, and a resolved table builds a tree model whose
// mass matrix at q = 0 is finite.
#include "mbgen/dynamics/tree/crba.hpp"
#include "mbgen/dynamics/tree/model.hpp"
#include "mbgen/dynamics/tree/workspace.hpp"
#include "mbgen/topology/descriptor.hpp"
#include "mbgen/topology/descriptor_hash.hpp"
#include "mbgen/topology/descriptor_io.hpp"
#include "mbgen/topology/descriptor_resolve.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

namespace {

namespace d = mbgen::descriptor;
constexpr int kModules = 64, kJoints = 48;

void check(const std::uint8_t* data, std::size_t size) {
  static auto decoded = std::make_unique<d::Descriptor<kModules>>();
  static auto ws = std::make_unique<d::ResolveWorkspace<kModules>>();
  static auto table = std::make_unique<d::JointTable<kJoints>>();
  static auto model = std::make_unique<mbgen::tree::Model<double, kJoints>>();
  static auto tree_ws = std::make_unique<mbgen::tree::Workspace<double, kJoints>>();
  const d::ModuleLibrary& library = mbgen::descriptor_module_library();
  d::Status s = d::decode_descriptor(data, static_cast<std::uint32_t>(size), library, *decoded);
  if (s.error == d::kOk) {
    (void)d::topology_hash(*decoded);
    s = d::resolve_descriptor(*decoded, library, *ws, *table);
  }
  if (std::strcmp(d::error_text(s.error), "unknown error") == 0) __builtin_trap();
  if (s.error != d::kOk) return;
  if (mbgen::tree::build_model(table->joints, table->nv, table->gravity, *model).error !=
      mbgen::tree::kOk)
    __builtin_trap();
  std::vector<double> q(static_cast<std::size_t>(table->nv), 0.0);
  std::vector<double> M(q.size() * q.size());
  mbgen::tree::mass_matrix(*model, *tree_ws, q.data(), M.data());
  for (double x : M)
    if (!std::isfinite(x)) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check(data, size);
  const std::size_t smallest = d::kHeaderBytes + d::kChecksumBytes;
  if (size >= smallest && size < (std::size_t(1) << 20)) {
    std::vector<std::uint8_t> sealed(data, data + size);
    d::write_u32(sealed.data() + 8, static_cast<std::uint32_t>(size));
    d::write_u32(sealed.data() + size - 4,
                 d::crc32(sealed.data(), static_cast<std::uint32_t>(size - 4)));
    check(sealed.data(), sealed.size());
  }
  return 0;
}
