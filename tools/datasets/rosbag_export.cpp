#include "datasets/rosbag_export.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "common/errors.h"

#ifdef RATSIM_HAVE_ROSBAG
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>
#endif

namespace ratsim {

#ifdef RATSIM_HAVE_ROSBAG

namespace {

ros::Time Stamp(double time_s) {
  if (!(time_s >= 0) || !std::isfinite(time_s) || time_s > 4e9) {
    throw InputError(fmt::format("stream: time {} s cannot be a ROS time (0 to 4e9 s)", time_s));
  }
  const auto ns = static_cast<std::uint64_t>(std::llround(time_s * 1e9));
  return ros::Time(static_cast<std::uint32_t>(ns / 1000000000u), static_cast<std::uint32_t>(ns % 1000000000u));
}

std_msgs::Header Header(double time_s, const std::string& frame) {
  std_msgs::Header h;
  h.stamp = Stamp(time_s);
  h.frame_id = frame;
  return h;
}

geometry_msgs::Quaternion Quaternion(const geometry::Quaternion& q) {
  geometry_msgs::Quaternion m;
  m.w = q.w(), m.x = q.x(), m.y = q.y(), m.z = q.z();
  return m;
}

geometry_msgs::Quaternion YawQuaternion(double yaw_rad) {
  return Quaternion({std::cos(yaw_rad / 2), 0, 0, std::sin(yaw_rad / 2)});
}

// Beam directions of a scan: evenly spaced ones as they are; uneven ones on the grid of their
// smallest spacing (slot per beam; -1 when they do not lie on one, then the mean spacing).
struct ScanGrid {
  double min_rad = 0, increment_rad = 0;
  std::vector<int> slot;  // per beam
  int slots = 0;
};

ScanGrid Grid(const std::vector<double>& angles) {
  ScanGrid g;
  const size_t n = angles.size();
  if (n == 0) return g;
  g.min_rad = angles[0];
  g.increment_rad = n > 1 ? (angles[n - 1] - angles[0]) / static_cast<double>(n - 1) : 0;
  double step = std::numeric_limits<double>::infinity();
  for (size_t b = 1; b < n; ++b) step = std::min(step, angles[b] - angles[b - 1]);
  if (n < 2 || !(step > 1e-6)) return g;
  std::vector<int> slot;
  for (size_t b = 0; b < n; ++b) {
    const double k = (angles[b] - g.min_rad) / step;
    if (std::fabs(k - std::round(k)) > 1e-6 || k > 4096) return g;
    slot.push_back(static_cast<int>(std::lround(k)));
  }
  g.increment_rad = step;
  g.slot = std::move(slot);
  g.slots = g.slot.back() + 1;
  return g;
}

}  // namespace

struct BagWriter::Impl {
  std::filesystem::path file;
  rosbag::Bag bag;

  template <class M>
  void Write(const std::string& topic, const ros::Time& stamp, const M& msg) {
    try {
      bag.write(topic, std::max(stamp, ros::TIME_MIN), msg);
    } catch (const rosbag::BagException& e) {
      throw std::runtime_error(file.string() + ": " + topic + ": " + e.what());
    }
  }
};

bool RosbagSupported() { return true; }

BagWriter::BagWriter(const std::filesystem::path& file) : impl_(std::make_unique<Impl>()) {
  impl_->file = file;
  try {
    impl_->bag.open(file.string(), rosbag::bagmode::Write);
    // LZ4 chunks: lossless and fast; every ROS 1 reader (rosbag, python rosbag) decodes them.
    impl_->bag.setCompression(rosbag::compression::LZ4);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(file.string() + ": cannot create: " + e.what());
  }
}

BagWriter::~BagWriter() = default;

void BagWriter::Image(const std::string& topic, double time_s, const std::string& frame, const cv::Mat& bgr) {
  sensor_msgs::Image m;
  m.header = Header(time_s, frame);
  m.height = static_cast<std::uint32_t>(bgr.rows);
  m.width = static_cast<std::uint32_t>(bgr.cols);
  m.encoding = "bgr8";
  m.step = static_cast<std::uint32_t>(bgr.cols * 3);
  m.data.resize(static_cast<size_t>(m.step) * m.height);
  for (int r = 0; r < bgr.rows; ++r) std::copy(bgr.ptr<std::uint8_t>(r), bgr.ptr<std::uint8_t>(r) + m.step, &m.data[r * m.step]);
  impl_->Write(topic, m.header.stamp, m);
}

void BagWriter::Depth(const std::string& topic, double time_s, const std::string& frame, const cv::Mat& depth_m) {
  sensor_msgs::Image m;
  m.header = Header(time_s, frame);
  m.height = static_cast<std::uint32_t>(depth_m.rows);
  m.width = static_cast<std::uint32_t>(depth_m.cols);
  m.encoding = "32FC1";
  m.step = static_cast<std::uint32_t>(depth_m.cols * 4);
  m.data.resize(static_cast<size_t>(m.step) * m.height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* in = depth_m.ptr<float>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float v = in[c] > 0 && std::isfinite(in[c]) ? in[c] : nan;
      std::memcpy(&m.data[r * m.step + 4 * c], &v, 4);
    }
  }
  impl_->Write(topic, m.header.stamp, m);
}

void BagWriter::CameraInfo(const std::string& topic, double time_s, const std::string& frame,
                           const sim::CameraInfo& c) {
  sensor_msgs::CameraInfo m;
  m.header = Header(time_s, frame);
  m.height = static_cast<std::uint32_t>(c.height_px);
  m.width = static_cast<std::uint32_t>(c.width_px);
  // ROS's equidistant model is OpenCV's fisheye (Kannala-Brandt): with k1..k4 = 0, r = f * theta.
  m.distortion_model = c.model == "equidistant" ? "equidistant" : "plumb_bob";
  m.D.assign(c.model == "equidistant" ? 4 : 5, 0.0);
  m.K = {c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1};
  m.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.P = {c.fx_px, 0, c.cx_px, 0, 0, c.fy_px, c.cy_px, 0, 0, 0, 1, 0};
  impl_->Write(topic, m.header.stamp, m);
}

void BagWriter::Scan(const std::string& topic, double time_s, const std::string& frame, const sim::RangeSample& r) {
  sensor_msgs::LaserScan m;
  m.header = Header(time_s, frame);
  const ScanGrid g = Grid(r.angles_rad);
  const bool on_grid = !g.slot.empty();
  const size_t slots = on_grid ? static_cast<size_t>(g.slots) : r.ranges_m.size();
  m.angle_min = static_cast<float>(g.min_rad);
  m.angle_increment = static_cast<float>(g.increment_rad);
  m.angle_max = static_cast<float>(g.min_rad + g.increment_rad * static_cast<double>(slots > 0 ? slots - 1 : 0));
  m.range_min = 0;
  m.range_max = static_cast<float>(r.max_range_m);
  m.ranges.assign(slots, std::numeric_limits<float>::quiet_NaN());
  for (size_t b = 0; b < r.ranges_m.size(); ++b) {
    const size_t k = on_grid ? static_cast<size_t>(g.slot[b]) : b;
    m.ranges[k] = r.no_return[b] ? std::numeric_limits<float>::infinity() : static_cast<float>(r.ranges_m[b]);
  }
  impl_->Write(topic, m.header.stamp, m);
}

void BagWriter::Imu(const std::string& topic, const std::string& frame, const sim::ImuSample& s) {
  sensor_msgs::Imu m;
  m.header = Header(s.time_s, frame);
  m.orientation_covariance[0] = -1;  // REP 145: no orientation estimate
  m.angular_velocity.x = s.gyro_rad_per_s[0], m.angular_velocity.y = s.gyro_rad_per_s[1];
  m.angular_velocity.z = s.gyro_rad_per_s[2];
  m.linear_acceleration.x = s.accel_m_per_s2[0], m.linear_acceleration.y = s.accel_m_per_s2[1];
  m.linear_acceleration.z = s.accel_m_per_s2[2];
  impl_->Write(topic, m.header.stamp, m);
}

void BagWriter::Odometry(const std::string& topic, double time_s, const std::string& frame, const std::string& child,
                         double x_m, double y_m, double yaw_rad, double v_m_per_s, double w_rad_per_s) {
  nav_msgs::Odometry m;
  m.header = Header(time_s, frame);
  m.child_frame_id = child;
  m.pose.pose.position.x = x_m, m.pose.pose.position.y = y_m;
  m.pose.pose.orientation = YawQuaternion(yaw_rad);
  m.twist.twist.linear.x = v_m_per_s;
  m.twist.twist.angular.z = w_rad_per_s;
  impl_->Write(topic, m.header.stamp, m);
}

void BagWriter::Truth(const std::string& topic, double time_s, const std::string& frame, const std::string& child,
                      const sim::TruthState& s) {
  nav_msgs::Odometry m;
  m.header = Header(time_s, frame);
  m.child_frame_id = child;
  const geometry::Pose3 T = dataset::FromTruth(s);
  m.pose.pose.position.x = s.x_m, m.pose.pose.position.y = s.y_m, m.pose.pose.position.z = s.z_m;
  m.pose.pose.orientation = Quaternion(geometry::QuaternionFromRotation(T.R));
  // nav_msgs/Odometry's twist is in the child frame: the world velocity turned into body axes.
  const geometry::Vector3 v = geometry::Multiply(geometry::Matrix3(T.R.transpose()), geometry::Vector3{s.vx_m_per_s, s.vy_m_per_s, s.vz_m_per_s});
  m.twist.twist.linear.x = v[0], m.twist.twist.linear.y = v[1], m.twist.twist.linear.z = v[2];
  m.twist.twist.angular.x = s.wx_rad_per_s, m.twist.twist.angular.y = s.wy_rad_per_s;
  m.twist.twist.angular.z = s.wz_rad_per_s;
  impl_->Write(topic, m.header.stamp, m);
}

void BagWriter::Transforms(const std::string& topic, double time_s, const std::vector<BagTransform>& transforms,
                           bool latched) {
  tf2_msgs::TFMessage m;
  for (const BagTransform& t : transforms) {
    geometry_msgs::TransformStamped s;
    s.header = Header(time_s, t.parent);
    s.child_frame_id = t.child;
    s.transform.translation.x = t.parent_from_child.t[0];
    s.transform.translation.y = t.parent_from_child.t[1];
    s.transform.translation.z = t.parent_from_child.t[2];
    s.transform.rotation = Quaternion(geometry::QuaternionFromRotation(t.parent_from_child.R));
    m.transforms.push_back(s);
  }
  if (!latched) {
    impl_->Write(topic, Stamp(time_s), m);
    return;
  }
  // A latched connection, as `rosbag record` stores /tf_static: `rosbag play` republishes it so
  // late subscribers get the mounts.
  auto header = boost::make_shared<ros::M_string>();
  (*header)["topic"] = topic;
  (*header)["type"] = ros::message_traits::datatype(m);
  (*header)["md5sum"] = ros::message_traits::md5sum(m);
  (*header)["message_definition"] = ros::message_traits::definition(m);
  (*header)["callerid"] = "/ratsim";
  (*header)["latching"] = "1";
  try {
    impl_->bag.write(topic, std::max(Stamp(time_s), ros::TIME_MIN), m, header);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(impl_->file.string() + ": " + topic + ": " + e.what());
  }
}

void BagWriter::Close() {
  try {
    impl_->bag.close();
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(impl_->file.string() + ": " + e.what());
  }
}

#else  // no ROS bag support in this build

struct BagWriter::Impl {};
bool RosbagSupported() { return false; }
BagWriter::BagWriter(const std::filesystem::path&) { throw InputError(std::string("--format rosbag: ") + kNoRosbagSupport); }
BagWriter::~BagWriter() = default;
void BagWriter::Image(const std::string&, double, const std::string&, const cv::Mat&) {}
void BagWriter::Depth(const std::string&, double, const std::string&, const cv::Mat&) {}
void BagWriter::CameraInfo(const std::string&, double, const std::string&, const sim::CameraInfo&) {}
void BagWriter::Scan(const std::string&, double, const std::string&, const sim::RangeSample&) {}
void BagWriter::Imu(const std::string&, const std::string&, const sim::ImuSample&) {}
void BagWriter::Odometry(const std::string&, double, const std::string&, const std::string&, double, double, double,
                         double, double) {}
void BagWriter::Truth(const std::string&, double, const std::string&, const std::string&, const sim::TruthState&) {}
void BagWriter::Transforms(const std::string&, double, const std::vector<BagTransform>&, bool) {}
void BagWriter::Close() {}

#endif

}  // namespace ratsim
