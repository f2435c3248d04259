// Scoring a place-recognition / SLAM run against ground truth (docs/evaluation.md).
//
// Inputs are plain per-frame records and the final experience map, so simulated and recorded
// runs are scored alike. Definitions follow the papers: precision-recall with a distance and
// heading tolerance (001, section 6), error-recall and template area (000, Fig. 6-9), plus
// loop-closure recall and map accuracy.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ratslam/experience_map.h"
#include "ratslam/pipeline.h"
#include "ratsim/geometry/planar_fit.h"

namespace ratsim::scenarios {

struct TruthPose {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

// One processed frame. Frames must be given in processing order with non-decreasing timestamps
// (and non-decreasing pass indices when passes are given).
struct FrameRecord {
  int64_t frame = 0;
  double timestamp_s = 0;
  std::optional<TruthPose> truth;  // frames without truth are skipped (never classified)
  bool corrupted = false;          // skipped too
  int template_id = -1;            // recalled or learnt template; < 0: none (skipped)
  bool learnt = false;             // the frame created template_id
  int pass = -1;                   // traversal index (lap); < 0: unknown
  int experience_id = -1;
  // Unscored frames (an earlier run learnt into the same map, e.g. Milford & Wyeth 2010's day-1
  // drive before the weeks-later one) count as history, where templates were learnt and places
  // visited, but are not classified themselves.
  bool scored = true;
};

// From a pipeline result plus the frame's truth and pass.
FrameRecord ToFrameRecord(const ratslam::FrameResult& r, std::optional<TruthPose> truth,
                          int pass = -1);

struct ExperienceRecord {
  double x_m = 0, y_m = 0;    // map position
  int64_t created_frame = -1;  // FrameRecord::frame of the frame that created it; < 0: unknown
};
struct MapRecord {
  std::vector<ExperienceRecord> experiences;  // index = experience id
  std::vector<std::pair<int, int>> links;     // (from, to) experience ids
};

// The map of a pipeline. created_frames[i] is the frame that created experience i (collect it from
// FrameResult::experience_created / experience_id); missing entries are unknown.
MapRecord ToMapRecord(const ratslam::ExperienceMap& map, const std::vector<int64_t>& created_frames);
// The creation frame of every experience, read off the frame results.
std::vector<int64_t> ExperienceCreationFrames(const std::vector<ratslam::FrameResult>& results);

struct EvaluationConfig {
  // Milford & Wyeth 2010 precision-recall: s = max(d / r, |dtheta| / theta); TP when s < 1. A
  // heading tolerance >= 180 deg ignores heading.
  double pr_distance_m = 25;
  double pr_heading_rad = 30.0 * 3.14159265358979323846 / 180.0;
  // Milford et al. 2011 error-recall: a recall farther than this from where the template was learnt
  // is FP.
  double er_distance_m = 5;
  double er_heading_rad = 3.14159265358979323846;  // used only for its revisit test; 180: ignored
  // Revisit rule: an earlier frame counts as a previous visit of the same place when it is on an
  // earlier pass (both passes known) or at least revisit_gap_s older and at least
  // revisit_gap_path_m of true path length behind. Without a gap every frame would "revisit" the
  // frame just before it.
  double revisit_gap_s = 30;
  double revisit_gap_path_m = 0;
  // Loop-closure recall without pass indices: "earlier pass" means older than this.
  double loop_gap_s = 30;
  // Map links: a link is correct when the truth places where its two experiences were created are
  // at most this far apart; <= 0: twice the mean true length of the odometric links.
  double link_tolerance_m = 0;
  // A link whose experiences were created more than this many frames apart is a loop closure.
  int64_t loop_link_min_frames = 50;
};

// Presets for the three kinds of scenario.
EvaluationConfig RoadConfig();    // 25 m / 30 deg
EvaluationConfig AerialConfig();  // 5 m, heading ignored
EvaluationConfig IndoorConfig();  // 1 m / 30 deg

enum class FrameClass : int8_t { kSkipped = 0, kTruePositive, kFalsePositive, kTrueNegative, kFalseNegative };
const char* ToString(FrameClass c);

struct Confusion {
  int64_t tp = 0, fp = 0, tn = 0, fn = 0;
  int64_t skipped = 0;  // corrupted, no truth, no template, or recalled template of unknown origin
  double precision() const;  // TP / (TP + FP); NaN without recalls
  double recall() const;     // TP / (TP + FN); NaN without either
};

struct PrecisionRecallResult {  // Milford & Wyeth 2010
  Confusion counts;
  std::vector<FrameClass> frames;  // per input frame, same order
};

struct ErrorRecallResult {  // Milford et al. 2011
  Confusion counts;
  std::vector<FrameClass> frames;
  std::vector<double> recall_error_m;  // per input frame; NaN where not a classified recall
  double mean_error_m = 0;             // over all classified recalls (NaN without)
  double mean_error_tp_m = 0;          // over TPs (NaN without)
  double max_error_m = 0;
  // Template area: radius of the minimum bounding circle of each template's recall locations,
  // averaged over templates recalled at least twice.
  double mean_template_radius_m = 0;  // NaN without such templates
  int64_t templates_recalled_twice = 0;
  int64_t templates = 0;  // distinct templates seen
};

struct LoopClosureResult {
  int64_t revisit_frames = 0;  // classified frames near a place of an earlier pass
  int64_t recalled_earlier = 0;  // of those: recall a template learnt on an earlier pass, s < 1
  double recall = 0;           // recalled_earlier / revisit_frames (NaN without revisits)
  bool used_passes = false;    // pass indices used (else the loop_gap_s rule)
};

struct MapAccuracyResult {
  int64_t experiences = 0, links = 0;
  int64_t aligned_experiences = 0;  // with a known creation pose
  geometry::Similarity2 alignment;            // map -> truth
  double rms_error_m = 0, max_error_m = 0;  // after alignment (NaN with < 2 experiences)
  double link_tolerance_m = 0;              // the tolerance used
  int64_t odometric_links = 0, odometric_links_correct = 0;
  int64_t loop_links = 0, loop_links_correct = 0;
  int64_t links_unknown = 0;  // an end without a creation pose
  double odometric_correct_share = 0, loop_correct_share = 0, link_correct_share = 0;  // NaN if none
};

// A frame of the stream the system never saw (lost on the radio link, to a camera fault or a
// dropout): the simulator knows where the vehicle was, the system made no decision. Lost frames
// are not history (a place seen only on lost frames was never seen), but a lost frame that
// revisits a place is a recall the system could not make.
struct LostFrame {
  int64_t delivered_before = 0;    // delivered FrameRecords before it in the stream
  double timestamp_s = 0;
  std::optional<TruthPose> truth;  // nullopt: unknown, never judged a revisit
  int pass = -1;
  bool scored = true;              // false: a phase learnt first (not counted)
};

// Recall over every frame of the stream, lost frames counted as misses, beside the papers' recall
// over delivered frames (metrics.json's "coverage"). Only scored frames count.
struct CoverageResult {
  int64_t frames_delivered = 0;     // frames the system took
  int64_t frames_lost = 0;          // frames it never saw
  int64_t lost_revisit_frames = 0;  // lost frames that revisit a place (precision-recall rule)
  // Lost frames near a place of an earlier pass (loop-closure rule); not in the JSON.
  int64_t lost_loop_revisit_frames = 0;
  double recall_all_frames = 0;  // TP / (TP + FN + lost_revisit_frames); NaN when 0 / 0
  // recalled_earlier / (revisit_frames + lost_loop_revisit_frames); NaN when 0 / 0
  double loop_closure_recall_all_frames = 0;
};

struct EvaluationResult {
  EvaluationConfig config;
  int64_t frames = 0;
  PrecisionRecallResult precision_recall;
  ErrorRecallResult error_recall;
  LoopClosureResult loop_closure;
  std::optional<MapAccuracyResult> map;
  std::optional<CoverageResult> coverage;  // set by EvaluateCoverage's caller
};

PrecisionRecallResult EvaluatePrecisionRecall(const std::vector<FrameRecord>& frames,
                                              const EvaluationConfig& config);
ErrorRecallResult EvaluateErrorRecall(const std::vector<FrameRecord>& frames,
                                      const EvaluationConfig& config);
LoopClosureResult EvaluateLoopClosure(const std::vector<FrameRecord>& frames,
                                      const EvaluationConfig& config);
MapAccuracyResult EvaluateMap(const std::vector<FrameRecord>& frames, const MapRecord& map,
                              const EvaluationConfig& config);
// All of the above (the map part only when `map` is given).
EvaluationResult Evaluate(const std::vector<FrameRecord>& frames, const std::optional<MapRecord>& map,
                          const EvaluationConfig& config);
// The coverage of `delivered` (the frames `result` scored, as given to Evaluate) and the `lost`
// frames between them (ordered by delivered_before). A lost frame revisits a place when an
// earlier delivered frame matches it by the rule its recall uses: the precision-recall tolerance
// and revisit gap for recall_all_frames, an earlier pass (or loop_gap_s, as
// result.loop_closure.used_passes says) for the loop-closure recall.
CoverageResult EvaluateCoverage(const std::vector<FrameRecord>& delivered, const std::vector<LostFrame>& lost,
                                const EvaluationResult& result);

// The config as metrics.json's "config" holds it (headings in degrees) and back. The reader is
// strict: every key known, every value a finite number in range; missing keys keep `defaults`.
// Throws std::invalid_argument "WHERE: KEY: problem".
nlohmann::json ToJson(const EvaluationConfig& config);
EvaluationConfig EvaluationConfigFromJson(const nlohmann::json& j, const std::string& where,
                                          EvaluationConfig defaults = {});

// Per-frame classes are included only when asked (they are as long as the run). NaN -> null.
// "coverage" only when result.coverage is set.
nlohmann::json ToJson(const EvaluationResult& result, bool per_frame = false);
// metrics.json's "coverage": frames_delivered, frames_lost, lost_revisit_frames,
// recall_all_frames, loop_closure_recall_all_frames.
nlohmann::json ToJson(const CoverageResult& coverage);

// One trial of a threshold sweep.
struct TrialPoint {
  std::string label;
  double precision = 0, recall = 0;
  double mean_error_m = 0, template_radius_m = 0;
};
struct SweepSummary {
  // Trapezoid area under precision over recall, points sorted by recall, over the covered recall
  // range only (no extrapolation to 0 or 1); NaN-precision/recall points are dropped.
  double pr_auc = 0;
  double recall_min = 0, recall_max = 0;
  // Best recall among trials with precision >= min_precision.
  double min_precision = 0;
  bool found = false;
  double recall_at_precision = 0;
  std::string best_label;
};
SweepSummary SummarizeSweep(const std::vector<TrialPoint>& trials, double min_precision);
nlohmann::json ToJson(const SweepSummary& summary);

}  // namespace ratsim::scenarios
