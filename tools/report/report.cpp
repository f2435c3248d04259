#include "report/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "common/errors.h"
#include "common/run_folder.h"
#include "ratsim/scenarios/evaluation.h"

namespace ratsim {

namespace fs = std::filesystem;
using nlohmann::json;

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

std::string Base64(const std::string& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | uint32_t(uint8_t(bytes[i + 1])) << 8 |
                       uint8_t(bytes[i + 2]);
    for (int k = 18; k >= 0; k -= 6) out += kAlphabet[(v >> k) & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

std::string ReadBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string DataImage(const std::string& mime, const std::string& bytes, const std::string& alt,
                      const std::string& cls = "") {
  return fmt::format("<img{} alt=\"{}\" src=\"data:{};base64,{}\">",
                     cls.empty() ? "" : " class=\"" + cls + "\"", HtmlEscape(alt), mime,
                     Base64(bytes));
}

// A JSON value as table text: null/NaN "n/a", numbers with 4 significant digits.
std::string ValueText(const json& v) {
  if (v.is_null()) return "n/a";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
  if (v.is_number_unsigned()) return std::to_string(v.get<uint64_t>());
  if (v.is_number()) {
    const double d = v.get<double>();
    return std::isfinite(d) ? fmt::format("{:.4g}", d) : "n/a";
  }
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    return s.size() > 120 ? fmt::format("({} characters)", s.size()) : s;
  }
  if (v.is_array()) {
    std::string s;
    for (const auto& e : v) s += (s.empty() ? "" : ", ") + ValueText(e);
    return s;
  }
  return v.dump();
}

// Rows of an object, nested objects flattened to "a.b".
void Flatten(const json& j, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& rows) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object())
      Flatten(*it, key, rows);
    else
      rows.emplace_back(key, ValueText(*it));
  }
}

std::string Table(const std::vector<std::pair<std::string, std::string>>& rows,
                  const std::string& cls = "kv") {
  std::string s = "<table class=\"" + cls + "\">\n";
  for (const auto& [k, v] : rows)
    s += "<tr><th>" + HtmlEscape(k) + "</th><td>" + HtmlEscape(v) + "</td></tr>\n";
  return s + "</table>\n";
}

// An array of objects as a table with one column per key (in order of first appearance).
std::string GridTable(const json& rows) {
  std::vector<std::string> keys;
  for (const auto& r : rows) {
    if (!r.is_object()) continue;
    for (auto it = r.begin(); it != r.end(); ++it) {
      if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) keys.push_back(it.key());
    }
  }
  std::string s = "<table class=\"grid\">\n<tr>";
  for (const auto& k : keys) s += "<th>" + HtmlEscape(k) + "</th>";
  s += "</tr>\n";
  for (const auto& r : rows) {
    s += "<tr>";
    for (const auto& k : keys)
      s += "<td>" + HtmlEscape(r.is_object() && r.contains(k) ? ValueText(r[k]) : "") + "</td>";
    s += "</tr>\n";
  }
  return s + "</table>\n";
}

const json& At(const json& j, std::initializer_list<const char*> path) {
  static const json kNull = nullptr;
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return kNull;
    p = &(*p)[k];
  }
  return *p;
}

std::string Pct(const json& v) {
  return v.is_number() && std::isfinite(v.get<double>())
             ? fmt::format("{:.1f} %", 100 * v.get<double>())
             : "n/a";
}
std::string Metres(const json& v) {
  return v.is_number() && std::isfinite(v.get<double>()) ? fmt::format("{:.2f} m", v.get<double>())
                                                         : "n/a";
}

constexpr char kCss[] =
    R"(body{font-family:sans-serif;margin:1.5em auto;max-width:1240px;color:#222;line-height:1.4}
h1{font-size:1.5em;margin-bottom:.2em}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}
h3{font-size:1em;margin:1em 0 .3em}code{background:#f3f3f3;padding:.1em .3em;word-break:break-all}
table{border-collapse:collapse;margin:.3em 0}th,td{padding:.15em .7em;border-bottom:1px solid #e4e4e4;text-align:left;vertical-align:top}
th{font-weight:normal;color:#555}td{font-variant-numeric:tabular-nums}table.grid th{font-weight:bold;color:#222}
.tables{display:flex;flex-wrap:wrap;gap:0 2.5em}figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{color:#555;font-size:.9em}.frames{display:flex;flex-wrap:wrap;gap:.8em}.frames figure{margin:0;width:19em}
.frames img{width:100%}.note{color:#666;font-size:.9em}pre{background:#f7f7f7;padding:.6em;overflow:auto;font-size:.85em}
)";

// Captions of the run figures, by file name.
std::string FigureCaption(const std::string& name, const plots::RunData& run) {
  if (name == "trajectory.png") {
    return "Ground truth (grey) and the final experience map (blue) mapped onto it by the "
           "similarity of "
           "metrics.json (or fitted to the experiences' creation places). Thick links join "
           "experiences "
           "created more than " +
           std::to_string(run.loop_link_min_frames) +
           " frames apart (loop closures): green when their creation places are within the link "
           "tolerance, red when not.";
  }
  if (name == "templates.png") {
    return "Top: the template each frame recalled or learnt, coloured by frame class (Milford et al. 2011, "
           "Fig. 9, "
           "Milford & Wyeth 2010, Fig. 9). Middle: difference D to the best template and that template's "
           "threshold T; a frame learns a new template when D >= T. Bottom (live runs): laps, "
           "lights, "
           "camera faults and corrupted frames.";
  }
  if (name == "recall_error.png") {
    return "Distance from each recalling frame to where its template was first learnt, against the "
           "recall tolerance; right: the share of recalls within a given error.";
  }
  if (name == "template_graph.png") {
    return "Frame classes on the ground-truth path, one panel per class (Milford & Wyeth 2010, Fig. 8); false "
           "positives are joined to where the template they recalled was learnt.";
  }
  if (name == "fusion_weights.png") {
    return "Multi-sensor fusion (the fusion paper, Fig. 9): each sensor's weight w and recognition rate r "
           "per frame from fusion.csv; frames with the lights off are shaded. A sensor that stops "
           "agreeing with the others on where the robot is loses weight in the super template match.";
  }
  if (name == "fusion_super_templates.png") {
    return "Super templates per frame (the fusion paper, Fig. 10/11): green, a recall of a template learnt with "
           "the lights on near where the robot is; red, of a lit template learnt elsewhere; blue, of "
           "one learnt in the dark. With weighting the dark laps recall the lit laps' templates; "
           "without it they learn templates of their own.";
  }
  return "";
}

// A live run's frame thumbnail (samples/<frame>.jpg, written by `ratsim run`).
fs::path SampleFile(const plots::RunData& run, int64_t frame) {
  return run.folder / "samples" / (std::to_string(frame) + ".jpg");
}

// Where a frames.csv image name points to, if the file is there.
std::optional<fs::path> FindImage(const plots::RunData& run, const std::string& image) {
  if (image.empty() || image.find('#') != std::string::npos)
    return std::nullopt;  // video / camera frames
  // Inside the run folder first (replay --demo writes its input there), then the replay's input
  // folder as summary.json names it; a bare name is never looked up in the working directory.
  std::vector<fs::path> candidates = {run.folder / image, run.folder / "input" / "images" / image};
  const json& input = At(run.summary, {"input"});
  if (input.is_string()) candidates.push_back(fs::path(input.get<std::string>()) / image);
  if (fs::path(image).is_absolute()) candidates.insert(candidates.begin(), fs::path(image));
  std::error_code ec;
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c, ec)) return c;
  }
  return std::nullopt;
}

}  // namespace

std::string ThumbnailJpeg(const cv::Mat& img) {
  if (img.empty()) return "";
  cv::Mat small;
  const double f = std::min(1.0, 320.0 / img.cols);
  if (f < 1)
    cv::resize(img, small, cv::Size(), f, f, cv::INTER_AREA);
  else
    small = img;
  std::vector<uchar> buf;
  cv::imencode(".jpg", small, buf, {cv::IMWRITE_JPEG_QUALITY, 85});
  return std::string(buf.begin(), buf.end());
}

namespace {

// A frame's thumbnail for the page: a live run's sample as written, else the image downscaled;
// empty if there is none. *used collects the samples embedded.
std::string FrameThumbnail(const plots::RunData& run, const plots::Frame& f, std::set<fs::path>* used) {
  std::error_code ec;
  const fs::path sample = SampleFile(run, f.frame);
  if (fs::is_regular_file(sample, ec)) {
    std::ifstream in(sample, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!bytes.empty()) used->insert(sample);
    return bytes;
  }
  const auto file = FindImage(run, f.image);
  return file ? ThumbnailJpeg(cv::imread(file->string(), cv::IMREAD_COLOR)) : "";
}

// About six evenly spaced frames with their images; a recalling frame shows beside it the frame
// that learnt its template, so a wrong recall can be seen.
std::string SampleFrames(const plots::RunData& run, std::set<fs::path>* used) {
  const size_t n = run.frames.size(), want = std::min<size_t>(6, n);
  std::map<int, size_t> learnt_by;  // template id -> frame index that learnt it
  for (size_t i = 0; i < n; ++i) {
    if (run.frames[i].learnt && run.frames[i].template_id >= 0 &&
        !learnt_by.count(run.frames[i].template_id)) {
      learnt_by[run.frames[i].template_id] = i;
    }
  }
  std::string items;
  for (size_t k = 0; k < want; ++k) {
    const size_t i = want > 1 ? (k * (n - 1)) / (want - 1) : 0;
    const auto& f = run.frames[i];
    const std::string jpg = FrameThumbnail(run, f, used);
    if (jpg.empty()) continue;
    std::string caption = fmt::format("frame {}, t = {:.1f} s: ", f.frame, f.timestamp_s);
    caption += f.corrupted ? "corrupted"
               : f.learnt  ? fmt::format("learnt template {}", f.template_id)
                           : fmt::format("recalled template {}", f.template_id);
    if (f.cls != plots::Class::kSkipped && f.cls != plots::Class::kLearnt &&
        f.cls != plots::Class::kRecalled) {
      caption += fmt::format(" ({})", plots::ClassName(f.cls));
    }
    if (std::isfinite(f.recall_error_m))
      caption += fmt::format(", error {:.2f} m", f.recall_error_m);
    std::string imgs = DataImage("image/jpeg", jpg, "frame " + std::to_string(f.frame));
    auto it = learnt_by.find(f.template_id);
    if (!f.learnt && it != learnt_by.end()) {
      const auto& l = run.frames[it->second];
      const std::string ljpg = FrameThumbnail(run, l, used);
      if (!ljpg.empty()) {
        imgs += DataImage("image/jpeg", ljpg, "frame " + std::to_string(l.frame));
        caption += fmt::format("; below: frame {}, where template {} was learnt", l.frame, f.template_id);
      }
    }
    items += "<figure>" + imgs + "<figcaption>" + HtmlEscape(caption) + "</figcaption></figure>\n";
  }
  if (items.empty()) return "";
  return "<h2>Sample frames</h2>\n<div class=\"frames\">\n" + items + "</div>\n";
}

std::string MetricsTables(const json& metrics) {
  if (!metrics.is_object())
    return "<p class=\"note\">No metrics.json (a run without ground truth).</p>\n";
  static const std::vector<std::pair<std::string, std::string>> kSections = {
      {"precision_recall", "Precision-recall (Milford & Wyeth 2010, section 6)"},
      {"error_recall", "Error-recall and template area (Milford et al. 2011)"},
      {"loop_closure", "Loop closure"},
      {"coverage", "Coverage (lost frames counted as misses)"},
      {"map", "Map accuracy"},
      {"config", "Evaluation settings"}};
  std::string s = "<div class=\"tables\">\n";
  for (const auto& [key, title] : kSections) {
    if (!metrics.contains(key) || !metrics[key].is_object()) continue;
    std::vector<std::pair<std::string, std::string>> rows;
    Flatten(metrics[key], "", rows);
    s += "<div><h3>" + HtmlEscape(title) + "</h3>\n" + Table(rows) + "</div>\n";
  }
  // Anything else a newer evaluation writes.
  std::vector<std::pair<std::string, std::string>> rest;
  for (auto it = metrics.begin(); it != metrics.end(); ++it) {
    const bool known = std::any_of(kSections.begin(), kSections.end(),
                                   [&](const auto& p) { return p.first == it.key(); });
    if (known) continue;
    if (it->is_object())
      Flatten(*it, it.key(), rest);
    else
      rest.emplace_back(it.key(), ValueText(*it));
  }
  if (!rest.empty()) s += "<div><h3>Other</h3>\n" + Table(rest) + "</div>\n";
  return s + "</div>\n";
}

std::string PageStart(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         HtmlEscape(title) + "</title>\n<style>\n" + kCss + "</style>\n</head>\n<body>\n<h1>" +
         HtmlEscape(title) + "</h1>\n";
}

std::string RunTitle(const json& summary) {
  const json& command = At(summary, {"command"});
  std::string kind = "run";
  if (command.is_string()) {
    std::istringstream words(command.get<std::string>());
    std::string exe, sub;
    words >> exe >> sub;
    if (!sub.empty()) kind = sub;
  }
  const json& world = At(summary, {"world"});
  const json& scenario = At(summary, {"scenario"});
  if (scenario.is_string() && world.is_string()) {
    std::string t =
        "ratsim " + kind + ": " + scenario.get<std::string>() + " (" + world.get<std::string>();
    const json& variant = At(summary, {"world_variant"});
    if (variant.is_string() && !variant.get<std::string>().empty())
      t += ", " + variant.get<std::string>();
    const json& seed = At(summary, {"random_seed"});
    if (!seed.is_null()) t += ", seed " + ValueText(seed);
    return t + ")";
  }
  if (world.is_string()) {
    std::string t = "ratsim " + kind + ": " + world.get<std::string>();
    const json& variant = At(summary, {"variant"});
    if (variant.is_string() && !variant.get<std::string>().empty())
      t += " (" + variant.get<std::string>() + ")";
    const json& seed = At(summary, {"seed"});
    if (!seed.is_null()) t += ", seed " + ValueText(seed);
    return t;
  }
  const json& input = At(summary, {"input"});
  if (input.is_string()) return "ratsim " + kind + ": " + input.get<std::string>();
  return "ratsim " + kind;
}

}  // namespace

std::string HtmlImage(const fs::path& file, const std::string& alt) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return DataImage(ext == ".jpg" || ext == ".jpeg" ? "image/jpeg" : "image/png", ReadBytes(file),
                   alt);
}

std::string RunReportHtml(const plots::RunData& run, const std::vector<fs::path>& figures,
                          const std::string& extra_html, std::set<fs::path>* used_samples) {
  const json& s = run.summary;
  std::string h = PageStart(RunTitle(s));
  const json& command = At(s, {"command"});
  if (command.is_string())
    h += "<p><code>" + HtmlEscape(command.get<std::string>()) + "</code></p>\n";

  // What was run: the summary's own fields (counts and evaluation are shown below).
  std::vector<std::pair<std::string, std::string>> setup, counts;
  std::string lists;  // arrays of objects (e.g. the phases of a scenario run) as their own tables
  static const std::vector<std::string> kCounts = {
      "frames",          "corrupted_frames", "templates_learnt",
      "frames_recalled", "templates",        "experiences",
      "links",           "frames_simulated", "frames_dropped",
      "simulated_s"};
  if (s.is_object()) {
    for (auto it = s.begin(); it != s.end(); ++it) {
      if (it.key() == "text" || it.key() == "command" || it.key() == "evaluation") continue;
      if (it->is_object()) continue;
      if (it->is_array() && !it->empty() && (*it)[0].is_object()) {
        lists += "<div><h3>" + HtmlEscape(it.key()) + "</h3>\n" + GridTable(*it) + "</div>\n";
        continue;
      }
      const bool is_count = std::find(kCounts.begin(), kCounts.end(), it.key()) != kCounts.end();
      (is_count ? counts : setup).emplace_back(it.key(), ValueText(*it));
    }
  } else {
    h += "<p class=\"note\">No summary.json (an interrupted or older run).</p>\n";
  }
  const json& t = run.timing;
  if (t.is_object()) {
    if (t.contains("frames_per_s"))
      counts.emplace_back("frames_per_s", ValueText(t["frames_per_s"]));
    if (t.contains("elapsed_s")) counts.emplace_back("elapsed_s", ValueText(t["elapsed_s"]));
  }

  // Headline numbers.
  const json& m = run.metrics;
  std::vector<std::pair<std::string, std::string>> key;
  if (m.is_object()) {
    key.emplace_back("precision (Milford & Wyeth 2010 rule)", Pct(At(m, {"precision_recall", "precision"})));
    key.emplace_back("recall (Milford & Wyeth 2010 rule)", Pct(At(m, {"precision_recall", "recall"})));
    // The papers score delivered frames only; frames lost on the link are misses here.
    key.emplace_back("recall over all frames (lost revisits as misses)",
                     Pct(At(m, {"coverage", "recall_all_frames"})));
    key.emplace_back(
        "precision / recall (Milford et al. 2011 rule)",
        Pct(At(m, {"error_recall", "precision"})) + " / " + Pct(At(m, {"error_recall", "recall"})));
    key.emplace_back("mean recall error", Metres(At(m, {"error_recall", "mean_error_m"})));
    key.emplace_back("mean template radius",
                     Metres(At(m, {"error_recall", "mean_template_radius_m"})));
    key.emplace_back("loop-closure recall", Pct(At(m, {"loop_closure", "recall"})));
    key.emplace_back("loop-closure recall over all frames",
                     Pct(At(m, {"coverage", "loop_closure_recall_all_frames"})));
    key.emplace_back("frames delivered / lost", ValueText(At(m, {"coverage", "frames_delivered"})) + " / " +
                                                    ValueText(At(m, {"coverage", "frames_lost"})));
    key.emplace_back("map error after alignment (RMS)", Metres(At(m, {"map", "rms_error_m"})));
    key.emplace_back("correct links", Pct(At(m, {"map", "link_correct_share"})));
    key.emplace_back("recall tolerance", fmt::format("{:g} m", run.tolerance_m));
  }
  h += "<div class=\"tables\">\n";
  if (!key.empty()) h += "<div><h3>Results</h3>\n" + Table(key) + "</div>\n";
  if (!setup.empty()) h += "<div><h3>Setup</h3>\n" + Table(setup) + "</div>\n";
  if (!counts.empty()) h += "<div><h3>Counts</h3>\n" + Table(counts) + "</div>\n";
  h += lists;
  h += "</div>\n";

  if (!figures.empty()) h += "<h2>Figures</h2>\n";
  for (const auto& f : figures) {
    const std::string name = f.filename().string();
    h += "<figure>" + HtmlImage(f, name) + "<figcaption>" +
         HtmlEscape("plots/" + name + ": " + FigureCaption(name, run)) + "</figcaption></figure>\n";
  }
  std::set<fs::path> used;
  h += SampleFrames(run, used_samples ? used_samples : &used);
  h += extra_html;
  h += "<h2>Metrics</h2>\n" + MetricsTables(m);
  if (!run.scenario_yaml.empty()) {
    h += "<h2>Scenario</h2>\n<details><summary>scenario.yaml (the effective scenario; it "
         "reproduces the run)</summary>\n<pre>" +
         HtmlEscape(run.scenario_yaml) + "</pre></details>\n";
  }
  if (run.params.is_object()) {
    h += "<h2>Parameters</h2>\n<details><summary>params.json</summary>\n<pre>" +
         HtmlEscape(run.params.dump(2)) + "</pre></details>\n";
  }
  h += "<p class=\"note\">Written by ratsim report from the run folder's "
       "files.</p>\n</body>\n</html>\n";
  return h;
}

std::string SweepHtmlSection(const fs::path& trials_csv, const fs::path& out_dir) {
  const auto files = plots::WriteSweepPlots(trials_csv, out_dir);
  const auto trials = plots::ReadTrials(trials_csv);
  // The precision floor the sweep summarised at (sweep.json beside trials.csv), else 99 %.
  double floor = 0.99;
  {
    std::ifstream in(trials_csv.parent_path() / "sweep.json", std::ios::binary);
    const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("min_precision") && j["min_precision"].is_number()) {
      floor = j["min_precision"].get<double>();
    }
  }
  std::string s = "<section>\n<h2>Sweep</h2>\n";
  // Per group: area under the precision-recall curve and the best recall at high precision.
  std::vector<std::string> groups;
  for (const auto& t : trials) {
    if (std::find(groups.begin(), groups.end(), t.group) == groups.end()) groups.push_back(t.group);
  }
  s += "<table class=\"grid\">\n<tr><th>group</th><th>trials</th><th>PR area</th><th>recall "
       "range</th>"
       "<th>best recall at precision &gt;= " + HtmlEscape(Pct(floor)) + "</th></tr>\n";
  for (const auto& g : groups) {
    std::vector<scenarios::TrialPoint> pts;
    for (const auto& t : trials) {
      if (t.group == g)
        pts.push_back({t.label, t.precision, t.recall, t.mean_error_m, t.template_radius_m});
    }
    const auto sum = scenarios::SummarizeSweep(pts, floor);
    s += "<tr><td>" + HtmlEscape(g.empty() ? "all" : g) + "</td><td>" + std::to_string(pts.size()) + "</td><td>" +
         ValueText(sum.pr_auc) + "</td><td>" +
         HtmlEscape(ValueText(sum.recall_min) + " to " + ValueText(sum.recall_max)) + "</td><td>" +
         (sum.found ? HtmlEscape(Pct(sum.recall_at_precision) + " (" + sum.best_label + ")")
                    : "none") +
         "</td></tr>\n";
  }
  s += "</table>\n";
  for (const auto& f : files) s += "<figure>" + HtmlImage(f, f.filename().string()) + "</figure>\n";
  s += "<details><summary>trials (" + std::to_string(trials.size()) +
       ")</summary>\n<table class=\"grid\">\n"
       "<tr><th>label</th><th>group</th><th>TD</th><th>precision</th><th>recall</th><th>recall over all "
       "frames</th><th>mean error (m)</th>"
       "<th>template radius (m)</th></tr>\n";
  for (const auto& t : trials) {
    s += "<tr><td>" + HtmlEscape(t.label) + "</td><td>" + HtmlEscape(t.group) + "</td>";
    for (double v : {t.td, t.precision, t.recall, t.recall_all_frames, t.mean_error_m, t.template_radius_m})
      s += "<td>" + ValueText(v) + "</td>";
    s += "</tr>\n";
  }
  return s + "</table></details>\n</section>\n";
}

fs::path WriteRunReport(const fs::path& run_folder) {
  std::error_code ec;
  if (!fs::is_directory(run_folder, ec)) throw InputError(run_folder.string() + ": no such folder");
  const std::optional<FolderKind> kind = MarkedKind(run_folder);
  if (kind != FolderKind::kRun && kind != FolderKind::kSweep) {
    throw InputError(run_folder.string() + ": not a run or sweep folder (no " + MarkerName(FolderKind::kRun) +
                     " or " + MarkerName(FolderKind::kSweep) + " marker)");
  }
  return WriteReportFiles(run_folder);
}

fs::path WriteReportFiles(const fs::path& run_folder) {
  std::error_code ec;
  const fs::path plots_dir = run_folder / "plots", trials = run_folder / "trials.csv";
  const bool sweep = fs::exists(trials, ec);
  const bool frames = fs::exists(run_folder / "frames.csv", ec);
  // Read everything before touching plots/, so a malformed folder keeps its old figures.
  std::optional<plots::RunData> run;
  if (frames || !sweep) run = plots::ReadRunFolder(run_folder);
  if (sweep) plots::ReadTrials(trials);
  fs::remove_all(plots_dir, ec);
  fs::create_directories(plots_dir, ec);
  if (ec) throw std::runtime_error(plots_dir.string() + ": cannot create folder: " + ec.message());
  const std::string sweep_html = sweep ? SweepHtmlSection(trials, plots_dir) : "";
  std::string html;
  if (run) {
    std::set<fs::path> used;
    html = RunReportHtml(*run, plots::WriteRunPlots(*run, plots_dir), sweep_html, &used);
    // A live run keeps every frame's thumbnail until its report has chosen: the rest go.
    for (const auto& e : fs::directory_iterator(run_folder / "samples", ec)) {
      if (e.path().extension() == ".jpg" && !used.count(e.path())) fs::remove(e.path(), ec);
    }
  } else {
    const json summary = [&] {
      std::ifstream in(run_folder / "summary.json", std::ios::binary);
      json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
      return j.is_discarded() ? json(nullptr) : j;
    }();
    // A sweep folder: no summary.json of its own.
    const std::string title = summary.is_object() ? RunTitle(summary) : "ratsim sweep";
    html = PageStart(title) + sweep_html + "</body>\n</html>\n";
  }
  const fs::path out = run_folder / "report.html";
  WriteTextFile(out, html);
  return out;
}

}  // namespace ratsim
