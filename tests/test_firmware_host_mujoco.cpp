// The firmware folder's host build against MuJoCo (-DMBGEN_FW_PLANT=mujoco, docs/plant.md): the
// emitted control step runs on a physics engine no one here wrote. On the folder's own MJCF
// (fixed base, no ground) it gives `mbgen simulate`'s CSV on the numeric plant; the floating
// organism on the ground (host/<prefix>_ground.xml) runs.
#include "support/csv.hpp"
#include "support/process.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace mbgen {
namespace {

namespace fs = std::filesystem;
using testing::RunResult;
using testing::describe;

const std::string kSnake = std::string(MBGEN_SOURCE_DIR) + "/examples/topologies/snake5.json";

RunResult run(const std::vector<std::string>& args) { return testing::run_program(args); }

// The folder's controller: gains and amplitude keep the snake off its joint limits, where the
// plants agree on the physics (docs/plant.md).
const std::vector<std::string> kController = {"--controller", "pid", "--estimator", "none",
                                              "--trajectory", "sine", "--amplitude", "0.1",
                                              "--frequency", "0.5", "--bandwidth", "10"};
// The run, for the host and for `mbgen simulate` alike.
const std::vector<std::string> kRun = {"--duration", "2", "--noise", "1e-8", "--seed", "7",
                                       "--disturbance", "0.5:2:-0.05"};

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

testing::CsvTable run_csv(const std::vector<std::string>& args, const fs::path& csv) {
  const RunResult r = run(joined(joined(args, kRun), {"--csv", csv.string()}));
  EXPECT_EQ(r.code, 0) << describe(r);
  return testing::parse_csv_table(testing::read_text(csv));
}

// One folder, one build against MuJoCo (a build costs far more than the runs): the fixed-base
// run against `mbgen simulate` on the numeric plant, the ground file, and a missing MJCF.
TEST(FirmwareHostMujocoTest, RunsAgainstMujocoFixedAndOnTheGround) {
  testing::TempDir dir{"fw-mujoco"};
  const fs::path src = dir / "snake5";
  const RunResult emit = run(joined({MBGEN_EXE, "firmware", kSnake, "-o", src.string(),
                                     "--scalar", "double"}, kController));
  ASSERT_EQ(emit.code, 0) << describe(emit);
  const fs::path build = dir / "build";
  const RunResult configure =
      run({"cmake", "-S", src.string(), "-B", build.string(), "-DCMAKE_BUILD_TYPE=Release",
           "-DCMAKE_C_FLAGS_RELEASE=-O1", "-DCMAKE_CXX_FLAGS_RELEASE=-O1",
           "-DMBGEN_FW_PLANT=mujoco"});
  ASSERT_EQ(configure.code, 0) << describe(configure);
  const RunResult made = run({"cmake", "--build", build.string(), "-j2"});
  ASSERT_EQ(made.code, 0) << describe(made);
  EXPECT_EQ((made.out + made.err).find("warning:"), std::string::npos) << made.out << made.err;
  for (const char* file : {"host/snake5.xml", "host/snake5_ground.xml", "host/mbgen_mujoco.hpp",
                           "host/mujoco_organism.cpp", "host/mujoco_host_plant.cpp"})
    EXPECT_TRUE(fs::exists(src / file)) << file;
  const std::string host = (build / "snake5_host").string();

  // Fixed base, no ground: MuJoCo's RK4 on the export and the runtime's RK4 integrate the same
  // equations at the same step, so the CSVs agree to their 12 digits.
  const testing::CsvTable fixed = run_csv({host}, dir / "host-fixed.csv");
  ASSERT_EQ(fixed.rows.size(), 2001u);
  const testing::CsvTable numeric =
      run_csv(joined({MBGEN_EXE, "simulate", kSnake}, kController), dir / "numeric.csv");
  EXPECT_LT(testing::max_cell_difference(fixed, numeric), 1e-9);

  // On the ground the floating organism runs (the firmware knows nothing of the replaced base
  // joint that `mbgen simulate --plant mujoco` makes passive, so the two runs differ): every
  // cell finite, and the free base on the ground changes the motion.
  const testing::CsvTable ground =
      run_csv({host, "--mjcf", (src / "host/snake5_ground.xml").string()}, dir / "ground.csv");
  ASSERT_EQ(ground.rows.size(), 2001u);
  for (const auto& row : ground.rows)
    for (double v : row) ASSERT_TRUE(std::isfinite(v));
  EXPECT_GT(testing::max_cell_difference(ground, fixed), 1e-3);

  // A file that is not there: a message naming it, no run.
  const RunResult r = run({host, "--mjcf", (dir / "none.xml").string()});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("none.xml"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mbgen
