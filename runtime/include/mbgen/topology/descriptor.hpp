// The binary topology descriptor (docs/descriptor.md): what the modules report to the base over
// their docks, and its checked decoding. decode_descriptor turns bytes into a Descriptor whose
// every field is known good against the module library: the base first, parents before
// children, docks that exist and mate once, quarter-turn rotations, unique ids, finite numbers.
// Any other input returns an error code and the module it concerns; nothing is read outside
// [bytes, bytes + size). C++11, freestanding: no heap, no exceptions, no RTTI, no recursion.
#ifndef MBGEN_TOPOLOGY_DESCRIPTOR_HPP
#define MBGEN_TOPOLOGY_DESCRIPTOR_HPP

#include "mbgen/topology/descriptor_library.hpp"

#include <stdint.h>
#include <string.h>

namespace mbgen {
namespace descriptor {

// ---- The format (docs/descriptor.md, "Layout"). ------------------------------------------------

const uint8_t kMagic[4] = {'M', 'B', 'T', 'D'};
const uint16_t kVersion = 1;
const int kHeaderBytes = 92;
const int kModuleBytes = 8;
const int kChecksumBytes = 4;
const int kMaxIdBytes = 64;            // as a topology file's ids (docs/topology.md)
const uint16_t kNoParent = 0xFFFF;
const uint8_t kNoDock = 0xFF;
const uint8_t kLockedFlag = 0x01;
const double kMaxMagnitude = 1e6;      // as a topology file's numbers (docs/topology.md)

/// Why a descriptor was refused. kOk is 0; the values are stable (docs/descriptor.md).
enum Error {
  kOk = 0,
  kTruncated = 1,         // shorter than its header or than its size field says
  kBadMagic = 2,
  kBadVersion = 3,
  kTrailingBytes = 4,     // longer than its size field says
  kBadChecksum = 5,
  kNoModules = 6,
  kTooManyModules = 7,    // more than the decoder's compile-time capacity
  kSizeMismatch = 8,      // the counts and id lengths do not add up to the size
  kReservedNotZero = 9,
  kLibraryMismatch = 10,  // made against another module library
  kNotFinite = 11,
  kOutOfRange = 12,       // a number beyond kMaxMagnitude
  kUnknownType = 13,
  kBadFlags = 14,
  kBadId = 15,            // empty, longer than kMaxIdBytes, or a control character
  kDuplicateId = 16,
  kBadBase = 17,          // the first module has a parent or docking fields
  kSecondBase = 18,       // another module without a parent
  kParentNotBefore = 19,  // missing parent, or a cycle: the parent is not listed earlier
  kUnknownDock = 20,      // the type has no such dock
  kDockTaken = 21,        // two modules on one dock
  kBadRotation = 22,      // not 0-3 quarter turns
  kOverlap = 23,          // two module centres coincide at q = 0
  kTooManyJoints = 24,    // more joints than the resolver's compile-time capacity
  kBadJoint = 25          // the tree runtime refused a resolved joint (a bad library entry)
};

/// What decoding or resolving reports: the error and the module it concerns (-1: the whole).
struct Status {
  Error error;
  int module;
};

inline Status status(Error error, int module) {
  Status s = {error, module};
  return s;
}

/// A short English description of an error, for messages.
inline const char* error_text(Error error) {
  switch (error) {
    case kOk: return "ok";
    case kTruncated: return "truncated";
    case kBadMagic: return "not a topology descriptor (bad magic)";
    case kBadVersion: return "unsupported version";
    case kTrailingBytes: return "bytes after the end";
    case kBadChecksum: return "checksum mismatch (corrupted)";
    case kNoModules: return "no modules";
    case kTooManyModules: return "more modules than the capacity";
    case kSizeMismatch: return "the counts do not add up to the size";
    case kReservedNotZero: return "a reserved field is not zero";
    case kLibraryMismatch: return "made against another module library";
    case kNotFinite: return "a number is not finite";
    case kOutOfRange: return "a number is out of range";
    case kUnknownType: return "unknown module type";
    case kBadFlags: return "unknown flag bits";
    case kBadId: return "bad module id";
    case kDuplicateId: return "duplicate module id";
    case kBadBase: return "the base module has docking fields";
    case kSecondBase: return "a second module without a parent";
    case kParentNotBefore: return "the parent is missing or not listed before the module";
    case kUnknownDock: return "no such dock";
    case kDockTaken: return "two modules on one dock";
    case kBadRotation: return "rotation is not 0-3 quarter turns";
    case kOverlap: return "two modules in one place";
    case kTooManyJoints: return "more joints than the capacity";
    case kBadJoint: return "the tree runtime refused a joint";
  }
  return "unknown error";
}

/// CRC-32 (IEEE 802.3, reflected, as zlib's crc32), bitwise: no table in flash.
inline uint32_t crc32(const uint8_t* bytes, uint32_t size, uint32_t crc = 0) {
  crc = ~crc;
  for (uint32_t i = 0; i < size; ++i) {
    crc ^= bytes[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

// ---- Little-endian fields. --------------------------------------------------------------------

inline uint16_t read_u16(const uint8_t* p) {
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
inline uint32_t read_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
inline uint64_t read_u64(const uint8_t* p) {
  return static_cast<uint64_t>(read_u32(p)) | (static_cast<uint64_t>(read_u32(p + 4)) << 32);
}
inline double bits_to_double(uint64_t bits) {
  double x;
  memcpy(&x, &bits, sizeof x);
  return x;
}
inline uint64_t double_to_bits(double x) {
  uint64_t bits;
  memcpy(&bits, &x, sizeof bits);
  return bits;
}
inline void write_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void write_u32(uint8_t* p, uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<uint8_t>(v >> (8 * k));
}
inline void write_u64(uint8_t* p, uint64_t v) {
  for (int k = 0; k < 8; ++k) p[k] = static_cast<uint8_t>(v >> (8 * k));
}

// ---- The decoded descriptor. ------------------------------------------------------------------

/// One module as decoded: indices into the library's types, the parent's docks and its own.
struct Module {
  int type;
  int parent;             // index of the parent module, -1 for the base (module 0)
  int parent_dock;        // -1 for the base
  int dock;               // its own mating dock, -1 for the base
  int rotation;           // quarter turns about the dock normal, 0-3
  bool locked;
  int id_length;
  char id[kMaxIdBytes + 1];   // NUL-terminated
};

template <int MaxModules>
struct Descriptor {
  static_assert(MaxModules > 0 && MaxModules <= 32767, "module indices are int16_t in child");
  static const int kCapacity = MaxModules;
  uint32_t library;               // the module library's fingerprint
  double gravity[3];              // world, m/s^2
  double base_position[3];        // the base module's origin, world, m
  double base_rpy[3];             // its orientation, R = Rz(yaw) Ry(pitch) Rx(roll), rad
  int module_count;
  Module modules[MaxModules];
  // child[m][d]: the module docked at dock d of module m, -1 if free, -2 if it is m's own
  // mating dock (to its parent).
  int16_t child[MaxModules][kMaxDocks];
};

namespace detail {

inline bool finite(double x) { return x == x && x - x == 0.0; }

// The doubles from offset 20: gravity, base position, base rpy; finite and in range.
template <int MaxModules>
inline Error read_header_numbers(const uint8_t* bytes, Descriptor<MaxModules>& out) {
  double* fields[3] = {out.gravity, out.base_position, out.base_rpy};
  for (int f = 0; f < 3; ++f) {
    for (int k = 0; k < 3; ++k) {
      const double x = bits_to_double(read_u64(bytes + 20 + 24 * f + 8 * k));
      if (!finite(x)) return kNotFinite;
      if (x > kMaxMagnitude || x < -kMaxMagnitude) return kOutOfRange;
      fields[f][k] = x;
    }
  }
  return kOk;
}

// The header's framing: magic, version, size, checksum, counts. Sets the module count.
template <int MaxModules>
inline Error check_framing(const uint8_t* bytes, uint32_t size, Descriptor<MaxModules>& out) {
  if (bytes == 0 || size < static_cast<uint32_t>(kHeaderBytes + kChecksumBytes))
    return kTruncated;
  if (memcmp(bytes, kMagic, 4) != 0) return kBadMagic;
  if (read_u16(bytes + 4) != kVersion) return kBadVersion;
  const uint32_t total = read_u32(bytes + 8);
  if (total > size) return kTruncated;
  if (total < size) return kTrailingBytes;
  if (crc32(bytes, size - kChecksumBytes) != read_u32(bytes + size - kChecksumBytes))
    return kBadChecksum;
  const int count = read_u16(bytes + 6);
  if (count == 0) return kNoModules;
  if (count > MaxModules) return kTooManyModules;
  const uint32_t id_bytes = read_u16(bytes + 16);
  if (static_cast<uint32_t>(kHeaderBytes + kChecksumBytes) +
          static_cast<uint32_t>(count) * kModuleBytes + id_bytes != size)
    return kSizeMismatch;
  if (read_u16(bytes + 18) != 0) return kReservedNotZero;
  out.module_count = count;
  out.library = read_u32(bytes + 12);
  return kOk;
}

// Module i's record, without its links: type, flags, id length.
inline Error read_record(const uint8_t* r, const ModuleLibrary& library, Module& m) {
  m.type = r[0];
  if (m.type >= library.type_count) return kUnknownType;
  if ((r[1] & ~kLockedFlag) != 0) return kBadFlags;
  m.locked = (r[1] & kLockedFlag) != 0;
  const uint16_t parent = read_u16(r + 2);
  m.parent = parent == kNoParent ? -1 : parent;
  m.parent_dock = r[4] == kNoDock ? -1 : r[4];
  m.dock = r[5] == kNoDock ? -1 : r[5];
  m.rotation = r[6];
  m.id_length = r[7];
  if (m.id_length < 1 || m.id_length > kMaxIdBytes) return kBadId;
  return kOk;
}

// Module i's id from the id table at `ids` (`left` bytes remain), NUL-terminated.
inline Error read_id(const uint8_t* ids, uint32_t left, Module& m) {
  if (static_cast<uint32_t>(m.id_length) > left) return kSizeMismatch;
  for (int k = 0; k < m.id_length; ++k) {
    if (ids[k] < 0x20 || ids[k] == 0x7f) return kBadId;
    m.id[k] = static_cast<char>(ids[k]);
  }
  m.id[m.id_length] = '\0';
  return kOk;
}

// Module i's links: the base is module 0 with no docking fields; every other module has an
// earlier parent (so there is no cycle), docks that exist, and a quarter-turn rotation.
template <int MaxModules>
inline Error check_links(const ModuleLibrary& library, int i, Descriptor<MaxModules>& d) {
  const Module& m = d.modules[i];
  if (i == 0)
    return (m.parent == -1 && m.parent_dock == -1 && m.dock == -1 && m.rotation == 0)
               ? kOk
               : kBadBase;
  if (m.parent == -1) return kSecondBase;
  if (m.parent >= i) return kParentNotBefore;
  const Module& p = d.modules[m.parent];
  if (m.parent_dock < 0 || m.parent_dock >= library.types[p.type].dock_count)
    return kUnknownDock;
  if (m.dock < 0 || m.dock >= library.types[m.type].dock_count) return kUnknownDock;
  if (m.rotation > 3) return kBadRotation;
  if (d.child[m.parent][m.parent_dock] != -1) return kDockTaken;
  d.child[m.parent][m.parent_dock] = static_cast<int16_t>(i);
  d.child[i][m.dock] = -2;
  return kOk;
}

inline bool same_id(const Module& a, const Module& b) {
  return a.id_length == b.id_length && memcmp(a.id, b.id, static_cast<size_t>(a.id_length)) == 0;
}

}  // namespace detail

/// Decodes and checks `size` bytes against `library`. On an error `out` is unusable (its
/// module_count is 0) and the status names the first bad module (-1: the header).
template <int MaxModules>
Status decode_descriptor(const uint8_t* bytes, uint32_t size, const ModuleLibrary& library,
                         Descriptor<MaxModules>& out) {
  out.module_count = 0;
  Error e = detail::check_framing(bytes, size, out);
  if (e == kOk && out.library != library.fingerprint) e = kLibraryMismatch;
  if (e == kOk) e = detail::read_header_numbers(bytes, out);
  if (e != kOk) {
    out.module_count = 0;
    return status(e, -1);
  }
  const int count = out.module_count;
  const uint8_t* ids = bytes + kHeaderBytes + count * kModuleBytes;
  uint32_t id_left = read_u16(bytes + 16);
  for (int i = 0; i < count; ++i)
    for (int k = 0; k < kMaxDocks; ++k) out.child[i][k] = -1;
  for (int i = 0; i < count && e == kOk; ++i) {
    Module& m = out.modules[i];
    e = detail::read_record(bytes + kHeaderBytes + i * kModuleBytes, library, m);
    if (e == kOk) e = detail::read_id(ids, id_left, m);
    if (e == kOk) e = detail::check_links(library, i, out);
    for (int j = 0; j < i && e == kOk; ++j)
      if (detail::same_id(out.modules[j], m)) e = kDuplicateId;
    if (e != kOk) {
      out.module_count = 0;
      return status(e, i);
    }
    ids += m.id_length;
    id_left -= static_cast<uint32_t>(m.id_length);
  }
  if (id_left != 0) {
    out.module_count = 0;
    return status(kSizeMismatch, -1);
  }
  return status(kOk, -1);
}

}  // namespace descriptor
}  // namespace mbgen

#endif  // MBGEN_TOPOLOGY_DESCRIPTOR_HPP
