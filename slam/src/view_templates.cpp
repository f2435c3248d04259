#include "ratslam/view_templates.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "ratslam/image.h"
#include "ratslam/sad.h"
#include "ratslam/template_search.h"

namespace ratslam {
namespace {

// Shifted sub frames of a normalised image: block (dy, dx) holds the s x s window whose corner is
// (c + dy, c + dx), c = (size - s) / 2.
std::vector<uint8_t> ShiftedBlocks(const cv::Mat& image, int s, int sigma, int block_bytes) {
  const int c = (image.cols - s) / 2;
  const int n = 2 * sigma + 1;
  std::vector<uint8_t> blocks(static_cast<size_t>(n) * n * block_bytes, 0);
  uint8_t* out = blocks.data();
  for (int dy = -sigma; dy <= sigma; ++dy) {
    for (int dx = -sigma; dx <= sigma; ++dx, out += block_bytes) {
      for (int y = 0; y < s; ++y) {
        const uint8_t* row = image.ptr<uint8_t>(c + dy + y) + c + dx;
        std::copy(row, row + s, out + y * s);
      }
    }
  }
  return blocks;
}

PreparedFrame BuildFrame(cv::Mat image, double contrast, const ViewTemplateParams& p) {
  PreparedFrame f;
  f.shifted = ShiftedBlocks(image, p.subframe_px, p.offset_range_px,
                            PaddedBlockBytes(p.subframe_px * p.subframe_px));
  f.image = std::move(image);
  f.contrast = contrast;
  return f;
}

}  // namespace

ViewTemplates::ViewTemplates(const ViewTemplateParams& params)
    : params_(params), block_bytes_(PaddedBlockBytes(params.subframe_px * params.subframe_px)) {
  const int n = 2 * params_.offset_range_px + 1;
  const int zero = params_.offset_range_px * n + params_.offset_range_px;
  shift_order_.push_back(zero);
  for (int k = 0; k < n * n; ++k) {
    if (k != zero) shift_order_.push_back(k);
  }
}

PreparedFrame ViewTemplates::Prepare(const cv::Mat& gray) const {
  CV_Assert(!gray.empty() && gray.type() == CV_8U);
  // GaussianBlurReflect and ResizeArea give cv::GaussianBlur's and cv::resize's bytes, faster.
  const int k = 2 * static_cast<int>(std::lround(params_.blur_radius_px)) + 1;
  const cv::Mat blurred = k > 1 ? GaussianBlurReflect(gray, k) : gray;
  const int size = params_.template_size_px;
  const cv::Mat small = ResizeArea(blurred, cv::Size(size, size));
  const double contrast = Contrast(small);
  PreparedFrame frame = BuildFrame(NormaliseMean(small), contrast, params_);
  const double input_contrast = Contrast(gray);
  if (input_contrast > 0) frame.structure = contrast / input_contrast;
  return frame;
}

const uint8_t* ViewTemplates::Centre(const std::vector<uint8_t>& shifted) const {
  return shifted.data() + static_cast<size_t>(shift_order_.front()) * block_bytes_;
}

uint32_t ViewTemplates::MinSad(const PreparedFrame& frame, const uint8_t* centre, uint32_t bound,
                               int* best_shift) const {
  return MinSadBounded(frame.shifted.data(), shift_order_.data(),
                       static_cast<int>(shift_order_.size()), centre, block_bytes_, bound,
                       best_shift);
}

double ViewTemplates::Difference(const PreparedFrame& frame, int template_id, int* shift_x,
                                 int* shift_y) const {
  int best = shift_order_.front();
  const uint32_t sad = MinSad(
      frame, centres_.data() + static_cast<size_t>(template_id) * block_bytes_, UINT32_MAX, &best);
  const int n = 2 * params_.offset_range_px + 1;
  if (shift_x) *shift_x = best % n - params_.offset_range_px;
  if (shift_y) *shift_y = best / n - params_.offset_range_px;
  return sad / Normaliser();
}

double ViewTemplates::Difference(const PreparedFrame& a, const PreparedFrame& b) const {
  int best = 0;
  return MinSad(a, Centre(b.shifted), UINT32_MAX, &best) / Normaliser();
}

bool ViewTemplates::IsCorrupted(const PreparedFrame& frame, TemplateMatch* match) const {
  if (!previous_.image.empty()) match->frame_difference = Difference(frame, previous_);
  if (!params_.corrupted_gate) return false;
  if (frame.contrast < params_.min_contrast || frame.structure < params_.min_structure) return true;
  if (previous_.image.empty() || match->frame_difference <= params_.corrupt_threshold) return false;
  // No frame accepted yet (every earlier one was corrupted): nothing to compare with.
  if (last_accepted_.image.empty()) return false;
  return Difference(frame, last_accepted_) > params_.corrupt_threshold;
}

TemplateMatch ViewTemplates::Process(const PreparedFrame& frame, int64_t frame_index,
                                     TemplateSearch* search) {
  TemplateMatch m;
  m.corrupted = IsCorrupted(frame, &m);
  previous_ = frame;
  if (m.corrupted) {
    UpdateThresholds(-1);
    return m;
  }
  last_accepted_ = frame;

  double best_ratio = 0;
  if (search) search->Sync(*this);
  const TemplateMatch best = search ? search->Match(*this, frame, &best_ratio) : Match(frame, &best_ratio);
  m.best_id = best.best_id;
  m.score = best.score;
  m.threshold = best.threshold;
  m.shift_x_px = best.shift_x_px;
  m.shift_y_px = best.shift_y_px;
  if (best_ratio < 1.0) {
    m.id = m.best_id;
  } else {
    m.id = Learn(frame, frame_index);
    m.learnt = true;
  }
  UpdateThresholds(m.learnt ? -1 : m.id);
  return m;
}

TemplateMatch ViewTemplates::Match(const PreparedFrame& frame, double* best_ratio_out) const {
  TemplateMatch m;
  // eq. 7: smallest D_j / T_j. The SAD bound for template j is what it would need to beat the
  // best ratio so far (+1 guards rounding); the exact comparison is made in double below.
  const double norm = Normaliser();
  double best_ratio = std::numeric_limits<double>::infinity();
  int best_shift = shift_order_.front();
  for (int j = 0; j < size(); ++j) {
    const double limit = best_ratio * thresholds_[j] * norm;
    const uint32_t bound =
        limit >= 4.0e9 ? UINT32_MAX : static_cast<uint32_t>(std::ceil(limit)) + 1;
    int shift = shift_order_.front();
    const uint32_t sad =
        MinSad(frame, centres_.data() + static_cast<size_t>(j) * block_bytes_, bound, &shift);
    if (sad >= bound) continue;
    const double d = sad / norm;
    const double ratio = d / thresholds_[j];
    if (ratio < best_ratio) {
      best_ratio = ratio;
      best_shift = shift;
      m.best_id = j;
      m.score = d;
      m.threshold = thresholds_[j];
    }
  }
  const int n = 2 * params_.offset_range_px + 1;
  if (m.best_id >= 0) {
    m.shift_x_px = best_shift % n - params_.offset_range_px;
    m.shift_y_px = best_shift / n - params_.offset_range_px;
  }
  if (best_ratio_out) *best_ratio_out = best_ratio;
  return m;
}

int ViewTemplates::Learn(const PreparedFrame& frame, int64_t frame_index) {
  const uint8_t* centre = Centre(frame.shifted);
  centres_.insert(centres_.end(), centre, centre + block_bytes_);
  images_.insert(images_.end(), frame.image.datastart, frame.image.dataend);
  thresholds_.push_back(params_.default_threshold);
  active_.push_back(0);  // at T_D: its update leaves it there until primed
  learnt_frame_.push_back(frame_index);
  return size() - 1;
}

void ViewTemplates::UpdateThresholds(int recalled_id) {
  if (!params_.expectation) return;
  // eq. 8: T_i += psi * sum_{j=i-mu}^{i-1} V_j - alpha (T_i - T_D), clamped to [T_D, T_M]. Only
  // the recalled template has V_j = 1, so it primes templates recalled_id + 1 .. + mu.
  const double td = params_.default_threshold;
  const double tm = params_.max_threshold_factor * td;
  const double psi =
      params_.expectation_increment * (params_.expectation_increment_relative ? td : 1.0);
  const int first = recalled_id + 1;
  const int last = recalled_id >= 0 ? std::min(size() - 1, recalled_id + params_.expectation_range) : -1;
  for (int i = first; i <= last; ++i) {
    if (!active_[i]) {
      active_[i] = 1;
      active_ids_.push_back(i);
    }
  }
  // The update of an unprimed threshold is a function of the threshold alone: once it leaves
  // the value's bits as they were (T_D, or a few ulps above where the decay rounds away), it does
  // so on every later frame, so the template leaves the active list until it is primed again.
  // The same bits as updating every template each frame, at a cost that does not grow with them.
  size_t kept = 0;
  for (size_t k = 0; k < active_ids_.size(); ++k) {
    const int i = active_ids_[k];
    const bool primed = i >= first && i <= last;
    const double old = thresholds_[i];
    double t = old;
    t += (primed ? psi : 0.0) - params_.threshold_decay * (t - td);
    thresholds_[i] = std::clamp(t, td, tm);
    if (primed || std::memcmp(&thresholds_[i], &old, sizeof old) != 0) {
      active_ids_[kept++] = i;
    } else {
      active_[i] = 0;
    }
  }
  active_ids_.resize(kept);
}

cv::Mat ViewTemplates::image(int id) const {
  const int size = params_.template_size_px;
  CV_Assert(id >= 0 && id < this->size());
  cv::Mat view(size, size, CV_8U,
               const_cast<uint8_t*>(images_.data()) + static_cast<size_t>(id) * size * size);
  return view.clone();
}

size_t ViewTemplates::MemoryBytes() const {
  return centres_.capacity() + images_.capacity() + thresholds_.capacity() * sizeof(double) +
         learnt_frame_.capacity() * sizeof(int64_t) + shift_order_.capacity() * sizeof(int) +
         active_.capacity() + active_ids_.capacity() * sizeof(int);
}

void ViewTemplates::Save(BinaryWriter& w) const {
  w.Tag("VT01");
  w.WriteVector(centres_);
  w.WriteVector(images_);
  w.WriteVector(thresholds_);
  w.WriteVector(learnt_frame_);
  for (const PreparedFrame* f : {&previous_, &last_accepted_}) {
    w.Write<uint8_t>(f->image.empty() ? 0 : 1);
    if (f->image.empty()) continue;
    w.WriteVector(std::vector<uint8_t>(f->image.datastart, f->image.dataend));
    w.Write(f->contrast);
  }
}

void ViewTemplates::Load(BinaryReader& r) {
  r.ExpectTag("VT01");
  centres_ = r.ReadVector<uint8_t>();
  images_ = r.ReadVector<uint8_t>();
  thresholds_ = r.ReadVector<double>();
  for (double t : thresholds_) {
    if (!(t >= 0 && std::isfinite(t))) throw std::runtime_error("map state corrupt: template threshold");
  }
  // Whether each loaded threshold is at rest is not saved: the first update finds out.
  active_.assign(thresholds_.size(), 1);
  active_ids_.resize(thresholds_.size());
  for (size_t i = 0; i < active_ids_.size(); ++i) active_ids_[i] = static_cast<int>(i);
  learnt_frame_ = r.ReadVector<int64_t>();
  const size_t n = thresholds_.size();
  const size_t side = static_cast<size_t>(params_.template_size_px);
  if (centres_.size() != n * block_bytes_ || images_.size() != n * side * side ||
      learnt_frame_.size() != n) {
    throw std::runtime_error("map state corrupt: template arrays disagree with the parameters");
  }
  for (PreparedFrame* f : {&previous_, &last_accepted_}) {
    *f = PreparedFrame{};
    if (r.Read<uint8_t>() == 0) continue;
    std::vector<uint8_t> pixels = r.ReadVector<uint8_t>();
    if (pixels.size() != side * side) throw std::runtime_error("map state corrupt: frame size");
    cv::Mat image = cv::Mat(static_cast<int>(side), static_cast<int>(side), CV_8U, pixels.data()).clone();
    const double contrast = r.Read<double>();
    *f = BuildFrame(image, contrast, params_);
  }
}

}  // namespace ratslam
