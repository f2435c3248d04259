#include "cli/run.h"

#include <gtest/gtest.h>

#include <fstream>

#include "common/errors.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::ScratchDir;

nlohmann::json RunTo(RunOptions o, const fs::path& out) {
  o.quiet = true;
  RunFolder folder(out);
  auto s = RunLive(o, folder);
  folder.Commit();
  return s;
}

RunOptions Lab(double seconds) {
  RunOptions o;
  o.world = "lab";
  o.duration_s = seconds;
  return o;
}

TEST(Run, LiveLabRunWritesEveryOutput) {
  ScratchDir d;
  const auto s = RunTo(Lab(3), d / "run");
  for (const char* f : {"frames.csv", "trajectory.txt", "groundtruth.txt", "params.json",
                        "experience_map.json", "experience_map.png", "summary.json",
                        "summary.txt", "timing.json", "map_state.bin", "world/lab/lab_0_atlas.png", "scenario.yaml", "frame_classes.csv", "metrics.json"}) {
    EXPECT_TRUE(fs::exists(d / "run" / f)) << f;
  }
  EXPECT_EQ(s["frames_simulated"].get<int>(), 30);  // 3 s at 10 Hz
  EXPECT_EQ(s["frames"].get<int>(), 30);            // no link: every frame arrives
  EXPECT_EQ(s["camera"], "kinect");
  // frames.csv carries the simulator's columns after the pipeline's.
  std::ifstream csv(d / "run" / "frames.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find(",phase,lap,camera_fault,lights_on,events"), std::string::npos) << header;
  // Ground truth has one pose per processed frame (plus its comment line).
  const std::string gt = ReadFile(d / "run" / "groundtruth.txt");
  EXPECT_EQ(std::count(gt.begin(), gt.end(), '\n'), 31);
}

TEST(Run, SameSeedSameBytes) {
  ScratchDir d;
  RunTo(Lab(2), d / "a");
  RunTo(Lab(2), d / "b");
  for (const char* f : {"frames.csv", "trajectory.txt", "groundtruth.txt", "experience_map.json",
                        "map_state.bin", "summary.json"}) {
    EXPECT_EQ(ReadFile(d / "a" / f), ReadFile(d / "b" / f)) << f;
  }
}

TEST(Run, BadOptionsAreInputErrors) {
  ScratchDir d;
  RunOptions o = Lab(1);
  o.camera = "periscope";
  EXPECT_THROW(RunTo(o, d / "x"), InputError);
  o = Lab(-1);
  EXPECT_THROW(RunTo(o, d / "y"), InputError);
  o = Lab(1);
  o.overrides = {"templates.nonsense=1"};
  EXPECT_THROW(RunTo(o, d / "z"), InputError);
  for (const char* r : {"x", "y", "z"}) EXPECT_FALSE(fs::exists(d / r)) << r;
}

}  // namespace
}  // namespace ratsim
