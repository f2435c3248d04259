#include "ratsim/scenarios/evaluation.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <unordered_map>

#include "ratsim/geometry/angles.h"

namespace ratsim::scenarios {
namespace {

using geometry::kPi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Ratio(int64_t num, int64_t den) { return den > 0 ? double(num) / double(den) : kNaN; }

double AngleDiff(double a, double b) {
  double d = std::fmod(a - b, 2 * kPi);
  if (d > kPi) d -= 2 * kPi;
  if (d < -kPi) d += 2 * kPi;
  return std::abs(d);
}

// s < 1 with s = max(d / r, |dtheta| / theta); theta >= pi ignores heading.
struct Tolerance {
  double distance_m, heading_rad;
  bool Match(const TruthPose& a, const TruthPose& b) const {
    const double d = std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
    if (!(d < distance_m)) return false;
    return heading_rad >= kPi || AngleDiff(a.yaw_rad, b.yaw_rad) < heading_rad;
  }
};

// Frames usable as truth: not corrupted, with a pose.
bool Usable(const FrameRecord& f) { return !f.corrupted && f.truth.has_value(); }

// Uniform grid of cell size >= the search radius: a query looks at the 3 x 3 cells around it.
class SpatialHash {
 public:
  explicit SpatialHash(double cell_m) : cell_(std::max(cell_m, 1e-6)) {}
  void Insert(int index, double x, double y) { cells_[Key(Cell(x), Cell(y))].push_back(index); }
  template <typename Pred>
  bool Any(double x, double y, Pred pred) const {
    const int64_t cx = Cell(x), cy = Cell(y);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (int i : it->second) {
          if (pred(i)) return true;
        }
      }
    }
    return false;
  }

 private:
  int64_t Cell(double v) const { return int64_t(std::floor(v / cell_)); }
  static uint64_t Key(int64_t cx, int64_t cy) {
    return (uint64_t(cx) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(cy) + 0x632BE59BD9B4E019ull +
                                                     (uint64_t(cx) << 6) + (uint64_t(cx) >> 2));
  }
  double cell_;
  // Key collisions only cost time: every candidate is checked exactly by the predicate.
  std::unordered_map<uint64_t, std::vector<int>> cells_;
};

// Frames marked here (by index) are queried but are never history: lost frames (LostFrame).
using HiddenFrames = std::vector<char>;
bool IsHidden(const HiddenFrames* hidden, size_t i) { return hidden && (*hidden)[i]; }

// "Has an eligible earlier frame within tolerance?" for frames queried in order. Earlier usable
// frames wait in a queue until they become eligible for the current frame (eligibility is
// monotonic along the run: older frames become eligible first), then go into the grid.
class RevisitIndex {
 public:
  template <typename Eligible>
  RevisitIndex(const std::vector<FrameRecord>& frames, Tolerance tol, Eligible eligible,
               const HiddenFrames* hidden = nullptr)
      : frames_(frames), tol_(tol), hash_(tol.distance_m), eligible_(std::move(eligible)), hidden_(hidden) {}

  // Call once per frame, in order, for every frame (skipped ones too).
  bool Query(int i) {
    while (!pending_.empty() && eligible_(pending_.front(), i)) {
      const TruthPose& p = *frames_[size_t(pending_.front())].truth;
      hash_.Insert(pending_.front(), p.x_m, p.y_m);
      pending_.pop_front();
    }
    bool found = false;
    if (Usable(frames_[size_t(i)])) {
      const TruthPose& q = *frames_[size_t(i)].truth;
      found = hash_.Any(q.x_m, q.y_m, [&](int j) { return tol_.Match(q, *frames_[size_t(j)].truth); });
      if (!IsHidden(hidden_, size_t(i))) pending_.push_back(i);
    }
    return found;
  }

 private:
  const std::vector<FrameRecord>& frames_;
  Tolerance tol_;
  SpatialHash hash_;
  std::function<bool(int, int)> eligible_;
  const HiddenFrames* hidden_;
  std::deque<int> pending_;
};

// Cumulative true path length per frame (over usable frames that are not hidden, so a lost frame
// is judged on the same path as the delivered frames around it).
std::vector<double> PathLength(const std::vector<FrameRecord>& frames, const HiddenFrames* hidden) {
  std::vector<double> out(frames.size(), 0);
  double total = 0;
  const TruthPose* last = nullptr;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (Usable(frames[i]) && !IsHidden(hidden, i)) {
      const TruthPose& p = *frames[i].truth;
      if (last) total += std::hypot(p.x_m - last->x_m, p.y_m - last->y_m);
      last = &p;
    }
    out[i] = total;
  }
  return out;
}

bool EarlierPass(const FrameRecord& a, const FrameRecord& b) {
  return a.pass >= 0 && b.pass >= 0 && a.pass < b.pass;
}

// The revisit rule shared by the 001 and 000 classifications.
std::function<bool(int, int)> RevisitEligible(const std::vector<FrameRecord>& frames,
                                              const EvaluationConfig& config,
                                              const HiddenFrames* hidden = nullptr) {
  auto path = std::make_shared<std::vector<double>>(PathLength(frames, hidden));
  return [&frames, path, gap_s = config.revisit_gap_s, gap_m = config.revisit_gap_path_m](int j, int i) {
    const FrameRecord& a = frames[size_t(j)];
    const FrameRecord& b = frames[size_t(i)];
    if (EarlierPass(a, b)) return true;
    return b.timestamp_s - a.timestamp_s >= gap_s && (*path)[size_t(i)] - (*path)[size_t(j)] >= gap_m;
  };
}

// The loop-closure rule's "earlier pass": on an earlier pass when passes are known, else older
// than gap_s.
std::function<bool(int, int)> LoopEarlier(const std::vector<FrameRecord>& frames, bool passes, double gap_s) {
  return [&frames, passes, gap_s](int j, int i) {
    const FrameRecord& a = frames[size_t(j)];
    const FrameRecord& b = frames[size_t(i)];
    return passes ? a.pass < b.pass : b.timestamp_s - a.timestamp_s >= gap_s;
  };
}

// First learning frame per template (index into frames), filled in order.
using LearntAt = std::unordered_map<int, int>;

// The classification of Milford & Wyeth 2010 / Milford et al. 2011 with a given tolerance.
// recall_error (optional) gets the distance of each classified recall.
Confusion Classify(const std::vector<FrameRecord>& frames, const EvaluationConfig& config,
                   Tolerance tol, std::vector<FrameClass>* classes, std::vector<double>* recall_error) {
  Confusion c;
  classes->assign(frames.size(), FrameClass::kSkipped);
  if (recall_error) recall_error->assign(frames.size(), kNaN);
  RevisitIndex revisits(frames, tol, RevisitEligible(frames, config));
  LearntAt learnt_at;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = frames[i];
    const bool revisit = revisits.Query(int(i));
    if (f.template_id >= 0 && f.learnt) learnt_at.emplace(f.template_id, int(i));
    if (!f.scored) continue;
    if (!Usable(f) || f.template_id < 0) {
      ++c.skipped;
      continue;
    }
    FrameClass k = FrameClass::kSkipped;
    const auto it = learnt_at.find(f.template_id);
    if (f.learnt && it->second == int(i)) {
      k = revisit ? FrameClass::kFalseNegative : FrameClass::kTrueNegative;
    } else if (it != learnt_at.end() && Usable(frames[size_t(it->second)])) {
      const TruthPose& at = *frames[size_t(it->second)].truth;
      k = tol.Match(*f.truth, at) ? FrameClass::kTruePositive : FrameClass::kFalsePositive;
      if (recall_error) (*recall_error)[i] = std::hypot(f.truth->x_m - at.x_m, f.truth->y_m - at.y_m);
    }
    (*classes)[i] = k;
    switch (k) {
      case FrameClass::kTruePositive: ++c.tp; break;
      case FrameClass::kFalsePositive: ++c.fp; break;
      case FrameClass::kTrueNegative: ++c.tn; break;
      case FrameClass::kFalseNegative: ++c.fn; break;
      case FrameClass::kSkipped: ++c.skipped; break;
    }
  }
  return c;
}

nlohmann::json JsonNumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json ToJson(const Confusion& c) {
  return {{"tp", c.tp}, {"fp", c.fp}, {"tn", c.tn}, {"fn", c.fn}, {"skipped", c.skipped},
          {"precision", JsonNumberOrNull(c.precision())},
          {"recall", JsonNumberOrNull(c.recall())}};
}

nlohmann::json Classes(const std::vector<FrameClass>& classes) {
  std::string s(classes.size(), '.');
  for (size_t i = 0; i < classes.size(); ++i) {
    static const char kCode[] = {'.', 'P', 'p', 'N', 'n'};  // TP, FP, TN, FN
    s[i] = kCode[int(classes[i])];
  }
  return s;
}

}  // namespace

FrameRecord ToFrameRecord(const ratslam::FrameResult& r, std::optional<TruthPose> truth, int pass) {
  FrameRecord f;
  f.frame = r.frame;
  f.timestamp_s = r.timestamp_s;
  f.truth = truth;
  f.corrupted = r.corrupted || r.view.corrupted;
  f.template_id = r.view.id;
  f.learnt = r.view.learnt;
  f.pass = pass;
  f.experience_id = r.experience_id;
  return f;
}

std::vector<int64_t> ExperienceCreationFrames(const std::vector<ratslam::FrameResult>& results) {
  std::vector<int64_t> out;
  for (const auto& r : results) {
    if (!r.experience_created || r.experience_id < 0) continue;
    if (size_t(r.experience_id) >= out.size()) out.resize(size_t(r.experience_id) + 1, -1);
    if (out[size_t(r.experience_id)] < 0) out[size_t(r.experience_id)] = r.frame;
  }
  return out;
}

MapRecord ToMapRecord(const ratslam::ExperienceMap& map, const std::vector<int64_t>& created_frames) {
  MapRecord m;
  const auto& exps = map.experiences();
  for (size_t i = 0; i < exps.size(); ++i) {
    m.experiences.push_back({exps[i].x_m, exps[i].y_m, i < created_frames.size() ? created_frames[i] : -1});
  }
  for (const auto& l : map.links()) m.links.emplace_back(l.from, l.to);
  return m;
}

EvaluationConfig RoadConfig() { return EvaluationConfig{}; }
EvaluationConfig AerialConfig() {
  EvaluationConfig c;
  c.pr_distance_m = 5;
  c.pr_heading_rad = kPi;
  return c;
}
EvaluationConfig IndoorConfig() {
  EvaluationConfig c;
  c.pr_distance_m = 1;
  c.er_distance_m = 1;
  return c;
}

const char* ToString(FrameClass c) {
  switch (c) {
    case FrameClass::kTruePositive: return "TP";
    case FrameClass::kFalsePositive: return "FP";
    case FrameClass::kTrueNegative: return "TN";
    case FrameClass::kFalseNegative: return "FN";
    case FrameClass::kSkipped: break;
  }
  return "skipped";
}

double Confusion::precision() const { return Ratio(tp, tp + fp); }
double Confusion::recall() const { return Ratio(tp, tp + fn); }

PrecisionRecallResult EvaluatePrecisionRecall(const std::vector<FrameRecord>& frames,
                                              const EvaluationConfig& config) {
  PrecisionRecallResult out;
  out.counts = Classify(frames, config, {config.pr_distance_m, config.pr_heading_rad}, &out.frames, nullptr);
  return out;
}

ErrorRecallResult EvaluateErrorRecall(const std::vector<FrameRecord>& frames,
                                      const EvaluationConfig& config) {
  ErrorRecallResult out;
  out.counts = Classify(frames, config, {config.er_distance_m, config.er_heading_rad}, &out.frames,
                        &out.recall_error_m);
  double sum = 0, sum_tp = 0;
  int64_t n = 0, n_tp = 0;
  out.max_error_m = kNaN;
  for (size_t i = 0; i < frames.size(); ++i) {
    const double e = out.recall_error_m[i];
    if (!std::isfinite(e)) continue;
    sum += e;
    ++n;
    out.max_error_m = n == 1 ? e : std::max(out.max_error_m, e);
    if (out.frames[i] == FrameClass::kTruePositive) {
      sum_tp += e;
      ++n_tp;
    }
  }
  out.mean_error_m = n ? sum / double(n) : kNaN;
  out.mean_error_tp_m = n_tp ? sum_tp / double(n_tp) : kNaN;

  // Template area over the recall locations (frames that recall, not the one that learnt).
  std::unordered_map<int, std::vector<std::array<double, 2>>> recalls;
  std::unordered_map<int, bool> seen;
  for (const auto& f : frames) {
    if (f.template_id < 0) continue;
    seen[f.template_id] = true;
    if (f.learnt || !Usable(f) || !f.scored) continue;
    recalls[f.template_id].push_back({f.truth->x_m, f.truth->y_m});
  }
  out.templates = int64_t(seen.size());
  double radius_sum = 0;
  for (auto& [id, pts] : recalls) {
    if (pts.size() < 2) continue;
    radius_sum += geometry::MinBoundingCircle(std::move(pts)).r;
    ++out.templates_recalled_twice;
  }
  out.mean_template_radius_m =
      out.templates_recalled_twice ? radius_sum / double(out.templates_recalled_twice) : kNaN;
  return out;
}

LoopClosureResult EvaluateLoopClosure(const std::vector<FrameRecord>& frames,
                                      const EvaluationConfig& config) {
  LoopClosureResult out;
  bool any_usable = false;
  out.used_passes = true;
  for (const auto& f : frames) {
    if (!Usable(f)) continue;
    any_usable = true;
    if (f.pass < 0) out.used_passes = false;
  }
  out.used_passes = out.used_passes && any_usable;
  const Tolerance tol{config.pr_distance_m, config.pr_heading_rad};
  const auto earlier = LoopEarlier(frames, out.used_passes, config.loop_gap_s);
  RevisitIndex revisits(frames, tol, earlier);
  LearntAt learnt_at;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = frames[i];
    const bool revisit = revisits.Query(int(i));
    if (f.template_id >= 0 && f.learnt) learnt_at.emplace(f.template_id, int(i));
    if (!f.scored || !revisit || !Usable(f) || f.template_id < 0) continue;
    ++out.revisit_frames;
    if (f.learnt) continue;
    const auto it = learnt_at.find(f.template_id);
    if (it == learnt_at.end() || !Usable(frames[size_t(it->second)])) continue;
    if (earlier(it->second, int(i)) && tol.Match(*f.truth, *frames[size_t(it->second)].truth)) {
      ++out.recalled_earlier;
    }
  }
  out.recall = Ratio(out.recalled_earlier, out.revisit_frames);
  return out;
}

MapAccuracyResult EvaluateMap(const std::vector<FrameRecord>& frames, const MapRecord& map,
                              const EvaluationConfig& config) {
  MapAccuracyResult out;
  out.experiences = int64_t(map.experiences.size());
  out.links = int64_t(map.links.size());
  std::unordered_map<int64_t, const TruthPose*> truth_of;
  for (const auto& f : frames) {
    if (f.truth) truth_of.emplace(f.frame, &*f.truth);
  }
  // Truth where each experience was created (nullptr: unknown).
  std::vector<const TruthPose*> where(map.experiences.size(), nullptr);
  std::vector<std::array<double, 2>> a, b;
  for (size_t i = 0; i < map.experiences.size(); ++i) {
    const auto it = truth_of.find(map.experiences[i].created_frame);
    if (map.experiences[i].created_frame < 0 || it == truth_of.end()) continue;
    where[i] = it->second;
    a.push_back({map.experiences[i].x_m, map.experiences[i].y_m});
    b.push_back({it->second->x_m, it->second->y_m});
  }
  out.aligned_experiences = int64_t(a.size());
  out.alignment = geometry::FitSimilarity(a, b);
  if (a.size() >= 2) {
    double sq = 0, mx = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      const auto p = out.alignment.Apply(a[i][0], a[i][1]);
      const double e = std::hypot(p[0] - b[i][0], p[1] - b[i][1]);
      sq += e * e;
      mx = std::max(mx, e);
    }
    out.rms_error_m = std::sqrt(sq / double(a.size()));
    out.max_error_m = mx;
  } else {
    out.rms_error_m = out.max_error_m = kNaN;
  }

  struct KnownLink {
    double length_m;
    bool loop;
  };
  std::vector<KnownLink> known;
  const auto n_exp = int(map.experiences.size());
  for (const auto& [from, to] : map.links) {
    if (from < 0 || to < 0 || from >= n_exp || to >= n_exp || !where[size_t(from)] || !where[size_t(to)]) {
      ++out.links_unknown;
      continue;
    }
    const TruthPose& p = *where[size_t(from)];
    const TruthPose& q = *where[size_t(to)];
    const int64_t gap = std::abs(map.experiences[size_t(from)].created_frame -
                                 map.experiences[size_t(to)].created_frame);
    known.push_back({std::hypot(p.x_m - q.x_m, p.y_m - q.y_m), gap > config.loop_link_min_frames});
  }
  out.link_tolerance_m = config.link_tolerance_m;
  if (out.link_tolerance_m <= 0) {
    double sum = 0, sum_all = 0;
    int64_t n = 0;
    for (const auto& l : known) {
      sum_all += l.length_m;
      if (!l.loop) {
        sum += l.length_m;
        ++n;
      }
    }
    out.link_tolerance_m = n ? 2 * sum / double(n) : known.empty() ? 0 : 2 * sum_all / double(known.size());
  }
  for (const auto& l : known) {
    const bool ok = l.length_m <= out.link_tolerance_m;
    if (l.loop) {
      ++out.loop_links;
      out.loop_links_correct += ok;
    } else {
      ++out.odometric_links;
      out.odometric_links_correct += ok;
    }
  }
  out.odometric_correct_share = Ratio(out.odometric_links_correct, out.odometric_links);
  out.loop_correct_share = Ratio(out.loop_links_correct, out.loop_links);
  out.link_correct_share =
      Ratio(out.odometric_links_correct + out.loop_links_correct, out.odometric_links + out.loop_links);
  return out;
}

CoverageResult EvaluateCoverage(const std::vector<FrameRecord>& delivered, const std::vector<LostFrame>& lost,
                                const EvaluationResult& result) {
  // The stream in order: each lost frame after the delivered frames that came before it.
  std::vector<FrameRecord> stream;
  HiddenFrames is_lost;
  stream.reserve(delivered.size() + lost.size());
  size_t next = 0;
  const auto deliver_until = [&](size_t n) {
    for (; next < delivered.size() && next < n; ++next) {
      stream.push_back(delivered[next]);
      is_lost.push_back(0);
    }
  };
  for (const LostFrame& l : lost) {
    deliver_until(size_t(std::max<int64_t>(0, l.delivered_before)));
    FrameRecord f;
    f.frame = -1;
    f.timestamp_s = l.timestamp_s;
    f.truth = l.truth;
    f.pass = l.pass;
    f.scored = l.scored;
    stream.push_back(f);
    is_lost.push_back(1);
  }
  deliver_until(delivered.size());

  const EvaluationConfig& config = result.config;
  const Tolerance tol{config.pr_distance_m, config.pr_heading_rad};
  RevisitIndex revisits(stream, tol, RevisitEligible(stream, config, &is_lost), &is_lost);
  RevisitIndex loop_revisits(stream, tol, LoopEarlier(stream, result.loop_closure.used_passes, config.loop_gap_s),
                             &is_lost);
  CoverageResult c;
  for (size_t i = 0; i < stream.size(); ++i) {
    // Both indexes are queried for every frame, in order (their contract).
    const bool revisit = revisits.Query(int(i));
    const bool loop_revisit = loop_revisits.Query(int(i));
    if (!stream[i].scored) continue;
    if (!is_lost[i]) {
      ++c.frames_delivered;
      continue;
    }
    ++c.frames_lost;
    c.lost_revisit_frames += revisit;
    c.lost_loop_revisit_frames += loop_revisit;
  }
  const Confusion& pr = result.precision_recall.counts;
  c.recall_all_frames = Ratio(pr.tp, pr.tp + pr.fn + c.lost_revisit_frames);
  const LoopClosureResult& lc = result.loop_closure;
  c.loop_closure_recall_all_frames = Ratio(lc.recalled_earlier, lc.revisit_frames + c.lost_loop_revisit_frames);
  return c;
}

nlohmann::json ToJson(const CoverageResult& c) {
  return {{"frames_delivered", c.frames_delivered},
          {"frames_lost", c.frames_lost},
          {"lost_revisit_frames", c.lost_revisit_frames},
          {"recall_all_frames", JsonNumberOrNull(c.recall_all_frames)},
          {"loop_closure_recall_all_frames", JsonNumberOrNull(c.loop_closure_recall_all_frames)}};
}

EvaluationResult Evaluate(const std::vector<FrameRecord>& frames, const std::optional<MapRecord>& map,
                          const EvaluationConfig& config) {
  EvaluationResult r;
  r.config = config;
  r.frames = int64_t(frames.size());
  r.precision_recall = EvaluatePrecisionRecall(frames, config);
  r.error_recall = EvaluateErrorRecall(frames, config);
  r.loop_closure = EvaluateLoopClosure(frames, config);
  if (map) r.map = EvaluateMap(frames, *map, config);
  return r;
}

nlohmann::json ToJson(const EvaluationConfig& c) {
  return {{"pr_distance_m", c.pr_distance_m},
          {"pr_heading_deg", c.pr_heading_rad * 180 / kPi},
          {"er_distance_m", c.er_distance_m},
          {"er_heading_deg", c.er_heading_rad * 180 / kPi},
          {"revisit_gap_s", c.revisit_gap_s},
          {"revisit_gap_path_m", c.revisit_gap_path_m},
          {"loop_gap_s", c.loop_gap_s},
          {"link_tolerance_m", c.link_tolerance_m},
          {"loop_link_min_frames", c.loop_link_min_frames}};
}

EvaluationConfig EvaluationConfigFromJson(const nlohmann::json& j, const std::string& where,
                                          EvaluationConfig c) {
  if (!j.is_object()) throw std::invalid_argument(where + ": not a JSON object");
  for (const auto& item : j.items()) {
    // Named copies, not a structured binding: C++17 lambdas cannot capture one.
    const std::string& key = item.key();
    const nlohmann::json& value = item.value();
    const auto bad = [&](const std::string& what) {
      return std::invalid_argument(where + ": " + key + ": " + what);
    };
    if (!value.is_number()) throw bad("not a number");
    const double v = value.get<double>();
    if (!std::isfinite(v)) throw bad("not finite");
    const auto positive = [&] {
      if (!(v > 0)) throw bad("must be > 0");
      return v;
    };
    const auto non_negative = [&] {
      if (!(v >= 0)) throw bad("must be >= 0");
      return v;
    };
    if (key == "pr_distance_m") c.pr_distance_m = positive();
    else if (key == "pr_heading_deg") c.pr_heading_rad = positive() * kPi / 180;
    else if (key == "er_distance_m") c.er_distance_m = positive();
    else if (key == "er_heading_deg") c.er_heading_rad = positive() * kPi / 180;
    else if (key == "revisit_gap_s") c.revisit_gap_s = non_negative();
    else if (key == "revisit_gap_path_m") c.revisit_gap_path_m = non_negative();
    else if (key == "loop_gap_s") c.loop_gap_s = non_negative();
    else if (key == "link_tolerance_m") c.link_tolerance_m = v;
    else if (key == "loop_link_min_frames") {
      if (v < 0 || v != std::floor(v)) throw bad("must be a whole number >= 0");
      c.loop_link_min_frames = static_cast<int64_t>(v);
    } else {
      throw bad("unknown key");
    }
  }
  return c;
}

nlohmann::json ToJson(const EvaluationResult& r, bool per_frame) {
  const auto& c = r.config;
  nlohmann::json j;
  j["config"] = ToJson(c);
  j["frames"] = r.frames;
  j["precision_recall"] = ToJson(r.precision_recall.counts);
  const auto& er = r.error_recall;
  j["error_recall"] = ToJson(er.counts);
  j["error_recall"]["mean_error_m"] = JsonNumberOrNull(er.mean_error_m);
  j["error_recall"]["mean_error_tp_m"] = JsonNumberOrNull(er.mean_error_tp_m);
  j["error_recall"]["max_error_m"] = JsonNumberOrNull(er.max_error_m);
  j["error_recall"]["mean_template_radius_m"] = JsonNumberOrNull(er.mean_template_radius_m);
  j["error_recall"]["templates_recalled_twice"] = er.templates_recalled_twice;
  j["error_recall"]["templates"] = er.templates;
  const auto& lc = r.loop_closure;
  j["loop_closure"] = {{"revisit_frames", lc.revisit_frames},
                       {"recalled_earlier", lc.recalled_earlier},
                       {"recall", JsonNumberOrNull(lc.recall)},
                       {"used_passes", lc.used_passes}};
  if (r.map) {
    const auto& m = *r.map;
    j["map"] = {{"experiences", m.experiences},
                {"links", m.links},
                {"aligned_experiences", m.aligned_experiences},
                {"scale", m.alignment.scale},
                {"rotation_deg", m.alignment.angle_rad * 180 / kPi},
                {"translation_m", {m.alignment.tx, m.alignment.ty}},
                {"rms_error_m", JsonNumberOrNull(m.rms_error_m)},
                {"max_error_m", JsonNumberOrNull(m.max_error_m)},
                {"link_tolerance_m", m.link_tolerance_m},
                {"odometric_links", m.odometric_links},
                {"odometric_links_correct", m.odometric_links_correct},
                {"loop_links", m.loop_links},
                {"loop_links_correct", m.loop_links_correct},
                {"links_unknown", m.links_unknown},
                {"odometric_correct_share", JsonNumberOrNull(m.odometric_correct_share)},
                {"loop_correct_share", JsonNumberOrNull(m.loop_correct_share)},
                {"link_correct_share", JsonNumberOrNull(m.link_correct_share)}};
  }
  if (r.coverage) j["coverage"] = ToJson(*r.coverage);
  if (per_frame) {
    // One character per frame: P = TP, p = FP, N = TN, n = FN, . = skipped.
    j["precision_recall"]["frames"] = Classes(r.precision_recall.frames);
    j["error_recall"]["frames"] = Classes(er.frames);
    nlohmann::json errs = nlohmann::json::array();
    for (double e : er.recall_error_m) errs.push_back(JsonNumberOrNull(e));
    j["error_recall"]["recall_error_m"] = std::move(errs);
  }
  return j;
}

SweepSummary SummarizeSweep(const std::vector<TrialPoint>& trials, double min_precision) {
  SweepSummary s;
  s.min_precision = min_precision;
  std::vector<const TrialPoint*> pts;
  for (const auto& t : trials) {
    if (std::isfinite(t.precision) && std::isfinite(t.recall)) pts.push_back(&t);
  }
  std::stable_sort(pts.begin(), pts.end(),
                   [](const TrialPoint* a, const TrialPoint* b) { return a->recall < b->recall; });
  for (size_t i = 1; i < pts.size(); ++i) {
    s.pr_auc += (pts[i]->recall - pts[i - 1]->recall) * 0.5 * (pts[i]->precision + pts[i - 1]->precision);
  }
  if (!pts.empty()) {
    s.recall_min = pts.front()->recall;
    s.recall_max = pts.back()->recall;
  }
  for (const TrialPoint* t : pts) {
    if (t->precision >= min_precision && (!s.found || t->recall > s.recall_at_precision)) {
      s.found = true;
      s.recall_at_precision = t->recall;
      s.best_label = t->label;
    }
  }
  return s;
}

nlohmann::json ToJson(const SweepSummary& s) {
  return {{"pr_auc", s.pr_auc},         {"recall_min", s.recall_min},
          {"recall_max", s.recall_max}, {"min_precision", s.min_precision},
          {"found", s.found},           {"recall_at_precision", s.recall_at_precision},
          {"best_label", s.best_label}};
}

}  // namespace ratsim::scenarios
