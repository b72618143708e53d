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

}  // namespace mbgen
