// The built-in module library as the freestanding descriptor resolver sees it
// (docs/descriptor.md): one plain table entry per module type, indexed as the descriptor's type
// byte. The host fills it from runtime/modules/library.json (mbgen::descriptor_module_library);
// a firmware folder carries the same numbers as a static table written from that file
// (src/mbgen_module_library.hpp), so module geometry has one source. C++11, freestanding.
#ifndef MBGEN_TOPOLOGY_DESCRIPTOR_LIBRARY_HPP
#define MBGEN_TOPOLOGY_DESCRIPTOR_LIBRARY_HPP

#include <stdint.h>

namespace mbgen {
namespace descriptor {

/// The most docks of one module type (the built-in types have four).
const int kMaxDocks = 8;

/// A dock in the module's frame: its centre and its frame, columns x = normal, y = up x normal,
/// z = up, row-major.
struct DockSpec {
  double position[3];
  double frame[9];
};

/// A module type: its mass distribution in its own frame, its joint, its docks.
struct ModuleTypeSpec {
  const char* name;
  double mass;
  double com[3];
  double inertia[6];      // about the com, module axes: xx, yy, zz, xy, xz, yz
  int joint_type;         // tree::kRevolute or tree::kPrismatic
  double axis[3];         // in the module's frame
  double point[3];
  double lower, upper;    // software limits (-HUGE_VAL, HUGE_VAL: none)
  double effort;          // HUGE_VAL: none
  int dock_count;         // at most kMaxDocks
  DockSpec docks[kMaxDocks];   // front, rear, left, right, then the others by name
};

/// The table and its fingerprint: the CRC-32 of the library file's text, which a descriptor
/// carries, so that a descriptor made against another library is refused.
struct ModuleLibrary {
  uint32_t fingerprint;
  int type_count;
  const ModuleTypeSpec* types;
};

}  // namespace descriptor
}  // namespace mbgen

#endif  // MBGEN_TOPOLOGY_DESCRIPTOR_LIBRARY_HPP
