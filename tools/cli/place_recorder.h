// The run folder of a system under test other than RatSLAM (the sequence-matching baseline, a
// Python object): what every system answers, as frames arrive, then the scores.
//   frames.csv       frame,timestamp_s,image,corrupted (undecided),template_id (the place),
//                    template_learnt (a new place),map_x_m,map_y_m,map_th_rad (the pose estimate),
//                    gt_x_m,gt_y_m,gt_yaw_rad + the run's columns (phase, lap, ...): RatSLAM's
//                    names, so plots and the report read both
//   trajectory.txt   TUM, the system's pose estimates (frames with one)
//   groundtruth.txt  TUM, planar truth
//   metrics.json, frame_classes.csv, coverage in summary.json, summary.txt, timing.json
#pragma once

#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/run_folder.h"
#include "ratsim/scenarios/runner.h"

namespace ratsim {

class PlaceRecorder {
 public:
  PlaceRecorder(const RunFolder& folder, const scenarios::EvaluationConfig& evaluation,
                std::vector<std::string> extra_columns);
  void Add(const scenarios::FrameRecord& record, const scenarios::PlaceDecision& decision,
           const std::string& image, const std::vector<std::string>& extra);
  // Closes the streams, writes metrics.json, frame_classes.csv, summary.json/txt and timing.json
  // from the run's result (its metrics, and its records: one per frame Add() was given, so the
  // recorder keeps none of its own); returns the summary with "text" added.
  nlohmann::json Finish(const scenarios::RunResult& run, nlohmann::json summary, double elapsed_s);

 private:
  const RunFolder& folder_;
  scenarios::EvaluationConfig evaluation_;
  size_t extra_columns_;
  std::ofstream frames_, trajectory_, truth_;
  std::int64_t frames_added_ = 0, new_places_ = 0, recalls_ = 0, undecided_ = 0;
};

}  // namespace ratsim
