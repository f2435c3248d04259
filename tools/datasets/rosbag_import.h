// ROS 1 bags as replay input: the images of one topic in time order, with odometry and ground
// truth from other topics, for ImageSequence (format "rosbag"; docs/datasets.md). Every problem
// is an InputError naming the bag and the topic.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "datasets/sequence.h"

namespace ratsim {

// Whether a path is a ROS bag: a file starting with "#ROSBAG V2.0", or named *.bag.
bool LooksLikeRosbag(const std::filesystem::path& file);

class RosbagImages {
 public:
  // Reads the bag's index and every message of the odometry and ground-truth topics; image
  // messages are read for their stamps and checked, and decoded again one by one by Read().
  // topics.image empty: the bag's only colour or grey image topic (depth encodings aside).
  RosbagImages(const std::filesystem::path& bag, const BagTopics& topics);
  ~RosbagImages();

  size_t size() const;
  // Per image, in time order: header.stamp (the record time where a stamp is 0), seconds.
  const std::vector<double>& timestamps_s() const;
  const std::string& image_topic() const;
  // Image i as 8-bit BGR (bgr8, rgb8, mono8, bgra8, rgba8 raw; jpeg or png compressed).
  cv::Mat Read(size_t i) const;
  std::string Name(size_t i) const;  // "<topic>#<i>"
  // The ground-truth topic's poses, sorted by time (empty without the topic).
  const std::vector<PoseStamped>& groundtruth() const;
  // Per image, the motion since the previous image from the odometry topic (empty without it):
  // the odometry pose at each image time (interpolated between the messages around it, the
  // first or last message outside them), translation the planar distance between consecutive
  // images' poses (negative when moving against the heading), rotation the yaw change in
  // (-pi, pi]. The first image has none.
  const std::vector<OdometryRow>& odometry() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ratsim
