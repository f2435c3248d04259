// SeqSLAM-style place recognition by sequence matching (Milford & Wyeth, ICRA 2012), online: one
// frame at a time, no look-ahead. A second system under test beside RatSLAM; see docs/seqslam.md.
//
// Each frame becomes a w x h patch-normalised image. Its difference column D_t[j] (mean absolute
// difference to every stored template j) is contrast-enhanced over +-contrast_window templates.
// A candidate end template j is scored by the smallest sum, over the velocities v, of the
// enhanced differences along the line back in time: sum_{k<ds} E_{t-k}[j - round(v k)]. The best
// j* is recalled when its score over the best score outside +-uniqueness_window of j* is below
// uniqueness_threshold. Every frame is stored as a template labelled with its place: a new
// place's own id, or the place it recalled.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>

namespace ratslam {

struct SeqSlamParams {
  int image_width_px = 64;    // downsampled size (the paper: 64 x 32)
  int image_height_px = 32;
  int patch_size_px = 8;      // patch normalisation: each P x P patch to zero mean, unit std
  int sequence_length = 10;   // ds: frames in the matched sequence
  double velocity_min = 0.8;  // template frames per query frame
  double velocity_max = 1.25;
  int velocity_steps = 5;     // velocities spaced evenly in [min, max]; 1: their midpoint
  // +- templates of each difference's local contrast enhancement. Wider than the paper's 10: the
  // enhanced contrast of a true match is capped at sqrt(2 W) (4.5 at W = 10) while chance
  // likeness reaches 3 - 4 std at any W; the paper's 320-frame sequences average that out, ten
  // frames do not (docs/seqslam.md has the measurements).
  int contrast_window = 50;
  int exclude_recent = 50;    // templates stored in the last N frames are never candidates
  double uniqueness_threshold = 0.8;  // recall when best / best competitor < this
  // Competitors of the best template j*: candidates more than this many templates from j* whose
  // place is also more than this many ids from j*'s place (a later lap's templates carry the
  // place they recalled, so laps of one route do not compete with each other).
  int uniqueness_window = 10;

  // The field list that JSON and --set go through (ratslam/io/params_json.h).
  template <class V>
  void Visit(V&& v) {
    v("image_width_px", image_width_px, "downsampled image width");
    v("image_height_px", image_height_px, "downsampled image height");
    v("patch_size_px", patch_size_px, "patch normalisation patch size");
    v("sequence_length", sequence_length, "ds: frames in the matched sequence");
    v("velocity_min", velocity_min, "slowest velocity, template frames per frame");
    v("velocity_max", velocity_max, "fastest velocity, template frames per frame");
    v("velocity_steps", velocity_steps, "velocities searched");
    v("contrast_window", contrast_window, "+- templates of the local contrast enhancement");
    v("exclude_recent", exclude_recent, "templates of the last N frames are never candidates");
    v("uniqueness_threshold", uniqueness_threshold, "recall when best / best competitor < this");
    v("uniqueness_window", uniqueness_window, "+- templates (and places) that do not compete");
  }
};

struct SeqSlamMatch {
  int64_t frame = 0;       // index of this frame, counting Process calls from 0
  // The recalled place, or this frame's own new place. A place id is the template index (= frame
  // index) of the place's first sighting; every frame is stored as a template, labelled with
  // this place.
  int place_id = -1;
  bool new_place = false;  // no sequence matched: place_id == frame
  bool matched = false;    // a recall
  int best_id = -1;        // template j*, also when not recalled (-1 when no score was computed)
  // Best sequence score (sum of ds enhanced differences, >= 0, lower is better; NaN before ds
  // frames or without a candidate) and the uniqueness ratio (NaN also with fewer than
  // 2 uniqueness_window + 1 competitors, or 0 / 0).
  double score = std::numeric_limits<double>::quiet_NaN();
  double ratio = std::numeric_limits<double>::quiet_NaN();
};

// Each patch_size_px square patch of an 8-bit gray image (tiled from the top left; the last
// row and column of patches may be smaller) shifted and scaled to zero mean and unit
// (population) std; a flat patch becomes 0. Returns CV_32F of the same size.
cv::Mat PatchNormalise(const cv::Mat& gray, int patch_size_px);

class SeqSlam {
 public:
  // Throws std::invalid_argument naming the field on out-of-range parameters.
  explicit SeqSlam(const SeqSlamParams& params);

  // One frame: any 8-bit gray, BGR or BGRA image of any size. Throws std::invalid_argument on
  // an empty or unsupported image.
  SeqSlamMatch Process(const cv::Mat& image);

  const SeqSlamParams& params() const { return params_; }
  // Templates stored: one per frame processed, template j is frame j.
  int templates() const { return static_cast<int>(place_.size()); }
  int place(int template_id) const { return place_.at(template_id); }  // its place id
  // Heap bytes held (vector capacities): templates, the kept columns and work arrays.
  size_t MemoryBytes() const;

 private:
  // The contrast-enhanced difference column of a prepared frame against templates 0 .. n-1.
  void DifferenceColumn(const uint8_t* frame, int n, std::vector<float>* column);
  const std::vector<float>& Column(int64_t frame) const {
    return columns_[static_cast<size_t>(frame % params_.sequence_length)];
  }

  SeqSlamParams params_;
  int block_bytes_ = 0;               // padded bytes of one template
  std::vector<std::vector<int>> offsets_;  // [velocity][k] = round(v k)
  std::vector<uint8_t> templates_;    // quantised patch-normalised images, block_bytes_ each
  std::vector<int> place_;            // place id of each template
  std::vector<std::vector<float>> columns_;  // enhanced columns of the last ds frames, ring
  std::vector<uint32_t> sad_;         // work arrays, kept to avoid a reallocation per frame
  std::vector<float> sum_;
  std::vector<float> score_;
  std::vector<uint8_t> frame_block_;
};

}  // namespace ratslam
