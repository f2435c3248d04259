// The RatSLAM stack, one frame at a time: visual templates (local view cells) with expectation,
// visual or external odometry, pose cells and the experience map. With fusion.enabled the local
// view cells are the fused super templates of the fusion paper instead (ratslam/fusion.h).
//
// Results depend only on the sequence of inputs, never on wall-clock time or on how fast frames
// arrive: each Process() call runs every stage to completion, and odometry is per frame, not a
// rate integrated over timestamps.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "ratslam/experience_map.h"
#include "ratslam/fusion.h"
#include "ratslam/params.h"
#include "ratslam/pose_cells.h"
#include "ratslam/template_search.h"
#include "ratslam/view_templates.h"
#include "ratslam/visual_odometry.h"

namespace ratslam {

struct FrameInput {
  double timestamp_s = 0;            // carried through to the result, never used to compute
  // 8-bit gray, BGR or BGRA, any size. With fusion it only feeds visual odometry and may be
  // empty when odometry is given.
  cv::Mat image;
  std::optional<Odometry> odometry;  // replaces visual odometry when given (motion since last frame)
  // With odometry given, visual odometry drives nothing: by default it is not run (vo stays zero
  // and vo_valid false; the frame is still kept as VO's previous frame, so a later frame without
  // odometry, and the saved state, are as if it had run). true: run it anyway and report vo, for
  // callers that log it next to the odometry that was used.
  bool measure_visual_odometry = false;
  // true: fill FrameResult::cpu_ms (six reads of the thread's CPU clock, about 1 us each here:
  // off unless a profile asks for it).
  bool measure_stage_cpu = false;
  // With fusion: a reading of every sensor in fusion.sensors, by name (ignored without fusion).
  SensorReadings sensors;
};

struct FrameResult {
  int64_t frame = 0;
  double timestamp_s = 0;
  bool corrupted = false;
  double frame_difference = std::numeric_limits<double>::quiet_NaN();
  // Visual odometry estimate (zero and invalid on the first frame, on corrupted frames and when
  // odometry was given without measure_visual_odometry).
  bool vo_valid = false;
  Odometry vo;
  // Its texture test (VisualOdometryResult): the patches' textures and whether each was too
  // flat to track (NaN and false when vo was not measured).
  double vo_texture_a = std::numeric_limits<double>::quiet_NaN();
  double vo_texture_b = std::numeric_limits<double>::quiet_NaN();
  bool vo_flat_a = false, vo_flat_b = false;
  Odometry odometry;        // what drove pose cells and map: external if given, else vo
  bool external_odometry = false;
  // Recalled or learnt local view cell, its score and threshold. With fusion: the super
  // template, D of the nearest one and S.
  TemplateMatch view;
  FusionResult fusion;      // per-sensor matches, weights and the super template (fusion only)
  PoseCellPose pose_cells;  // decoded best pose, in cells
  int experience_id = -1;
  bool experience_created = false;
  double map_x_m = 0, map_y_m = 0, map_th_rad = 0;  // current experience-map pose estimate
  // The current experience's map pose at this frame. Later relaxation moves the experience; the
  // vehicle's offset from it does not change, which gives its pose in the final map.
  double experience_x_m = 0, experience_y_m = 0, experience_th_rad = 0;
  int templates = 0, experiences = 0, links = 0;    // sizes after this frame
  // This thread's CPU time in each stage of the frame, ms (zero unless
  // FrameInput::measure_stage_cpu). It varies run to run, so it goes to the profile
  // (run --profile) only, never into a reproducible output.
  struct StageCpuMs {
    double view_prepare = 0;  // grey image and the template's preparation (constant work)
    double view_match = 0;    // the template search and the learn-or-recall decision (fusion: super templates)
    double odometry = 0;      // visual odometry
    double pose_cells = 0;    // injection, attractor dynamics, path integration, decoding
    double map = 0;           // experience map: integration, experience update, relaxation
  } cpu_ms;
};

// Per local view cell: where in pose-cell space it was learnt and which experiences use it.
struct ViewCell {
  PoseCellPose pose;
  double decay = 0;
  std::vector<int> experiences;
};

class Pipeline {
 public:
  explicit Pipeline(const PipelineParams& params);

  // Throws std::invalid_argument on an empty or unsupported image, or non-finite odometry; with
  // fusion, on missing, unknown or malformed sensor readings, or no image and no odometry.
  FrameResult Process(const FrameInput& input);

  // Whole state: parameters, templates with thresholds, fusion state, view cells, pose cells,
  // experiences, links, odometry memory. Load(Save(x)) continues bit-identically.
  void Save(std::ostream& out) const;
  static Pipeline Load(std::istream& in);

  const PipelineParams& params() const { return params_; }
  const ViewTemplates& templates() const { return templates_; }  // unused with fusion
  const Fusion& fusion() const { return fusion_; }
  const std::vector<ViewCell>& view_cells() const { return view_cells_; }
  const PoseCellNetwork& pose_cells() const { return pose_cells_; }
  const ExperienceMap& experience_map() const { return map_; }
  int64_t frames() const { return frame_; }

 private:
  // Local view cells: visual templates, or super templates with fusion.
  int ViewCount() const;
  void InjectView(int template_id);
  // RatSLAM's choice of experience after a view: stay, move to a matching one, or create one.
  void UpdateExperience(int template_id, const PoseCellPose& best, FrameResult* result);

  PipelineParams params_;
  ViewTemplates templates_;
  TemplateSearch search_;  // exact, faster matching over templates_ (rebuilt after a Load)
  Fusion fusion_;
  VisualOdometry vo_;
  PoseCellNetwork pose_cells_;
  ExperienceMap map_;
  std::vector<ViewCell> view_cells_;
  int64_t frame_ = 0;
  int current_view_ = -1;  // template of the last accepted frame
};

}  // namespace ratslam
