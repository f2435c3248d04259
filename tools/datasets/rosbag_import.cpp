#include "datasets/rosbag_import.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/errors.h"
#include "datasets/rosbag_export.h"
#include "ratsim/geometry/angles.h"
#include "ratsim/geometry/rotation.h"

#ifdef RATSIM_HAVE_ROSBAG
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#endif

namespace ratsim {

bool LooksLikeRosbag(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return false;
  if (file.extension() == ".bag") return true;
  std::ifstream in(file, std::ios::binary);
  char magic[13] = {};
  in.read(magic, sizeof(magic));
  return in.gcount() == 13 && std::string(magic, 13) == "#ROSBAG V2.0\n";
}

#ifdef RATSIM_HAVE_ROSBAG

namespace {

constexpr const char* kImage = "sensor_msgs/Image";
constexpr const char* kCompressed = "sensor_msgs/CompressedImage";

double Seconds(const ros::Time& stamp, const ros::Time& record) {
  const ros::Time& t = stamp.isZero() ? record : stamp;
  return static_cast<double>(t.toNSec()) / 1e9;
}

// The 8-bit BGR image of a raw message, or the reason it has none.
std::string ToBgr(const sensor_msgs::Image& m, cv::Mat* out) {
  static const std::map<std::string, std::pair<int, int>> kTypes = {  // encoding: type, cvtColor code (-1 none)
      {"bgr8", {CV_8UC3, -1}},           {"rgb8", {CV_8UC3, cv::COLOR_RGB2BGR}},
      {"mono8", {CV_8UC1, cv::COLOR_GRAY2BGR}}, {"8UC1", {CV_8UC1, cv::COLOR_GRAY2BGR}},
      {"8UC3", {CV_8UC3, -1}},           {"bgra8", {CV_8UC4, cv::COLOR_BGRA2BGR}},
      {"rgba8", {CV_8UC4, cv::COLOR_RGBA2BGR}}};
  const auto it = kTypes.find(m.encoding);
  if (it == kTypes.end()) {
    return "encoding '" + m.encoding + "' is not an 8-bit colour or grey image (bgr8, rgb8, mono8, bgra8, rgba8)";
  }
  if (m.width == 0 || m.height == 0) return "empty image (0 pixels)";
  const size_t row = static_cast<size_t>(m.width) * CV_ELEM_SIZE(it->second.first);
  if (m.step < row || m.data.size() < static_cast<size_t>(m.step) * m.height) {
    return fmt::format("{} bytes of data for {}x{} {} with step {}", m.data.size(), m.width, m.height, m.encoding,
                       m.step);
  }
  if (!out) return "";
  const cv::Mat view(static_cast<int>(m.height), static_cast<int>(m.width), it->second.first,
                     const_cast<std::uint8_t*>(m.data.data()), m.step);
  if (it->second.second < 0) {
    *out = view.clone();
  } else {
    cv::cvtColor(view, *out, it->second.second);
  }
  return "";
}

std::string Decode(const sensor_msgs::CompressedImage& m, cv::Mat* out) {
  if (m.data.empty()) return "empty image (no data)";
  if (!out) return "";
  *out = cv::imdecode(m.data, cv::IMREAD_COLOR);
  return out->empty() ? "format '" + m.format + "': cannot be decoded as an image" : "";
}

// Depth and other non-colour encodings are not offered as the image topic by default.
bool IsDepth(const rosbag::MessageInstance& m) {
  const auto image = m.instantiate<sensor_msgs::Image>();
  return image && (image->encoding == "32FC1" || image->encoding == "16UC1" || image->encoding == "mono16" ||
                   image->encoding == "16SC1");
}

}  // namespace

struct RosbagImages::Impl {
  std::filesystem::path file;
  rosbag::Bag bag;
  std::map<std::string, std::string> types;  // topic: message type
  std::string topic;
  bool compressed = false;
  std::vector<rosbag::MessageInstance> images;  // in time order
  std::vector<double> times_s;
  std::vector<PoseStamped> truth;
  std::vector<OdometryRow> odometry;

  InputError Error(const std::string& t, const std::string& what) const {
    return InputError(fmt::format("{}: topic {}: {}", file.string(), t, what));
  }
  std::string TopicList(bool images_only) const;
  std::vector<rosbag::MessageInstance> Messages(const std::string& t) const;
  void ChooseImageTopic(const std::string& wanted);
  void ReadImages();
  void ReadTruth(const std::string& t);
  void ReadOdometry(const std::string& t);
  cv::Mat Image(size_t i) const;
};

std::string RosbagImages::Impl::TopicList(bool images_only) const {
  std::string s;
  for (const auto& [t, type] : types) {
    if (images_only && type != kImage && type != kCompressed) continue;
    s += (s.empty() ? "" : ", ") + t + " (" + type + ")";
  }
  return s.empty() ? "none" : s;
}

std::vector<rosbag::MessageInstance> RosbagImages::Impl::Messages(const std::string& t) const {
  if (!types.count(t)) throw Error(t, "not in the bag (topics: " + TopicList(false) + ")");
  std::vector<rosbag::MessageInstance> out;
  rosbag::View view(bag, rosbag::TopicQuery(t));
  for (const rosbag::MessageInstance& m : view) out.push_back(m);
  if (out.empty()) throw Error(t, "no messages");
  return out;
}

void RosbagImages::Impl::ChooseImageTopic(const std::string& wanted) {
  if (!wanted.empty()) {
    const auto it = types.find(wanted);
    if (it == types.end()) throw Error(wanted, "not in the bag (image topics: " + TopicList(true) + ")");
    if (it->second != kImage && it->second != kCompressed) {
      throw Error(wanted, it->second + ", not sensor_msgs/Image or sensor_msgs/CompressedImage");
    }
    topic = wanted;
  } else {
    std::vector<std::string> colour;
    for (const auto& [t, type] : types) {
      if (type != kImage && type != kCompressed) continue;
      rosbag::View first(bag, rosbag::TopicQuery(t));
      if (first.begin() == first.end() || !IsDepth(*first.begin())) colour.push_back(t);
    }
    if (colour.empty()) {
      throw InputError(file.string() + ": no image topic (sensor_msgs/Image or CompressedImage); topics: " +
                       TopicList(false));
    }
    if (colour.size() > 1) {
      throw InputError(fmt::format("{}: {} image topics, choose one with --image-topic: {}", file.string(),
                                   colour.size(), TopicList(true)));
    }
    topic = colour[0];
  }
  compressed = types.at(topic) == kCompressed;
}

// Every image message is read once for its stamp and checked, so a bad one stops the replay
// before any work; Read() decodes them again one at a time (memory stays flat).
void RosbagImages::Impl::ReadImages() {
  std::vector<rosbag::MessageInstance> messages = Messages(topic);
  std::vector<double> stamps;
  for (size_t k = 0; k < messages.size(); ++k) {
    std::string problem;
    ros::Time stamp;
    if (compressed) {
      const auto m = messages[k].instantiate<sensor_msgs::CompressedImage>();
      problem = Decode(*m, nullptr);
      stamp = m->header.stamp;
    } else {
      const auto m = messages[k].instantiate<sensor_msgs::Image>();
      problem = ToBgr(*m, nullptr);
      stamp = m->header.stamp;
    }
    if (!problem.empty()) throw Error(topic, fmt::format("message {}: {}", k, problem));
    stamps.push_back(Seconds(stamp, messages[k].getTime()));
  }
  std::vector<size_t> order(messages.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return stamps[a] < stamps[b]; });
  for (size_t k : order) {
    if (!times_s.empty() && !(stamps[k] > times_s.back())) {
      throw Error(topic, fmt::format("message {}: stamp {:.9f} s repeats an earlier image's", k, stamps[k]));
    }
    images.push_back(messages[k]);
    times_s.push_back(stamps[k]);
  }
}

void RosbagImages::Impl::ReadTruth(const std::string& t) {
  for (const rosbag::MessageInstance& m : Messages(t)) {
    PoseStamped p{};
    ros::Time stamp;
    if (const auto o = m.instantiate<nav_msgs::Odometry>()) {
      const auto& q = o->pose.pose;
      p = {0, q.position.x, q.position.y, q.position.z, q.orientation.x, q.orientation.y, q.orientation.z,
           q.orientation.w};
      stamp = o->header.stamp;
    } else if (const auto s = m.instantiate<geometry_msgs::PoseStamped>()) {
      const auto& q = s->pose;
      p = {0, q.position.x, q.position.y, q.position.z, q.orientation.x, q.orientation.y, q.orientation.z,
           q.orientation.w};
      stamp = s->header.stamp;
    } else if (const auto tr = m.instantiate<geometry_msgs::TransformStamped>()) {
      const auto& q = tr->transform;
      p = {0, q.translation.x, q.translation.y, q.translation.z, q.rotation.x, q.rotation.y, q.rotation.z,
           q.rotation.w};
      stamp = tr->header.stamp;
    } else {
      throw Error(t, m.getDataType() + ", not nav_msgs/Odometry, geometry_msgs/PoseStamped or TransformStamped");
    }
    p.timestamp_s = Seconds(stamp, m.getTime());
    const double qn = std::sqrt(p.qw * p.qw + p.qx * p.qx + p.qy * p.qy + p.qz * p.qz);
    if (!std::isfinite(p.x + p.y + p.z) || std::fabs(qn - 1) > 1e-3) {
      throw Error(t, fmt::format("message {}: pose not finite or quaternion norm {:.6f} not 1", truth.size(), qn));
    }
    truth.push_back(p);
  }
  std::stable_sort(truth.begin(), truth.end(),
                   [](const PoseStamped& a, const PoseStamped& b) { return a.timestamp_s < b.timestamp_s; });
}

void RosbagImages::Impl::ReadOdometry(const std::string& t) {
  std::vector<PoseStamped> poses;  // the planar pose: x, y and yaw (in qz)
  for (const rosbag::MessageInstance& m : Messages(t)) {
    const auto o = m.instantiate<nav_msgs::Odometry>();
    if (!o) throw Error(t, m.getDataType() + ", not nav_msgs/Odometry");
    const auto& q = o->pose.pose.orientation;
    const double yaw = geometry::YawOfQuaternion(geometry::Quaternion(q.w, q.x, q.y, q.z));
    if (!std::isfinite(o->pose.pose.position.x + o->pose.pose.position.y + yaw)) {
      throw Error(t, fmt::format("message {}: pose not finite", poses.size()));
    }
    poses.push_back({Seconds(o->header.stamp, m.getTime()), o->pose.pose.position.x, o->pose.pose.position.y, 0, 0,
                     0, yaw, 0});
  }
  std::stable_sort(poses.begin(), poses.end(),
                   [](const PoseStamped& a, const PoseStamped& b) { return a.timestamp_s < b.timestamp_s; });
  // The pose at time s: interpolated between the messages around it, clamped outside them.
  const auto at = [&](double s) {
    auto it = std::lower_bound(poses.begin(), poses.end(), s,
                               [](const PoseStamped& p, double v) { return p.timestamp_s < v; });
    if (it == poses.begin()) return *it;
    if (it == poses.end()) return poses.back();
    const PoseStamped &a = *(it - 1), &b = *it;
    const double f = (s - a.timestamp_s) / (b.timestamp_s - a.timestamp_s);
    return PoseStamped{s, a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), 0, 0, 0, a.qz + f * geometry::WrapAngle(b.qz - a.qz), 0};
  };
  PoseStamped previous{};
  for (size_t i = 0; i < times_s.size(); ++i) {
    const PoseStamped p = at(times_s[i]);
    ratslam::Odometry d{0, 0};
    if (i > 0) {
      const double dx = p.x - previous.x, dy = p.y - previous.y;
      const bool backwards = dx * std::cos(previous.qz) + dy * std::sin(previous.qz) < 0;
      d = {(backwards ? -1 : 1) * std::hypot(dx, dy), geometry::WrapAngle(p.qz - previous.qz)};
    }
    odometry.push_back({times_s[i], d});
    previous = p;
  }
}

cv::Mat RosbagImages::Impl::Image(size_t i) const {
  cv::Mat out;
  std::string problem;
  if (compressed) {
    problem = Decode(*images[i].instantiate<sensor_msgs::CompressedImage>(), &out);
  } else {
    problem = ToBgr(*images[i].instantiate<sensor_msgs::Image>(), &out);
  }
  if (!problem.empty()) throw Error(topic, fmt::format("image {}: {}", i, problem));
  return out;
}

RosbagImages::RosbagImages(const std::filesystem::path& file, const BagTopics& topics)
    : impl_(std::make_unique<Impl>()) {
  Impl& b = *impl_;
  b.file = file;
  try {
    b.bag.open(file.string(), rosbag::bagmode::Read);
    rosbag::View all(b.bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      const auto [it, added] = b.types.emplace(c->topic, c->datatype);
      if (!added && it->second != c->datatype) {
        throw b.Error(c->topic, "carries both " + it->second + " and " + c->datatype);
      }
    }
    b.ChooseImageTopic(topics.image);
    b.ReadImages();
    if (!topics.groundtruth.empty()) b.ReadTruth(topics.groundtruth);
    if (!topics.odometry.empty()) b.ReadOdometry(topics.odometry);
  } catch (const rosbag::BagException& e) {
    throw InputError(file.string() + ": not a readable ROS bag (" + e.what() + ")");
  } catch (const ros::Exception& e) {
    throw InputError(file.string() + ": damaged message (" + e.what() + ")");
  }
}

cv::Mat RosbagImages::Read(size_t i) const {
  try {
    return impl_->Image(i);
  } catch (const rosbag::BagException& e) {
    throw InputError(fmt::format("{}: topic {}: image {}: {}", impl_->file.string(), impl_->topic, i, e.what()));
  } catch (const ros::Exception& e) {
    throw InputError(fmt::format("{}: topic {}: image {}: {}", impl_->file.string(), impl_->topic, i, e.what()));
  }
}

size_t RosbagImages::size() const { return impl_->images.size(); }
const std::vector<double>& RosbagImages::timestamps_s() const { return impl_->times_s; }
const std::string& RosbagImages::image_topic() const { return impl_->topic; }
std::string RosbagImages::Name(size_t i) const { return fmt::format("{}#{}", impl_->topic, i); }
const std::vector<PoseStamped>& RosbagImages::groundtruth() const { return impl_->truth; }
const std::vector<OdometryRow>& RosbagImages::odometry() const { return impl_->odometry; }

#else  // no ROS bag support in this build

struct RosbagImages::Impl {
  std::vector<double> times_s;
  std::string topic;
  std::vector<PoseStamped> truth;
  std::vector<OdometryRow> odometry;
};
RosbagImages::RosbagImages(const std::filesystem::path& file, const BagTopics&) {
  throw InputError(file.string() + ": " + kNoRosbagSupport);
}
cv::Mat RosbagImages::Read(size_t) const { return {}; }
size_t RosbagImages::size() const { return 0; }
const std::vector<double>& RosbagImages::timestamps_s() const { return impl_->times_s; }
const std::string& RosbagImages::image_topic() const { return impl_->topic; }
std::string RosbagImages::Name(size_t i) const { return std::to_string(i); }
const std::vector<PoseStamped>& RosbagImages::groundtruth() const { return impl_->truth; }
const std::vector<OdometryRow>& RosbagImages::odometry() const { return impl_->odometry; }

#endif

RosbagImages::~RosbagImages() = default;

}  // namespace ratsim
