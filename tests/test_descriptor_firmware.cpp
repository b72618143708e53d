// The firmware folder's descriptor entry (src/mbgen_numeric.h, docs/descriptor.md): the folder
// `mbgen firmware` writes, its numeric fallback compiled on its own with the strict C++11 flags
// of docs/targets.md, builds its model from descriptors of other organisms and evaluates the
// same mass matrix and bias as the host runtime built from the topology files; malformed
// descriptors and ones beyond its capacities are refused with their codes and the model in use
// stays.
#include "mbgen/dynamics/model.hpp"
#include "mbgen/dynamics/tree/numeric_tree.hpp"
#include "mbgen/topology/descriptor.hpp"
#include "mbgen/topology/descriptor_io.hpp"
#include "mbgen/topology/model_io.hpp"
#include "support/process.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using mbgen::testing::RunResult;
using mbgen::testing::TempDir;

const std::string kTopologies = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/";
const std::string kGood = std::string(MBGEN_TEST_DATA) + "/topologies/good/";
constexpr int kCapacity = 16;   // the driver's -DMBGEN_NUMERIC_CAPACITY

// Builds the model from each descriptor file in turn, and prints per file: the codes, the
// hash, the joints' modules, M and the bias at a fixed state.
const char* const kDriver = R"(#include "mbgen_numeric.h"
#include <stdio.h>
static unsigned char buffer[65536];
int main(int argc, char** argv) {
  for (int a = 1; a < argc; ++a) {
    FILE* f = fopen(argv[a], "rb");
    const unsigned n = f ? static_cast<unsigned>(fread(buffer, 1, sizeof buffer, f)) : 0u;
    if (f) fclose(f);
    unsigned long long hash = 0;
    const int hashed = mbgen_numeric_descriptor_hash(buffer, n, &hash);
    const int code = mbgen_numeric_build_from_descriptor(buffer, n);
    const int dof = mbgen_numeric_dof();
    printf("code %d hashed %d hash %016llx dof %d\nids", code, hashed, hash, dof);
    for (int j = 0; j < dof; ++j) printf(" %s", mbgen_numeric_joint_module(j));
    mbgen_numeric_scalar q[MBGEN_NUMERIC_CAPACITY], qd[MBGEN_NUMERIC_CAPACITY];
    mbgen_numeric_scalar M[MBGEN_NUMERIC_CAPACITY * MBGEN_NUMERIC_CAPACITY];
    mbgen_numeric_scalar b[MBGEN_NUMERIC_CAPACITY];
    for (int i = 0; i < dof; ++i) {
      q[i] = 0.1 * (i + 1) - 0.3;
      qd[i] = 0.2 * i - 0.5;
    }
    mbgen_numeric_mass_matrix(q, M);
    mbgen_numeric_bias(q, qd, b);
    printf("\nM");
    for (int k = 0; k < dof * dof; ++k) printf(" %.17g", M[k]);
    printf("\nb");
    for (int k = 0; k < dof; ++k) printf(" %.17g", b[k]);
    printf("\n");
  }
  return 0;
}
)";

struct Report {
  int code = -1, hashed = -1, dof = -1;
  std::string hash;
  std::vector<std::string> ids;
  std::vector<double> M, b;
};

std::vector<Report> parse_reports(const std::string& text) {
  std::vector<Report> reports;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "code") {
      Report r;
      std::string w;
      words >> r.code >> w >> r.hashed >> w >> r.hash >> w >> r.dof;
      reports.push_back(r);
    } else if (key == "ids") {
      for (std::string id; words >> id;) reports.back().ids.push_back(id);
    } else {
      std::vector<double>& out = key == "M" ? reports.back().M : reports.back().b;
      for (double x; words >> x;) out.push_back(x);
    }
  }
  return reports;
}

// The host runtime on the topology file, at the driver's state.
void expect_host_numbers(const Report& r, const std::string& topology) {
  SCOPED_TRACE(topology);
  const mbgen::ResolvedModel model = mbgen::load_model_file(topology);
  ASSERT_EQ(r.code, 0);
  ASSERT_EQ(r.dof, model.nv());
  for (int j = 0; j < model.nv(); ++j) EXPECT_EQ(r.ids[j], model.joints[j].name);
  EXPECT_EQ(r.hash, mbgen::topology_hash_text(
                        mbgen::topology_hash(mbgen::encode_descriptor_file(topology))));
  const std::vector<mbgen::tree::JointSpec> specs = mbgen::tree_joint_specs(model);
  const double g[3] = {model.gravity.x(), model.gravity.y(), model.gravity.z()};
  auto tree = std::make_unique<mbgen::tree::NumericTree<double, kCapacity>>();
  ASSERT_EQ(tree->build(specs.data(), model.nv(), g).error, mbgen::tree::kOk);
  const int n = model.nv();
  std::vector<double> q(n), qd(n), M(n * n), b(n);
  for (int i = 0; i < n; ++i) {
    q[i] = 0.1 * (i + 1) - 0.3;
    qd[i] = 0.2 * i - 0.5;
  }
  tree->mass_matrix(q.data(), M.data());
  tree->bias(q.data(), qd.data(), b.data());
  ASSERT_EQ(r.M.size(), M.size());
  ASSERT_EQ(r.b.size(), b.size());
  double scale = 0.0;
  for (double x : M) scale = std::max(scale, std::abs(x));
  for (std::size_t k = 0; k < M.size(); ++k) EXPECT_NEAR(r.M[k], M[k], 1e-12 * scale) << k;
  scale = 0.0;
  for (double x : b) scale = std::max(scale, std::abs(x));
  for (std::size_t k = 0; k < b.size(); ++k) EXPECT_NEAR(r.b[k], b[k], 1e-12 * scale) << k;
}

class DescriptorFirmware : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>("descriptor_firmware");
    const fs::path folder = dir_->path() / "quadruped";
    const RunResult w = mbgen::testing::run_program(
        {MBGEN_EXE, "firmware", kTopologies + "quadruped.json", "-o", folder.string(),
         "--scalar", "double", "-q"});
    ASSERT_EQ(w.code, 0) << mbgen::testing::describe(w);
    mbgen::testing::write_text(dir_->path() / "driver.cpp", kDriver);
    driver_ = (dir_->path() / "driver").string();
    const RunResult c = mbgen::testing::run_program(
        {"g++", "-std=c++11", "-fno-exceptions", "-fno-rtti", "-Wall", "-Wextra", "-Werror",
         "-pedantic", "-O1", fmt::format("-DMBGEN_NUMERIC_CAPACITY={}", kCapacity),
         "-DMBGEN_NUMERIC_MAX_MODULES=32", "-I" + (folder / "numeric").string(),
         "-I" + (folder / "src").string(), (dir_->path() / "driver.cpp").string(),
         (folder / "src" / "mbgen_numeric.cpp").string(), "-lm", "-o", driver_});
    ASSERT_EQ(c.code, 0) << mbgen::testing::describe(c);
  }
  static void TearDownTestSuite() { dir_.reset(); }

  // Writes each descriptor and runs the driver over them in order.
  static std::vector<Report> run(const std::vector<std::vector<std::uint8_t>>& descriptors) {
    std::vector<std::string> args = {driver_};
    for (std::size_t i = 0; i < descriptors.size(); ++i) {
      const fs::path p = dir_->path() / fmt::format("d{}.bin", i);
      mbgen::testing::write_text(p, std::string(descriptors[i].begin(), descriptors[i].end()));
      args.push_back(p.string());
    }
    const RunResult r = mbgen::testing::run_program(args);
    EXPECT_EQ(r.code, 0) << mbgen::testing::describe(r);
    return parse_reports(r.out);
  }

  static std::unique_ptr<TempDir> dir_;
  static std::string driver_;
};

std::unique_ptr<TempDir> DescriptorFirmware::dir_;
std::string DescriptorFirmware::driver_;

TEST_F(DescriptorFirmware, BuildsOtherOrganismsAsTheHostRuntime) {
  const std::vector<std::string> topologies = {kTopologies + "snake5.json",
                                               kTopologies + "pendulum2.json",
                                               kGood + "quadruped_spine.json",
                                               kTopologies + "quadruped.json"};
  std::vector<std::vector<std::uint8_t>> descriptors;
  for (const std::string& t : topologies) descriptors.push_back(mbgen::encode_descriptor_file(t));
  const std::vector<Report> reports = run(descriptors);
  ASSERT_EQ(reports.size(), topologies.size());
  for (std::size_t i = 0; i < topologies.size(); ++i) expect_host_numbers(reports[i], topologies[i]);
}

TEST_F(DescriptorFirmware, RefusesBadDescriptorsAndKeepsTheModelInUse) {
  const std::vector<std::uint8_t> snake = mbgen::encode_descriptor_file(kTopologies + "snake5.json");
  std::vector<std::uint8_t> flipped = snake, truncated(snake.begin(), snake.end() - 1);
  flipped[100] ^= 0x10;
  const std::vector<std::uint8_t> too_many =   // 24 joints, over the capacity of 16
      mbgen::encode_descriptor_file(kGood + "snake24.json");
  const std::vector<Report> reports = run({snake, flipped, truncated, too_many, {}});
  ASSERT_EQ(reports.size(), 5u);
  EXPECT_EQ(reports[1].code, mbgen::descriptor::kBadChecksum);
  EXPECT_EQ(reports[1].hashed, mbgen::descriptor::kBadChecksum);
  EXPECT_EQ(reports[2].code, mbgen::descriptor::kTruncated);
  EXPECT_EQ(reports[3].code, mbgen::descriptor::kTooManyJoints);
  EXPECT_EQ(reports[4].code, mbgen::descriptor::kTruncated);
  for (std::size_t i = 1; i < reports.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(reports[i].dof, reports[0].dof);
    EXPECT_EQ(reports[i].ids, reports[0].ids);
    EXPECT_EQ(reports[i].M, reports[0].M);
    EXPECT_EQ(reports[i].b, reports[0].b);
  }
  expect_host_numbers(reports[0], kTopologies + "snake5.json");
}

}  // namespace
