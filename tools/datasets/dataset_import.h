// Dataset folders as replay input: a TUM RGB-D folder (rgb.txt, groundtruth.txt) or an EuRoC/ASL
// folder (mav0/cam0/data.csv, mav0/state_groundtruth_estimate0/data.csv), read into the images,
// timestamps and ground truth ImageSequence hands to `ratsim replay`. Every reader checks its
// files and throws InputError naming the file and line.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "datasets/sequence.h"
#include "ratsim/scenarios/evaluation.h"

namespace ratsim {

struct DatasetListing {
  std::string format;                  // "tum_rgbd", "euroc", "kitti" or "ratsim_folder"
  std::vector<fs::path> images;        // in time order, each an existing non-empty file
  std::vector<double> timestamps_s;    // strictly increasing
  // Ground truth in ratsim axes (empty when the folder has none). TUM: the camera, converted from
  // the optical axes of groundtruth.txt to x forward, y left, z up. EuRoC: the body as written.
  std::vector<PoseStamped> groundtruth;
  fs::path groundtruth_file;
  // A ratsim export's own files (empty / none for other datasets): per listed image its lap
  // from timeline.csv, and evaluation.json's rule.
  std::vector<int> passes;
  std::optional<scenarios::EvaluationConfig> evaluation;
  // Also per listed image, from timeline.csv: the exact time and the vehicle's exact planar pose,
  // which `ratsim run` scored (empty in exports older than the vehicle columns). Replay scores
  // these, not the format's truth (the camera's, or rounded), so every format replays exactly.
  std::vector<double> export_times_s;
  std::vector<PlanarPose> export_truth;
  fs::path export_truth_file;
  // timeline.csv's frames without a primary image (dropped, a silent camera) with their exact
  // time, lap and vehicle pose: the frames the live run lost, scored as its metrics.json's
  // coverage (empty without the vehicle columns).
  std::vector<scenarios::LostFrame> export_lost;
};

// "tum_rgbd" (rgb.txt), "euroc" (mav0/cam0/data.csv, or cam0/data.csv inside mav0/), "kitti"
// (times.txt and image_0/), "ratsim_folder" (ratsim's folder export: timeline.csv, vehicle.csv,
// camera.yaml), "rosbag" (data.bag, ratsim's rosbag export) or "".
std::string DetectDatasetFolder(const fs::path& folder);

DatasetListing ReadTumRgbdFolder(const fs::path& folder);
DatasetListing ReadEurocFolder(const fs::path& folder);  // the folder holding mav0/, or mav0/
// KITTI odometry: image_0/*.png with times.txt, poses from poses.txt (a ratsim export) or
// KITTI's ../../poses/<sequence>.txt; the poses turned into ratsim camera axes within the first
// camera's frame.
DatasetListing ReadKittiFolder(const fs::path& folder);
// ratsim's folder export: the primary camera's images as timeline.csv lists them.
DatasetListing ReadRatsimFolder(const fs::path& folder);

// A ratsim export's timeline.csv and evaluation.json in root, when there: the laps, exact times
// and vehicle poses of out's timestamps_s.size() images (checked against it) and the rule.
void ReadRatsimExtras(const fs::path& root, DatasetListing* out);

// Per timestamp, the trajectory sample nearest in time when within max_gap_s (the rule of TUM's
// associate tool), else nothing. The trajectory must be sorted by time.
std::vector<std::optional<PoseStamped>> AssociateNearest(const std::vector<PoseStamped>& trajectory,
                                                         const std::vector<double>& timestamps_s,
                                                         double max_gap_s);

// Ground truth samples further than this from an image are not associated with it.
constexpr double kDatasetTruthMaxGapS = 0.02;

}  // namespace ratsim
