#include "ratsim/scenarios/fusion_score.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ratsim::scenarios {
namespace {

using nlohmann::json;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

double Share(std::int64_t part, std::int64_t whole) { return whole > 0 ? double(part) / double(whole) : kNan; }
json Value(double v) { return std::isnan(v) ? json(nullptr) : json(v); }

json LightingJson(const FusionLighting& l) {
  json w = json::object();
  for (const auto& [name, v] : l.mean_weight) w[name] = Value(v);
  return {{"frames", l.frames}, {"mean_weight", w}};
}

}  // namespace

json ToJson(const FusionMetrics& m) {
  json out;
  out["tolerance_m"] = m.tolerance_m;
  out["frames"] = m.frames;
  out["lit"] = LightingJson(m.lit);
  json dark = LightingJson(m.dark);
  dark["recall"] = Value(m.dark_recall);
  dark["recall_any"] = Value(m.dark_recall_any);
  dark["on_lit_experience"] = Value(m.dark_on_lit_experience);
  out["dark"] = dark;
  out["cross_lighting"] = {{"links", m.cross_links},
                           {"links_correct", m.cross_links_correct},
                           {"correct_share", Value(m.cross_correct_share)}};
  out["super_templates"] = m.super_templates;
  out["super_templates_lit"] = m.super_templates_lit;
  return out;
}

FusionScore::FusionScore(const ratslam::FusionParams& params, double tolerance_m) : tolerance_m_(tolerance_m) {
  for (const auto& s : params.sensors) names_.push_back(s.name);
  lit_.weight_sum.assign(names_.size(), 0.0);
  dark_.weight_sum.assign(names_.size(), 0.0);
}

void FusionScore::Add(const ratslam::FrameResult& r, bool lights_on, bool scored,
                      const std::optional<std::array<double, 2>>& truth_xy) {
  const ratslam::FusionResult& u = r.fusion;
  if (u.sensors.size() != names_.size()) throw std::logic_error("FusionScore: sensor count");
  ++n_;
  const std::array<double, 3> here = {truth_xy ? (*truth_xy)[0] : kNan, truth_xy ? (*truth_xy)[1] : kNan,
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

FusionLighting FusionScore::Part(const Tally& t) const {
  FusionLighting l;
  l.frames = t.frames;
  for (size_t i = 0; i < names_.size(); ++i) {
    l.mean_weight.emplace_back(names_[i], t.frames > 0 ? t.weight_sum[i] / double(t.frames) : kNan);
  }
  return l;
}

FusionMetrics FusionScore::Finish(const std::vector<ratslam::Link>& links) const {
  FusionMetrics m;
  m.tolerance_m = tolerance_m_;
  m.frames = n_;
  m.lit = Part(lit_);
  m.dark = Part(dark_);
  m.dark_recall = Share(dark_.recalled_lit_near, dark_.frames);
  m.dark_recall_any = Share(dark_.recalled_lit, dark_.frames);
  m.dark_on_lit_experience = Share(dark_.on_lit_experience, dark_.frames);
  for (const auto& l : links) {
    const auto a = experiences_.find(l.from), b = experiences_.find(l.to);
    if (a == experiences_.end() || b == experiences_.end() || a->second[2] == b->second[2]) continue;
    ++m.cross_links;
    m.cross_links_correct += std::hypot(a->second[0] - b->second[0], a->second[1] - b->second[1]) <= tolerance_m_;
  }
  m.cross_correct_share = Share(m.cross_links_correct, m.cross_links);
  m.super_templates = static_cast<std::int64_t>(learnt_.size());
  for (const auto& [id, where] : learnt_) m.super_templates_lit += where[2] == 1.0;
  return m;
}

}  // namespace ratsim::scenarios
