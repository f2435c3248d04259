#include "ratsim/scenarios/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace ratsim::scenarios {
namespace {

namespace fs = std::filesystem;

// Parses `text`, expects a ScenarioError whose message contains every fragment.
void ExpectError(const std::string& text, std::initializer_list<const char*> fragments) {
  try {
    ParseScenario(text, "s.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    for (const char* f : fragments) EXPECT_NE(m.find(f), std::string::npos) << "'" << f << "' not in: " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "one line: " << m;
  }
}

TEST(Scenario, EffectiveYamlReadsBackToTheSameScenario) {
  std::vector<Scenario> all = {DefaultScenario()};
  for (const char* w : {"park", "suburb", "lab", "campus"}) all.push_back(WorldScenario(w));
  for (const Scenario& s : all) {
    const std::string once = EffectiveYaml(s);
    const Scenario back = ParseScenario(once, s.name + ".yaml");
    EXPECT_EQ(EffectiveYaml(back), once) << s.name;
    EXPECT_EQ(back.simulation.cameras.size(), s.simulation.cameras.size());
    EXPECT_EQ(back.simulation.laser.has_value(), s.simulation.laser.has_value());
    EXPECT_EQ(back.simulation.radio.has_value(), s.simulation.radio.has_value());
    EXPECT_EQ(back.simulation.route.size(), s.simulation.route.size());
    // Numbers survive the text exactly (radians written as degrees included).
    EXPECT_EQ(back.evaluation.pr_distance_m, s.evaluation.pr_distance_m);
    EXPECT_NEAR(back.evaluation.pr_heading_rad, s.evaluation.pr_heading_rad, 1e-12);
    EXPECT_EQ(back.slam.params.templates.default_threshold, s.slam.params.templates.default_threshold);
  }
}

TEST(Scenario, AFileOverridesOnlyWhatItNames) {
  const Scenario s = ParseScenario(R"(
world: {name: lab, seed: 7}
random_seed: 18446744073709551615
run: {laps: 2}
sensors:
  cameras:
    - {name: kinect, width_px: 320, height_px: 240}
  sonar: {enabled: false}
slam:
  preset: aerial
  params:
    templates: {default_threshold: 0.05}
bounds:
  precision_recall.precision: {min: 0.9}
)",
                                   "lab_test.yaml");
  const Scenario lab = WorldScenario("lab");
  EXPECT_EQ(s.name, "lab_test");
  EXPECT_EQ(s.world, "lab");
  EXPECT_EQ(s.world_seed, 7u);
  EXPECT_EQ(s.random_seed, 18446744073709551615ull);  // exact, not through a double
  EXPECT_EQ(s.laps, 2);
  ASSERT_EQ(s.simulation.cameras.size(), 1u);
  // The kinect keeps the world's settings it does not override.
  EXPECT_EQ(s.simulation.cameras[0].width_px, 320);
  EXPECT_TRUE(s.simulation.cameras[0].depth);
  EXPECT_EQ(s.simulation.cameras[0].fovy_deg, lab.simulation.cameras[0].fovy_deg);
  EXPECT_FALSE(s.simulation.sonar.has_value());
  EXPECT_TRUE(s.simulation.laser.has_value());
  EXPECT_EQ(s.simulation.frame_rate_hz, lab.simulation.frame_rate_hz);
  EXPECT_EQ(s.slam.params.templates.default_threshold, 0.05);
  EXPECT_EQ(s.slam.params.templates.subframe_px, lab.slam.params.templates.subframe_px);
  ASSERT_EQ(s.bounds.size(), 1u);
  EXPECT_EQ(s.bounds[0].metric, "precision_recall.precision");
  EXPECT_EQ(s.bounds[0].min, 0.9);
}

TEST(Scenario, SlamParamsKeepTheWorldsCalibrationUnlessAPresetIsNamed) {
  const Scenario lab = WorldScenario("lab");
  const Scenario kept = ParseScenario(
      "world: {name: lab}\nrun: {laps: 1}\nslam:\n  params:\n    templates: {default_threshold: 0.04}\n", "k.yaml");
  EXPECT_EQ(kept.slam.params.odometry.yaw_gain_deg_per_px, lab.slam.params.odometry.yaw_gain_deg_per_px);
  EXPECT_EQ(kept.slam.params.templates.default_threshold, 0.04);
  const Scenario reset = ParseScenario("world: {name: lab}\nrun: {laps: 1}\nslam: {preset: aerial}\n", "r.yaml");
  EXPECT_EQ(reset.slam.params.odometry.yaw_gain_deg_per_px,
            ratslam::PresetByName("aerial").odometry.yaw_gain_deg_per_px);
}

TEST(Scenario, EventsAreReadWithTheirTimes) {
  const Scenario s = ParseScenario(R"(
world: {name: lab}
run: {duration_s: 60}
events:
  - {kind: lights_off, start: 2, end: 5, by_lap: true}
  - {kind: frame_fault, target: snow, value: 0.5, start: 10}
)",
                                   "e.yaml");
  ASSERT_EQ(s.simulation.events.size(), 2u);
  EXPECT_EQ(s.simulation.events[0].kind, sim::EventKind::kLightsOff);
  EXPECT_TRUE(s.simulation.events[0].by_lap);
  EXPECT_EQ(s.simulation.events[0].end, 5);
  EXPECT_GE(s.simulation.events[1].end, 1e300);  // no end: for ever
  EXPECT_NE(EffectiveYaml(s).find("end: .inf"), std::string::npos);
}

TEST(Scenario, BadInputNamesFileLineAndField) {
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nroute:\n  wayponts: []\n",
              {"s.yaml:4:3", "route.wayponts", "unknown key"});
  ExpectError("world: {name: lab}\nrun: {laps: lots}\n", {"s.yaml:2:13", "run.laps", "must be a number"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nsensors: {frame_rate_hz: -1}\n",
              {"s.yaml:3", "sensors.frame_rate_hz", "out of range"});
  ExpectError("world: {name: lab}\nrun: {duration_s: .nan}\n", {"run.duration_s", "NaN"});
  ExpectError("world: {name: atlantis}\nrun: {duration_s: 10}\n", {"s.yaml", "unknown world 'atlantis'"});
  ExpectError("world: {name: lab}\n", {"run.duration_s or run.laps"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nslam:\n  params:\n    templates: {nonsense: 1}\n",
              {"s.yaml:5", "templates.nonsense"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nslam: {preset: sea}\n", {"slam.preset", "'sea'"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nevents:\n  - {kind: earthquake}\n",
              {"s.yaml:4", "events[0].kind", "earthquake"});
  // The kind is parsed at load; an event without one is no default kind.
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nevents:\n  - {start: 1, end: 2}\n",
              {"s.yaml:4", "events[0].kind", "missing"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nevents:\n  - {kind: frame_fault, target: fog}\n",
              {"events[0].target", "fog"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nevents:\n  - {kind: lights_off, start: 5, end: 2}\n",
              {"events[0]", "end must be after start"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nevents:\n  - {kind: silent, target: radar}\n",
              {"events[0].target", "radar"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nslam: {camera: periscope}\n", {"slam.camera", "periscope"});
  // A camera the vehicle does not mount fails at load (it failed 13 s later naming park.xml).
  ExpectError("world: {name: park}\nrun: {duration_s: 10}\nsensors:\n  cameras: [{name: nope}]\n",
              {"sensors.cameras[0].name", "'nope' is not a camera of the park world's vehicle (camera_front, camera_back)"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nsensors:\n  cameras: [{name: kinect}, {name: kinect}]\n",
              {"camera 'kinect' twice"});
  ExpectError("world: {name: lab}\nrun: [1, 2\n", {"s.yaml:", "malformed YAML"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nbounds:\n  precision_recall.precision: {min: 1, max: 0}\n",
              {"bounds.precision_recall.precision", "min is above max"});
  // A bound path that names no metric fails at load, with a suggestion, not as NaN after the run.
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nbounds:\n  precision_recall.recal: {min: 0.5}\n",
              {"s.yaml:4:3", "bounds.precision_recall.recal", "names no metric", "'precision_recall.recall'"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nbounds:\n  rms_error_m: {max: 2}\n",
              {"s.yaml:4:3", "'map.rms_error_m'"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nbounds:\n  fusion.dark.recall: {min: 0.5}\n",
              {"fusion.* needs slam.params.fusion.enabled"});
  // Keys repeated in a mapping, at any depth, are errors naming both lines.
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nrun: {duration_s: 20}\n",
              {"s.yaml:3:1", "run: key repeated (first at line 2)"});
  ExpectError("world: {name: lab}\nrun:\n  duration_s: 10\n  duration_s: 20\n",
              {"s.yaml:4:3", "duration_s: key repeated"});
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nevents:\n  - {kind: lights_off, start: 1, start: 2}\n",
              {"s.yaml:4", "start: key repeated"});
  ExpectError("world: {name: lab}\nrandom_seed: 1.5\nrun: {duration_s: 10}\n", {"random_seed", "whole number"});
  ExpectError("- a\n- b\n", {"mapping"});
}

// Every path MetricPaths offers is one that metrics.json really has (checked against the result
// of an evaluation), so a bound that loads can be checked after the run.
TEST(Scenario, CameraEffectsAreReadPerCameraAndWrittenOnlyWhenOn) {
  const Scenario s = ParseScenario(
      "world: {name: lab}\nrun: {duration_s: 10}\nsensors:\n  cameras:\n    - name: kinect\n      effects:\n"
      "        vignetting: {strength: 0.4}\n        motion_blur: {exposure_ms: 20, sub_frames: 3}\n"
      "        auto_exposure: {enabled: true, time_constant_s: 0.3, gain_max: 6}\n"
      "        jpeg: {quality: 35}\n        analog_video: {enabled: true, noise_sigma: 5}\n",
      "s.yaml");
  const sim::CameraEffectsConfig& fx = s.simulation.cameras.at(0).effects;
  EXPECT_EQ(fx.vignetting.strength, 0.4);
  EXPECT_EQ(fx.motion_blur.exposure_ms, 20);
  EXPECT_EQ(fx.motion_blur.sub_frames, 3);
  EXPECT_TRUE(fx.auto_exposure.enabled);
  EXPECT_EQ(fx.auto_exposure.time_constant_s, 0.3);
  EXPECT_EQ(fx.auto_exposure.gain_max, 6);
  EXPECT_EQ(fx.jpeg.quality, 35);
  EXPECT_TRUE(fx.analog_video.enabled);
  EXPECT_EQ(fx.analog_video.noise_sigma, 5);
  const std::string yaml = EffectiveYaml(s);
  EXPECT_NE(yaml.find("effects"), std::string::npos);
  EXPECT_EQ(EffectiveYaml(ParseScenario(yaml, "back.yaml")), yaml);
  // Without effects the effective file has no effects block (the outputs of before).
  EXPECT_EQ(EffectiveYaml(WorldScenario("lab")).find("effects"), std::string::npos);
}

// The speed options that change image bytes (docs/benchmarks_sim.md) are read per camera and
// written only when set, so a scenario without them writes the scenario.yaml of before.
TEST(Scenario, NoiseStreamsAndFisheyeFacesAreReadAndWrittenOnlyWhenSet) {
  const Scenario s = ParseScenario(
      "world: {name: park}\nrun: {duration_s: 10}\nsensors:\n  cameras:\n"
      "    - {name: camera_front, fisheye_face_px: 121, noise: {streams: row}}\n",
      "s.yaml");
  const sim::CameraSpec& cam = s.simulation.cameras.at(0);
  EXPECT_EQ(cam.noise.streams, sim::NoiseStreams::kRow);
  EXPECT_EQ(cam.fisheye_face_px, 121);
  EXPECT_TRUE(cam.fisheye);  // the world's camera settings stay the defaults
  const std::string yaml = EffectiveYaml(s);
  EXPECT_NE(yaml.find("streams: row"), std::string::npos);
  EXPECT_NE(yaml.find("fisheye_face_px: 121"), std::string::npos);
  EXPECT_EQ(EffectiveYaml(ParseScenario(yaml, "back.yaml")), yaml);
  for (const char* world : {"park", "lab"}) {
    const std::string plain = EffectiveYaml(WorldScenario(world));
    EXPECT_EQ(plain.find("streams"), std::string::npos) << world;
    EXPECT_EQ(plain.find("fisheye_face_px"), std::string::npos) << world;
  }
  ExpectError("world: {name: lab}\nrun: {duration_s: 10}\nsensors:\n  cameras:\n"
              "    - {name: kinect, noise: {streams: column}}\n",
              {"sensors.cameras[0].noise.streams", "'column' is not one of image, row"});
}

TEST(Scenario, BadCameraEffectsNameTheField) {
  const std::string head = "world: {name: lab}\nrun: {duration_s: 10}\nsensors:\n  cameras:\n    - name: kinect\n      effects:\n";
  ExpectError(head + "        jpeg: {quality: 101}\n", {"s.yaml:7:", "sensors.cameras[0].effects.jpeg.quality", "out of range"});
  ExpectError(head + "        vignetting: {strength: 2}\n", {"sensors.cameras[0].effects.vignetting.strength"});
  ExpectError(head + "        motion_blur: {exposure_ms: 500}\n",
              {"sensors.cameras[0].effects.motion_blur.exposure_ms", "longer than the frame interval"});
  ExpectError(head + "        auto_exposure: {gain_min: 4, gain_max: 2}\n",
              {"sensors.cameras[0].effects.auto_exposure.gain_min", "above gain_max"});
  ExpectError(head + "        fog: {density: 1}\n", {"sensors.cameras[0].effects.fog", "unknown key"});
  ExpectError(head + "        analog_video: {enabled: maybe}\n", {"effects.analog_video.enabled", "true or false"});
}

TEST(Scenario, MetricPathsAreTheEvaluationsNumbers) {
  Scenario s = WorldScenario("lab");
  const std::vector<std::string> paths = MetricPaths(s);
  for (const char* p : {"precision_recall.precision", "precision_recall.recall", "error_recall.mean_error_m",
                        "loop_closure.recall", "map.rms_error_m", "frames", "coverage.recall_all_frames",
                        "coverage.loop_closure_recall_all_frames", "coverage.frames_lost"}) {
    EXPECT_NE(std::find(paths.begin(), paths.end(), p), paths.end()) << p;
  }
  for (const std::string& p : paths) EXPECT_NE(p.rfind("config.", 0), 0u) << p;
  s.slam.params.fusion.enabled = true;
  s.slam.params.fusion.sensors = {{"camera", 1}, {"laser", 1}};
  const std::vector<std::string> fused = MetricPaths(s);
  for (const char* p : {"fusion.dark.recall", "fusion.dark.mean_weight.laser", "fusion.cross_lighting.links"}) {
    EXPECT_NE(std::find(fused.begin(), fused.end(), p), fused.end()) << p;
  }
}

TEST(Scenario, LoadResolvesAfterNextToTheFileAndNamesMissingFiles) {
  const fs::path dir = fs::temp_directory_path() / "ratsim_scenario_test";
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "second.yaml");
    f << "world: {name: lab}\nrun: {duration_s: 10}\nafter: first.yaml\n";
  }
  const Scenario s = LoadScenario(dir / "second.yaml");
  EXPECT_EQ(s.after, dir / "first.yaml");
  EXPECT_EQ(s.source, dir / "second.yaml");
  try {
    LoadScenario(dir / "missing.yaml");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.yaml"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(Scenario, BoundsCheckMetricsByPath) {
  const nlohmann::json metrics = {{"precision_recall", {{"precision", 0.97}, {"recall", nullptr}}},
                                  {"map", {{"rms_error_m", 2.5}}}};
  const std::vector<Bound> bounds = {{"precision_recall.precision", 0.95, 1e300},
                                     {"map.rms_error_m", -1e300, 2.0},
                                     {"precision_recall.recall", 0.5, 1e300},
                                     {"loop_closure.recall", 0.5, 1e300}};
  const auto c = CheckBounds(bounds, metrics);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_TRUE(c[0].pass);
  EXPECT_DOUBLE_EQ(c[0].value, 0.97);
  EXPECT_FALSE(c[1].pass);  // above max
  EXPECT_FALSE(c[2].pass);  // null
  EXPECT_TRUE(std::isnan(c[2].value));
  EXPECT_FALSE(c[3].pass);  // missing
}

}  // namespace
}  // namespace ratsim::scenarios
