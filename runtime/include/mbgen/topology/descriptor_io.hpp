// The host side of the binary topology descriptor (docs/descriptor.md): encoding a topology
// file's organism, the built-in module library as the freestanding resolver's table, the
// canonical topology hash and the firmware's copy of the library. Decoding and resolving are
// the freestanding headers' (descriptor.hpp, descriptor_resolve.hpp, descriptor_hash.hpp),
// which the host uses as they are.
#pragma once

#include "mbgen/topology/descriptor_library.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace mbgen {

/// The built-in module library (runtime/modules/library.json) as the freestanding table: type
/// index = position of the name in sorted order, dock index = position in the type's docks
/// (front, rear, left, right, then the others by name).
const descriptor::ModuleLibrary& descriptor_module_library();

/// The names of the library's types, and of the docks of type `type`, in index order.
const std::vector<std::string>& descriptor_type_names();
const std::vector<std::string>& descriptor_dock_names(int type);

/// The descriptor of a parsed topology document `doc` that resolved to `model` (its modules in
/// the file's order). Throws InputError naming `label` and the JSON path when the organism
/// cannot be carried: a type that is not built in or that the file redefines in module_types.
std::vector<std::uint8_t> encode_descriptor(const nlohmann::json& doc, const ResolvedModel& model,
                                            const std::string& label);

/// Reads, resolves and encodes a topology file. Throws InputError (also for a resolved-model
/// file, which has no modules).
std::vector<std::uint8_t> encode_descriptor_file(const std::string& path);

/// The canonical topology hash (descriptor_hash.hpp) of a descriptor, which must decode
/// against the built-in library; throws std::invalid_argument with the decoder's error if not.
std::uint64_t topology_hash(const std::vector<std::uint8_t>& descriptor);

/// The hash as 16 lower-case hex digits, as `mbgen describe` prints it.
std::string topology_hash_text(std::uint64_t hash);

/// The C++11 source of the library table for a firmware folder (src/mbgen_module_library.hpp):
/// `mbgen_module_library::kLibrary`, every number exact to the last bit.
std::string module_library_source(const std::string& banner);

}  // namespace mbgen
