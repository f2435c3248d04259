// `ratsim replay`: the RatSLAM pipeline over a recorded image sequence, written to a run folder.
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/run_folder.h"
#include "ratslam/params.h"

namespace ratsim {

struct ReplayOptions {
  std::filesystem::path input;                       // image folder, video, dataset folder or ROS bag
  // A ROS bag's topics: images (empty: its only image topic), odometry (nav_msgs/Odometry, in
  // place of visual odometry), ground truth (in place of a ratsim export's).
  std::string image_topic, odometry_topic, groundtruth_topic;
  std::optional<std::filesystem::path> odometry;     // odometry CSV (replaces visual odometry)
  std::optional<std::filesystem::path> groundtruth;  // TUM trajectory (else a dataset's own)
  std::optional<std::filesystem::path> load_state;   // continue from a saved map state
  std::string preset = "aerial";
  std::vector<std::filesystem::path> params_files;   // JSON overrides, applied in order
  std::vector<std::string> overrides;                // "group.field=value", applied last
  double rate_hz = 10;        // timestamps for folders without timestamp names
  long long max_frames = -1;  // stop after this many frames (-1: all)
  bool save_state = true;     // write map_state.bin
  bool quiet = false;
  // Recall error above this is a false positive (Milford et al. 2011); none: 5 m, or a ratsim
  // export's evaluation.json.
  std::optional<double> tolerance_m;
  std::string command_line;   // recorded in the summary
  std::string input_label;    // how the summary names the input (default: the input path)
  const std::atomic<bool>* stop = nullptr;  // set: end after the current frame, write what was done
  bool profile = false;  // profile.csv: wall and CPU time and resident memory per frame
};

// The effective parameters: preset, then files, then overrides. Throws InputError.
ratslam::PipelineParams ResolveParams(const ReplayOptions& options);

// Runs the replay, writing into folder.dir(): frames.csv, trajectory.txt (TUM), params.json,
// experience_map.json, experience_map.png, summary.json, summary.txt, map_state.bin. Returns the
// summary. Throws InputError on bad input, std::runtime_error on other failures.
nlohmann::json RunReplay(const ReplayOptions& options, const RunFolder& folder);

}  // namespace ratsim
