// The outputs every run folder shares, written as frames arrive: frames.csv, trajectory.txt
// (TUM, experience-map estimate), groundtruth.txt (TUM, when truth is known), then at the end
// experience_map.json/png, map_state.bin, summary.json/txt and timing.json. Used by `replay`
// (recorded images) and `run` (live simulation).
#pragma once

#include <array>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/run_folder.h"
#include "ratslam/pipeline.h"

namespace ratsim {

struct PlanarTruth {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

class RunRecorder {
 public:
  // extra_columns are appended to frames.csv (values given per frame to Add).
  RunRecorder(const RunFolder& folder, double tolerance_m,
              std::vector<std::string> extra_columns = {});

  void Add(const ratslam::FrameResult& r, const std::string& image,
           const std::optional<PlanarTruth>& truth, const std::vector<std::string>& extra = {});
  std::int64_t frames() const { return n_; }

  // Closes the streams and writes the map, the state and the summary; `summary` holds the
  // caller's fields (input, command, ...) and gets the counts and evaluation added. Returns it
  // with "text", the human-readable summary, added.
  nlohmann::json Finish(const ratslam::Pipeline& pipeline, nlohmann::json summary, bool save_state,
                        double elapsed_s);

 private:
  const RunFolder& folder_;
  double tolerance_m_;
  size_t extra_columns_;
  std::ofstream frames_, trajectory_, truth_file_;
  std::map<int, std::array<double, 2>> learnt_at_;  // where each template was first learnt
  std::map<int, std::array<double, 2>> exp_truth_;  // where the vehicle was when each was made
  std::vector<std::array<double, 2>> truth_path_;
  std::int64_t n_ = 0, corrupted_ = 0, learnt_ = 0, recalled_ = 0, tp_ = 0, fp_ = 0;
  double error_sum_ = 0;
};

}  // namespace ratsim
