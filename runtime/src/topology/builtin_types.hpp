// The built-in module types as topology.cpp reads them (runtime/modules/library.json), in the
// freestanding table's form, for the descriptor (descriptor.cpp, docs/descriptor.md).
#pragma once

#include "mbgen/topology/descriptor_library.hpp"

#include <string>
#include <vector>

namespace mbgen {

struct BuiltinTypeEntry {
  std::string name;
  std::vector<std::string> dock_names;   // in dock index order
  descriptor::ModuleTypeSpec spec;       // spec.name points into `name`: keep the entry alive
};

/// Sorted by name (the descriptor's type index); built once.
const std::vector<BuiltinTypeEntry>& builtin_type_entries();

/// The nearest multiple of 90 degrees to `degrees`, in quarter turns modulo 4 (0-3), as the
/// resolver rounds a docking rotation.
int quarter_turn_count(double degrees);

}  // namespace mbgen
