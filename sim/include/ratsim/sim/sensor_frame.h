// What the simulator hands to everything downstream (slam, recording, export): one frame of every
// sensor with exact ground truth and the fault and light state. Plain data: no MuJoCo types, so a
// recorded stream can be read back without the simulator.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ratsim/geometry/rotation.h"

namespace ratsim::sim {

// What happened to one camera frame on its way to the receiver.
enum class FrameFault : std::uint8_t {
  kNone = 0,
  kDropped,      // never arrived: no image
  kNoiseBands,   // horizontal bands of interference snow
  kTearing,      // rows below a line come from the previous frame, shifted sideways
  kFrozen,       // the previous frame again
  kColourShift,  // channel gains off (a bad analogue link or white balance)
  kSnow,         // the whole frame interference noise (Milford et al. 2011, Fig. 2f)
};
const char* FrameFaultName(FrameFault f);

// Exact pose and velocity of a frame (vehicle body or sensor), world axes x east, y north, z up;
// body axes x forward, y left, z up. The orientation is stored once, as a unit quaternion; Euler
// angles (Z-Y-X) are derived from it (docs/conventions.md).
struct TruthState {
  double x_m = 0, y_m = 0, z_m = 0;
  // World-from-frame rotation (w, x, y, z), w >= 0. For simulated frames it is MuJoCo's own
  // quaternion (a body's xquat; for a site, its body's times the site's local one), so the angles
  // below equal those of MuJoCo's rotation matrix bit for bit.
  double qw = 1, qx = 0, qy = 0, qz = 0;
  double vx_m_per_s = 0, vy_m_per_s = 0, vz_m_per_s = 0;  // linear, world axes
  double wx_rad_per_s = 0, wy_rad_per_s = 0, wz_rad_per_s = 0;  // angular, frame axes

  geometry::Quaternion Orientation() const { return geometry::Quaternion(qw, qx, qy, qz); }
  geometry::EulerZyx Euler() const {
    return geometry::EulerFromRotation(geometry::RotationFromUnitQuaternion(Orientation()));
  }
  double roll_rad() const { return Euler().roll_rad; }
  double pitch_rad() const { return Euler().pitch_rad; }
  double yaw_rad() const { return Euler().yaw_rad; }
  // Sets the orientation from Z-Y-X Euler angles (hand-made states: tests, imported poses).
  void SetEuler(double roll_rad, double pitch_rad, double yaw_rad);
  // Sets the orientation from any non-zero quaternion: normalised, w >= 0.
  void SetOrientation(const geometry::Quaternion& q);
};

struct CameraSample {
  std::string name;
  FrameFault fault = FrameFault::kNone;
  cv::Mat bgr;      // CV_8UC3; empty when dropped
  cv::Mat depth_m;  // CV_32FC1 for depth cameras (0 = no return after noise); else empty
  TruthState pose;  // of the camera (x forward = viewing direction)
};

// A laser scan or a sonar ring: one range per beam / transducer.
struct RangeSample {
  std::string name;
  std::vector<double> angles_rad;  // beam directions in the sensor frame, CCW from +x
  std::vector<double> ranges_m;    // max_range_m where nothing returned
  std::vector<std::uint8_t> no_return;  // 1 where nothing returned (or a miss was simulated)
  double max_range_m = 0;
  bool silent = false;              // the sensor delivered nothing (a scripted failure)
  TruthState pose;
};

struct OdometrySample {
  double translation_m = 0;  // since the previous frame, along the heading
  double rotation_rad = 0;   // positive = left (CCW)
};

// One inertial measurement at the vehicle's "imu" site, axes of that site (x forward, y left, z up).
// The accelerometer reports specific force (gravity included: +9.81 m/s^2 on z at rest).
// Truth, taken after a physics step ending at time_s: the angular velocity of the state at
// time_s, and the site's acceleration over that step (the difference of its world velocity
// across the step, divided by the step) minus gravity, in the site's axes at time_s. At the
// physics rate, composing the gyro samples reproduces the attitude and summing the specific
// force (rotated, plus gravity) the velocity, to rounding.
struct ImuSample {
  double time_s = 0;  // physics time of the sample (within half a step of its nominal time)
  std::array<double, 3> gyro_rad_per_s{};   // with noise and bias
  std::array<double, 3> accel_m_per_s2{};   // with noise and bias
  std::array<double, 3> true_gyro_rad_per_s{};
  std::array<double, 3> true_accel_m_per_s2{};
};

struct SensorFrame {
  std::int64_t index = 0;
  double time_s = 0;
  long lap = 0;                 // of the route plan
  double route_distance_m = 0;  // along the plan (laps * length + s)
  TruthState vehicle;
  std::vector<CameraSample> cameras;
  std::vector<RangeSample> ranges;
  std::optional<OdometrySample> odometry;       // noisy (what a robot would report)
  std::optional<OdometrySample> true_odometry;  // exact, for evaluation
  // IMU samples taken since the previous frame (time_s in (previous frame, this frame]), when
  // SimulationConfig::imu_rate_hz > 0.
  std::vector<ImuSample> imu;
  bool lights_on = true;
  double light_gain = 1;
  std::vector<std::string> active_events;  // names of the scheduled events in force
};

}  // namespace ratsim::sim
