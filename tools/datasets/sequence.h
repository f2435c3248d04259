// Inputs of an offline replay: an image sequence (folder or video), per-frame odometry, ground
// truth. Every reader checks its input and throws InputError naming the file and the problem.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "ratsim/scenarios/evaluation.h"
#include "ratslam/visual_odometry.h"

namespace ratsim {

namespace fs = std::filesystem;

// Strict decimal number: the whole text must parse (classic locale) and be finite.
bool ParseNumber(const std::string& text, double* value);

// A timestamped pose: position and unit quaternion (world-from-frame).
struct PoseStamped {
  double timestamp_s;
  double x, y, z;
  double qx, qy, qz, qw;
  double Yaw() const;
};

// A planar pose: position and heading (counter-clockwise from x east).
struct PlanarPose {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

// Odometry of one frame: the motion since the previous frame (rotation positive counter-clockwise).
struct OdometryRow {
  double timestamp_s;
  ratslam::Odometry odometry;
};

// Topics of a ROS bag input (rosbag_import.h); empty: image the only image topic, no odometry,
// no ground truth.
struct BagTopics {
  std::string image, odometry, groundtruth;
};

class RosbagImages;

// Frames in order: the images of a folder sorted by file name, the frames of a video file, the
// images a dataset folder lists (TUM RGB-D, EuRoC/ASL: see dataset_import.h) or those of a ROS
// bag's image topic (a .bag file, or a folder holding data.bag: rosbag_import.h).
class ImageSequence {
 public:
  // rate_hz sets timestamps (frame / rate) where nothing better is known: for a folder whose
  // file names are all decimal timestamps ("1305031102.175304.png") those are used instead (and
  // give the order); a video uses its own frame times when it reports a frame rate; a dataset
  // folder gives its own timestamps and ground truth.
  static ImageSequence Open(const fs::path& input, double rate_hz, const BagTopics& topics = {});

  // Next frame (8-bit BGR), or false at the end. Throws InputError on an unreadable or empty
  // image or one whose size differs from the first.
  bool Next(cv::Mat* image, double* timestamp_s, std::string* name);
  // Frames in the sequence (-1 if a video does not say).
  int64_t size() const { return size_; }
  const fs::path& input() const { return input_; }
  bool is_video() const { return video_ != nullptr; }
  cv::Size frame_size() const { return frame_size_; }
  // Timestamps of a folder sequence (empty for a video).
  const std::vector<double>& timestamps() const { return timestamps_; }
  // "images", "video", "tum_rgbd", "euroc", "kitti", "ratsim_folder" or "rosbag".
  const std::string& format() const { return format_; }
  // Ground truth a dataset folder carries, one entry per frame (nothing where no sample is within
  // kDatasetTruthMaxGapS of the image), in ratsim axes; empty when the input has none.
  const std::vector<std::optional<PoseStamped>>& frame_truth() const { return frame_truth_; }
  const fs::path& truth_file() const { return truth_file_; }
  // A ratsim export's exact vehicle pose per frame (timeline.csv; empty otherwise): preferred to
  // frame_truth, it is what the live run scored. With it, timestamps() are the exact times too.
  const std::vector<PlanarPose>& export_truth() const { return export_truth_; }
  const fs::path& export_truth_file() const { return export_truth_file_; }
  // With export_truth, the frames the live run lost (DatasetListing::export_lost).
  const std::vector<scenarios::LostFrame>& export_lost() const { return export_lost_; }
  // A ratsim export's laps per frame (empty otherwise) and its evaluation rule (evaluation.json).
  const std::vector<int>& passes() const { return passes_; }
  const std::optional<scenarios::EvaluationConfig>& evaluation() const { return evaluation_; }
  // The folder of the input's own files (evaluation.json, timeline.csv): a bag's folder.
  fs::path root() const { return bag_ ? bag_file_.parent_path() : input_; }
  // A bag's odometry topic as per-frame motion (empty without --odometry-topic).
  const std::vector<OdometryRow>& topic_odometry() const { return topic_odometry_; }

 private:
  void CheckHeaders() const;  // empty or oversized image files, before any is decoded
  void OpenBag(const fs::path& bag, const BagTopics& topics);

  fs::path input_;
  std::string format_ = "images";
  std::vector<std::optional<PoseStamped>> frame_truth_;
  fs::path truth_file_;
  std::vector<PlanarPose> export_truth_;
  fs::path export_truth_file_;
  std::vector<scenarios::LostFrame> export_lost_;
  std::vector<int> passes_;
  std::optional<scenarios::EvaluationConfig> evaluation_;
  std::vector<fs::path> files_;
  std::vector<double> timestamps_;
  std::shared_ptr<cv::VideoCapture> video_;
  std::shared_ptr<RosbagImages> bag_;
  fs::path bag_file_;
  std::vector<OdometryRow> topic_odometry_;
  double rate_hz_ = 10;
  int64_t next_ = 0;
  int64_t size_ = 0;
  cv::Size frame_size_;
};

// Odometry CSV: header "timestamp_s,translation_m,rotation_rad" (OdometryRow above), one row
// per frame with the motion since the previous frame (rotation positive counter-clockwise).
std::vector<OdometryRow> ReadOdometryCsv(const fs::path& file);

// TUM trajectory: "timestamp tx ty tz qx qy qz qw" per line, '#' comments.
std::vector<PoseStamped> ReadTumTrajectory(const fs::path& file);

// Ground truth at time t: position interpolated linearly, orientation of the nearer sample;
// or nothing when t lies outside the trajectory by more than max_gap_s.
std::optional<PoseStamped> InterpolatePose(const std::vector<PoseStamped>& trajectory, double t,
                                           double max_gap_s);

}  // namespace ratsim
