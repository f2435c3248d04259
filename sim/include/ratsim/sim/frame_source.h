// A stream of SensorFrames and what is fixed over it (sensor models, rates, provenance), so that
// slam runs, recordings and dataset exports read a live simulation and a recorded log alike.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ratsim/sim/sensor_frame.h"

namespace ratsim::sim {

// Intrinsics of one camera stream, in OpenCV's camera frame (x right, y down, z along the view;
// CameraSample::pose has x along the view, y left, z up) with pixel centres at integer
// coordinates. Pinhole: u = fx X / Z + cx. Fisheye: the equidistant model r = f * theta about
// (cx, cy), theta the angle from the axis (OpenCV's fisheye model with k1..k4 = 0). Depth images:
// pinhole depth is along the axis (Z), fisheye depth the range along each pixel's ray; 0 where
// nothing returned within [depth_min_m, depth_max_m].
struct CameraInfo {
  std::string name;
  std::string model = "pinhole";  // "pinhole" or "equidistant"
  int width_px = 0, height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  double fov_deg = 0;  // pinhole: vertical; fisheye: across the width
  bool depth = false;
  double depth_min_m = 0, depth_max_m = 0;  // valid depth range (depth cameras)
  bool radio_link = false;
};

struct RangeInfo {
  std::string name;  // "laser" or "sonar"
  std::vector<double> angles_rad;
  double max_range_m = 0;
};

struct StreamInfo {
  std::string world;            // catalog name or MJCF file name
  std::string vehicle;          // "quadrotor", "diff_drive", "car"
  std::uint64_t seed = 0;
  double frame_rate_hz = 0;     // nominal
  double imu_rate_hz = 0;       // 0: no IMU samples
  std::vector<CameraInfo> cameras;  // in SensorFrame::cameras order
  std::vector<RangeInfo> ranges;    // in SensorFrame::ranges order
  std::string provenance;       // free text: the scenario / command that made the stream
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const StreamInfo& info() const = 0;
  // The next frame, or nullopt at the end of the stream.
  virtual std::optional<SensorFrame> Next() = 0;
};

}  // namespace ratsim::sim
