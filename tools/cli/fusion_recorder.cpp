#include "cli/fusion_recorder.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "common/exact_number.h"
#include "ratslam/fusion.h"

namespace ratsim {
namespace {

using nlohmann::json;

std::string Num(double v) { return ExactNum(v); }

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
