// The canonical topology hash (docs/descriptor.md, "The topology hash"): FNV-1a 64 of a
// traversal of the module tree from the base in which each module's children come in the order
// of the parent's docks, so that it does not depend on the order the modules are listed in.
// It covers the module library's fingerprint, gravity, the base pose, and per module its id,
// type, locked flag, own dock, rotation and the parent dock it hangs from. The host computes it
// with this same code from the descriptor of a topology file. C++11, freestanding, no
// recursion.
#ifndef MBGEN_TOPOLOGY_DESCRIPTOR_HASH_HPP
#define MBGEN_TOPOLOGY_DESCRIPTOR_HASH_HPP

#include "mbgen/topology/descriptor.hpp"

#include <stdint.h>

namespace mbgen {
namespace descriptor {

namespace detail {

struct Fnv1a {
  uint64_t h;
  Fnv1a() : h(0xcbf29ce484222325ull) {}
  void byte(uint8_t b) {
    h ^= b;
    h *= 0x100000001b3ull;
  }
  void bytes(const void* p, int n) {
    const uint8_t* b = static_cast<const uint8_t*>(p);
    for (int k = 0; k < n; ++k) byte(b[k]);
  }
  void u32(uint32_t v) {
    for (int k = 0; k < 4; ++k) byte(static_cast<uint8_t>(v >> (8 * k)));
  }
  // A number's IEEE bits, little-endian; -0 hashes as +0.
  void number(double x) {
    const uint64_t bits = x == 0.0 ? 0u : double_to_bits(x);
    for (int k = 0; k < 8; ++k) byte(static_cast<uint8_t>(bits >> (8 * k)));
  }
  void module(const Module& m) {
    byte(static_cast<uint8_t>(m.id_length));
    bytes(m.id, m.id_length);
    byte(static_cast<uint8_t>(m.type));
    byte(m.locked ? kLockedFlag : 0);
    byte(m.dock < 0 ? kNoDock : static_cast<uint8_t>(m.dock));
    byte(static_cast<uint8_t>(m.rotation));
  }
};

}  // namespace detail

/// The hash of a decoded descriptor (decode_descriptor returned kOk); 0 for an empty one.
template <int MaxModules>
uint64_t topology_hash(const Descriptor<MaxModules>& d) {
  if (d.module_count <= 0) return 0;
  detail::Fnv1a f;
  f.bytes("MBTH", 4);
  f.byte(static_cast<uint8_t>(kVersion));
  f.u32(d.library);
  for (int k = 0; k < 3; ++k) f.number(d.gravity[k]);
  for (int k = 0; k < 3; ++k) f.number(d.base_position[k]);
  for (int k = 0; k < 3; ++k) f.number(d.base_rpy[k]);
  // Depth-first from the base: a module, then per occupied dock (ascending) the dock's index
  // and the subtree on it, then kNoDock to close the module.
  int stack[MaxModules], next_dock[MaxModules];
  int top = 0;
  stack[0] = 0;
  next_dock[0] = 0;
  f.module(d.modules[0]);
  while (top >= 0) {
    const int m = stack[top];
    int dock = next_dock[top];
    while (dock < kMaxDocks && d.child[m][dock] < 0) ++dock;
    if (dock == kMaxDocks) {
      f.byte(kNoDock);
      --top;
      continue;
    }
    next_dock[top] = dock + 1;
    const int c = d.child[m][dock];
    f.byte(static_cast<uint8_t>(dock));
    f.module(d.modules[c]);
    ++top;
    stack[top] = c;
    next_dock[top] = 0;
  }
  return f.h;
}

}  // namespace descriptor
}  // namespace mbgen

#endif  // MBGEN_TOPOLOGY_DESCRIPTOR_HASH_HPP
