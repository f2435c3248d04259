#include "ratslam/fusion.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "ratslam/image.h"
#include "ratslam/sad.h"

namespace ratslam {
namespace {

// SAD bound that a block must stay below to beat `remaining`, for a sensor of weight w.
uint32_t WeightedBound(double remaining, double w) {
  const double limit = remaining / w;
  return limit >= 4.0e9 ? UINT32_MAX : static_cast<uint32_t>(std::ceil(limit)) + 1;
}

}  // namespace

Fusion::Fusion(const FusionParams& params) : params_((Validate(params), params)) {
  const int n = static_cast<int>(params_.sensors.size());
  sensors_.resize(n);
  for (int i = 0; i < n; ++i) {
    sensors_[i].length = params_.sensors[i].length;
    sensors_[i].block_bytes = PaddedBlockBytes(params_.sensors[i].length);
    offsets_.push_back(super_bytes_);
    super_bytes_ += sensors_[i].block_bytes;
  }
  recognition_.assign(n, 0.0);
  weights_.assign(n, 1.0);
  // Sensors start out trusted: coherent with each other, so weights start at 1.
  coherence_.assign(static_cast<size_t>(n) * n, 1.0);
  for (int i = 0; i < n; ++i) coherence_[static_cast<size_t>(i) * n + i] = 0;
  pending_.assign(n, -1);
}

std::vector<uint8_t> Fusion::Quantise(const SensorReadings& readings) const {
  std::vector<uint8_t> out(super_bytes_, 0);  // padding stays 0 in every block: SAD adds nothing
  size_t used = 0;
  for (size_t i = 0; i < sensors_.size(); ++i) {
    const SensorSpec& spec = params_.sensors[i];
    const auto it = readings.find(spec.name);
    if (it == readings.end()) {
      throw std::invalid_argument("fusion: no reading for sensor '" + spec.name + "'");
    }
    const std::vector<float>& values = it->second;
    if (static_cast<int>(values.size()) != spec.length) {
      throw std::invalid_argument("fusion: sensor '" + spec.name + "' gave " +
                                  std::to_string(values.size()) + " values, expected " +
                                  std::to_string(spec.length));
    }
    uint8_t* block = out.data() + offsets_[i];
    for (int x = 0; x < spec.length; ++x) {
      const double v = values[x];
      if (!std::isfinite(v)) {
        throw std::invalid_argument("fusion: sensor '" + spec.name + "' value " +
                                    std::to_string(x) + " is not finite");
      }
      block[x] = static_cast<uint8_t>(std::lround(255.0 * std::clamp(v / spec.max_reading, 0.0, 1.0)));
    }
    ++used;
  }
  if (readings.size() != used) {
    for (const auto& reading : readings) {
      const std::string& name = reading.first;  // not a structured binding: C++17 lambdas cannot capture one
      const bool known = std::any_of(params_.sensors.begin(), params_.sensors.end(),
                                     [&](const SensorSpec& s) { return s.name == name; });
      if (!known) {
        throw std::invalid_argument("fusion: reading for unknown sensor '" + name +
                                    "' (not in fusion.sensors)");
      }
    }
  }
  return out;
}

const uint8_t* Fusion::Block(int sensor, int id) const {
  const Store& s = sensors_[sensor];
  return s.blocks.data() + static_cast<size_t>(id) * s.block_bytes;
}

double Fusion::Agreement(int i, int j, const std::vector<int>& matched,
                         const ExperiencePosition& position) const {
  const int n = sensor_count();
  const int ti = matched[i], tj = matched[j];
  // d(i,j): the two matches are of one place on the experience map.
  const int ei = sensors_[i].experience[ti], ej = sensors_[j].experience[tj];
  if (ei < 0 || ej < 0) return 0;
  if (ei != ej) {
    double xi = 0, yi = 0, xj = 0, yj = 0;
    if (!position || !position(ei, &xi, &yi) || !position(ej, &xj, &yj)) return 0;
    if (std::hypot(xi - xj, yi - yj) > params_.dthresh_m) return 0;
  }
  if (!params_.expectation) return 1;
  // v(i,j): what sensor i saw when j's matched template was learnt is what i matches now.
  const int expected = sensors_[j].cross[static_cast<size_t>(tj) * n + i];
  if (expected < 0) return 0;
  if (expected == ti) return 1;
  const Store& s = sensors_[i];
  const uint32_t sad = SadBounded(Block(i, expected), Block(i, ti), s.block_bytes, UINT32_MAX);
  return Distance(i, sad) < params_.srecall ? 1 : 0;
}

SuperMatch Fusion::MatchSuperQuantised(const std::vector<uint8_t>& frame,
                                       const std::vector<double>& weights) const {
  // D_j = sum_x w_x |p_x - p^j_x| / sum_x w_x: each element counts with its sensor's weight (a
  // sensor with more values counts more, as in the paper), normalised so S is a mean difference
  // whatever the weights. Sensors of weight 0 are skipped: they can neither make nor veto a match.
  SuperMatch best;
  double denominator = 0;
  for (int i = 0; i < sensor_count(); ++i) denominator += weights[i] * sensors_[i].length;
  double best_sum = std::numeric_limits<double>::infinity();
  for (int k = 0; k < super_count_; ++k) {
    const uint8_t* stored = super_.data() + static_cast<size_t>(k) * super_bytes_;
    double sum = 0;
    bool beaten = false;
    for (int i = 0; i < sensor_count() && !beaten; ++i) {
      if (weights[i] <= 0) continue;
      // Stop this template as soon as it cannot beat the best so far.
      const uint32_t bound = WeightedBound(best_sum - sum, weights[i]);
      const uint32_t sad =
          SadBounded(frame.data() + offsets_[i], stored + offsets_[i], sensors_[i].block_bytes, bound);
      if (sad >= bound) {
        beaten = true;
      } else {
        sum += weights[i] * sad;
      }
    }
    if (!beaten && sum < best_sum) {  // strict: of equal templates the oldest wins
      best_sum = sum;
      best.id = k;
    }
  }
  if (best.id >= 0) best.distance = best_sum / (255.0 * denominator);
  return best;
}

SuperMatch Fusion::MatchSuper(const SensorReadings& readings, const std::vector<double>& weights) const {
  if (static_cast<int>(weights.size()) != sensor_count()) {
    throw std::invalid_argument("fusion: " + std::to_string(weights.size()) + " weights for " +
                                std::to_string(sensor_count()) + " sensors");
  }
  double sum = 0;
  for (double w : weights) {
    if (!std::isfinite(w) || w < 0) throw std::invalid_argument("fusion: weights must be finite and >= 0");
    sum += w;
  }
  if (sum <= 0) throw std::invalid_argument("fusion: at least one weight must be > 0");
  return MatchSuperQuantised(Quantise(readings), weights);
}

FusionResult Fusion::Process(const SensorReadings& readings, const ExperiencePosition& position) {
  const std::vector<uint8_t> frame = Quantise(readings);
  const int n = sensor_count();
  FusionResult result;
  result.sensors.resize(n);
  std::fill(pending_.begin(), pending_.end(), -1);
  for (const Store& s : sensors_) {
    if (static_cast<int>(order_.size()) < s.count) {
      const int from = static_cast<int>(order_.size());
      order_.resize(s.count);
      std::iota(order_.begin() + from, order_.end(), from);
    }
  }

  // 1. Per-sensor recognition. Only templates older than sigma frames are candidates: matching
  // the template learnt a moment ago says nothing about the place (eq. 5's q).
  const int64_t cutoff = frame_ - params_.recency_frames;
  std::vector<int> matched(n, -1), nearest(n, -1);
  std::vector<uint32_t> nearest_sad(n, UINT32_MAX);
  int familiar_majority = 0;
  for (int i = 0; i < n; ++i) {
    const Store& s = sensors_[i];
    const uint8_t* reading = frame.data() + offsets_[i];
    const int old = static_cast<int>(
        std::upper_bound(s.learnt_frame.begin(), s.learnt_frame.end(), cutoff) - s.learnt_frame.begin());
    uint32_t best = UINT32_MAX;
    if (old > 0) {
      best = MinSadBounded(s.blocks.data(), order_.data(), old, reading, s.block_bytes, UINT32_MAX,
                           &matched[i]);
    }
    nearest[i] = matched[i];
    nearest_sad[i] = best;
    if (params_.novelty_learning && old < s.count) {
      // Novelty is judged against every template, the young ones too.
      int id = -1;
      const uint32_t young = MinSadBounded(s.blocks.data(), order_.data() + old, s.count - old,
                                           reading, s.block_bytes, nearest_sad[i], &id);
      if (id >= 0 && young < nearest_sad[i]) {
        nearest[i] = id;
        nearest_sad[i] = young;
      }
    }
    SensorMatch& m = result.sensors[i];
    m.template_id = matched[i];
    if (matched[i] >= 0) {
      m.distance = Distance(i, best);
      m.familiar = m.distance < params_.sensors[i].sthresh;
    }
    if (!m.familiar) matched[i] = -1;
    recognition_[i] = params_.k1 * recognition_[i] + (1 - params_.k1) * (m.familiar ? 1 : 0);
    m.recognition = recognition_[i];
    if (recognition_[i] > 0.5) ++familiar_majority;
  }
  // chi: a strict majority of sensors is recognising places (a tie is no majority).
  const bool chi = 2 * familiar_majority > n;
  result.majority_familiar = chi;

  // 2. Coherence between every ordered pair of sensors.
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const double now = matched[i] >= 0 && matched[j] >= 0 ? Agreement(i, j, matched, position) : 0;
      double& c = coherence_[static_cast<size_t>(i) * n + j];
      c = params_.k2 * c + (1 - params_.k2) * now;
    }
  }
  result.coherence = coherence_;

  // 3. Weights: relative coherence when most sensors see the familiar, else 1.
  if (params_.dynamic_weights) {
    std::vector<double> mean(n, 1.0);
    double best = 0;
    for (int i = 0; i < n && n > 1; ++i) {
      double sum = 0;
      for (int j = 0; j < n; ++j) sum += coherence_[static_cast<size_t>(i) * n + j];
      mean[i] = sum / (n - 1);
      best = std::max(best, mean[i]);
    }
    const bool consensus = n > 1 && chi && best > 0 && best >= params_.min_coherence;
    for (int i = 0; i < n; ++i) {
      const double target = consensus ? mean[i] / best : 1.0;
      weights_[i] = params_.k3 * weights_[i] + (1 - params_.k3) * target;
    }
  }
  for (int i = 0; i < n; ++i) result.sensors[i].weight = weights_[i];

  // 4. Super template: recall the nearest within S, else learn this frame.
  const SuperMatch super = MatchSuperQuantised(frame, weights_);
  result.super_best_id = super.id;
  if (super.id >= 0) result.super_distance = super.distance;
  if (super.id >= 0 && super.distance <= params_.super_threshold) {
    result.super_id = super.id;
  } else {
    super_.insert(super_.end(), frame.begin(), frame.end());
    super_frame_.push_back(frame_);
    result.super_id = super_count_++;
    result.super_learnt = true;
  }

  // 5. Sensor templates. Fixed rate: all sensors together, so template t of every sensor is one
  // moment. Novelty: a sensor learns when nothing it has, young or old, is within
  // novelty_fraction * sthresh, so its templates stay dense enough to place a match to dthresh.
  std::vector<bool> learn(n, false);
  if (!params_.novelty_learning) {
    std::fill(learn.begin(), learn.end(), frame_ % params_.learn_interval_frames == 0);
  } else {
    for (int i = 0; i < n; ++i) {
      learn[i] = nearest[i] < 0 || Distance(i, nearest_sad[i]) >= params_.novelty_fraction * params_.sensors[i].sthresh;
    }
  }
  // What each sensor stands for at this moment: its new template, else its nearest one.
  std::vector<int32_t> current(n);
  for (int i = 0; i < n; ++i) current[i] = learn[i] ? sensors_[i].count : nearest[i];
  for (int i = 0; i < n; ++i) {
    if (!learn[i]) continue;
    Store& s = sensors_[i];
    const uint8_t* reading = frame.data() + offsets_[i];
    s.blocks.insert(s.blocks.end(), reading, reading + s.block_bytes);
    s.learnt_frame.push_back(frame_);
    s.experience.push_back(-1);
    s.cross.insert(s.cross.end(), current.begin(), current.end());
    pending_[i] = s.count;
    result.sensors[i].learnt_id = s.count;
    ++s.count;
  }
  ++frame_;
  return result;
}

void Fusion::LinkLearnt(int experience_id) {
  for (int i = 0; i < sensor_count(); ++i) {
    if (pending_[i] >= 0) sensors_[i].experience[pending_[i]] = experience_id;
    pending_[i] = -1;
  }
}

std::vector<float> Fusion::template_values(int sensor, int id) const {
  const Store& s = sensors_.at(sensor);
  if (id < 0 || id >= s.count) throw std::out_of_range("fusion: no template " + std::to_string(id));
  const uint8_t* b = Block(sensor, id);
  std::vector<float> out(s.length);
  for (int x = 0; x < s.length; ++x) out[x] = b[x] / 255.0f;
  return out;
}

void Fusion::Save(BinaryWriter& w) const {
  w.Tag("FUSION\n");
  w.Write<uint64_t>(sensors_.size());
  for (const Store& s : sensors_) {
    w.Write<int32_t>(s.count);
    w.WriteVector(s.blocks);
    w.WriteVector(s.learnt_frame);
    w.WriteVector(s.experience);
    w.WriteVector(s.cross);
  }
  w.Write<int32_t>(super_count_);
  w.WriteVector(super_);
  w.WriteVector(super_frame_);
  w.WriteVector(recognition_);
  w.WriteVector(weights_);
  w.WriteVector(coherence_);
  std::vector<int32_t> pending(pending_.begin(), pending_.end());
  w.WriteVector(pending);
  w.Write(frame_);
}

void Fusion::Load(BinaryReader& r) {
  auto corrupt = [](const char* what) {
    throw std::runtime_error(std::string("map state corrupt: fusion ") + what);
  };
  r.ExpectTag("FUSION\n");
  const size_t n = sensors_.size();
  if (r.Read<uint64_t>() != n) corrupt("sensor count differs from its parameters");
  for (Store& s : sensors_) {
    s.count = r.Read<int32_t>();
    s.blocks = r.ReadVector<uint8_t>();
    s.learnt_frame = r.ReadVector<int64_t>();
    s.experience = r.ReadVector<int32_t>();
    s.cross = r.ReadVector<int32_t>();
    const size_t count = s.count < 0 ? 0 : static_cast<size_t>(s.count);
    if (s.count < 0 || s.blocks.size() != count * s.block_bytes || s.learnt_frame.size() != count ||
        s.experience.size() != count || s.cross.size() != count * n) {
      corrupt("template sizes");
    }
    for (int32_t t : s.cross) {
      if (t < -1) corrupt("cross index");
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (const Store& s : sensors_) {
      for (size_t t = 0; t < static_cast<size_t>(s.count); ++t) {
        if (s.cross[t * n + i] >= sensors_[i].count) corrupt("cross index");
      }
    }
  }
  super_count_ = r.Read<int32_t>();
  super_ = r.ReadVector<uint8_t>();
  super_frame_ = r.ReadVector<int64_t>();
  recognition_ = r.ReadVector<double>();
  weights_ = r.ReadVector<double>();
  coherence_ = r.ReadVector<double>();
  const std::vector<int32_t> pending = r.ReadVector<int32_t>();
  pending_.assign(pending.begin(), pending.end());
  r.Read(frame_);
  if (super_count_ < 0 || super_.size() != static_cast<size_t>(super_count_) * super_bytes_ ||
      super_frame_.size() != static_cast<size_t>(super_count_) || recognition_.size() != n ||
      weights_.size() != n || coherence_.size() != n * n || pending_.size() != n) {
    corrupt("state sizes");
  }
  for (size_t i = 0; i < n; ++i) {
    if (pending_[i] < -1 || pending_[i] >= sensors_[i].count) corrupt("pending template");
  }
  order_.clear();
}

std::vector<float> ImageReading(const cv::Mat& image, int cols, int rows) {
  if (cols < 1 || rows < 1) throw std::invalid_argument("ImageReading: cols and rows must be >= 1");
  const cv::Mat gray = ToGray(image, cols, rows);
  std::vector<float> out;
  out.reserve(static_cast<size_t>(cols) * rows);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) out.push_back(gray.at<uint8_t>(y, x));
  }
  return out;
}

std::vector<float> DepthReading(const cv::Mat& depth_m, double max_range_m, int cols, int rows) {
  if (depth_m.empty()) throw std::invalid_argument("DepthReading: empty depth image");
  if (depth_m.channels() != 1 || (depth_m.depth() != CV_32F && depth_m.depth() != CV_64F)) {
    throw std::invalid_argument("DepthReading: need a 1-channel float depth image, type " +
                                std::to_string(depth_m.type()));
  }
  if (!(max_range_m > 0) || !std::isfinite(max_range_m)) {
    throw std::invalid_argument("DepthReading: max_range_m must be > 0");
  }
  if (cols < 1 || rows < 1) throw std::invalid_argument("DepthReading: cols and rows must be >= 1");
  cv::Mat depth;
  depth_m.convertTo(depth, CV_32F);
  const float max_range = static_cast<float>(max_range_m);
  // No return and out of range read as the maximum before averaging, so holes do not pull
  // the averaged cell towards the camera.
  for (int y = 0; y < depth.rows; ++y) {
    float* row = depth.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) {
      if (!std::isfinite(row[x]) || row[x] <= 0 || row[x] > max_range) row[x] = max_range;
    }
  }
  cv::Mat small;
  cv::resize(depth, small, cv::Size(cols, rows), 0, 0, cv::INTER_AREA);
  std::vector<float> out;
  out.reserve(static_cast<size_t>(cols) * rows);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) out.push_back(std::min(small.at<float>(y, x), max_range));
  }
  return out;
}

std::vector<float> RangeReading(const std::vector<double>& ranges_m, double max_range_m,
                                const std::vector<uint8_t>& no_return) {
  if (!(max_range_m > 0) || !std::isfinite(max_range_m)) {
    throw std::invalid_argument("RangeReading: max_range_m must be > 0");
  }
  if (!no_return.empty() && no_return.size() != ranges_m.size()) {
    throw std::invalid_argument("RangeReading: " + std::to_string(no_return.size()) +
                                " no-return flags for " + std::to_string(ranges_m.size()) + " ranges");
  }
  std::vector<float> out(ranges_m.size());
  for (size_t b = 0; b < ranges_m.size(); ++b) {
    const double range = ranges_m[b];
    const bool missing = (!no_return.empty() && no_return[b]) || !std::isfinite(range) || range > max_range_m;
    out[b] = static_cast<float>(missing ? max_range_m : std::max(range, 0.0));
  }
  return out;
}

std::vector<float> NormalisedReading(const std::vector<float>& reading, const SensorSpec& spec) {
  std::vector<float> out(reading.size());
  for (size_t x = 0; x < reading.size(); ++x) {
    const double v = std::isfinite(reading[x]) ? reading[x] / spec.max_reading : 0.0;
    out[x] = std::lround(255.0 * std::clamp(v, 0.0, 1.0)) / 255.0f;
  }
  return out;
}

}  // namespace ratslam
