#include "cli/run.h"

#include "cli/export.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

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
  // The final map's trajectory: one pose per frame too; the last is where the online estimate ends.
  const std::string final_traj = ReadFile(d / "run" / "trajectory_final.txt");
  EXPECT_EQ(std::count(final_traj.begin(), final_traj.end(), '\n'), 31);
  const std::string online = ReadFile(d / "run" / "trajectory.txt");
  const auto last_line = [](const std::string& t) {
    const size_t end = t.find_last_not_of('\n');
    return t.substr(t.rfind('\n', end) + 1, end - t.rfind('\n', end));
  };
  std::istringstream a(last_line(final_traj)), b(last_line(online));
  for (int k = 0; k < 8; ++k) {
    double u = 0, v = 0;
    a >> u;
    b >> v;
    EXPECT_NEAR(u, v, 1e-9) << "field " << k;
  }
}

TEST(Run, BoundsAreWrittenAsJunitFailingFirstAndExportAsRpg) {
  ScratchDir d;
  testing::WriteFile(d / "b.yaml",
                     "name: bounded\nworld: {name: lab}\nrun: {duration_s: 3}\nbounds:\n"
                     "  frames: {min: 1}\n  map.experiences: {min: 1000}\n");
  RunOptions o;
  o.scenario = d / "b.yaml";
  const auto s = RunTo(o, d / "run");
  EXPECT_FALSE(s["bounds_pass"].get<bool>());
  // The failing bound is the first thing printed.
  EXPECT_EQ(s["text"].get<std::string>().rfind("bounds of bounded: FAILED\n  FAIL map.experiences", 0), 0u)
      << s["text"];
  const std::string xml = ReadFile(d / "run" / "bounds.xml");
  EXPECT_NE(xml.find("<testsuite name=\"bounded\" tests=\"2\" failures=\"1\">"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<testcase classname=\"ratsim.bounds.bounded\" name=\"frames\"/>"),
            std::string::npos) << xml;
  EXPECT_NE(xml.find("name=\"map.experiences\">\n      <failure message=\"map.experiences = "), std::string::npos)
      << xml;
  EXPECT_NE(xml.find("(min 1000)\"/>"), std::string::npos) << xml;

  ExportCommandOptions e;
  e.source = d / "run";
  e.format = "rpg";
  e.out = d / "rpg";
  RunExport(e);
  const std::string est = ReadFile(d / "rpg" / "stamped_traj_estimate.txt");
  const std::string gt = ReadFile(d / "rpg" / "stamped_groundtruth.txt");
  EXPECT_EQ(est.rfind("# timestamp tx ty tz qx qy qz qw\n", 0), 0u);
  EXPECT_EQ(std::count(est.begin(), est.end(), '\n'), 31);  // header + 30 frames
  EXPECT_EQ(std::count(gt.begin(), gt.end(), '\n'), 31);
  EXPECT_EQ(ReadFile(d / "rpg" / "eval_cfg.yaml"), "align_type: sim3\nalign_num_frames: -1\n");
  // Only a run folder can be one.
  e.source = d / "b.yaml";
  e.out = d / "rpg2";
  EXPECT_THROW(RunExport(e), InputError);
  EXPECT_FALSE(fs::exists(d / "rpg2"));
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
