#include "cli/fusion_recorder.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "cli/exact_number.h"
#include "cli/errors.h"
#include "ratslam/fusion.h"

namespace ratsim {
namespace {

using nlohmann::json;

std::string Num(double v) { return ExactNum(v); }

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::vector<float> CameraImage(const sim::CameraSample& c, const ratslam::SensorSpec& spec, int width_px,
                               int height_px) {
  const auto [cols, rows] = ReadingGrid(spec.length, width_px, height_px, spec.name);
  // Dropped: no light reached the sensor, as far as fusion can tell.
  if (c.bgr.empty()) return std::vector<float>(static_cast<size_t>(spec.length), 0.0f);
  return ratslam::ImageReading(c.bgr, cols, rows);
}

std::vector<float> CameraDepth(const sim::CameraSample& c, const ratslam::SensorSpec& spec, int width_px,
                               int height_px) {
  const auto [cols, rows] = ReadingGrid(spec.length, width_px, height_px, spec.name);
  // Dropped: nothing returned.
  if (c.depth_m.empty()) return std::vector<float>(static_cast<size_t>(spec.length), float(spec.max_reading));
  return ratslam::DepthReading(c.depth_m, spec.max_reading, cols, rows);
}

std::vector<std::string> Names(const ratslam::FusionParams& p) {
  std::vector<std::string> out;
  for (const auto& s : p.sensors) out.push_back(s.name);
  return out;
}

json WeightJson(const std::vector<std::string>& names, const std::vector<double>& sum, std::int64_t n) {
  json w = json::object();
  for (size_t i = 0; i < names.size(); ++i) w[names[i]] = n > 0 ? json(sum[i] / double(n)) : json(nullptr);
  return w;
}

}  // namespace

std::pair<int, int> ReadingGrid(int length, int width_px, int height_px, const std::string& sensor) {
  if (length < 1) throw InputError("fusion sensor '" + sensor + "': length must be >= 1");
  const double aspect = height_px > 0 && width_px > 0 ? double(width_px) / double(height_px) : 4.0 / 3.0;
  int best_cols = length;
  double best = std::numeric_limits<double>::infinity();
  for (int cols = 1; cols <= length; ++cols) {
    if (length % cols != 0) continue;
    const double err = std::abs(std::log(double(cols) / double(length / cols) / aspect));
    if (err < best - 1e-12) {
      best = err;
      best_cols = cols;
    }
  }
  return {best_cols, length / best_cols};
}

ratslam::SensorReadings FusionReadings(const sim::SensorFrame& f, const sim::StreamInfo& info,
                                       const ratslam::FusionParams& params, size_t slam_camera) {
  if (f.cameras.size() != info.cameras.size()) throw std::logic_error("FusionReadings: camera count");
  auto camera = [&](const std::string& name) -> int {
    for (size_t i = 0; i < info.cameras.size(); ++i) {
      if (info.cameras[i].name == name) return static_cast<int>(i);
    }
    return -1;
  };
  ratslam::SensorReadings out;
  for (const ratslam::SensorSpec& spec : params.sensors) {
    const std::string& name = spec.name;
    const sim::RangeSample* range = nullptr;
    for (const auto& r : f.ranges) {
      if (r.name == name) range = &r;
    }
    const std::string base = name.size() > 6 ? name.substr(0, name.size() - 6) : "";
    std::vector<float> v;
    int cam = -1;
    bool depth = false;
    if (range) {
      if (range->silent || range->ranges_m.empty()) {
        v.assign(static_cast<size_t>(spec.length), static_cast<float>(range->max_range_m));
      } else {
        v = ratslam::RangeReading(range->ranges_m, range->max_range_m, range->no_return);
      }
    } else if ((cam = camera(name)) >= 0) {
      depth = info.cameras[cam].depth;
    } else if (EndsWith(name, "_depth") && (cam = camera(base)) >= 0) {
      if (!info.cameras[cam].depth) throw InputError("fusion sensor '" + name + "': camera '" + base + "' has no depth");
      depth = true;
    } else if (EndsWith(name, "_image") && (cam = camera(base)) >= 0) {
      depth = false;
    } else if (name == "camera" && slam_camera < info.cameras.size()) {
      cam = static_cast<int>(slam_camera);
    } else {
      std::string have;
      for (const auto& c : info.cameras) have += (have.empty() ? "" : ", ") + c.name;
      for (const auto& r : f.ranges) have += (have.empty() ? "" : ", ") + r.name;
      throw InputError("fusion sensor '" + name + "' is none of the scenario's sensors (" + have + ")");
    }
    if (cam >= 0) {
      const sim::CameraInfo& ci = info.cameras[cam];
      const sim::CameraSample& c = f.cameras[cam];
      v = depth ? CameraDepth(c, spec, ci.width_px, ci.height_px) : CameraImage(c, spec, ci.width_px, ci.height_px);
    }
    if (v.size() != static_cast<size_t>(spec.length)) {
      throw InputError(fmt::format("fusion sensor '{}': the scenario's sensor gives {} values, fusion.sensors "
                                   "says length {}", name, v.size(), spec.length));
    }
    out[name] = std::move(v);
  }
  return out;
}

FusionRecorder::FusionRecorder(const RunFolder& folder, const ratslam::FusionParams& params, double tolerance_m)
    : folder_(folder), names_(Names(params)), tolerance_m_(tolerance_m) {
  csv_.open(folder / "fusion.csv", std::ios::binary);
  csv_ << "frame,timestamp_s,lap,lights_on,chi";
  for (const auto& n : names_) {
    csv_ << fmt::format(",{0}_template,{0}_distance,{0}_familiar,{0}_r,{0}_weight", n);
  }
  csv_ << ",super_id,super_learnt,super_best_id,super_distance\n";
  lit_.weight_sum.assign(names_.size(), 0.0);
  dark_.weight_sum.assign(names_.size(), 0.0);
}

void FusionRecorder::Add(const ratslam::FrameResult& r, long lap, bool lights_on, bool scored,
                         const std::optional<std::array<double, 2>>& truth_xy) {
  const ratslam::FusionResult& u = r.fusion;
  if (u.sensors.size() != names_.size()) throw std::logic_error("FusionRecorder: sensor count");
  csv_ << fmt::format("{},{},{},{:d},{:d}", r.frame, Num(r.timestamp_s), lap, lights_on, u.majority_familiar);
  for (const auto& m : u.sensors) {
    csv_ << fmt::format(",{},{},{:d},{},{}", m.template_id, Num(m.distance), m.familiar, Num(m.recognition),
                        Num(m.weight));
  }
  csv_ << fmt::format(",{},{:d},{},{}\n", u.super_id, u.super_learnt, u.super_best_id, Num(u.super_distance));
  ++n_;

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::array<double, 3> here = {truth_xy ? (*truth_xy)[0] : nan, truth_xy ? (*truth_xy)[1] : nan,
                                      lights_on ? 1.0 : 0.0};
  if (u.super_learnt) learnt_[u.super_id] = here;
  if (r.experience_created) experiences_[r.experience_id] = here;
  if (!scored) return;
  Tally& t = lights_on ? lit_ : dark_;
  ++t.frames;
  if (auto e = experiences_.find(r.experience_id); e != experiences_.end() && e->second[2] == 1.0) {
    ++t.on_lit_experience;
  }
  for (size_t i = 0; i < names_.size(); ++i) t.weight_sum[i] += u.sensors[i].weight;
  if (u.super_learnt) return;
  auto it = learnt_.find(u.super_id);
  if (it == learnt_.end() || it->second[2] != 1.0) return;
  ++t.recalled_lit;
  if (truth_xy && std::hypot((*truth_xy)[0] - it->second[0], (*truth_xy)[1] - it->second[1]) <= tolerance_m_) {
    ++t.recalled_lit_near;
  }
}

json FusionRecorder::Finish(const std::vector<ratslam::Link>& links) {
  csv_.close();
  if (!csv_) throw std::runtime_error("cannot write fusion.csv");
  auto part = [&](const Tally& t, bool dark) {
    json j;
    j["frames"] = t.frames;
    j["mean_weight"] = WeightJson(names_, t.weight_sum, t.frames);
    if (dark) {
      j["recall"] = t.frames > 0 ? json(double(t.recalled_lit_near) / double(t.frames)) : json(nullptr);
      j["recall_any"] = t.frames > 0 ? json(double(t.recalled_lit) / double(t.frames)) : json(nullptr);
      j["on_lit_experience"] = t.frames > 0 ? json(double(t.on_lit_experience) / double(t.frames)) : json(nullptr);
    }
    return j;
  };
  json out;
  out["tolerance_m"] = tolerance_m_;
  out["frames"] = n_;
  out["lit"] = part(lit_, false);
  out["dark"] = part(dark_, true);
  int lit_templates = 0;
  for (const auto& [id, where] : learnt_) lit_templates += where[2] == 1.0;
  int64_t cross = 0, cross_correct = 0;
  for (const auto& l : links) {
    const auto a = experiences_.find(l.from), b = experiences_.find(l.to);
    if (a == experiences_.end() || b == experiences_.end() || a->second[2] == b->second[2]) continue;
    ++cross;
    cross_correct += std::hypot(a->second[0] - b->second[0], a->second[1] - b->second[1]) <= tolerance_m_;
  }
  out["cross_lighting"] = {{"links", cross},
                           {"links_correct", cross_correct},
                           {"correct_share", cross > 0 ? json(double(cross_correct) / double(cross)) : json(nullptr)}};
  out["super_templates"] = learnt_.size();
  out["super_templates_lit"] = lit_templates;
  WriteTextFile(folder_ / "fusion.json", out.dump(2) + "\n");
  return out;
}

}  // namespace ratsim
