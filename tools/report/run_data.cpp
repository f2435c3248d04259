#include "report/run_data.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/errors.h"
#include "ratsim/scenarios/evaluation.h"
#include "ratsim/geometry/angles.h"
#include "ratsim/geometry/planar_fit.h"
#include "report/chart.h"
#include "report/csv_table.h"

namespace ratsim::plots {

namespace fs = std::filesystem;

using ratsim::geometry::kPi;
using nlohmann::json;

const char* ClassName(Class c) {
  switch (c) {
    case Class::kTp:
      return "TP";
    case Class::kFp:
      return "FP";
    case Class::kTn:
      return "TN";
    case Class::kFn:
      return "FN";
    case Class::kLearnt:
      return "learnt";
    case Class::kRecalled:
      return "recalled";
    case Class::kRecalledNear:
      return "recalled within tolerance";
    case Class::kRecalledFar:
      return "recalled beyond tolerance";
    case Class::kSkipped:
      break;
  }
  return "skipped";
}

cv::Scalar ClassColor(Class c) {
  switch (c) {
    case Class::kTp:
      return color::kTp;
    case Class::kFp:
      return color::kFp;
    case Class::kTn:
      return color::kTn;
    case Class::kFn:
      return color::kFn;
    case Class::kLearnt:
      return color::kBlue;
    case Class::kRecalled:
    case Class::kRecalledNear:
      return color::kGreen;
    case Class::kRecalledFar:
      return color::kRed;
    case Class::kSkipped:
      break;
  }
  return color::kSkipped;
}

std::array<double, 2> Alignment::Apply(double x, double y) const {
  return geometry::Similarity2{scale, angle_rad, tx, ty}.Apply(x, y);
}

namespace {

Class ClassFromText(const std::string& s) {
  if (s == "TP" || s == "P") return Class::kTp;
  if (s == "FP" || s == "p") return Class::kFp;
  if (s == "TN" || s == "N") return Class::kTn;
  if (s == "FN" || s == "n") return Class::kFn;
  return Class::kSkipped;
}

// The exact Milford et al. 2011 classes: the evaluation rerun on the frames with metrics.json's config,
// accepted only when its counts reproduce metrics.json's.
bool RecomputeClasses(RunData& run) {
  const json& m = run.metrics;
  if (!m.is_object() || !m.contains("config") || !m.contains("error_recall")) return false;
  scenarios::EvaluationConfig c;
  try {
    c = scenarios::EvaluationConfigFromJson(m["config"], "metrics.json: config");
  } catch (const std::invalid_argument&) {
    return false;  // a metrics.json of another version: fall back to the frames' own classes
  }
  std::vector<scenarios::FrameRecord> records;
  for (const auto& f : run.frames) {
    scenarios::FrameRecord r;
    r.frame = f.frame;
    r.timestamp_s = f.timestamp_s;
    if (f.has_truth())
      r.truth =
          scenarios::TruthPose{f.gt_x_m, f.gt_y_m, std::isfinite(f.gt_yaw_rad) ? f.gt_yaw_rad : 0};
    r.corrupted = f.corrupted;
    r.template_id = f.template_id;
    r.learnt = f.learnt;
    r.pass = f.lap;
    r.experience_id = f.experience_id;
    records.push_back(r);
  }
  scenarios::ErrorRecallResult er;
  try {
    er = scenarios::EvaluateErrorRecall(records, c);
  } catch (const std::exception&) {
    return false;
  }
  const json& e = m["error_recall"];
  auto same = [&](const char* key, int64_t v) {
    return e.contains(key) && e[key].is_number() && e[key].get<int64_t>() == v;
  };
  if (!same("tp", er.counts.tp) || !same("fp", er.counts.fp) || !same("tn", er.counts.tn) ||
      !same("fn", er.counts.fn) || !same("skipped", er.counts.skipped)) {
    return false;
  }
  for (size_t i = 0; i < run.frames.size(); ++i) {
    run.frames[i].cls = static_cast<Class>(static_cast<int>(er.frames[i]));
  }
  return true;
}

// frame_classes.csv (frame,pr_class,er_class,scored): the recorder's own classes, by frame.
bool ReadFrameClasses(RunData& run) {
  const fs::path file = run.folder / "frame_classes.csv";
  std::error_code ec;
  if (!fs::exists(file, ec)) return false;
  std::map<std::string, size_t> col;
  std::map<int64_t, std::pair<Class, bool>> by_frame;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c : {"frame", "er_class"}) {
      if (!col.count(c))
        throw InputError(fmt::format("{}: line 1: no column '{}' in the header", file.string(), c));
    }
  };
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto field = [&](const char* name) {
      return Field{file, line, col.find(name)->first, v[col[name]]};
    };
    const Field cls = field("er_class");
    const Class c = ClassFromText(cls.text);
    if (c == Class::kSkipped && cls.text != "skipped" && !cls.text.empty())
      cls.Fail("is not TP, FP, TN, FN or skipped");
    by_frame[field("frame").Integer()] = {c, col.count("scored") ? field("scored").Flag() : true};
  };
  ReadCsv(file, on_header, on_row);
  for (auto& f : run.frames) {
    auto it = by_frame.find(f.frame);
    f.cls = it == by_frame.end() ? Class::kSkipped : it->second.first;
    if (it != by_frame.end()) f.scored = it->second.second;
  }
  return true;
}

void AssignClasses(RunData& run, bool class_column) {
  if (class_column) {
    run.class_source = "frames.csv";
    return;
  }
  if (ReadFrameClasses(run)) {
    run.class_source = "frame_classes.csv";
    return;
  }
  const json* per_frame = nullptr;
  if (run.metrics.is_object() && run.metrics.contains("error_recall") &&
      run.metrics["error_recall"].contains("frames")) {
    per_frame = &run.metrics["error_recall"]["frames"];
  }
  if (per_frame && per_frame->is_string() &&
      per_frame->get<std::string>().size() == run.frames.size()) {
    const std::string s = per_frame->get<std::string>();
    for (size_t i = 0; i < s.size(); ++i) run.frames[i].cls = ClassFromText(std::string(1, s[i]));
    run.class_source = "metrics.json";
    return;
  }
  if (run.has_truth && RecomputeClasses(run)) {
    run.class_source = "recomputed";
    return;
  }
  // Coarse: learnt, or recalled within / beyond tolerance of where the template was learnt.
  run.class_source = run.has_truth ? "tolerance" : "learnt/recalled";
  for (auto& f : run.frames) {
    if (f.corrupted || f.template_id < 0)
      f.cls = Class::kSkipped;
    else if (f.learnt)
      f.cls = Class::kLearnt;
    else if (!run.has_truth)
      f.cls = Class::kRecalled;
    else if (!std::isfinite(f.recall_error_m))
      f.cls = Class::kSkipped;
    else
      f.cls = f.recall_error_m <= run.tolerance_m ? Class::kRecalledNear : Class::kRecalledFar;
  }
}

}  // namespace

RunData ReadRunFolder(const fs::path& folder) {
  RunData run;
  run.folder = folder;
  const fs::path frames_csv = folder / "frames.csv";
  std::error_code ec;
  if (!fs::exists(frames_csv, ec))
    throw InputError(frames_csv.string() + ": missing (not a finished run folder?)");
  run.summary = ReadJsonIfPresent(folder / "summary.json");
  run.metrics = ReadJsonIfPresent(folder / "metrics.json");
  run.params = ReadJsonIfPresent(folder / "params.json");
  run.timing = ReadJsonIfPresent(folder / "timing.json");
  if (fs::exists(folder / "scenario.yaml", ec)) {
    std::ifstream in(folder / "scenario.yaml", std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    run.scenario_yaml = text.str();
  }
  run.tolerance_m = JsonNumber(run.metrics, {"config", "er_distance_m"},
                               JsonNumber(run.summary, {"evaluation", "tolerance_m"}, 5.0));

  // frames.csv, by column name so older and newer layouts both read.
  std::map<std::string, size_t> col;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* required : {"frame", "template_id", "template_learnt"}) {
      if (!col.count(required)) {
        throw InputError(
            fmt::format("{}: line 1: no column '{}' in the header", frames_csv.string(), required));
      }
    }
  };
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    Frame f;
    auto field = [&](const char* name) -> std::optional<Field> {
      auto it = col.find(name);
      if (it == col.end()) return std::nullopt;
      return Field{frames_csv, line, it->first, v[it->second]};
    };
    f.frame = field("frame")->Integer();
    if (auto x = field("timestamp_s")) f.timestamp_s = x->Number();
    if (auto x = field("image")) f.image = x->text;
    if (auto x = field("corrupted")) f.corrupted = x->Flag();
    f.template_id = static_cast<int>(field("template_id")->Integer());
    f.learnt = field("template_learnt")->Flag();
    if (auto x = field("template_score")) f.score = x->Number();
    if (auto x = field("template_threshold")) f.threshold = x->Number();
    if (auto x = field("experience_id")) f.experience_id = static_cast<int>(x->Integer());
    if (auto x = field("experience_created")) f.experience_created = x->Flag();
    if (auto x = field("map_x_m")) f.map_x_m = x->Number();
    if (auto x = field("map_y_m")) f.map_y_m = x->Number();
    if (auto x = field("gt_x_m")) f.gt_x_m = x->Number();
    if (auto x = field("gt_y_m")) f.gt_y_m = x->Number();
    if (auto x = field("gt_yaw_rad")) f.gt_yaw_rad = x->Number();
    if (auto x = field("recall_error_m")) f.recall_error_m = x->Number();
    if (auto x = field("lap")) f.lap = static_cast<int>(x->Integer());
    if (auto x = field("phase")) f.phase = x->text;
    if (auto x = field("camera_fault")) f.camera_fault = x->text;
    if (auto x = field("lights_on")) f.lights_on = x->text.empty() ? -1 : x->Flag();
    if (auto x = field("events")) f.events = x->text;
    if (auto x = field("class")) {
      f.cls = ClassFromText(x->text);
      if (f.cls == Class::kSkipped && !x->text.empty() && x->text != "skipped" && x->text != ".") {
        x->Fail("is not TP, FP, TN, FN or skipped");
      }
    }
    run.frames.push_back(std::move(f));
  };
  ReadCsv(frames_csv, on_header, on_row);
  if (run.frames.empty()) throw InputError(frames_csv.string() + ": line 2: no frames");
  for (const auto& f : run.frames) {
    run.has_truth |= f.has_truth();
    run.has_lap |= f.lap >= 0;
    run.has_lights |= f.lights_on >= 0;
    run.has_fault |= !f.camera_fault.empty() && f.camera_fault != "none";
    run.has_phases |= f.phase != run.frames.front().phase;
  }
  AssignClasses(run, col.count("class") > 0);

  // experience_map.json: positions and links; creation frames from frames.csv.
  const fs::path map_json = folder / "experience_map.json";
  const json map = ReadJsonIfPresent(map_json);
  if (map.is_object()) {
    try {
      for (const auto& e : map.at("experiences")) {
        run.experiences.push_back({e.at("x_m").get<double>(), e.at("y_m").get<double>(), -1});
      }
      for (const auto& l : map.at("links")) {
        const int a = l.at("from").get<int>(), b = l.at("to").get<int>();
        if (a < 0 || b < 0 || a >= int(run.experiences.size()) ||
            b >= int(run.experiences.size())) {
          throw InputError(
              fmt::format("{}: link {} -> {} names a missing experience", map_json.string(), a, b));
        }
        run.links.emplace_back(a, b);
      }
    } catch (const json::exception& e) {
      throw InputError(map_json.string() + ": " + e.what());
    }
  }
  for (const auto& f : run.frames) {
    if (f.experience_created && f.experience_id >= 0 &&
        f.experience_id < int(run.experiences.size()) &&
        run.experiences[size_t(f.experience_id)].created_frame < 0) {
      run.experiences[size_t(f.experience_id)].created_frame = f.frame;
    }
  }
  run.loop_link_min_frames =
      static_cast<int64_t>(JsonNumber(run.metrics, {"config", "loop_link_min_frames"}, 50));
  run.link_tolerance_m = JsonNumber(run.metrics, {"map", "link_tolerance_m"}, 0);

  // Map -> truth alignment: metrics.json's when present, else fitted as the recorder does.
  run.alignment_source = "none";
  if (run.metrics.is_object() && run.metrics.contains("map") && run.metrics["map"].is_object()) {
    const json& m = run.metrics["map"];
    run.alignment.scale = JsonNumber(m, {"scale"}, 1);
    run.alignment.angle_rad = JsonNumber(m, {"rotation_deg"}, 0) * kPi / 180;
    if (m.contains("translation_m") && m["translation_m"].is_array() &&
        m["translation_m"].size() == 2) {
      run.alignment.tx = m["translation_m"][0].get<double>();
      run.alignment.ty = m["translation_m"][1].get<double>();
    }
    run.alignment_source = "metrics.json";
  } else if (run.has_truth) {
    std::map<int64_t, const Frame*> by_frame;
    for (const auto& f : run.frames) by_frame[f.frame] = &f;
    std::vector<std::array<double, 2>> a, b;
    for (const auto& e : run.experiences) {
      auto it = by_frame.find(e.created_frame);
      if (it == by_frame.end() || !it->second->has_truth()) continue;
      a.push_back({e.x_m, e.y_m});
      b.push_back({it->second->gt_x_m, it->second->gt_y_m});
    }
    const auto s = geometry::FitSimilarity(a, b);
    run.alignment = {s.scale, s.angle_rad, s.tx, s.ty};
    run.alignment_source = "fitted";
  }
  return run;
}

}  // namespace ratsim::plots
