// The system under test: any place-recognition or SLAM method the runner (runner.h) puts in the
// loop. Each frame it receives what a real robot would have (images, depth, ranges, odometry,
// IMU, timestamps and the sensors' fixed models), never the ground truth, and answers with its
// place decision and, optionally, a pose estimate. Every system is scored by the same code
// (evaluation.h), so RatSLAM (ratslam_system.h), the sequence-matching baseline
// (seqslam_system.h) and a user's Python object compare on the same frames.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ratsim/scenarios/evaluation.h"
#include "ratsim/sim/frame_source.h"

namespace ratsim::scenarios {

struct CameraObservation {
  std::string name;
  bool dropped = false;  // the frame never arrived: bgr and depth_m are empty
  cv::Mat bgr;           // CV_8UC3 (shares the frame's pixels)
  cv::Mat depth_m;       // CV_32FC1 for depth cameras (0 = no return); else empty
};

struct RangeObservation {
  std::string name;
  std::vector<double> angles_rad;  // sensor frame, CCW from +x
  std::vector<double> ranges_m;    // max_range_m where nothing returned
  std::vector<std::uint8_t> no_return;
  double max_range_m = 0;
  bool silent = false;  // the sensor delivered nothing
};

// What the IMU reports (the simulator's truth columns left out).
struct ImuReading {
  double time_s = 0;
  std::array<double, 3> gyro_rad_per_s{};
  std::array<double, 3> accel_m_per_s2{};
};

struct Observation {
  // The index this frame has among the frames the system takes (0, 1, ... over the whole run,
  // every phase), which FrameRecord::frame and MapRecord's created_frame use.
  std::int64_t frame = 0;
  std::int64_t stream_index = 0;  // sim::SensorFrame::index (frames not taken included)
  double time_s = 0;
  const sim::StreamInfo* info = nullptr;  // intrinsics, rates, range-sensor models
  size_t camera = 0;  // the scenario's SLAM camera (slam.camera), an index into cameras
  std::vector<CameraObservation> cameras;
  std::vector<RangeObservation> ranges;
  // Wheel odometry since the last frame the system took (frames it did not take carry over);
  // nullopt when the vehicle has no odometry sensor.
  std::optional<sim::OdometrySample> odometry;
  std::vector<ImuReading> imu;  // samples since the previous frame of the stream

  const CameraObservation& slam_camera() const { return cameras.at(camera); }
};

// The robot's view of a frame: truth, faults, lights and events left out.
Observation Observe(const sim::SensorFrame& frame, const sim::StreamInfo& info, size_t camera,
                    std::optional<sim::OdometrySample> odometry);

struct PoseEstimate {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

struct PlaceDecision {
  // The place recalled, or with new_place the id the system gives the new place. A new place
  // with id < 0 is numbered by the runner: the n-th new place of a run gets id n - 1, so a
  // system that appends a descriptor per new place can answer with list indices.
  int place_id = -1;
  bool new_place = false;
  // No decision (e.g. a frame the system judged corrupted): the frame is not classified.
  bool undecided = false;
  std::optional<PoseEstimate> pose;  // the system's estimate in its own map frame
};

class SystemUnderTest {
 public:
  virtual ~SystemUnderTest() = default;
  virtual std::string name() const = 0;
  // Whether the system takes this frame at all. A frame not taken counts as dropped, and its
  // odometry is carried to the next frame taken. Default: the SLAM camera's image arrived.
  virtual bool Takes(const Observation& observation) const;
  // Throws ScenarioError (bad input, e.g. a sensor the scenario lacks) or std::runtime_error.
  virtual PlaceDecision Process(const Observation& observation) = 0;
  // The system's map, for the map metrics; experiences' created_frame are Observation::frame
  // values. nullopt: the map is not scored.
  virtual std::optional<MapRecord> Map() const { return std::nullopt; }
};

}  // namespace ratsim::scenarios
