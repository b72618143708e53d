// The binary topology descriptor (docs/descriptor.md): the host encoder, the freestanding
// decoder and resolver, the canonical hash. The resolver must build the joint table the host
// resolver (topology.cpp) builds from the same file, to 1e-12, on every example and on random
// module trees; every malformed input is refused with its error code.
#include "mbgen/dynamics/model.hpp"
#include "mbgen/topology/descriptor.hpp"
#include "mbgen/topology/descriptor_hash.hpp"
#include "mbgen/topology/descriptor_io.hpp"
#include "mbgen/topology/descriptor_resolve.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/process.hpp"
#include "support/random_topologies.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace d = mbgen::descriptor;
using json = nlohmann::json;
using Bytes = std::vector<std::uint8_t>;

constexpr int kModules = 64;
constexpr int kJoints = 48;
using Decoded = d::Descriptor<kModules>;
using Table = d::JointTable<kJoints>;

// Decoding and resolving in one, the way a module does it.
struct Resolved {
  d::Status status{d::kOk, -1};
  std::unique_ptr<Decoded> descriptor = std::make_unique<Decoded>();
  std::unique_ptr<Table> table = std::make_unique<Table>();
};

Resolved decode_and_resolve(const Bytes& bytes) {
  Resolved r;
  const d::ModuleLibrary& library = mbgen::descriptor_module_library();
  r.status = d::decode_descriptor(bytes.data(), static_cast<std::uint32_t>(bytes.size()),
                                  library, *r.descriptor);
  if (r.status.error != d::kOk) return r;
  auto ws = std::make_unique<d::ResolveWorkspace<kModules>>();
  r.status = d::resolve_descriptor(*r.descriptor, library, *ws, *r.table);
  return r;
}

json read_json(const std::string& path) {
  return mbgen::parse_model_json(mbgen::read_model_file(path), path);
}

// The topology files of the examples (organisms, reconfiguration scenarios) and the good test
// data whose types are all built in.
std::vector<std::string> builtin_topologies() {
  std::vector<std::string> files;
  for (const std::string& dir : {std::string(MBGEN_SOURCE_DIR) + "/examples/topologies",
                                 std::string(MBGEN_SOURCE_DIR) + "/examples/reconfiguration",
                                 std::string(MBGEN_TEST_DATA) + "/topologies/good"}) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().extension() != ".json") continue;
      const json doc = read_json(entry.path().string());
      if (!doc.contains("module_types")) files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

void expect_near3(const double* a, const double* b, double tol, const std::string& what) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], tol) << what << "[" << k << "]";
}

// The freestanding table against the host's: the same joints, in the same order, to `tol`.
void expect_same_table(const Resolved& r, const mbgen::ResolvedModel& host, double tol) {
  ASSERT_EQ(r.status.error, d::kOk) << d::error_text(r.status.error) << " at " << r.status.module;
  const std::vector<mbgen::tree::JointSpec> specs = mbgen::tree_joint_specs(host);
  ASSERT_EQ(r.table->nv, static_cast<int>(specs.size()));
  const double g[3] = {host.gravity.x(), host.gravity.y(), host.gravity.z()};
  expect_near3(r.table->gravity, g, 0.0, "gravity");
  for (int j = 0; j < r.table->nv; ++j) {
    SCOPED_TRACE("joint " + std::to_string(j));
    const mbgen::tree::JointSpec& a = r.table->joints[j];
    const mbgen::tree::JointSpec& b = specs[static_cast<std::size_t>(j)];
    EXPECT_EQ(r.descriptor->modules[r.table->module_of_joint[j]].id, host.joints[j].name);
    EXPECT_EQ(a.parent, b.parent);
    EXPECT_EQ(a.type, b.type);
    expect_near3(a.axis, b.axis, tol, "axis");
    expect_near3(a.point, b.point, tol, "point");
    expect_near3(a.com, b.com, tol, "com");
    EXPECT_NEAR(a.mass, b.mass, tol);
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(a.inertia[k], b.inertia[k], tol) << "inertia " << k;
    EXPECT_EQ(a.lower, b.lower);
    EXPECT_EQ(a.upper, b.upper);
    EXPECT_EQ(a.effort, b.effort);
  }
}

TEST(DescriptorTest, ResolvesEveryBuiltinExampleAsTheHostResolverDoes) {
  const std::vector<std::string> files = builtin_topologies();
  ASSERT_GE(files.size(), 10u);
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const Bytes bytes = mbgen::encode_descriptor_file(file);
    expect_same_table(decode_and_resolve(bytes), mbgen::load_model_file(file), 1e-12);
  }
}

TEST(DescriptorTest, SizeIsHeaderRecordsIdsAndChecksum) {
  const std::string file = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/quadruped.json";
  const mbgen::ResolvedModel model = mbgen::load_model_file(file);
  std::size_t ids = 0;
  for (const auto& m : model.modules) ids += m.id.size();
  const Bytes bytes = mbgen::encode_descriptor_file(file);
  EXPECT_EQ(bytes.size(), 92 + 8 * model.modules.size() + ids + 4);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "MBTD");
  EXPECT_EQ(d::read_u32(bytes.data() + 8), bytes.size());
  // The CRC-32 check value of the standard ("123456789" -> cbf43926).
  const std::string check = "123456789";
  EXPECT_EQ(d::crc32(reinterpret_cast<const std::uint8_t*>(check.data()), 9), 0xCBF43926u);
}

TEST(DescriptorTest, RefusesCustomTypesNamingTheFileAndPath) {
  const std::string file = std::string(MBGEN_TEST_DATA) + "/topologies/good/custom_types.json";
  try {
    mbgen::encode_descriptor_file(file);
    FAIL() << "a custom type was encoded";
  } catch (const mbgen::InputError& e) {
    ASSERT_FALSE(e.messages().empty());
    EXPECT_NE(e.messages()[0].find(file + ": modules["), std::string::npos) << e.messages()[0];
    EXPECT_NE(e.messages()[0].find("built-in"), std::string::npos) << e.messages()[0];
  }
}

// After a change to the body: the size field and checksum made right again, so that the
// structural checks behind them are what refuses.
void reseal(Bytes& b) {
  d::write_u32(b.data() + 8, static_cast<std::uint32_t>(b.size()));
  d::write_u32(b.data() + b.size() - 4,
               d::crc32(b.data(), static_cast<std::uint32_t>(b.size() - 4)));
}

// One module record's fields, for crafting descriptors.
struct Record {
  int type = 0, flags = 0, parent = d::kNoParent, parent_dock = d::kNoDock, dock = d::kNoDock,
      rotation = 0;
  std::string id;
};

Bytes craft(const std::vector<Record>& records, const json& doc = json()) {
  Bytes b(d::kHeaderBytes, 0);
  for (int k = 0; k < 4; ++k) b[k] = d::kMagic[k];
  d::write_u16(b.data() + 4, d::kVersion);
  d::write_u16(b.data() + 6, static_cast<std::uint16_t>(records.size()));
  d::write_u32(b.data() + 12, mbgen::descriptor_module_library().fingerprint);
  d::write_u64(b.data() + 20 + 16, d::double_to_bits(-9.81));
  if (doc.is_object()) {   // gravity and the base pose from a topology document
    const json fields[3] = {doc["gravity"], doc["base"]["position"], doc["base"]["rpy"]};
    for (int f = 0; f < 3; ++f)
      for (int k = 0; k < 3; ++k)
        d::write_u64(b.data() + 20 + 24 * f + 8 * k, d::double_to_bits(fields[f][k].get<double>()));
  }
  std::string ids;
  for (const Record& r : records) {
    const std::uint8_t rec[8] = {static_cast<std::uint8_t>(r.type),
                                 static_cast<std::uint8_t>(r.flags),
                                 static_cast<std::uint8_t>(r.parent & 0xFF),
                                 static_cast<std::uint8_t>(r.parent >> 8),
                                 static_cast<std::uint8_t>(r.parent_dock),
                                 static_cast<std::uint8_t>(r.dock),
                                 static_cast<std::uint8_t>(r.rotation),
                                 static_cast<std::uint8_t>(r.id.size())};
    b.insert(b.end(), rec, rec + 8);
    ids += r.id;
  }
  d::write_u16(b.data() + 16, static_cast<std::uint16_t>(ids.size()));
  b.insert(b.end(), ids.begin(), ids.end());
  b.resize(b.size() + 4);
  reseal(b);
  return b;
}


// The records of a topology document of built-in types given in quarter turns, written
// without the host resolver (for organisms it refuses).
std::vector<Record> records_of(const json& doc) {
  const std::vector<std::string> docks = {"front", "rear", "left", "right"};
  auto dock_index = [&](const json& name) {
    return static_cast<int>(std::find(docks.begin(), docks.end(), name.get<std::string>()) -
                            docks.begin());
  };
  std::vector<Record> out;
  std::map<std::string, int> index;
  for (const json& m : doc["modules"]) {
    Record r;
    r.id = m["id"].get<std::string>();
    r.type = m["type"] == "backbone" ? 0 : 1;
    r.flags = m.value("locked", false) ? 1 : 0;
    if (m.contains("parent")) {
      r.parent = index.at(m["parent"].get<std::string>());
      r.parent_dock = dock_index(m["parent_dock"]);
      r.dock = dock_index(m["dock"]);
      r.rotation = ((m["rotation"].get<int>() / 90) % 4 + 4) % 4;
    }
    index[r.id] = static_cast<int>(out.size());
    out.push_back(r);
  }
  return out;
}

// ---- Random module trees. ---------------------------------------------------------------------

TEST(DescriptorTest, RandomTreesResolveAsTheHostResolverDoes) {
  std::mt19937 rng(20261215);
  int resolved = 0, overlapping = 0;
  for (int trial = 0; trial < 300; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const json doc = mbgen::testing::random_topology(rng, 2 + trial % 40);
    mbgen::ResolvedModel host;
    try {
      host = mbgen::resolve_topology(doc, "random.json");
    } catch (const mbgen::InputError& e) {
      // Only a fold-back is refused; the same organism written as bytes must be too.
      ASSERT_NE(e.messages()[0].find("would overlap"), std::string::npos) << e.messages()[0];
      ++overlapping;
      const Resolved r = decode_and_resolve(craft(records_of(doc), doc));
      EXPECT_EQ(r.status.error, d::kOverlap) << d::error_text(r.status.error);
      continue;
    }
    if (host.nv() > kJoints) continue;
    ++resolved;
    // The crafted bytes are the encoder's, byte for byte.
    EXPECT_EQ(craft(records_of(doc), doc), mbgen::encode_descriptor(doc, host, "random.json"));
    expect_same_table(decode_and_resolve(mbgen::encode_descriptor(doc, host, "random.json")),
                      host, 1e-12);
  }
  EXPECT_GT(resolved, 100);
  EXPECT_GT(overlapping, 50);
}

// ---- The hash. --------------------------------------------------------------------------------

std::uint64_t hash_of(const json& doc) {
  const mbgen::ResolvedModel model = mbgen::resolve_topology(doc, "t.json");
  return mbgen::topology_hash(mbgen::encode_descriptor(doc, model, "t.json"));
}

// The same modules in another order that still lists parents before children.
json reordered(const json& doc, std::mt19937& rng) {
  json rest = json::array();
  for (std::size_t i = 1; i < doc["modules"].size(); ++i) rest.push_back(doc["modules"][i]);
  std::vector<json> pending(rest.begin(), rest.end());
  std::shuffle(pending.begin(), pending.end(), rng);
  std::set<std::string> placed = {doc["modules"][0]["id"].get<std::string>()};
  json out = doc;
  out["modules"] = json::array({doc["modules"][0]});
  while (!pending.empty()) {
    for (auto it = pending.begin(); it != pending.end(); ++it) {
      if (placed.count((*it)["parent"].get<std::string>())) {
        placed.insert((*it)["id"].get<std::string>());
        out["modules"].push_back(*it);
        pending.erase(it);
        break;
      }
    }
  }
  return out;
}

TEST(DescriptorHashTest, DoesNotDependOnTheOrderOfModules) {
  std::mt19937 rng(7);
  const json quadruped =
      read_json(std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/quadruped.json");
  const std::uint64_t h = hash_of(quadruped);
  int different_order = 0;
  for (int k = 0; k < 20; ++k) {
    const json other = reordered(quadruped, rng);
    different_order += other["modules"] != quadruped["modules"];
    EXPECT_EQ(hash_of(other), h);
  }
  EXPECT_GT(different_order, 15);
  // And the joints follow the listed order, module by module the same joints.
  const json other = reordered(quadruped, rng);
  const auto a = decode_and_resolve(mbgen::encode_descriptor_file(
      std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/quadruped.json"));
  const auto b = decode_and_resolve(
      mbgen::encode_descriptor(other, mbgen::resolve_topology(other, "t.json"), "t.json"));
  ASSERT_EQ(a.table->nv, b.table->nv);
  for (int i = 0; i < a.table->nv; ++i) {
    const std::string id = a.descriptor->modules[a.table->module_of_joint[i]].id;
    for (int j = 0; j < b.table->nv; ++j) {
      if (id != b.descriptor->modules[b.table->module_of_joint[j]].id) continue;
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(a.table->joints[i].point[k], b.table->joints[j].point[k]) << id;
    }
  }
}

TEST(DescriptorHashTest, ChangesWithEveryFieldItCovers) {
  const json base = read_json(std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/quadruped.json");
  const std::uint64_t h = hash_of(base);
  std::vector<std::pair<std::string, json>> variants;
  auto variant = [&](const std::string& what, auto change) {
    json v = base;
    change(v);
    variants.push_back({what, v});
  };
  variant("rotation", [](json& v) { v["modules"][6]["rotation"] = 180; });
  variant("own dock", [](json& v) { v["modules"][6]["dock"] = "left"; });
  variant("parent dock", [](json& v) { v["modules"][5]["parent_dock"] = "front"; });
  variant("type", [](json& v) { v["modules"][6]["type"] = "scout"; });
  variant("locked", [](json& v) { v["modules"][0]["locked"] = false; });
  variant("id", [](json& v) { v["modules"][12]["id"] = "rr_foot"; });
  variant("base position", [](json& v) { v["base"]["position"][2] = 0.06; });
  variant("base rpy", [](json& v) { v["base"]["rpy"][2] = 0.1; });
  variant("gravity", [](json& v) { v["gravity"][2] = -9.8; });
  std::set<std::uint64_t> seen = {h};
  for (const auto& [what, v] : variants) {
    const std::uint64_t hv = hash_of(v);
    EXPECT_NE(hv, h) << what;
    EXPECT_TRUE(seen.insert(hv).second) << what << " collides with another variant";
  }
  // -0 and +0 are one number.
  json negative_zero = base;
  negative_zero["base"]["rpy"][0] = -0.0;
  EXPECT_EQ(hash_of(negative_zero), h);
}

TEST(DescriptorHashTest, TextIsSixteenHexDigits) {
  EXPECT_EQ(mbgen::topology_hash_text(0x00ab), "00000000000000ab");
}

// ---- Malformed input. -------------------------------------------------------------------------

Bytes quadruped_bytes() {
  return mbgen::encode_descriptor_file(std::string(MBGEN_SOURCE_DIR) +
                                       "/examples/topologies/quadruped.json");
}

d::Error decode_error(const Bytes& b) {
  auto out = std::make_unique<Decoded>();
  return d::decode_descriptor(b.data(), static_cast<std::uint32_t>(b.size()),
                              mbgen::descriptor_module_library(), *out)
      .error;
}

TEST(DescriptorDecodeTest, EveryTruncationIsRefused) {
  const Bytes full = quadruped_bytes();
  ASSERT_EQ(decode_error(full), d::kOk);
  for (std::size_t n = 0; n < full.size(); ++n) {
    const Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_EQ(decode_error(cut), d::kTruncated) << n << " bytes";
  }
  Bytes longer = full;
  longer.push_back(0);
  EXPECT_EQ(decode_error(longer), d::kTrailingBytes);
  auto out = std::make_unique<Decoded>();
  EXPECT_EQ(d::decode_descriptor<kModules>(nullptr, 0, mbgen::descriptor_module_library(), *out)
                .error,
            d::kTruncated);
}

TEST(DescriptorDecodeTest, EveryFlippedBitIsRefused) {
  const Bytes full = quadruped_bytes();
  for (std::size_t i = 0; i < full.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      Bytes b = full;
      b[i] ^= static_cast<std::uint8_t>(1 << bit);
      EXPECT_NE(decode_error(b), d::kOk) << "byte " << i << " bit " << bit;
    }
  }
}

// Random bytes changed and the descriptor resealed: decoding either refuses or yields a
// descriptor that resolves or is refused; nothing else (the sanitizer build checks for UB).
TEST(DescriptorDecodeTest, RandomlyCorruptedAndResealedIsRefusedOrUsable) {
  const Bytes full = quadruped_bytes();
  std::mt19937 rng(42);
  int refused = 0, usable = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Bytes b = full;
    const int changes = 1 + static_cast<int>(rng() % 4);
    for (int c = 0; c < changes; ++c)
      b[4 + rng() % (b.size() - 8)] = static_cast<std::uint8_t>(rng());
    reseal(b);
    const Resolved r = decode_and_resolve(b);
    if (r.status.error != d::kOk) {
      ++refused;
      EXPECT_NE(std::string(d::error_text(r.status.error)), "unknown error");
      continue;
    }
    ++usable;
    mbgen::tree::Model<double, kJoints> model;
    const mbgen::tree::BuildStatus built = mbgen::tree::build_model(
        r.table->joints, r.table->nv, r.table->gravity, model);
    EXPECT_EQ(built.error, mbgen::tree::kOk) << "trial " << trial;
  }
  EXPECT_GT(refused, 1000);
  EXPECT_GT(usable, 100);
}

// A chain base - a - b on front docks (dock 0), own dock rear (1).
std::vector<Record> chain() {
  Record base;
  base.id = "base";
  Record a;
  a.parent = 0;
  a.parent_dock = 0;
  a.dock = 1;
  a.id = "a";
  Record b = a;
  b.parent = 1;
  b.id = "b";
  return {base, a, b};
}

d::Error crafted(void (*change)(std::vector<Record>&)) {
  std::vector<Record> r = chain();
  change(r);
  return decode_error(craft(r));
}

TEST(DescriptorDecodeTest, EachMalformationHasItsErrorCode) {
  EXPECT_EQ(decode_error(craft(chain())), d::kOk);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].type = 7; }), d::kUnknownType);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].flags = 2; }), d::kBadFlags);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].id = ""; }), d::kBadId);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].id = "a\n"; }), d::kBadId);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].id = std::string(65, 'x'); }), d::kBadId);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[2].id = "a"; }), d::kDuplicateId);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[0].parent = 1; }), d::kBadBase);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[0].rotation = 1; }), d::kBadBase);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[2].parent = d::kNoParent; }), d::kSecondBase);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].parent = 1; }), d::kParentNotBefore);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].parent = 2; }), d::kParentNotBefore);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].parent = 40; }), d::kParentNotBefore);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].parent_dock = 4; }), d::kUnknownDock);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].dock = d::kNoDock; }), d::kUnknownDock);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[1].rotation = 4; }), d::kBadRotation);
  // Two modules on the base's front dock; a child on its parent's own mating dock.
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[2].parent = 0; }), d::kDockTaken);
  EXPECT_EQ(crafted([](std::vector<Record>& r) { r[2].parent_dock = 1; }), d::kDockTaken);
}

TEST(DescriptorDecodeTest, HeaderMalformationsHaveTheirErrorCodes) {
  const Bytes good = craft(chain());
  auto changed = [&](std::size_t at, std::uint8_t value, bool seal) {
    Bytes b = good;
    b[at] = value;
    if (seal) reseal(b);
    return decode_error(b);
  };
  EXPECT_EQ(changed(0, 'X', false), d::kBadMagic);
  EXPECT_EQ(changed(4, 2, false), d::kBadVersion);
  EXPECT_EQ(changed(good.size() - 1, good.back() ^ 1, false), d::kBadChecksum);
  EXPECT_EQ(changed(12, good[12] ^ 1, true), d::kLibraryMismatch);
  EXPECT_EQ(changed(18, 1, true), d::kReservedNotZero);
  EXPECT_EQ(changed(16, good[16] + 1, true), d::kSizeMismatch);
  EXPECT_EQ(changed(6, 0, true), d::kNoModules);
  EXPECT_EQ(changed(6, 5, true), d::kSizeMismatch);
  Bytes nan = good;
  d::write_u64(nan.data() + 20, d::double_to_bits(std::nan("")));
  reseal(nan);
  EXPECT_EQ(decode_error(nan), d::kNotFinite);
  Bytes far = good;
  d::write_u64(far.data() + 44, d::double_to_bits(2e6));
  reseal(far);
  EXPECT_EQ(decode_error(far), d::kOutOfRange);
  // Over the capacity.
  auto small = std::make_unique<d::Descriptor<2>>();
  EXPECT_EQ(d::decode_descriptor(good.data(), static_cast<std::uint32_t>(good.size()),
                                 mbgen::descriptor_module_library(), *small)
                .error,
            d::kTooManyModules);
}

TEST(DescriptorResolveTest, RefusesOverlapsAndTablesBeyondItsCapacity) {
  // Four turns to the right bring the fifth module back onto the base (docks 3 = right).
  std::vector<Record> square(5);
  square[0].id = "m0";
  for (int i = 1; i < 5; ++i) {
    square[i].parent = i - 1;
    square[i].parent_dock = i == 1 ? 2 : 3;   // the base's left, then right, right, right
    square[i].dock = 1;
    square[i].id = "m" + std::to_string(i);
  }
  const Resolved r = decode_and_resolve(craft(square));
  EXPECT_EQ(r.status.error, d::kOverlap);
  EXPECT_EQ(r.status.module, 4);
  EXPECT_EQ(r.table->nv, 0);

  auto decoded = std::make_unique<Decoded>();
  const Bytes q = quadruped_bytes();
  ASSERT_EQ(d::decode_descriptor(q.data(), static_cast<std::uint32_t>(q.size()),
                                 mbgen::descriptor_module_library(), *decoded)
                .error,
            d::kOk);
  auto ws = std::make_unique<d::ResolveWorkspace<kModules>>();
  d::JointTable<11> small;
  const d::Status s =
      d::resolve_descriptor(*decoded, mbgen::descriptor_module_library(), *ws, small);
  EXPECT_EQ(s.error, d::kTooManyJoints);
  EXPECT_EQ(small.nv, 0);
}

// ---- The command line and the fuzzer's seeds. -------------------------------------------------

TEST(DescribeDescriptorTest, WritesTheEncodersBytesAndPrintsTheHash) {
  const mbgen::testing::TempDir dir("describe_descriptor");
  const std::string file = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/snake5.json";
  const std::string out = (dir / "snake5.bin").string();
  const auto r = mbgen::testing::run_program({MBGEN_EXE, "describe", file, "--descriptor", out});
  ASSERT_EQ(r.code, 0) << mbgen::testing::describe(r);
  const Bytes bytes = mbgen::encode_descriptor_file(file);
  const std::string written = mbgen::testing::read_text(out);
  EXPECT_EQ(Bytes(written.begin(), written.end()), bytes);
  const std::string line = "Topology hash " +
                           mbgen::topology_hash_text(mbgen::topology_hash(bytes)) +
                           ", descriptor " + std::to_string(bytes.size()) + " bytes, written to " +
                           out + " (docs/descriptor.md).\n";
  EXPECT_NE(r.out.find(line), std::string::npos) << r.out;
  // --json keeps the resolved-model format and still writes the file.
  fs::remove(out);
  const auto j =
      mbgen::testing::run_program({MBGEN_EXE, "describe", file, "--json", "--descriptor", out});
  ASSERT_EQ(j.code, 0) << mbgen::testing::describe(j);
  EXPECT_EQ(json::parse(j.out), mbgen::to_json(mbgen::load_model_file(file)));
  EXPECT_TRUE(fs::exists(out));
}

TEST(DescribeDescriptorTest, CustomTypesAreRefusedAndNothingIsWritten) {
  const mbgen::testing::TempDir dir("describe_descriptor");
  const std::string file = std::string(MBGEN_TEST_DATA) + "/topologies/good/custom_types.json";
  const std::string out = (dir / "custom.bin").string();
  const auto r = mbgen::testing::run_program({MBGEN_EXE, "describe", file, "--descriptor", out});
  EXPECT_EQ(r.code, 2) << mbgen::testing::describe(r);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find(file + ": modules[0].type:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // Without --descriptor the table says why there is no hash.
  const auto t = mbgen::testing::run_program({MBGEN_EXE, "describe", file});
  EXPECT_EQ(t.code, 0);
  EXPECT_NE(t.out.find("No topology hash or descriptor: "), std::string::npos) << t.out;
}

// The fuzzer's seeds (tests/data/fuzz/descriptor) are the current encoder's output.
TEST(DescriptorTest, FuzzSeedsAreTheExamplesDescriptors) {
  const fs::path seeds = fs::path(MBGEN_TEST_DATA) / "fuzz" / "descriptor";
  int count = 0;
  for (const auto& entry : fs::directory_iterator(seeds)) {
    const std::string stem = entry.path().stem().string();
    std::string topology = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/" + stem + ".json";
    if (!fs::exists(topology))
      topology = std::string(MBGEN_TEST_DATA) + "/topologies/good/" + stem + ".json";
    const std::string text = mbgen::testing::read_text(entry.path());
    EXPECT_EQ(Bytes(text.begin(), text.end()), mbgen::encode_descriptor_file(topology))
        << entry.path() << " is stale: rewrite it with mbgen describe " << topology
        << " --descriptor " << entry.path();
    ++count;
  }
  EXPECT_GE(count, 4);
}

}  // namespace
