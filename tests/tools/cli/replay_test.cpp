#include "cli/replay.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;

using testing::ReadFile;
using testing::ScratchDir;
using testing::WriteFile;

// Writes a TUM ground truth matching WriteSlidingSequence: 4 px a frame = 0.1 m along x.
void WriteTruth(const fs::path& file, int frames, int loop, double rate_hz) {
  std::ofstream out(file);
  for (int i = 0; i < frames; ++i) out << i / rate_hz << " " << 0.1 * (i % loop) << " 0 0 0 0 0 1\n";
}

ReplayOptions Options(const ScratchDir& d) {
  ReplayOptions o;
  o.input = d / "img";
  o.quiet = true;
  return o;
}

nlohmann::json RunTo(const ReplayOptions& o, const fs::path& out) {
  RunFolder f(out);
  auto s = RunReplay(o, f);
  f.Commit();
  return s;
}

TEST(Replay, WritesRunFolderAndRecallsOnRepeat) {
  ScratchDir d;
  // Two 12 s passes over a 12 m strip.
  testing::WriteSlidingSequence(d / "img", 240, 120);
  WriteTruth(d / "gt.txt", 240, 120, 10);
  ReplayOptions o = Options(d);
  o.groundtruth = d / "gt.txt";
  o.tolerance_m = 1.0;
  const auto s = RunTo(o, d / "run");
  for (const char* f : {"frames.csv", "trajectory.txt", "params.json", "experience_map.json",
                        "experience_map.png", "summary.json", "summary.txt", "timing.json",
                        "map_state.bin", "metrics.json", "groundtruth.txt"}) {
    EXPECT_TRUE(fs::exists(d / "run" / f)) << f;
  }
  // The papers' evaluation: the second pass recalls the first (loop closures), precisely.
  const auto metrics = nlohmann::json::parse(ReadFile(d / "run" / "metrics.json"));
  EXPECT_GT(metrics["precision_recall"]["precision"].get<double>(), 0.9);
  EXPECT_GT(metrics["loop_closure"]["recall"].get<double>(), 0.5);
  EXPECT_EQ(s["frames"], 240);
  // Second pass over the same views: most frames recall, and recall the right place.
  EXPECT_GT(s["frames_recalled"].get<int>(), 100);
  EXPECT_LT(s["templates_learnt"].get<int>(), 140);
  EXPECT_GT(s["evaluation"]["recall_precision"].get<double>(), 0.9);
  // frames.csv: a header and one row per frame, each with the header's column count.
  std::ifstream csv(d / "run" / "frames.csv");
  std::string line;
  std::getline(csv, line);
  const auto columns = std::count(line.begin(), line.end(), ',');
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns) << line;
  }
  EXPECT_EQ(rows, 240);
  // Effective parameters are written out in full.
  const auto params = nlohmann::json::parse(ReadFile(d / "run" / "params.json"));
  EXPECT_TRUE(params["templates"].contains("default_threshold"));
  EXPECT_TRUE(params["pose_cells"].contains("dim_xy"));
}

TEST(Replay, SameInputGivesSameBytes) {
  ScratchDir d;
  testing::WriteSlidingSequence(d / "img", 50, 25);
  WriteTruth(d / "gt.txt", 50, 25, 10);
  ReplayOptions o = Options(d);
  o.groundtruth = d / "gt.txt";
  RunTo(o, d / "a");
  RunTo(o, d / "b");
  for (const char* f : {"frames.csv", "trajectory.txt", "params.json", "experience_map.json",
                        "experience_map.png", "summary.json", "map_state.bin"}) {
    EXPECT_EQ(ReadFile(d / "a" / f), ReadFile(d / "b" / f)) << f;
  }
}

TEST(Replay, LoadStateContinuesIdentically) {
  ScratchDir d;
  testing::WriteSlidingSequence(d / "img", 60, 30);
  // Whole run vs first 30 frames, then the last 30 from the saved state.
  ReplayOptions whole = Options(d);
  RunTo(whole, d / "whole");
  const fs::path parts = d / "parts";
  testing::WriteSlidingSequence(parts / "first", 30, 30);
  fs::create_directories(parts / "second");
  for (int i = 30; i < 60; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    fs::copy_file(d / "img" / name, parts / "second" / name);
  }
  ReplayOptions a = Options(d);
  a.input = parts / "first";
  RunTo(a, parts / "run1");
  ReplayOptions b = Options(d);
  b.input = parts / "second";
  b.load_state = parts / "run1" / "map_state.bin";
  RunTo(b, parts / "run2");
  EXPECT_EQ(ReadFile(d / "whole" / "map_state.bin"), ReadFile(parts / "run2" / "map_state.bin"));
  EXPECT_EQ(ReadFile(d / "whole" / "experience_map.json"),
            ReadFile(parts / "run2" / "experience_map.json"));
}

TEST(Replay, BadInputIsAnInputError) {
  ScratchDir d;
  testing::WriteSlidingSequence(d / "img", 5, 5);
  ReplayOptions o = Options(d);
  o.overrides = {"templates.subframe_px=40"};
  EXPECT_THROW(RunTo(o, d / "r1"), InputError);
  o.overrides = {"templates.no_such_field=1"};
  EXPECT_THROW(RunTo(o, d / "r2"), InputError);
  o.overrides = {};
  WriteFile(d / "odo.csv", "timestamp_s,translation_m,rotation_rad\n0,0,0\n");
  o.odometry = d / "odo.csv";  // 1 row for 5 frames
  try {
    RunTo(o, d / "r3");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1 rows but the sequence has 5"), std::string::npos);
  }
  o.odometry.reset();
  WriteFile(d / "p.json", "{\"templates\": {\"expectation\": 3}}");
  o.params_files = {d / "p.json"};
  try {
    RunTo(o, d / "r4");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("templates.expectation"), std::string::npos);
  }
  // Nothing was left behind by the failed runs.
  for (const char* r : {"r1", "r2", "r3", "r4"}) EXPECT_FALSE(fs::exists(d / r)) << r;
}

}  // namespace
}  // namespace ratsim
