// The host side of the topology descriptor (docs/descriptor.md): the built-in library as the
// freestanding table, the encoder of a topology file's organism, the hash through the
// freestanding decoder, and the firmware's copy of the table.
#include "mbgen/topology/descriptor_io.hpp"

#include "builtin_types.hpp"
#include "json_checks.hpp"
#include "mbgen/topology/descriptor.hpp"
#include "mbgen/topology/descriptor_hash.hpp"
#include "mbgen/topology/model_io.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

namespace mbgen {

namespace {

using json_checks::Diagnostics;
using json_checks::index_path;
using json_checks::key_path;
using json_checks::quote;

const char* const kFormatDoc = "docs/descriptor.md";

std::vector<descriptor::ModuleTypeSpec> library_specs() {
  std::vector<descriptor::ModuleTypeSpec> specs;
  for (const BuiltinTypeEntry& e : builtin_type_entries()) specs.push_back(e.spec);
  return specs;
}

int index_of(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

// Module i's record: type, flags, parent, docks, rotation, id length.
void put_module(const ModuleInfo& m, int type, int parent, const ModuleInfo* parent_info,
                std::uint8_t* r) {
  r[0] = static_cast<std::uint8_t>(type);
  r[1] = m.locked ? descriptor::kLockedFlag : 0;
  descriptor::write_u16(r + 2, parent < 0 ? descriptor::kNoParent
                                          : static_cast<std::uint16_t>(parent));
  r[4] = r[5] = descriptor::kNoDock;
  r[6] = 0;
  if (parent_info) {
    const int parent_type = index_of(descriptor_type_names(), parent_info->type);
    r[4] = static_cast<std::uint8_t>(index_of(descriptor_dock_names(parent_type), m.parent_dock));
    r[5] = static_cast<std::uint8_t>(index_of(descriptor_dock_names(type), m.dock));
    // The resolver has checked that it is a multiple of 90 degrees: every type in a
    // descriptor is built in, and built-in docks are square.
    r[6] = static_cast<std::uint8_t>(quarter_turn_count(m.rotation_deg));
  }
  r[7] = static_cast<std::uint8_t>(m.id.size());
}

// The types a descriptor cannot carry: not built in, or redefined by the file.
void check_types(const nlohmann::json& doc, const ResolvedModel& model, Diagnostics& diag) {
  const bool has_own = doc.is_object() && doc.contains("module_types") &&
                       doc["module_types"].is_object();
  for (std::size_t i = 0; i < model.modules.size(); ++i) {
    const std::string& type = model.modules[i].type;
    const std::string path = key_path(index_path("modules", i), "type");
    if (has_own && doc["module_types"].contains(type)) {
      diag.error(path, fmt::format("type {} is defined in this file's module_types; a "
                                   "descriptor carries only the built-in types ({}), whose "
                                   "geometry the firmware holds in flash ({})",
                                   quote(type), json_checks::join(descriptor_type_names()),
                                   kFormatDoc));
    } else if (index_of(descriptor_type_names(), type) < 0) {
      diag.error(path, "type " + quote(type) + " is not built in; a descriptor carries only " +
                           json_checks::join(descriptor_type_names()));
    }
  }
}

std::array<double, 3> base_field(const nlohmann::json& doc, const char* key) {
  std::array<double, 3> v{0.0, 0.0, 0.0};
  if (doc.contains("base") && doc["base"].is_object() && doc["base"].contains(key))
    for (int k = 0; k < 3; ++k) v[static_cast<std::size_t>(k)] = doc["base"][key][k].get<double>();
  return v;
}

// Header fields but the size and the id table's length.
void put_header(const nlohmann::json& doc, const ResolvedModel& model, std::uint8_t* h) {
  for (int k = 0; k < 4; ++k) h[k] = descriptor::kMagic[k];
  descriptor::write_u16(h + 4, descriptor::kVersion);
  descriptor::write_u16(h + 6, static_cast<std::uint16_t>(model.modules.size()));
  descriptor::write_u32(h + 12, descriptor_module_library().fingerprint);
  descriptor::write_u16(h + 18, 0);
  const std::array<double, 3> fields[3] = {
      {model.gravity.x(), model.gravity.y(), model.gravity.z()},
      base_field(doc, "position"), base_field(doc, "rpy")};
  for (int f = 0; f < 3; ++f)
    for (int k = 0; k < 3; ++k)
      descriptor::write_u64(h + 20 + 24 * f + 8 * k,
                            descriptor::double_to_bits(fields[f][static_cast<std::size_t>(k)]));
}

}  // namespace

const descriptor::ModuleLibrary& descriptor_module_library() {
  static const std::vector<descriptor::ModuleTypeSpec> specs = library_specs();
  static const descriptor::ModuleLibrary library = {
      descriptor::crc32(reinterpret_cast<const std::uint8_t*>(builtin_module_library_json().data()),
                        static_cast<std::uint32_t>(builtin_module_library_json().size())),
      static_cast<int>(specs.size()), specs.data()};
  return library;
}

const std::vector<std::string>& descriptor_type_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const BuiltinTypeEntry& e : builtin_type_entries()) out.push_back(e.name);
    return out;
  }();
  return names;
}

const std::vector<std::string>& descriptor_dock_names(int type) {
  return builtin_type_entries().at(static_cast<std::size_t>(type)).dock_names;
}

std::vector<std::uint8_t> encode_descriptor(const nlohmann::json& doc, const ResolvedModel& model,
                                            const std::string& label) {
  Diagnostics diag(label);
  if (model.modules.empty())
    diag.error("", "a resolved-model file has no modules; a descriptor is made from a topology "
                   "file");
  check_types(doc, model, diag);
  std::size_t id_bytes = 0;
  for (const ModuleInfo& m : model.modules) id_bytes += m.id.size();
  if (id_bytes > 0xFFFF)
    diag.error("modules", fmt::format("the module ids take {} bytes, more than a descriptor's "
                                      "65535 ({})", id_bytes, kFormatDoc));
  diag.throw_if_any();

  const std::size_t n = model.modules.size();
  const std::size_t size = descriptor::kHeaderBytes + n * descriptor::kModuleBytes + id_bytes +
                           descriptor::kChecksumBytes;
  std::vector<std::uint8_t> out(size, 0);
  put_header(doc, model, out.data());
  descriptor::write_u32(out.data() + 8, static_cast<std::uint32_t>(size));
  descriptor::write_u16(out.data() + 16, static_cast<std::uint16_t>(id_bytes));
  std::map<std::string, int> index;
  std::size_t id_at = descriptor::kHeaderBytes + n * descriptor::kModuleBytes;
  for (std::size_t i = 0; i < n; ++i) {
    const ModuleInfo& m = model.modules[i];
    const int parent = m.parent.empty() ? -1 : index.at(m.parent);
    put_module(m, index_of(descriptor_type_names(), m.type), parent,
               parent < 0 ? nullptr : &model.modules[static_cast<std::size_t>(parent)],
               out.data() + descriptor::kHeaderBytes + i * descriptor::kModuleBytes);
    std::copy(m.id.begin(), m.id.end(), out.begin() + static_cast<std::ptrdiff_t>(id_at));
    id_at += m.id.size();
    index[m.id] = static_cast<int>(i);
  }
  const std::uint32_t crc =
      descriptor::crc32(out.data(), static_cast<std::uint32_t>(size - descriptor::kChecksumBytes));
  descriptor::write_u32(out.data() + size - descriptor::kChecksumBytes, crc);
  return out;
}

std::vector<std::uint8_t> encode_descriptor_file(const std::string& path) {
  const nlohmann::json doc = parse_model_json(read_model_file(path), path);
  if (doc.is_object() && doc.contains("joints"))
    throw InputError({path + ": a resolved-model file has no modules; a descriptor is made "
                             "from a topology file (" + kFormatDoc + ")"});
  return encode_descriptor(doc, resolve_topology(doc, path), path);
}

std::uint64_t topology_hash(const std::vector<std::uint8_t>& bytes) {
  typedef descriptor::Descriptor<static_cast<int>(kMaxModules)> Decoded;
  const auto decoded = std::make_unique<Decoded>();
  const descriptor::Status s = descriptor::decode_descriptor(
      bytes.data(), static_cast<std::uint32_t>(bytes.size()), descriptor_module_library(),
      *decoded);
  if (s.error != descriptor::kOk)
    throw std::invalid_argument(fmt::format("descriptor refused: {} (error {}, module {})",
                                            descriptor::error_text(s.error),
                                            static_cast<int>(s.error), s.module));
  return descriptor::topology_hash(*decoded);
}

std::string topology_hash_text(std::uint64_t hash) { return fmt::format("{:016x}", hash); }

namespace {

// A double as C++ source that reads back exactly; infinities as HUGE_VAL.
std::string number_source(double x) {
  if (std::isinf(x)) return x > 0 ? "HUGE_VAL" : "-HUGE_VAL";
  return fmt::format("{}", x);   // the shortest text that reads back exactly
}

std::string numbers_source(const double* x, int count) {
  std::string out = "{";
  for (int k = 0; k < count; ++k) out += (k ? ", " : "") + number_source(x[k]);
  return out + "}";
}

std::string type_source(const descriptor::ModuleTypeSpec& t) {
  std::string docks;
  for (int d = 0; d < t.dock_count; ++d)
    docks += fmt::format("      {{{}, {}}},\n", numbers_source(t.docks[d].position, 3),
                         numbers_source(t.docks[d].frame, 9));
  return fmt::format(
      "  {{\"{}\", {}, {}, {},\n   {}, {}, {},\n   {}, {}, {}, {},\n   {{\n{}    }}}},\n",
      t.name, number_source(t.mass), numbers_source(t.com, 3), numbers_source(t.inertia, 6),
      t.joint_type == 0 ? "mbgen::tree::kRevolute" : "mbgen::tree::kPrismatic",
      numbers_source(t.axis, 3), numbers_source(t.point, 3), number_source(t.lower),
      number_source(t.upper), number_source(t.effort), t.dock_count, docks);
}

}  // namespace

std::string module_library_source(const std::string& banner) {
  const descriptor::ModuleLibrary& library = descriptor_module_library();
  std::string types;
  for (int t = 0; t < library.type_count; ++t) types += type_source(library.types[t]);
  return fmt::format(
      "// {}\n// The built-in module library (mbgen's runtime/modules/library.json) for the "
      "descriptor\n// resolver (mbgen/topology/descriptor_resolve.hpp): type index = position, "
      "dock index =\n// position in docks. Name, mass, com, inertia (xx, yy, zz, xy, xz, yz), "
      "joint type, axis,\n// point, limits, effort, docks (position, frame row-major).\n"
      "#ifndef MBGEN_MODULE_LIBRARY_HPP\n#define MBGEN_MODULE_LIBRARY_HPP\n\n"
      "#include \"mbgen/dynamics/tree/joint_spec.hpp\"\n"
      "#include \"mbgen/topology/descriptor_library.hpp\"\n\n#include <math.h>\n\n"
      "namespace mbgen_module_library {{\n\nconst mbgen::descriptor::ModuleTypeSpec kTypes[{}] = "
      "{{\n{}}};\n\n// The CRC-32 of the library file's text, which descriptors carry.\n"
      "const mbgen::descriptor::ModuleLibrary kLibrary = {{0x{:08x}u, {}, kTypes}};\n\n"
      "}}  // namespace mbgen_module_library\n\n#endif  // MBGEN_MODULE_LIBRARY_HPP\n",
      banner, library.type_count, types, library.fingerprint, library.type_count);
}

}  // namespace mbgen
