#include "cli/fusion_recorder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "common/errors.h"
#include "ratsim/scenarios/ratslam_system.h"
#include "ratsim/scenarios/scenario.h"
#include "test_util.h"

namespace ratsim {
namespace {

using nlohmann::json;
using testing::ReadFile;
using testing::ScratchDir;

// The lab robot as the simulator streams it: one RGB-D camera "kinect", a 181-beam laser and
// 8 sonars; the camera grey 100, depth 2 m except one hole, the laser at 3 m with one miss.
struct LabFrame {
  sim::StreamInfo info;
  sim::SensorFrame frame;
  LabFrame() {
    sim::CameraInfo cam;
    cam.name = "kinect";
    cam.width_px = 64;
    cam.height_px = 48;
    cam.depth = true;
    info.cameras = {cam};
    sim::CameraSample c;
    c.name = "kinect";
    c.bgr = cv::Mat(48, 64, CV_8UC3, cv::Scalar(100, 100, 100));
    c.depth_m = cv::Mat(48, 64, CV_32F, cv::Scalar(2.0f));
    frame.cameras = {c};
    sim::RangeSample laser;
    laser.name = "laser";
    laser.max_range_m = 8;
    laser.ranges_m.assign(181, 3.0);
    laser.no_return.assign(181, 0);
    laser.ranges_m[90] = 8.0;
    laser.no_return[90] = 1;
    sim::RangeSample sonar;
    sonar.name = "sonar";
    sonar.max_range_m = 5;
    sonar.ranges_m.assign(8, 1.5);
    sonar.no_return.assign(8, 0);
    frame.ranges = {laser, sonar};
  }
};

// The fusion readings RatSLAM takes from the robot's view of the frame.
ratslam::SensorReadings Readings(const LabFrame& lab, const ratslam::FusionParams& p) {
  return scenarios::FusionReadings(scenarios::Observe(lab.frame, lab.info, 0, std::nullopt), p);
}

TEST(RunFusionReadings, ReadingGridFollowsTheImageAspect) {
  EXPECT_EQ(scenarios::ReadingGrid(108, 640, 480, "x"), (std::pair<int, int>{12, 9}));
  EXPECT_EQ(scenarios::ReadingGrid(108, 480, 640, "x"), (std::pair<int, int>{9, 12}));
  EXPECT_EQ(scenarios::ReadingGrid(7, 640, 480, "x"), (std::pair<int, int>{7, 1}));  // a prime: one row
  EXPECT_THROW(scenarios::ReadingGrid(0, 640, 480, "x"), scenarios::ScenarioError);
}

TEST(RunFusionReadings, PioneerLabSensorsFromTheLabRobot) {
  LabFrame lab;
  const ratslam::FusionParams p;  // PioneerLabSensors(): kinect depth, laser, sonar, camera image
  const ratslam::SensorReadings r = Readings(lab, p);
  ASSERT_EQ(r.size(), 4u);
  ASSERT_EQ(r.at("kinect").size(), 108u);
  ASSERT_EQ(r.at("camera").size(), 108u);
  ASSERT_EQ(r.at("laser").size(), 181u);
  ASSERT_EQ(r.at("sonar").size(), 8u);
  for (float v : r.at("kinect")) EXPECT_FLOAT_EQ(v, 2.0f);   // the depth, not the image
  for (float v : r.at("camera")) EXPECT_FLOAT_EQ(v, 100.0f); // the grey image
  EXPECT_FLOAT_EQ(r.at("laser")[0], 3.0f);
  EXPECT_FLOAT_EQ(r.at("laser")[90], 8.0f);  // the miss reads as out of range
  for (float v : r.at("sonar")) EXPECT_FLOAT_EQ(v, 1.5f);
}

TEST(RunFusionReadings, SilentAndDroppedSensorsReadAsNothing) {
  LabFrame lab;
  lab.frame.ranges[1].silent = true;
  lab.frame.ranges[1].ranges_m.clear();
  lab.frame.ranges[1].no_return.clear();
  lab.frame.cameras[0].fault = sim::FrameFault::kDropped;
  lab.frame.cameras[0].bgr = cv::Mat();
  lab.frame.cameras[0].depth_m = cv::Mat();
  const ratslam::SensorReadings r = Readings(lab, ratslam::FusionParams{});
  for (float v : r.at("sonar")) EXPECT_FLOAT_EQ(v, 5.0f);   // out of range on every beam
  for (float v : r.at("kinect")) EXPECT_FLOAT_EQ(v, 4.5f);  // no depth return
  for (float v : r.at("camera")) EXPECT_FLOAT_EQ(v, 0.0f);  // black
  EXPECT_FLOAT_EQ(r.at("laser")[0], 3.0f);
}

TEST(RunFusionReadings, ExplicitCameraChannelsAndErrors) {
  LabFrame lab;
  ratslam::FusionParams p;
  p.sensors = ratslam::ParseSensors("kinect_image:12:0.1:255,kinect_depth:12:0.1:4.5");
  const ratslam::SensorReadings r = Readings(lab, p);
  EXPECT_FLOAT_EQ(r.at("kinect_image")[0], 100.0f);
  EXPECT_FLOAT_EQ(r.at("kinect_depth")[0], 2.0f);
  p.sensors = ratslam::ParseSensors("radar:10:0.1:30");
  EXPECT_THROW(Readings(lab, p), scenarios::ScenarioError);
  p.sensors = ratslam::ParseSensors("laser:180:0.07:8");
  EXPECT_THROW(Readings(lab, p), scenarios::ScenarioError);
}

ratslam::FrameResult Result(int64_t frame, int super_id, bool learnt, double camera_weight) {
  ratslam::FrameResult r;
  r.frame = frame;
  r.timestamp_s = 0.1 * double(frame);
  r.fusion.sensors.resize(4);
  for (auto& m : r.fusion.sensors) m.weight = 1;
  r.fusion.sensors[3].weight = camera_weight;  // PioneerLabSensors order: kinect laser sonar camera
  r.fusion.super_id = super_id;
  r.fusion.super_learnt = learnt;
  return r;
}

// What a run does with fusion: the runner scores each frame (scenarios::FusionScore) and the
// recorder writes fusion.csv as it goes, then the measures as fusion.json.
struct Fused {
  FusionRecorder rec;
  scenarios::FusionScore score;
  Fused(const RunFolder& folder, const ratslam::FusionParams& p, double tolerance_m)
      : rec(folder, p), score(p, tolerance_m) {}
  void Add(const ratslam::FrameResult& r, long lap, bool lights_on, bool scored, std::array<double, 2> xy) {
    rec.Add(r, lap, lights_on);
    score.Add(r, lights_on, scored, xy);
  }
  std::int64_t frames() const { return rec.frames(); }
  json Finish(const std::vector<ratslam::Link>& links = {}) { return rec.Finish(score.Finish(links)); }
};

TEST(FusionRecorder, DarkRecallCountsLitTemplatesNearWhereTheyWereLearnt) {
  ScratchDir d;
  json out;
  {
    RunFolder folder(d / "run");
    Fused rec(folder, ratslam::FusionParams{}, 1.0);
    rec.Add(Result(0, 0, true, 1.0), 0, true, true, std::array<double, 2>{0, 0});    // lit, learns 0
    rec.Add(Result(1, 0, false, 0.2), 1, false, true, std::array<double, 2>{0.5, 0});  // recalls 0 nearby
    rec.Add(Result(2, 0, false, 0.2), 1, false, true, std::array<double, 2>{3, 0});    // recalls 0 far away
    rec.Add(Result(3, 1, true, 0.2), 1, false, true, std::array<double, 2>{4, 0});     // learns 1 in the dark
    rec.Add(Result(4, 1, false, 0.0), 2, false, true, std::array<double, 2>{4, 0});    // recalls a dark one
    EXPECT_EQ(rec.frames(), 5);
    out = rec.Finish();
    const std::string csv = ReadFile(folder / "fusion.csv");
    EXPECT_EQ(csv.substr(0, csv.find('\n')),
              "frame,timestamp_s,lap,lights_on,chi,kinect_template,kinect_distance,kinect_familiar,kinect_r,"
              "kinect_weight,laser_template,laser_distance,laser_familiar,laser_r,laser_weight,sonar_template,"
              "sonar_distance,sonar_familiar,sonar_r,sonar_weight,camera_template,camera_distance,"
              "camera_familiar,camera_r,camera_weight,super_id,super_learnt,super_best_id,super_distance");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6);
    EXPECT_EQ(json::parse(ReadFile(folder / "fusion.json")), out);
  }
  EXPECT_EQ(out["dark"]["frames"], 4);
  EXPECT_EQ(out["lit"]["frames"], 1);
  EXPECT_DOUBLE_EQ(out["dark"]["recall"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(out["dark"]["recall_any"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(out["dark"]["mean_weight"]["camera"].get<double>(), 0.15);
  EXPECT_DOUBLE_EQ(out["dark"]["mean_weight"]["laser"].get<double>(), 1.0);
  EXPECT_EQ(out["super_templates"], 2);
  EXPECT_EQ(out["super_templates_lit"], 1);
}

TEST(FusionRecorder, SaysWhetherTheDarkRanOnTheLitMap) {
  ScratchDir d;
  RunFolder folder(d / "run");
  Fused rec(folder, ratslam::FusionParams{}, 1.0);
  auto frame = [&](int64_t i, int experience, bool created, bool lit, double x) {
    ratslam::FrameResult r = Result(i, 0, i == 0, 1.0);
    r.experience_id = experience;
    r.experience_created = created;
    rec.Add(r, lit ? 0 : 1, lit, true, std::array<double, 2>{x, 0});
  };
  frame(0, 0, true, true, 0);     // lit: experiences 0 and 1
  frame(1, 1, true, true, 2);
  frame(2, 0, false, false, 0.2);  // dark, back on lit experience 0
  frame(3, 2, true, false, 2.5);   // dark, a new experience 2 beside lit 1
  frame(4, 3, true, false, 9);     // dark, a new experience 3 far from everything
  std::vector<ratslam::Link> links(4);
  links[0].from = 0, links[0].to = 1;  // lit-lit: not crossing
  links[1].from = 1, links[1].to = 2;  // crossing, 0.5 m apart: correct
  links[2].from = 3, links[2].to = 0;  // crossing, 9 m apart: wrong
  links[3].from = 2, links[3].to = 3;  // dark-dark
  const json out = rec.Finish(links);
  EXPECT_DOUBLE_EQ(out["dark"]["on_lit_experience"].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(out["cross_lighting"]["links"], 2);
  EXPECT_EQ(out["cross_lighting"]["links_correct"], 1);
  EXPECT_DOUBLE_EQ(out["cross_lighting"]["correct_share"].get<double>(), 0.5);
}

// Scenario bounds may name fusion.* paths (scenarios::MetricPaths lists them when the scenario is
// read): the list and what the recorder writes must be the same set of numbers.
TEST(FusionRecorder, WritesExactlyTheMetricPathsBoundsMayName) {
  ScratchDir d;
  RunFolder folder(d / "run");
  scenarios::Scenario s = scenarios::WorldScenario("lab");
  s.slam.params.fusion.enabled = true;
  s.slam.params.fusion.sensors = {{"kinect", 1}, {"laser", 1}};
  Fused rec(folder, s.slam.params.fusion, 1.0);
  const json out = rec.Finish();
  std::vector<std::string> written;
  const std::function<void(const json&, const std::string&)> walk = [&](const json& j, const std::string& path) {
    if (j.is_object()) {
      for (const auto& [k, v] : j.items()) walk(v, path + "." + k);
    } else {
      written.push_back(path);
    }
  };
  walk(out, "fusion");
  std::vector<std::string> listed;
  for (const std::string& p : scenarios::MetricPaths(s)) {
    if (p.rfind("fusion.", 0) == 0) listed.push_back(p);
  }
  std::sort(written.begin(), written.end());
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(written, listed);
}

TEST(FusionRecorder, UnscoredFramesTeachButAreNotCounted) {
  ScratchDir d;
  RunFolder folder(d / "run");
  Fused rec(folder, ratslam::FusionParams{}, 1.0);
  rec.Add(Result(0, 0, true, 1.0), 0, true, false, std::array<double, 2>{0, 0});
  rec.Add(Result(1, 0, false, 0.5), 0, false, true, std::array<double, 2>{0, 0});
  const json out = rec.Finish();
  EXPECT_EQ(out["lit"]["frames"], 0);
  EXPECT_EQ(out["dark"]["frames"], 1);
  EXPECT_DOUBLE_EQ(out["dark"]["recall"].get<double>(), 1.0);
  EXPECT_TRUE(out["lit"]["mean_weight"]["camera"].is_null());
}

}  // namespace
}  // namespace ratsim
