// Writing a ROS 1 bag (rosbag::Bag) from ratsim's types, for the `rosbag` export format
// (dataset_export.cpp's RosbagWriter decides what goes where; docs/datasets.md lists the topics).
// The ROS headers stay in rosbag_export.cpp, so a build without librosbag-dev compiles the rest
// unchanged and BagWriter's constructor says what is missing.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "datasets/optical_frames.h"
#include "ratsim/sim/frame_source.h"

namespace ratsim {

// Whether this build can read and write ROS bags (librosbag-dev was found).
bool RosbagSupported();
// The error of a build without them, naming what to install.
constexpr const char* kNoRosbagSupport = "built without ROS bag support (install librosbag-dev)";

// A parent-to-child transform for /tf and /tf_static: the child's pose in the parent frame.
struct BagTransform {
  std::string parent, child;
  geometry::Pose3 parent_from_child;
};

// One bag, written message by message. Times are simulated seconds, stored as ros::Time rounded
// to the nanosecond; a message's record time is its stamp (1 ns for a stamp of 0: rosbag refuses
// time 0). Throws InputError for negative times or a build without ROS bags, std::runtime_error
// when writing fails (naming the file).
class BagWriter {
 public:
  explicit BagWriter(const std::filesystem::path& file);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // sensor_msgs/Image bgr8 of an 8-bit BGR image: lossless, so a replay sees the same pixels.
  void Image(const std::string& topic, double time_s, const std::string& frame, const cv::Mat& bgr);
  // sensor_msgs/Image 32FC1, metres (REP 118): NaN where nothing returned (0 or not finite).
  void Depth(const std::string& topic, double time_s, const std::string& frame, const cv::Mat& depth_m);
  // sensor_msgs/CameraInfo: plumb_bob with zero coefficients (pinhole) or equidistant (fisheye).
  void CameraInfo(const std::string& topic, double time_s, const std::string& frame, const sim::CameraInfo& c);
  // sensor_msgs/LaserScan: ranges +inf where nothing returned (REP 117). Beams not evenly spaced
  // (a sonar ring) are placed on the grid of their smallest spacing, NaN between them, when
  // every beam lies on it.
  void Scan(const std::string& topic, double time_s, const std::string& frame, const sim::RangeSample& r);
  // sensor_msgs/Imu: measured gyro and specific force; no orientation (covariance[0] = -1).
  void Imu(const std::string& topic, const std::string& frame, const sim::ImuSample& s);
  // nav_msgs/Odometry: the pose of child in frame, planar (z 0, yaw only) with its velocities.
  void Odometry(const std::string& topic, double time_s, const std::string& frame, const std::string& child,
                double x_m, double y_m, double yaw_rad, double v_m_per_s, double w_rad_per_s);
  // nav_msgs/Odometry of an exact state: pose, and twist in the child's (body) axes.
  void Truth(const std::string& topic, double time_s, const std::string& frame, const std::string& child,
             const sim::TruthState& s);
  // tf2_msgs/TFMessage; latched marks the connection latching (/tf_static).
  void Transforms(const std::string& topic, double time_s, const std::vector<BagTransform>& transforms,
                  bool latched);
  void Close();  // flushes the index; the bag is complete only after it

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ratsim
