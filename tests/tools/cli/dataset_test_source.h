// A hand-made FrameSource for the dataset tests: a pinhole RGB-D camera looking forward, a fisheye
// looking down, a laser, a sonar ring, an IMU and odometry, over a known motion (forward along
// world x, then a 90 deg turn left), with a dropped frame on each camera, a silent laser scan,
// lights off and events. Every value is a function of the frame index, so two sources give the
// same stream.
#pragma once

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ratsim/geometry/angles.h"
#include "ratsim/sim/frame_source.h"

namespace ratsim::testing {

// Truth state of a frame at (x, y, z) with Z-Y-X Euler angles.
inline sim::TruthState MakePose(double x, double y, double z, double roll, double pitch, double yaw) {
  sim::TruthState s;
  s.x_m = x, s.y_m = y, s.z_m = z;
  s.SetEuler(roll, pitch, yaw);
  return s;
}

struct TestSourceOptions {
  int frames = 6;
  bool imu = true;
  int rgbd_width_px = 64, rgbd_height_px = 48;
  int throw_at = -1;   // Next() throws at this frame
  int bad_size_at = -1;  // the RGB-D image has the wrong size at this frame
};

class TestSource : public sim::FrameSource {
 public:
  static constexpr int kRgbdDropped = 3;
  static constexpr int kFishDropped = 1;
  static constexpr int kLaserSilent = 2;
  static constexpr double kT0 = 10.0, kDt = 0.1;

  explicit TestSource(TestSourceOptions o = {}) : o_(o) {
    info_.world = "unit_world";
    info_.vehicle = "quadrotor";
    info_.seed = 7;
    info_.frame_rate_hz = 10;
    info_.imu_rate_hz = o.imu ? 40 : 0;
    info_.provenance = "hand-made test stream\nsecond line of provenance";
    sim::CameraInfo rgbd;
    rgbd.name = "rgbd";
    rgbd.width_px = o.rgbd_width_px, rgbd.height_px = o.rgbd_height_px;
    rgbd.fx_px = rgbd.fy_px = 40;
    rgbd.cx_px = (o.rgbd_width_px - 1) / 2.0, rgbd.cy_px = (o.rgbd_height_px - 1) / 2.0;
    rgbd.fov_deg = 60;
    rgbd.depth = true;
    rgbd.depth_min_m = 0.5, rgbd.depth_max_m = 4.5;
    sim::CameraInfo fish;
    fish.name = "fish";
    fish.model = "equidistant";
    fish.width_px = fish.height_px = 48;
    fish.fx_px = fish.fy_px = 16;
    fish.cx_px = fish.cy_px = 23.5;
    fish.fov_deg = 170;
    fish.radio_link = true;
    info_.cameras = {rgbd, fish};
    info_.ranges = {{"laser", LaserAngles(), 8.0}, {"sonar", SonarAngles(), 5.0}};
  }

  const sim::StreamInfo& info() const override { return info_; }

  std::optional<sim::SensorFrame> Next() override {
    if (next_ >= o_.frames) return std::nullopt;
    const int i = next_++;
    if (i == o_.throw_at) throw std::runtime_error("test source fails at frame " + std::to_string(i));
    return Frame(i);
  }

  // The vehicle's pose at frame i: 0.5 m per frame along x, then a quarter turn left and on
  // along y, climbing 0.2 m at frame 4.
  static sim::TruthState Vehicle(int i) {
    if (i <= 2) return MakePose(0.5 * i, 0, 1, 0, 0, 0);
    const double z = i >= 4 ? 1.2 : 1.0;
    return MakePose(1.0, 0.5 * (i - 2), z, 0, 0, geometry::kPi / 2);
  }
  // The RGB-D camera: 0.1 m ahead of the body, looking forward.
  static sim::TruthState RgbdPose(int i) {
    const sim::TruthState v = Vehicle(i);
    return MakePose(v.x_m + 0.1 * std::cos(v.yaw_rad()), v.y_m + 0.1 * std::sin(v.yaw_rad()), v.z_m, 0, 0, v.yaw_rad());
  }
  // The fisheye: 0.05 m below the body, looking straight down (pitch +90 deg).
  static sim::TruthState FishPose(int i) {
    const sim::TruthState v = Vehicle(i);
    return MakePose(v.x_m, v.y_m, v.z_m - 0.05, 0, geometry::kPi / 2, v.yaw_rad());
  }

  static cv::Mat Image(int i, int w, int h, int salt) {
    cv::Mat m(h, w, CV_8UC3);
    cv::RNG rng(static_cast<uint64_t>(1000 * salt + i + 1));
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    return m;
  }

  // Depth of the RGB-D camera: 1 m everywhere but a row of known values.
  static cv::Mat Depth(int w, int h) {
    cv::Mat d(h, w, CV_32FC1, cv::Scalar(1.0f));
    const float row[] = {0.5f, 0.0f, INFINITY, NAN, 20.0f, 2.3456f, 13.107f, 1e-5f, 4.5f};
    for (int c = 0; c < 9; ++c) d.at<float>(0, c) = row[c];
    return d;
  }

  static std::vector<double> LaserAngles() { return {-geometry::kPi / 2, -geometry::kPi / 4, 0, geometry::kPi / 4, geometry::kPi / 2}; }
  static std::vector<double> SonarAngles() {
    std::vector<double> a;
    for (int b = 0; b < 8; ++b) a.push_back(-geometry::kPi / 2 + b * geometry::kPi / 7);
    return a;
  }

  sim::SensorFrame Frame(int i) const {
    sim::SensorFrame f;
    f.index = i;
    f.time_s = kT0 + kDt * i;
    f.lap = i / 3;
    f.route_distance_m = 0.5 * i;
    f.vehicle = Vehicle(i);
    f.vehicle.vx_m_per_s = 5;
    sim::CameraSample rgbd;
    rgbd.name = "rgbd";
    rgbd.pose = RgbdPose(i);
    if (i == kRgbdDropped) {
      rgbd.fault = sim::FrameFault::kDropped;
    } else {
      const int w = i == o_.bad_size_at ? o_.rgbd_width_px + 1 : o_.rgbd_width_px;
      rgbd.bgr = Image(i, w, o_.rgbd_height_px, 1);
      rgbd.depth_m = Depth(w, o_.rgbd_height_px);
      if (i == 5) rgbd.fault = sim::FrameFault::kSnow;
    }
    sim::CameraSample fish;
    fish.name = "fish";
    fish.pose = FishPose(i);
    if (i == kFishDropped) {
      fish.fault = sim::FrameFault::kDropped;
    } else {
      fish.bgr = Image(i, 48, 48, 2);
    }
    f.cameras = {rgbd, fish};

    sim::RangeSample laser;
    laser.name = "laser";
    laser.max_range_m = 8;
    laser.pose = MakePose(f.vehicle.x_m, f.vehicle.y_m, f.vehicle.z_m + 0.2, 0, 0, f.vehicle.yaw_rad());
    laser.angles_rad = LaserAngles();
    laser.silent = i == kLaserSilent;
    if (!laser.silent) {
      for (int b = 0; b < 5; ++b) {
        const bool miss = b == 4;
        laser.ranges_m.push_back(miss ? 8.0 : 1 + 0.1 * i + b);
        laser.no_return.push_back(miss ? 1 : 0);
      }
    }
    sim::RangeSample sonar;
    sonar.name = "sonar";
    sonar.max_range_m = 5;
    sonar.pose = f.vehicle;
    sonar.angles_rad = SonarAngles();
    for (int b = 0; b < 8; ++b) {
      sonar.ranges_m.push_back(2.0 + 0.25 * b);
      sonar.no_return.push_back(0);
    }
    f.ranges = {laser, sonar};

    f.odometry = sim::OdometrySample{0.5, i == 3 ? 0.3 : 0.0};
    f.true_odometry = sim::OdometrySample{0.49, i == 3 ? 0.31 : 0.0};
    if (o_.imu) {
      for (int k = 3; k >= 0; --k) {
        sim::ImuSample s;
        s.time_s = f.time_s - 0.025 * k;
        s.gyro_rad_per_s = {0.001 * i, -0.002, 0.003 * k};
        s.accel_m_per_s2 = {0.1, 0.0, 9.81 + 0.01 * i};
        s.true_gyro_rad_per_s = {0, 0, 0.003 * k};
        s.true_accel_m_per_s2 = {0, 0, 9.81};
        f.imu.push_back(s);
      }
    }
    f.lights_on = i != 4;
    f.light_gain = i == 5 ? 0.5 : 1.0;
    if (i == 4) f.active_events = {"lights_off"};
    if (i == 5) f.active_events = {"light_gain", "frame_fault, snow"};
    return f;
  }

 private:
  TestSourceOptions o_;
  sim::StreamInfo info_;
  int next_ = 0;
};

}  // namespace ratsim::testing
