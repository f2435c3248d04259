// The outputs every run folder shares, written as frames arrive: frames.csv, trajectory.txt
// (TUM, experience-map estimate), groundtruth.txt (TUM, when truth is known), then at the end
// experience_map.json/png, map_state.bin, summary.json/txt and timing.json. Used by `replay`
// (recorded images) and `run` (live simulation).
#pragma once

#include <array>
#include <chrono>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/run_folder.h"
#include "ratslam/pipeline.h"
#include "ratsim/scenarios/evaluation.h"
#include "ratsim/scenarios/runner.h"

namespace ratsim {

struct PlanarTruth {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

// summary.txt's coverage line (RunRecorder and PlaceRecorder): frames delivered and lost, and
// both recalls over every frame, lost revisits counted as misses; "-" for an undefined recall.
std::string CoverageText(const scenarios::CoverageResult& coverage);

class RunRecorder {
 public:
  // extra_columns are appended to frames.csv (values given per frame to Add). With ground truth,
  // Finish() also writes metrics.json: the papers' evaluation (scenarios/evaluation.h) with
  // `evaluation`, whose er_distance_m is the recall tolerance of frames.csv and the summary.
  RunRecorder(const RunFolder& folder, const scenarios::EvaluationConfig& evaluation,
              std::vector<std::string> extra_columns = {});

  // pass: the lap or traversal the frame belongs to, < 0 if unknown.
  void Add(const ratslam::FrameResult& r, const std::string& image,
           const std::optional<PlanarTruth>& truth, const std::vector<std::string>& extra = {},
           int pass = -1);
  std::int64_t frames() const { return n_; }
  // Records, per frame, the wall time since the previous frame and the process's resident memory,
  // written by Finish() as profile.csv with the map's heap bytes in timing.json (the soak
  // benchmark; docs/reliability.md). Timing varies run to run, so it is opt-in.
  // Also the frame's CPU time: the process's (all threads: llvmpipe renders on threads of its
  // own), split at the marks below into the source's part (simulation or reading) and SLAM's,
  // and the pipeline's stages (FrameResult::cpu_ms); and the heap bytes in use. A caller that
  // never marks gets the source's part as 0 and SLAM's as all since the previous frame's record.
  void EnableProfile();
  // The source delivered a frame: what the process spent since the previous frame was recorded
  // is the source's; from here to Add() it is SLAM's.
  void MarkArrived();
  // The caller's own per-frame recording after Add() ended (e.g. a thumbnail): not the source's.
  void MarkRecorded();
  // What the caller keeps per frame besides the recorder (timing.json's runner_bytes_per_frame).
  void set_runner_bytes_per_frame(size_t bytes) { runner_bytes_per_frame_ = bytes; }
  // The caller (the scenario runner) keeps every frame's record and scores them itself: Add()
  // keeps none, and Finish() is given the runner's records and evaluation.
  void use_runner_records() { keep_records_ = false; }
  // Frames added from now on count as history only, not scored (scenarios::FrameRecord::scored).
  void set_scored(bool scored) { scored_ = scored; }
  // metrics.json as written by Finish() (null without ground truth).
  const nlohmann::json& metrics() const { return metrics_; }
  // The frames the system never saw (the runner's RunResult::lost), scored as metrics.json's
  // coverage. Without any (a replayed dataset), coverage reports no lost frame.
  void set_lost_frames(std::vector<scenarios::LostFrame> lost) { lost_ = std::move(lost); }

  // Closes the streams and writes the map, the state and the summary; `summary` holds the
  // caller's fields (input, command, ...) and gets the counts and evaluation added. Returns it
  // with "text", the human-readable summary, added.
  // After use_runner_records(), `runner` is the run's result: its records (one per frame Add()
  // was given, in order) and its evaluation (the same scorer) are what metrics.json reports.
  nlohmann::json Finish(const ratslam::Pipeline& pipeline, nlohmann::json summary, bool save_state,
                        double elapsed_s, const scenarios::RunResult* runner = nullptr);

 private:
  // The steps of Finish(), in order.
  void CloseStreams();
  void WriteFinalTrajectory(const ratslam::ExperienceMap& map) const;
  geometry::Similarity2 WriteExperienceMap(const ratslam::ExperienceMap& map) const;
  void SaveState(const ratslam::Pipeline& pipeline) const;
  void AddCounts(const ratslam::Pipeline& pipeline, const geometry::Similarity2& align,
                 nlohmann::json* summary) const;
  // `frames`: every frame's record, the recorder's own or the runner's (use_runner_records()).
  scenarios::EvaluationResult WriteMetrics(const ratslam::ExperienceMap& map,
                                           const scenarios::RunResult* runner,
                                           const std::vector<scenarios::FrameRecord>& frames);
  void WriteFrameClasses(const scenarios::EvaluationResult& metrics,
                         const std::vector<scenarios::FrameRecord>& frames) const;
  nlohmann::json WriteProfile(const ratslam::Pipeline& pipeline,
                              const std::vector<scenarios::FrameRecord>& frames) const;
  std::string SummaryText(const ratslam::ExperienceMap& map,
                          const std::optional<scenarios::EvaluationResult>& metrics) const;

  const RunFolder& folder_;
  scenarios::EvaluationConfig evaluation_;
  std::vector<scenarios::FrameRecord> records_;  // empty after use_runner_records()
  bool keep_records_ = true;
  std::vector<scenarios::LostFrame> lost_;
  std::vector<std::int64_t> created_frames_;  // per experience id; empty after use_runner_records()
  size_t extra_columns_;
  std::ofstream frames_, trajectory_, truth_file_;
  std::map<int, std::array<double, 2>> learnt_at_;  // where each template was first learnt
  std::map<int, std::array<double, 2>> exp_truth_;  // where the vehicle was when each was made
  std::vector<std::array<double, 2>> truth_path_;
  // Per frame, for trajectory_final.txt: its experience (-1: none yet) and the vehicle's pose in
  // that experience's frame, or the map pose itself when there is no experience.
  struct MapAnchor {
    int experience;
    double timestamp_s, x_m, y_m, th_rad;
  };
  std::vector<MapAnchor> anchors_;
  std::int64_t n_ = 0, corrupted_ = 0, learnt_ = 0, recalled_ = 0, tp_ = 0, fp_ = 0;
  std::int64_t vo_flat_frames_ = 0, vo_flat_a_ = 0, vo_flat_b_ = 0;  // texture test rejections
  double error_sum_ = 0;
  bool scored_ = true;
  nlohmann::json metrics_;
  struct ProfileRow {
    double wall_ms, rss_mb;
    int templates, experiences, links;
    double cpu_ms, sim_cpu_ms, slam_cpu_ms;  // process CPU time: the frame, the source, SLAM
    ratslam::FrameResult::StageCpuMs stages;
    double heap_mb;  // heap bytes in use after the frame
  };
  bool profile_ = false;
  std::vector<ProfileRow> profile_rows_;
  std::chrono::steady_clock::time_point last_frame_;
  // Process CPU time (ms) at the previous Add(), the previous frame's end of recording, and the
  // latest arrival.
  double cpu_at_add_ms_ = 0, cpu_at_recorded_ms_ = 0, cpu_at_arrived_ms_ = -1;
  size_t runner_bytes_per_frame_ = 0;
};

}  // namespace ratsim
