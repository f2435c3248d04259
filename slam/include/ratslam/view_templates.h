// Visual templates and local view cells with visual expectation (Milford et al. 2011, eq. 5-8).
//
// A frame becomes a template_size^2 grayscale image normalised to 50 % mean intensity. Its
// difference to template j is D_j = min over shifts (dx, dy) in [-sigma, sigma]^2 of the mean
// absolute difference between the frame's s x s sub frame at (c + dx, c + dy) and the template's
// central sub frame at (c, c), c = (size - s) / 2, in intensity units [0, 1]. The frame recalls
// k = argmin_j D_j / T_j when that ratio is < 1, else it is learnt as a new template (eq. 7).
// With expectation on, every frame then updates each threshold per eq. 8.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>

#include "ratslam/params.h"
#include "ratslam/serialization.h"

namespace ratslam {

// A frame prepared for matching: the full normalised image and its sub frames at every shift,
// each laid out contiguously and padded for the SAD kernel.
struct PreparedFrame {
  cv::Mat image;                  // template_size^2, CV_8U, mean 127.5
  std::vector<uint8_t> shifted;   // (2 sigma + 1)^2 blocks, dy-major, of PaddedBlockBytes(s^2)
  double contrast = 0;            // std of the blurred image before normalisation, [0, 1]
  double structure = 1;           // contrast / std of the input frame (1 for a flat input)
};

struct TemplateMatch {
  int id = -1;           // recalled or learnt template; -1 on a corrupted frame
  bool learnt = false;
  bool corrupted = false;
  // D and T of the best template (the recalled one; the nearest one when learning). NaN when
  // there was no template to compare with.
  double score = std::numeric_limits<double>::quiet_NaN();
  double threshold = std::numeric_limits<double>::quiet_NaN();
  int best_id = -1;      // template with the smallest D/T, also when a new one was learnt
  int shift_x_px = 0;    // content displacement of the frame relative to the best template
  int shift_y_px = 0;
  // D between this frame and the previous one (the corrupted-frame gate), NaN on the first.
  double frame_difference = std::numeric_limits<double>::quiet_NaN();
};

class TemplateSearch;

class ViewTemplates {
 public:
  explicit ViewTemplates(const ViewTemplateParams& params);

  // Grayscale frame (any size; the pipeline passes the odometry-resolution image) -> blurred,
  // resized, normalised and shifted sub frames.
  PreparedFrame Prepare(const cv::Mat& gray) const;

  // One frame: gate, match or learn, expectation update. frame_index is stored with a learnt
  // template (when it was learnt). search, when given, does the matching step (the same result
  // bit for bit, faster with many templates); Process syncs it with this store first, so one
  // search must serve one store.
  TemplateMatch Process(const PreparedFrame& frame, int64_t frame_index,
                        TemplateSearch* search = nullptr);

  // The matching step of Process (eq. 7) without its side effects: fills best_id, score,
  // threshold and the shift of the template with the smallest D/T; id stays -1. *best_ratio, when
  // given, receives that smallest D/T (infinity without templates).
  TemplateMatch Match(const PreparedFrame& frame, double* best_ratio = nullptr) const;
  // Stores frame as a new template at the default threshold, as Process does when nothing is
  // recalled, without matching, gate or threshold update. Returns its id. Lets benchmarks and
  // tests build large template sets quickly.
  int Learn(const PreparedFrame& frame, int64_t frame_index);

  // D between a prepared frame and a template (min over shifts), with the best shift.
  double Difference(const PreparedFrame& frame, int template_id, int* shift_x = nullptr,
                    int* shift_y = nullptr) const;
  // D between two prepared frames (b's central sub frame against a's shifts).
  double Difference(const PreparedFrame& a, const PreparedFrame& b) const;

  int size() const { return static_cast<int>(thresholds_.size()); }
  double threshold(int id) const { return thresholds_.at(id); }
  const std::vector<double>& thresholds() const { return thresholds_; }
  cv::Mat image(int id) const;  // the template's full normalised image
  // The template's central sub frame as Match compares it: s x s bytes, zero-padded to the
  // SAD kernels' block size.
  const uint8_t* centre_block(int id) const {
    return centres_.data() + static_cast<size_t>(id) * block_bytes_;
  }
  int64_t learnt_frame(int id) const { return learnt_frame_.at(id); }
  const ViewTemplateParams& params() const { return params_; }
  // Heap bytes the template store holds (vector capacities): what the map costs in memory.
  size_t MemoryBytes() const;

  void Save(BinaryWriter& w) const;
  void Load(BinaryReader& r);

 private:
  int ShiftCount() const { return (2 * params_.offset_range_px + 1) * (2 * params_.offset_range_px + 1); }
  double Normaliser() const { return 255.0 * params_.subframe_px * params_.subframe_px; }
  const uint8_t* Centre(const std::vector<uint8_t>& shifted) const;
  // Smallest SAD over shifts between frame and one central block, stopping at bound.
  uint32_t MinSad(const PreparedFrame& frame, const uint8_t* centre, uint32_t bound,
                  int* best_shift) const;
  bool IsCorrupted(const PreparedFrame& frame, TemplateMatch* match) const;
  void UpdateThresholds(int recalled_id);

  ViewTemplateParams params_;
  int block_bytes_ = 0;
  std::vector<int> shift_order_;  // zero shift first, so early exit bites sooner
  std::vector<uint8_t> centres_;  // each template's padded central sub frame
  std::vector<uint8_t> images_;   // each template's full image
  std::vector<double> thresholds_;
  // Templates whose threshold the next update may change (primed and not yet back at rest).
  std::vector<char> active_;
  std::vector<int> active_ids_;
  std::vector<int64_t> learnt_frame_;
  PreparedFrame previous_;        // previous frame, for the gate
  PreparedFrame last_accepted_;   // last frame that passed the gate
};

}  // namespace ratslam
