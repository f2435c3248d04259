#include "datasets/dataset_export.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "datasets/optical_frames.h"
#include "common/errors.h"
#include "common/sanitizers.h"
#include "dataset_test_source.h"
#include "test_util.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::ScratchDir;
using testing::TestSource;
using testing::TestSourceOptions;

std::vector<std::string> Lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  if (sep == ' ') {
    std::istringstream in(line);
    for (std::string s; in >> s;) out.push_back(s);
    return out;
  }
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) out.push_back(field);
  if (!line.empty() && line.back() == sep) out.push_back("");
  return out;
}

std::vector<double> Numbers(const std::string& line, char sep) {
  std::vector<double> v;
  for (const auto& s : Split(line, sep)) v.push_back(std::stod(s));
  return v;
}

ExportResult Export(DatasetFormat format, const fs::path& out, std::vector<std::string> cameras = {},
                    TestSourceOptions so = {}) {
  TestSource source(so);
  ExportOptions o;
  o.format = format;
  o.out = out;
  o.cameras = std::move(cameras);
  o.command_line = "ratsim export scenarios/unit.yaml --format test";
  o.imu_noise.gyro_noise_density = 1.5e-4;
  return ExportDataset(source, o);
}

// Every file under root: relative path -> bytes.
std::map<std::string, std::string> Tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = ReadFile(e.path());
  }
  return files;
}

// Rotation of a TUM / EuRoC quaternion.
geometry::Matrix3 Rot(double w, double x, double y, double z) { return geometry::RotationFromQuaternion(geometry::Quaternion(w, x, y, z)); }

void ExpectVecNear(const geometry::Vector3& a, const geometry::Vector3& b, double tol) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << "component " << i;
}

// Checks a timeline.csv against the test source: one row per frame, dropped frames named.
void CheckTimeline(const fs::path& root, const std::vector<std::string>& cameras) {
  const auto lines = Lines(root / "timeline.csv");
  ASSERT_EQ(lines.size(), 7u);
  const auto header = Split(lines[0], ',');
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* c : {"frame", "timestamp_s", "lights_on", "light_gain", "events", "silent_sensors"}) {
    ASSERT_TRUE(col.count(c)) << c;
  }
  for (int i = 0; i < 6; ++i) {
    // Row 5 quotes an event holding a comma; the rest split plainly.
    if (i == 5) {
      EXPECT_NE(lines[i + 1].find("\"light_gain;frame_fault, snow\""), std::string::npos) << lines[i + 1];
      continue;
    }
    const auto row = Split(lines[i + 1], ',');
    ASSERT_EQ(row.size(), header.size()) << lines[i + 1];
    EXPECT_EQ(row[col["frame"]], std::to_string(i));
    EXPECT_DOUBLE_EQ(std::stod(row[col["timestamp_s"]]), TestSource::kT0 + TestSource::kDt * i);
    EXPECT_EQ(row[col["lights_on"]], i == 4 ? "0" : "1");
    EXPECT_EQ(row[col["silent_sensors"]], i == TestSource::kLaserSilent ? "laser" : "");
    EXPECT_EQ(row[col["events"]], i == 4 ? "lights_off" : "");
    for (const auto& cam : cameras) {
      const bool dropped = (cam == "rgbd" && i == TestSource::kRgbdDropped) || (cam == "fish" && i == TestSource::kFishDropped);
      EXPECT_EQ(row[col[cam + "_fault"]], dropped ? "dropped" : "none") << cam << " frame " << i;
      EXPECT_EQ(row[col[cam + "_image"]].empty(), dropped) << cam << " frame " << i;
      if (!dropped) {
        EXPECT_TRUE(fs::exists(root / row[col[cam + "_image"]])) << row[col[cam + "_image"]];
      }
    }
  }
}

// The files every format shares.
void CheckCommonFiles(const fs::path& root, const std::string& primary) {
  // odometry.csv: replay's columns, one row per primary image, dropped motion carried over.
  const auto odo = Lines(root / "odometry.csv");
  ASSERT_EQ(odo[0], "timestamp_s,translation_m,rotation_rad");
  const int dropped = primary == "rgbd" ? TestSource::kRgbdDropped : TestSource::kFishDropped;
  ASSERT_EQ(odo.size(), 6u);
  double last = -1;
  for (size_t r = 1; r < odo.size(); ++r) {
    const auto v = Numbers(odo[r], ',');
    ASSERT_EQ(v.size(), 3u);
    EXPECT_GT(v[0], last);
    last = v[0];
    const bool after_drop = std::abs(v[0] - (TestSource::kT0 + TestSource::kDt * (dropped + 1))) < 1e-9;
    EXPECT_DOUBLE_EQ(v[1], after_drop ? 1.0 : 0.5) << odo[r];
  }
  // laser.csv: 5 beams per delivered scan, the silent one absent, misses flagged.
  const auto laser = Lines(root / "laser.csv");
  ASSERT_EQ(laser[0], "frame,timestamp_s,beam,angle_rad,range_m,no_return");
  EXPECT_EQ(laser.size(), 1u + 5 * 5);
  for (size_t r = 1; r < laser.size(); ++r) {
    const auto v = Numbers(laser[r], ',');
    ASSERT_EQ(v.size(), 6u);
    EXPECT_NE(v[0], TestSource::kLaserSilent);
    EXPECT_DOUBLE_EQ(v[3], TestSource::LaserAngles()[static_cast<int>(v[2])]);
    EXPECT_EQ(v[5], v[2] == 4 ? 1 : 0);
    if (v[2] == 4) {
      EXPECT_EQ(v[4], 8.0);
    }
  }
  EXPECT_EQ(Lines(root / "sonar.csv").size(), 1u + 6 * 8);
  const auto imu = Lines(root / "imu.csv");
  ASSERT_EQ(imu.size(), 1u + 6 * 4);
  EXPECT_EQ(Split(imu[0], ',').size(), 13u);
  // README: provenance, the command and the conventions.
  const std::string readme = ReadFile(root / "README.md");
  EXPECT_NE(readme.find("hand-made test stream"), std::string::npos);
  EXPECT_NE(readme.find("    second line of provenance"), std::string::npos);
  EXPECT_NE(readme.find("ratsim export scenarios/unit.yaml --format test"), std::string::npos);
  EXPECT_NE(readme.find("x east, y north, z up"), std::string::npos);
  EXPECT_NE(readme.find("Frames: 6"), std::string::npos);
}

TEST(DatasetExport, TumRgbd) {
  ScratchDir d;
  const auto r = Export(DatasetFormat::kTumRgbd, d / "tum");
  const fs::path root = d / "tum";
  EXPECT_EQ(r.frames, 6);
  EXPECT_EQ(r.images.at("rgbd"), 5);
  EXPECT_EQ(r.dropped.at("rgbd"), 1);
  EXPECT_EQ(r.images.count("fish"), 0u);  // TUM holds the depth camera only

  // rgb.txt / depth.txt: three comment lines, then "timestamp filename", times increasing.
  for (const char* list : {"rgb.txt", "depth.txt"}) {
    const auto lines = Lines(root / list);
    ASSERT_EQ(lines.size(), 3u + 5) << list;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(lines[i][0], '#') << list;
    EXPECT_EQ(lines[2], "# timestamp filename");
    double last = -1;
    for (size_t k = 3; k < lines.size(); ++k) {
      const auto f = Split(lines[k], ' ');
      ASSERT_EQ(f.size(), 2u) << lines[k];
      EXPECT_GT(std::stod(f[0]), last);
      last = std::stod(f[0]);
      EXPECT_EQ(f[1], std::string(list == std::string("rgb.txt") ? "rgb/" : "depth/") + f[0] + ".png");
      EXPECT_TRUE(fs::exists(root / f[1])) << f[1];
    }
    EXPECT_EQ(lines[3].substr(0, 10), "10.000000 ");
  }
  EXPECT_FALSE(fs::exists(root / "rgb" / "10.300000.png"));  // the dropped frame

  // Depth: 16-bit, 5000 = 1 m exactly, 0 for no return / non-finite / out of 16-bit range.
  const cv::Mat depth = cv::imread((root / "depth" / "10.000000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  ASSERT_EQ(depth.size(), cv::Size(64, 48));
  const int want[] = {2500, 0, 0, 0, 0, 11728, 65535, 0, 22500};
  for (int c = 0; c < 9; ++c) EXPECT_EQ(depth.at<uint16_t>(0, c), want[c]) << "column " << c;
  EXPECT_EQ(depth.at<uint16_t>(10, 10), 5000);
  const cv::Mat rgb = cv::imread((root / "rgb" / "10.200000.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::norm(rgb, TestSource::Image(2, 64, 48, 1), cv::NORM_INF), 0);

  // associations.txt: rgb and depth of the same instant.
  const auto assoc = Lines(root / "associations.txt");
  ASSERT_EQ(assoc.size(), 5u);
  for (const auto& line : assoc) {
    const auto f = Split(line, ' ');
    ASSERT_EQ(f.size(), 4u);
    EXPECT_EQ(f[0], f[2]);
    EXPECT_EQ(f[1], "rgb/" + f[0] + ".png");
  }

  // groundtruth.txt: every frame (the dropped one too), unit quaternions, the optical frame:
  // at yaw 0 the camera views along world +x and its image x axis points to world -y.
  const auto gt = Lines(root / "groundtruth.txt");
  ASSERT_EQ(gt.size(), 3u + 6);
  EXPECT_EQ(gt[2], "# timestamp tx ty tz qx qy qz qw");
  for (size_t k = 3; k < gt.size(); ++k) {
    const auto v = Numbers(gt[k], ' ');
    ASSERT_EQ(v.size(), 8u);
    EXPECT_NEAR(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7], 1, 1e-12);
  }
  const auto g0 = Numbers(gt[3], ' ');
  EXPECT_DOUBLE_EQ(g0[1], 0.1);
  const auto R0 = Rot(g0[7], g0[4], g0[5], g0[6]);
  ExpectVecNear(geometry::Multiply(R0, geometry::Vector3{0, 0, 1}), {1, 0, 0}, 1e-12);
  ExpectVecNear(geometry::Multiply(R0, geometry::Vector3{1, 0, 0}), {0, -1, 0}, 1e-12);
  ExpectVecNear(geometry::Multiply(R0, geometry::Vector3{0, 1, 0}), {0, 0, -1}, 1e-12);
  // After the left turn it views along world +y.
  const auto g5 = Numbers(gt[8], ' ');
  ExpectVecNear(geometry::Multiply(Rot(g5[7], g5[4], g5[5], g5[6]), geometry::Vector3{0, 0, 1}), {0, 1, 0}, 1e-12);

  const std::string yaml = ReadFile(root / "camera.yaml");
  EXPECT_NE(yaml.find("rgb:\n  name: rgbd\n"), std::string::npos);
  EXPECT_NE(yaml.find("distortion_model: radial-tangential"), std::string::npos);
  EXPECT_NE(yaml.find("intrinsics: [40, 40, 31.5, 23.5]"), std::string::npos);
  CheckTimeline(root, {"rgbd"});
  CheckCommonFiles(root, "rgbd");
}

TEST(DatasetExport, TumFisheyeHasNoDepthAndSaysEquidistant) {
  ScratchDir d;
  Export(DatasetFormat::kTumRgbd, d / "tum", {"fish"});
  const fs::path root = d / "tum";
  EXPECT_EQ(Lines(root / "rgb.txt").size(), 3u + 5);
  EXPECT_FALSE(fs::exists(root / "depth"));
  EXPECT_FALSE(fs::exists(root / "depth.txt"));
  EXPECT_FALSE(fs::exists(root / "associations.txt"));
  EXPECT_NE(ReadFile(root / "camera.yaml").find("distortion_model: equidistant"), std::string::npos);
  EXPECT_NE(ReadFile(root / "README.md").find("fisheye"), std::string::npos);
  // The fisheye looks down: its optical z is world -z.
  const auto g = Numbers(Lines(root / "groundtruth.txt")[3], ' ');
  ExpectVecNear(geometry::Multiply(Rot(g[7], g[4], g[5], g[6]), geometry::Vector3{0, 0, 1}), {0, 0, -1}, 1e-12);
  CheckTimeline(root, {"fish"});
  CheckCommonFiles(root, "fish");
}

TEST(DatasetExport, RejectsBadOptionsAndStreams) {
  ScratchDir d;
  const auto expect_error = [&](auto f, const std::string& fragment) {
    try {
      f();
      ADD_FAILURE() << "no InputError, expected " << fragment;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  };
  expect_error([&] { Export(DatasetFormat::kTumRgbd, d / "a", {"rgbd", "fish"}); }, "one camera");
  expect_error([&] { Export(DatasetFormat::kEuroc, d / "a", {"front"}); }, "rgbd, fish");
  expect_error([&] { Export(DatasetFormat::kKitti, d / "a", {"rgbd", "rgbd"}); }, "twice");
  expect_error([&] { ParseDatasetFormat("bogus"); }, "tum, euroc, kitti, folder");
  TestSourceOptions bad;
  bad.bad_size_at = 2;
  expect_error([&] { Export(DatasetFormat::kFolder, d / "a", {}, bad); }, "frame 2: camera rgbd: image is 65x48");
  EXPECT_FALSE(fs::exists(d / "a"));
  TestSourceOptions none;
  none.frames = 0;
  expect_error([&] { Export(DatasetFormat::kFolder, d / "a", {}, none); }, "no frames");
  // A folder that is not an earlier export is never overwritten.
  fs::create_directories(d / "mine");
  testing::WriteFile(d / "mine" / "notes.txt", "keep");
  expect_error([&] { Export(DatasetFormat::kFolder, d / "mine"); }, "not empty");
  EXPECT_EQ(ReadFile(d / "mine" / "notes.txt"), "keep");
}

TEST(DatasetExport, FailureMidStreamLeavesTheTargetAsItWas) {
  ScratchDir d;
  Export(DatasetFormat::kFolder, d / "out");
  const auto before = Tree(d / "out");
  TestSourceOptions failing;
  failing.throw_at = 3;
  EXPECT_THROW(Export(DatasetFormat::kKitti, d / "out", {}, failing), std::runtime_error);
  EXPECT_EQ(Tree(d / "out"), before);
  for (const auto& e : fs::directory_iterator(d.path())) EXPECT_EQ(e.path().filename(), "out");
}

TEST(DatasetExport, Euroc) {
  ScratchDir d;
  const auto r = Export(DatasetFormat::kEuroc, d / "euroc");
  const fs::path mav = d / "euroc" / "mav0";
  EXPECT_EQ(r.imu_samples, 24);
  for (int k = 0; k < 2; ++k) {
    const fs::path cam = mav / ("cam" + std::to_string(k));
    const auto lines = Lines(cam / "data.csv");
    ASSERT_EQ(lines.size(), 1u + 5);
    EXPECT_EQ(lines[0], "#timestamp [ns],filename");
    long long last = -1;
    for (size_t i = 1; i < lines.size(); ++i) {
      const auto f = Split(lines[i], ',');
      ASSERT_EQ(f.size(), 2u);
      EXPECT_EQ(f[1], f[0] + ".png");
      EXPECT_GT(std::stoll(f[0]), last);
      last = std::stoll(f[0]);
      EXPECT_TRUE(fs::exists(cam / "data" / f[1]));
    }
    EXPECT_EQ(Split(lines[1], ',')[0], "10000000000");
  }
  EXPECT_FALSE(fs::exists(mav / "cam0" / "data" / "10300000000.png"));
  EXPECT_FALSE(fs::exists(mav / "cam1" / "data" / "10100000000.png"));

  // sensor.yaml: EuRoC's keys; radial-tangential for the pinhole, equidistant for the fisheye.
  const std::string cam0 = ReadFile(mav / "cam0" / "sensor.yaml");
  EXPECT_NE(cam0.find("sensor_type: camera"), std::string::npos);
  EXPECT_NE(cam0.find("intrinsics: [40, 40, 31.5, 23.5] #fu, fv, cu, cv"), std::string::npos);
  EXPECT_NE(cam0.find("resolution: [64, 48]"), std::string::npos);
  EXPECT_NE(cam0.find("distortion_model: radial-tangential"), std::string::npos);
  EXPECT_NE(cam0.find("rate_hz: 10"), std::string::npos);
  const std::string cam1 = ReadFile(mav / "cam1" / "sensor.yaml");
  EXPECT_NE(cam1.find("distortion_model: equidistant"), std::string::npos);
  // T_BS of the fisheye: 5 cm below the body, viewing along body -z, image x along body -y.
  const auto b = cam1.find("data: [") + 7;
  std::string data = cam1.substr(b, cam1.find(']', b) - b);
  std::replace(data.begin(), data.end(), '\n', ' ');
  const auto T = Numbers(data, ',');
  ASSERT_EQ(T.size(), 16u);
  const geometry::Matrix3 R{{T[0], T[1], T[2]}, {T[4], T[5], T[6]}, {T[8], T[9], T[10]}};
  ExpectVecNear({T[3], T[7], T[11]}, {0, 0, -0.05}, 1e-12);
  ExpectVecNear(geometry::Multiply(R, geometry::Vector3{0, 0, 1}), {0, 0, -1}, 1e-12);
  ExpectVecNear(geometry::Multiply(R, geometry::Vector3{1, 0, 0}), {0, -1, 0}, 1e-12);
  EXPECT_EQ(T[15], 1);

  // imu0: 7 columns, nanoseconds increasing, the noise model given.
  const auto imu = Lines(mav / "imu0" / "data.csv");
  ASSERT_EQ(imu.size(), 1u + 24);
  EXPECT_EQ(imu[0].substr(0, 15), "#timestamp [ns]");
  long long last = -1;
  for (size_t i = 1; i < imu.size(); ++i) {
    const auto f = Split(imu[i], ',');
    ASSERT_EQ(f.size(), 7u);
    EXPECT_GT(std::stoll(f[0]), last);
    last = std::stoll(f[0]);
  }
  const std::string imu_yaml = ReadFile(mav / "imu0" / "sensor.yaml");
  EXPECT_NE(imu_yaml.find("gyroscope_noise_density: 0.00015 "), std::string::npos) << imu_yaml;
  EXPECT_NE(imu_yaml.find("rate_hz: 40"), std::string::npos);

  // Ground truth: 17 columns, body pose with unit quaternion (w x y z), every frame.
  const auto gt = Lines(mav / "state_groundtruth_estimate0" / "data.csv");
  ASSERT_EQ(gt.size(), 1u + 6);
  EXPECT_EQ(Split(gt[0], ',').size(), 17u);
  for (size_t i = 1; i < gt.size(); ++i) {
    const auto v = Numbers(gt[i], ',');
    ASSERT_EQ(v.size(), 17u);
    EXPECT_NEAR(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7], 1, 1e-12);
    const auto truth = TestSource::Vehicle(static_cast<int>(i - 1));
    EXPECT_DOUBLE_EQ(v[1], truth.x_m);
    EXPECT_DOUBLE_EQ(v[2], truth.y_m);
    EXPECT_NEAR(v[4], truth.qw, 1e-12);
    EXPECT_NEAR(v[7], truth.qz, 1e-12);
    EXPECT_DOUBLE_EQ(v[8], 5);
  }
  EXPECT_TRUE(fs::exists(mav / "body.yaml"));
  CheckTimeline(d / "euroc", {"rgbd", "fish"});
  CheckCommonFiles(d / "euroc", "rgbd");
}

TEST(DatasetExport, EurocWithoutImuHasNoImu0) {
  ScratchDir d;
  TestSourceOptions so;
  so.imu = false;
  const auto r = Export(DatasetFormat::kEuroc, d / "euroc", {"fish"}, so);
  EXPECT_EQ(r.imu_samples, 0);
  EXPECT_FALSE(fs::exists(d / "euroc" / "mav0" / "imu0"));
  EXPECT_FALSE(fs::exists(d / "euroc" / "imu.csv"));
  EXPECT_TRUE(fs::exists(d / "euroc" / "mav0" / "cam0" / "data.csv"));
  EXPECT_FALSE(fs::exists(d / "euroc" / "mav0" / "cam1"));
  EXPECT_NE(ReadFile(d / "euroc" / "README.md").find("No `mav0/imu0`"), std::string::npos);
}

TEST(DatasetExport, KittiPosesInCameraAxes) {
  ScratchDir d;
  Export(DatasetFormat::kKitti, d / "kitti");
  const fs::path root = d / "kitti";
  const auto poses = Lines(root / "poses.txt");
  ASSERT_EQ(poses.size(), 5u);  // frames 0, 1, 2, 4, 5 (3 dropped)
  EXPECT_EQ(poses[0],
            "1.000000000e+00 0.000000000e+00 0.000000000e+00 0.000000000e+00 0.000000000e+00 1.000000000e+00 "
            "0.000000000e+00 0.000000000e+00 0.000000000e+00 0.000000000e+00 1.000000000e+00 0.000000000e+00");
  struct Pose {
    geometry::Matrix3 R;
    geometry::Vector3 t;
  };
  std::vector<Pose> p;
  for (const auto& line : poses) {
    const auto v = Numbers(line, ' ');
    ASSERT_EQ(v.size(), 12u);
    p.push_back({geometry::Matrix3{{v[0], v[1], v[2]}, {v[4], v[5], v[6]}, {v[8], v[9], v[10]}}, {v[3], v[7], v[11]}});
  }
  // Forward motion along the viewing direction is +z; 0.5 m per frame.
  ExpectVecNear(p[1].t, {0, 0, 0.5}, 1e-9);
  ExpectVecNear(p[2].t, {0, 0, 1.0}, 1e-9);
  ExpectVecNear(geometry::Multiply(p[1].R, geometry::Vector3{0, 0, 1}), {0, 0, 1}, 1e-9);
  // Frame 4: turned 90 deg left (viewing along the first camera's -x), moved left 1.1 m (-x),
  // up 0.2 m (-y), forward 0.9 m (+z).
  ExpectVecNear(p[3].t, {-1.1, -0.2, 0.9}, 1e-9);
  ExpectVecNear(geometry::Multiply(p[3].R, geometry::Vector3{0, 0, 1}), {-1, 0, 0}, 1e-9);
  ExpectVecNear(geometry::Multiply(p[3].R, geometry::Vector3{0, 1, 0}), {0, 1, 0}, 1e-9);  // down stays down

  const auto times = Lines(root / "times.txt");
  ASSERT_EQ(times.size(), 5u);
  EXPECT_EQ(times[0], "0.000000e+00");
  EXPECT_NEAR(std::stod(times[3]), 0.4, 1e-9);
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(fs::exists(root / "image_0" / cv::format("%06d.png", k)));
  EXPECT_FALSE(fs::exists(root / "image_0" / "000005.png"));
  EXPECT_TRUE(fs::exists(root / "depth_0" / "000004.png"));
  // The second camera: its own poses from its own first image.
  EXPECT_EQ(Lines(root / "poses_1.txt").size(), 5u);
  EXPECT_EQ(Lines(root / "poses_1.txt")[0], poses[0]);

  // calib.txt: P0 = K [I | 0]; P1 maps camera-0 points into the fisheye.
  const auto calib = Lines(root / "calib.txt");
  ASSERT_EQ(calib.size(), 2u);
  ASSERT_EQ(calib[0].substr(0, 4), "P0: ");
  const auto P0 = Numbers(calib[0].substr(4), ' ');
  const std::vector<double> want = {40, 0, 31.5, 0, 0, 40, 23.5, 0, 0, 0, 1, 0};
  ASSERT_EQ(P0.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_DOUBLE_EQ(P0[i], want[i]);
  ASSERT_EQ(calib[1].substr(0, 4), "P1: ");
  // A point 5 cm below camera 0 (camera-0 optical y = 0.05) is level with the fisheye and 0.1 m
  // ahead of it: fisheye optical x = 0, y = -0.1 (ahead of the body is image up), z = 0.
  const auto P1 = Numbers(calib[1].substr(4), ' ');
  ASSERT_EQ(P1.size(), 12u);
  const double X[4] = {0, 0.05, 0, 1};
  double u[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) u[r] += P1[4 * r + c] * X[c];
  EXPECT_NEAR(u[0], 0, 1e-9);
  EXPECT_NEAR(u[2], 0, 1e-9);
  EXPECT_NEAR(u[1], 16 * -0.1, 1e-9);

  const std::string yaml = ReadFile(root / "camera.yaml");
  EXPECT_NE(yaml.find("image_1:\n  name: fish\n"), std::string::npos);
  EXPECT_NE(yaml.find("distortion_model: equidistant"), std::string::npos);
  EXPECT_NE(ReadFile(root / "README.md").find("fisheye"), std::string::npos);
  CheckTimeline(root, {"rgbd", "fish"});
  CheckCommonFiles(root, "rgbd");
}

TEST(DatasetExport, Folder) {
  ScratchDir d;
  Export(DatasetFormat::kFolder, d / "f");
  const fs::path root = d / "f";
  EXPECT_EQ(std::distance(fs::directory_iterator(root / "rgbd"), fs::directory_iterator()), 5);
  EXPECT_EQ(std::distance(fs::directory_iterator(root / "rgbd_depth"), fs::directory_iterator()), 5);
  EXPECT_EQ(std::distance(fs::directory_iterator(root / "fish"), fs::directory_iterator()), 5);
  EXPECT_FALSE(fs::exists(root / "fish_depth"));
  const auto depth = cv::imread((root / "rgbd_depth" / "10.500000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(depth.at<uint16_t>(0, 0), 2500);
  const auto cam = Lines(root / "rgbd.csv");
  ASSERT_EQ(cam.size(), 7u);
  const auto header = Split(cam[0], ',');
  for (size_t i = 1; i < cam.size(); ++i) {
    const auto row = Split(cam[i], ',');
    ASSERT_EQ(row.size(), header.size()) << cam[i];
    const int frame = std::stoi(row[0]);
    EXPECT_EQ(row[2], frame == 3 ? "dropped" : frame == 5 ? "snow" : "none");
    const auto pose = TestSource::RgbdPose(frame);
    EXPECT_DOUBLE_EQ(std::stod(row[5]), pose.x_m);
    EXPECT_DOUBLE_EQ(std::stod(row[6]), pose.y_m);
  }
  const auto vehicle = Lines(root / "vehicle.csv");
  ASSERT_EQ(vehicle.size(), 7u);
  EXPECT_EQ(Split(vehicle[1], ',').size(), Split(vehicle[0], ',').size());
  CheckTimeline(root, {"rgbd", "fish"});
  CheckCommonFiles(root, "rgbd");
}

TEST(DatasetExport, SecondExportIsByteIdentical) {
  for (DatasetFormat f : {DatasetFormat::kTumRgbd, DatasetFormat::kEuroc, DatasetFormat::kKitti, DatasetFormat::kFolder}) {
    ScratchDir d;
    Export(f, d / "a");
    Export(f, d / "b");
    const auto a = Tree(d / "a"), b = Tree(d / "b");
    EXPECT_GT(a.size(), 10u) << DatasetFormatName(f);
    EXPECT_TRUE(a == b) << DatasetFormatName(f);
    // Replacing an earlier export gives the same bytes again.
    Export(f, d / "a");
    EXPECT_TRUE(Tree(d / "a") == b) << DatasetFormatName(f);
  }
}

// Resident memory of this process, bytes. Under AddressSanitizer the live heap instead: its
// quarantine keeps freed blocks resident (up to 256 MB), which would read as growth.
long ResidentBytes() {
#ifdef RATSIM_UNDER_ASAN
  return static_cast<long>(__sanitizer_get_current_allocated_bytes());
#endif
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * 4096;
}

// A long stream of large frames, sampling the process's memory as it goes.
class LongSource : public TestSource {
 public:
  LongSource() : TestSource(Options()) {}
  static TestSourceOptions Options() {
    TestSourceOptions o;
    o.frames = 400;
    o.rgbd_width_px = 320;
    o.rgbd_height_px = 240;
    return o;
  }
  std::optional<sim::SensorFrame> Next() override {
    auto f = TestSource::Next();
    if (f && f->index == 100) rss_100 = ResidentBytes();
    if (f && f->index == 399) rss_399 = ResidentBytes();
    return f;
  }
  long rss_100 = 0, rss_399 = 0;
};

TEST(DatasetExport, MemoryDoesNotGrowWithTheStream) {
  ScratchDir d;
  LongSource source;
  ExportOptions o;
  o.format = DatasetFormat::kTumRgbd;
  o.out = d / "long";
  o.png_compression = 0;
  const auto r = ExportDataset(source, o);
  EXPECT_EQ(r.images.at("rgbd"), 399);
  // 300 frames of 320x240 colour + depth are 160 MB; holding any of it would show.
  EXPECT_LT(source.rss_399 - source.rss_100, 8l << 20) << source.rss_100 << " -> " << source.rss_399;
}

TEST(DatasetExport, StopEndsEarlyAndSaysSo) {
  ScratchDir d;
  TestSource source;
  std::atomic<bool> stop{false};
  ExportOptions o;
  o.format = DatasetFormat::kFolder;
  o.out = d / "f";
  o.stop = &stop;
  o.on_frame = [&](std::int64_t n) { if (n == 2) stop = true; };
  const auto r = ExportDataset(source, o);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.frames, 2);
  EXPECT_EQ(Lines(d / "f" / "timeline.csv").size(), 3u);
  EXPECT_NE(ReadFile(d / "f" / "README.md").find("interrupted"), std::string::npos);
}

}  // namespace
}  // namespace ratsim
