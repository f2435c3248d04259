#include "cli/run.h"

#include "cli/export.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

// --profile splits each frame's CPU time: the simulation (rendering, on llvmpipe's threads too),
// SLAM and the pipeline's stages. Nested intervals, so the parts never exceed the whole; no claim
// on speed (a shared machine).
TEST(Run, ProfileSplitsEachFramesCpuTime) {
  ScratchDir d;
  RunOptions o = Lab(3);
  o.profile = true;
  RunTo(o, d / "run");
  std::ifstream csv(d / "run" / "profile.csv");
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line,
            "frame,wall_ms,rss_mb,templates,experiences,links,cpu_ms,sim_cpu_ms,slam_cpu_ms,view_prepare_cpu_ms,"
            "match_cpu_ms,odometry_cpu_ms,pose_cells_cpu_ms,map_cpu_ms,heap_mb");
  constexpr double kRoundingMs = 0.01;  // three decimals per column
  int rows = 0;
  double sim_total_ms = 0, match_total_ms = 0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 15u) << line;
    EXPECT_EQ(v[0], rows) << line;
    for (size_t i = 6; i < v.size(); ++i) EXPECT_GE(v[i], 0) << "column " << i << ": " << line;
    EXPECT_GT(v[14], 1.0) << line;  // the heap holds at least the world's MB
    const double wall = v[1], cpu = v[6], sim = v[7], slam = v[8];
    const double stages = v[9] + v[10] + v[11] + v[12] + v[13];
    EXPECT_LE(sim + slam, cpu + kRoundingMs) << line;
    // The stages run on one thread inside SLAM's interval, which lies inside the frame's.
    EXPECT_LE(stages, slam + kRoundingMs) << line;
    EXPECT_LE(stages, wall + kRoundingMs) << line;
    sim_total_ms += sim;
    match_total_ms += v[10];
    ++rows;
  }
  EXPECT_EQ(rows, 30);
  EXPECT_GT(sim_total_ms, 0);    // rendering 30 frames costs CPU
  EXPECT_GT(match_total_ms, 0);  // so does matching them
  const auto timing = nlohmann::json::parse(ReadFile(d / "run" / "timing.json"));
  EXPECT_GT(timing["profile"]["runner_bytes_per_frame"].get<int>(), 0);
  EXPECT_GT(timing["profile"]["recorder_bytes_per_frame"].get<int>(), 0);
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

// Prefetching simulates the next frames on a thread of their own while SLAM works on this one:
// the same frames in the same order, so every output byte is the run's without it. The lab has one
// camera; the default park flight two, which a run without prefetching draws on two threads and a
// run read ahead on the prefetch thread alone (two GL contexts drawing beside SLAM crashed inside
// llvmpipe, docs/STATUS.md session 12).
void ExpectPrefetchingChangesNoByte(RunOptions o, const std::vector<int>& aheads) {
  ScratchDir d;
  RunTo(o, d / "direct");
  for (int ahead : aheads) {
    o.prefetch_frames = ahead;
    const fs::path ahead_dir = d / ("ahead" + std::to_string(ahead));
    RunTo(o, ahead_dir);
    for (const char* f : {"frames.csv", "trajectory.txt", "groundtruth.txt", "experience_map.json",
                          "map_state.bin", "summary.json", "metrics.json", "frame_classes.csv"}) {
      EXPECT_EQ(ReadFile(d / "direct" / f), ReadFile(ahead_dir / f)) << "ahead " << ahead << ": " << f;
    }
  }
}

TEST(Run, PrefetchingChangesNoOutputByte) { ExpectPrefetchingChangesNoByte(Lab(2), {1, 3}); }

TEST(Run, PrefetchingTwoCamerasChangesNoOutputByte) {
  RunOptions park;  // the built-in default: two fisheye cameras over a radio link
  park.duration_s = 2;
  ExpectPrefetchingChangesNoByte(park, {1});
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
