#include "report/plots.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/errors.h"
#include "ratsim/geometry/angles.h"
#include "ratsim/scenarios/evaluation.h"
#include "ratsim/geometry/planar_fit.h"

namespace ratsim::plots {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using ratsim::geometry::kPi;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.42, kLabelScale = 0.5, kTitleScale = 0.55;

enum class Align { kLeft, kCenter, kRight };

// Text with its baseline at org.y, aligned horizontally on org.x.
void Text(cv::Mat& img, const std::string& s, cv::Point org, double scale, const cv::Scalar& c,
          Align align = Align::kLeft, int thickness = 1) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, thickness, &base);
  if (align == Align::kCenter) org.x -= sz.width / 2;
  if (align == Align::kRight) org.x -= sz.width;
  cv::putText(img, s, org, kFont, scale, c, thickness, cv::LINE_AA);
}

cv::Size TextSize(const std::string& s, double scale, int thickness = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &base);
}

int Px(double v) { return static_cast<int>(std::lround(std::clamp(v, -1e6, 1e6))); }

}  // namespace

cv::Scalar PaletteColor(size_t i) {
  static const cv::Scalar kPalette[] = {color::kBlue,    color::kOrange, color::kGreen,
                                        color::kRed,     color::kPurple, color::kBrown,
                                        {194, 119, 227}, {34, 189, 188}, {207, 190, 23}};
  return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  // The step of 1, 2 or 5 x 10^k whose tick count is nearest the target (the finer on a tie).
  const double p = std::pow(10.0, std::floor(std::log10((hi - lo) / std::max(1, target))));
  auto count = [&](double step) {
    return std::floor(hi / step + 1e-9) - std::ceil(lo / step - 1e-9) + 1;
  };
  double step = p;
  for (double f : {0.5, 1.0, 2.0, 5.0, 10.0}) {
    if (std::abs(count(f * p) - target) < std::abs(count(step) - target)) step = f * p;
  }
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1) {
    const double v = k * step;
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return ticks;
}

std::string TickLabel(double v, double step) {
  const int decimals =
      step > 0 ? std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9))) : 0;
  std::string s = fmt::format("{:.{}f}", v, decimals);
  if (s[0] == '-' && std::stod(s) == 0) s = s.substr(1);  // no "-0"
  return s;
}

// ---- Chart ----

Chart::Chart(cv::Mat& canvas, cv::Rect area, Options options)
    : canvas_(canvas), area_(area), o_(std::move(options)) {
  const int left = o_.left_px > 0       ? o_.left_px
                   : o_.y_label.empty() ? 55
                                        : 75,
            bottom = o_.x_label.empty() ? 28 : 50;
  const int top = o_.title.empty() ? 12 : 32, right = 18;
  plot_ = cv::Rect(area.x + left, area.y + top, std::max(10, area.width - left - right),
                   std::max(10, area.height - top - bottom));
}

void Chart::SetRange(double x0, double x1, double y0, double y1) {
  auto widen = [](double& a, double& b) {
    if (!std::isfinite(a) || !std::isfinite(b)) a = 0, b = 1;
    if (b - a < 1e-9 * std::max(1.0, std::abs(a))) {
      const double d = std::max(0.5, 0.05 * std::abs(a));
      a -= d, b += d;
    }
  };
  widen(x0, x1);
  widen(y0, y1);
  if (o_.equal_aspect) {
    // Grow the range whose metres are longer in pixels, about its centre.
    const double sx = plot_.width / (x1 - x0), sy = plot_.height / (y1 - y0);
    if (sx > sy) {
      const double half = 0.5 * plot_.width / sy, c = 0.5 * (x0 + x1);
      x0 = c - half, x1 = c + half;
    } else {
      const double half = 0.5 * plot_.height / sx, c = 0.5 * (y0 + y1);
      y0 = c - half, y1 = c + half;
    }
  }
  x0_ = x0, x1_ = x1, y0_ = y0, y1_ = y1;
}

void Chart::FitRange(const std::vector<const std::vector<double>*>& xs,
                     const std::vector<const std::vector<double>*>& ys, double pad) {
  auto span = [](const std::vector<const std::vector<double>*>& sets, double& lo, double& hi) {
    lo = INFINITY, hi = -INFINITY;
    for (const auto* s : sets) {
      for (double v : *s) {
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
      }
    }
  };
  double x0, x1, y0, y1;
  span(xs, x0, x1);
  span(ys, y0, y1);
  const double dx = std::isfinite(x1 - x0) ? pad * (x1 - x0) : 0;
  const double dy = std::isfinite(y1 - y0) ? pad * (y1 - y0) : 0;
  SetRange(x0 - dx, x1 + dx, y0 - dy, y1 + dy);
}

cv::Point Chart::ToPx(double x, double y) const {
  return {Px(plot_.x + (x - x0_) / (x1_ - x0_) * plot_.width),
          Px(plot_.y + plot_.height - (y - y0_) / (y1_ - y0_) * plot_.height)};
}

void Chart::DrawAxes() {
  const cv::Scalar kGridColor(235, 235, 235);
  const auto xt = NiceTicks(x0_, x1_, std::max(3, plot_.width / 100));
  const auto yt = NiceTicks(y0_, y1_, std::max(2, plot_.height / 60));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  const int bottom = plot_.y + plot_.height;
  for (double v : xt) {
    const int x = ToPx(v, 0).x;
    if (o_.grid) cv::line(canvas_, {x, plot_.y}, {x, bottom}, kGridColor, 1);
    cv::line(canvas_, {x, bottom}, {x, bottom + 5}, color::kBlack, 1);
    Text(canvas_, TickLabel(v, xstep), {x, bottom + 20}, kTickScale, color::kBlack, Align::kCenter);
  }
  for (double v : o_.y_ticks ? yt : std::vector<double>{}) {
    const int y = ToPx(0, v).y;
    if (o_.grid) cv::line(canvas_, {plot_.x, y}, {plot_.x + plot_.width, y}, kGridColor, 1);
    cv::line(canvas_, {plot_.x - 5, y}, {plot_.x, y}, color::kBlack, 1);
    Text(canvas_, TickLabel(v, ystep), {plot_.x - 8, y + 5}, kTickScale, color::kBlack,
         Align::kRight);
  }
  cv::rectangle(canvas_, plot_, color::kBlack, 1);
  if (!o_.x_label.empty()) {
    Text(canvas_, o_.x_label, {plot_.x + plot_.width / 2, bottom + 42}, kLabelScale, color::kBlack,
         Align::kCenter);
  }
  if (!o_.y_label.empty()) {
    // Vertical text: drawn flat on a white strip, rotated, then darkest-of blended in.
    const cv::Size sz = TextSize(o_.y_label, kLabelScale);
    cv::Mat flat(sz.height + 8, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    Text(flat, o_.y_label, {2, sz.height + 2}, kLabelScale, color::kBlack);
    cv::Mat up;
    cv::rotate(flat, up, cv::ROTATE_90_COUNTERCLOCKWISE);
    cv::Rect at(area_.x + 4, plot_.y + plot_.height / 2 - up.rows / 2, up.cols, up.rows);
    at &= cv::Rect(0, 0, canvas_.cols, canvas_.rows);
    cv::Mat dst = canvas_(at);
    cv::min(dst, up(cv::Rect(0, 0, at.width, at.height)), dst);
  }
  if (!o_.title.empty()) {
    Text(canvas_, o_.title, {plot_.x, plot_.y - 10}, kTitleScale, color::kBlack);
  }
}

void Chart::Remember(cv::Point p) {
  if (plot_.contains(p)) drawn_.push_back(p);
}

void Chart::Line(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& c,
                 int thickness_px) {
  cv::Mat roi = canvas_(plot_);
  std::vector<std::vector<cv::Point>> runs(1);
  const size_t n = std::min(x.size(), y.size());
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      if (!runs.back().empty()) runs.emplace_back();
      continue;
    }
    const cv::Point p = ToPx(x[i], y[i]);
    // Samples along the segment too, so labels and the legend keep off the line.
    if (!runs.back().empty()) {
      const cv::Point q = runs.back().back() + plot_.tl();
      const int steps = static_cast<int>(cv::norm(p - q) / 5);
      for (int k = 1; k < steps; ++k) Remember(q + (p - q) * (double(k) / steps));
    }
    Remember(p);
    runs.back().push_back(p - plot_.tl());
  }
  for (const auto& r : runs) {
    if (r.size() == 1)
      cv::circle(roi, r[0], std::max(1, thickness_px / 2), c, cv::FILLED, cv::LINE_AA);
    if (r.size() > 1) cv::polylines(roi, r, false, c, thickness_px, cv::LINE_AA);
  }
}

void Chart::Steps(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& c,
                  int thickness_px) {
  std::vector<double> sx, sy;
  const size_t n = std::min(x.size(), y.size());
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) sx.push_back(x[i]), sy.push_back(y[i - 1]);
    sx.push_back(x[i]), sy.push_back(y[i]);
  }
  Line(sx, sy, c, thickness_px);
}

void Chart::Dots(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& c,
                 int radius_px) {
  cv::Mat roi = canvas_(plot_);
  const size_t n = std::min(x.size(), y.size());
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    const cv::Point p = ToPx(x[i], y[i]);
    Remember(p);
    if (radius_px <= 1) {
      cv::rectangle(roi, cv::Rect(p - plot_.tl(), cv::Size(radius_px + 1, radius_px + 1)), c,
                    cv::FILLED);
    } else {
      cv::circle(roi, p - plot_.tl(), radius_px, c, cv::FILLED, cv::LINE_AA);
    }
  }
}

void Chart::Segment(double xa, double ya, double xb, double yb, const cv::Scalar& c,
                    int thickness_px) {
  cv::Mat roi = canvas_(plot_);
  const cv::Point a = ToPx(xa, ya), b = ToPx(xb, yb);
  Remember(a);
  Remember(b);
  Remember((a + b) / 2);
  cv::line(roi, a - plot_.tl(), b - plot_.tl(), c, thickness_px, cv::LINE_AA);
}

void Chart::Marker(double x, double y, const cv::Scalar& c, int size_px, bool cross) {
  cv::Mat roi = canvas_(plot_);
  const cv::Point p = ToPx(x, y);
  Remember(p);
  cv::drawMarker(roi, p - plot_.tl(), c, cross ? cv::MARKER_CROSS : cv::MARKER_TRIANGLE_UP,
                 2 * size_px, 2, cv::LINE_AA);
}

void Chart::HLine(double y, const cv::Scalar& c, const std::string& label, int thickness_px) {
  const int py = ToPx(0, y).y;
  if (py < plot_.y || py > plot_.y + plot_.height) return;
  cv::line(canvas_, {plot_.x, py}, {plot_.x + plot_.width, py}, c, thickness_px, cv::LINE_AA);
  if (!label.empty()) {
    Text(canvas_, label, {plot_.x + plot_.width - 6, py - 6}, kTickScale, c, Align::kRight);
    const cv::Size sz = TextSize(label, kTickScale);
    labels_.emplace_back(plot_.x + plot_.width - 6 - sz.width, py - 6 - sz.height, sz.width,
                         sz.height);
  }
}

void Chart::VLine(double x, const cv::Scalar& c, int thickness_px) {
  const int px = ToPx(x, 0).x;
  if (px < plot_.x || px > plot_.x + plot_.width) return;
  cv::line(canvas_, {px, plot_.y}, {px, plot_.y + plot_.height}, c, thickness_px);
}

bool Chart::Label(double x, double y, const std::string& text, const cv::Scalar& c, bool force) {
  const cv::Point p = ToPx(x, y);
  const cv::Size sz = TextSize(text, kTickScale);
  // Right above, right below, left above, left below, above, below the point: the first place
  // clear of the plot edge, earlier labels and drawn curves.
  const int w = sz.width, h = sz.height + 4;
  const cv::Point at[] = {{p.x + 6, p.y - 6 - h},     {p.x + 6, p.y + 6},
                          {p.x - 6 - w, p.y - 6 - h}, {p.x - 6 - w, p.y + 6},
                          {p.x - w / 2, p.y - 9 - h}, {p.x - w / 2, p.y + 9}};
  for (int pass = 0; pass < (force ? 2 : 1); ++pass) {
    for (const auto& tl : at) {
      const cv::Rect box(tl, cv::Size(w, h));
      if ((box & plot_) != box) continue;
      if (std::any_of(labels_.begin(), labels_.end(),
                      [&](const cv::Rect& r) { return (r & box).area() > 0; }))
        continue;
      if (pass == 0 && std::any_of(drawn_.begin(), drawn_.end(),
                                   [&](const cv::Point& q) { return box.contains(q); })) {
        continue;
      }
      labels_.push_back(box);
      Text(canvas_, text, {box.x, box.y + sz.height + 1}, kTickScale, c);
      return true;
    }
  }
  return false;
}

void Chart::Legend(const std::vector<LegendEntry>& entries) {
  if (entries.empty()) return;
  int w = 0;
  for (const auto& e : entries) w = std::max(w, TextSize(e.name, kTickScale).width);
  const int row = 18, width = w + 42, height = row * static_cast<int>(entries.size()) + 8,
            inset = 8;
  const cv::Rect corners[] = {
      {plot_.x + plot_.width - inset - width, plot_.y + inset, width, height},
      {plot_.x + inset, plot_.y + inset, width, height},
      {plot_.x + plot_.width - inset - width, plot_.y + plot_.height - inset - height, width,
       height},
      {plot_.x + inset, plot_.y + plot_.height - inset - height, width, height}};
  cv::Rect box = corners[0];
  size_t best = SIZE_MAX;
  for (const auto& r : corners) {
    size_t n = 0;
    for (const auto& p : drawn_) n += r.contains(p);
    for (const auto& l : labels_) n += (l & r).area() > 0 ? 1000 : 0;
    if (n < best) best = n, box = r;
  }
  cv::rectangle(canvas_, box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(canvas_, box, color::kGrey, 1);
  for (size_t i = 0; i < entries.size(); ++i) {
    const int y = box.y + 4 + row * static_cast<int>(i) + row / 2;
    if (entries[i].dot) {
      cv::circle(canvas_, {box.x + 18, y}, 4, entries[i].color, cv::FILLED, cv::LINE_AA);
    } else {
      cv::line(canvas_, {box.x + 6, y}, {box.x + 30, y}, entries[i].color, 3, cv::LINE_AA);
    }
    Text(canvas_, entries[i].name, {box.x + 36, y + 5}, kTickScale, color::kBlack);
  }
  labels_.push_back(box);
}

cv::Mat Canvas(int width_px, int height_px) {
  return cv::Mat(height_px, width_px, CV_8UC3, cv::Scalar(255, 255, 255));
}

void WritePng(const cv::Mat& image, const fs::path& png) {
  std::error_code ec;
  if (!png.parent_path().empty()) fs::create_directories(png.parent_path(), ec);
  if (!cv::imwrite(png.string(), image)) throw std::runtime_error(png.string() + ": write failed");
}

void CanvasTitle(cv::Mat& canvas, const std::string& text, int y_px) {
  Text(canvas, text, {canvas.cols / 2, y_px}, 0.65, color::kBlack, Align::kCenter);
}

// ---- Reading a run folder ----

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

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(
        line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// Reads a CSV with a header line: header(names), then row(fields, line_number) per data line.
template <typename Header, typename Row>
void ReadCsv(const fs::path& file, Header header_fn, Row row) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line))
    throw InputError(file.string() + ": line 1: empty file, expected a header");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto header = SplitCsv(line);
  header_fn(header);
  int64_t n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto fields = SplitCsv(line);
    if (fields.size() != header.size()) {
      throw InputError(fmt::format("{}: line {}: {} fields, the header has {}", file.string(), n,
                                   fields.size(), header.size()));
    }
    row(fields, n);
  }
}

// One field of a CSV row, by column name, with the file and line for errors.
struct Field {
  const fs::path& file;
  int64_t line;
  const std::string& column;
  const std::string& text;

  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(
        fmt::format("{}: line {}: column {}: '{}' {}", file.string(), line, column, text, what));
  }
  double Number() const {  // empty or nan: NaN
    if (text.empty() || text == "nan" || text == "NaN") return NAN;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0') Fail("is not a number");
    return v;
  }
  int64_t Integer(int64_t missing = -1) const {
    if (text.empty()) return missing;
    const double v = Number();
    if (!std::isfinite(v) || v != std::floor(v)) Fail("is not an integer");
    return static_cast<int64_t>(v);
  }
  bool Flag() const {
    if (text.empty()) return false;
    if (text == "0" || text == "false") return false;
    if (text == "1" || text == "true") return true;
    Fail("is not 0 or 1");
  }
};

json ReadJsonIfPresent(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return nullptr;
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": not valid JSON: " + e.what());
  }
}

double JsonNumber(const json& j, const std::vector<std::string>& path, double fallback) {
  const json* p = &j;
  for (const auto& k : path) {
    if (!p->is_object() || !p->contains(k)) return fallback;
    p = &(*p)[k];
  }
  return p->is_number() ? p->get<double>() : fallback;
}

Class ClassFromText(const std::string& s) {
  if (s == "TP" || s == "P") return Class::kTp;
  if (s == "FP" || s == "p") return Class::kFp;
  if (s == "TN" || s == "N") return Class::kTn;
  if (s == "FN" || s == "n") return Class::kFn;
  return Class::kSkipped;
}

// The exact seed 000 classes: the evaluation rerun on the frames with metrics.json's config,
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

// ---- The run's figures ----

namespace ratsim::plots {
namespace {

std::string Percent(double v) {
  return std::isfinite(v) ? fmt::format("{:.1f} %", 100 * v) : "n/a";
}

// Frames where a lap begins (after the first).
std::vector<std::pair<double, int>> LapStarts(const RunData& run) {
  std::vector<std::pair<double, int>> out;
  for (size_t i = 1; i < run.frames.size(); ++i) {
    if (run.frames[i].lap >= 0 && run.frames[i].lap != run.frames[i - 1].lap) {
      out.emplace_back(double(run.frames[i].frame), run.frames[i].lap);
    }
  }
  return out;
}

// Lap starts as grey lines, phase starts (a scenario run after another) as dark ones.
void DrawLaps(Chart& c, const RunData& run, bool labels) {
  for (size_t i = 1; i < run.frames.size(); ++i) {
    if (run.frames[i].phase == run.frames[i - 1].phase) continue;
    c.VLine(double(run.frames[i].frame), color::kBlack, 2);
    if (labels)
      c.Label(double(run.frames[i].frame), c.y1(), run.frames[i].phase, color::kBlack,
              /*force=*/true);
  }
  for (const auto& [x, lap] : LapStarts(run)) {
    c.VLine(x, color::kGrey, 1);
    if (labels) c.Label(x, c.y1(), fmt::format("lap {}", lap), color::kGrey, /*force=*/true);
  }
}

// Fault kinds get palette colours other than the four class colours.
cv::Scalar FaultColor(size_t k) { return PaletteColor(4 + k % 5); }

// Dots large enough to see in short runs, small enough not to merge in long ones.
int DotRadius(size_t n) { return n < 300 ? 3 : 2; }

std::string Frames(size_t n) { return fmt::format("{} frame{}", n, n == 1 ? "" : "s"); }

// The classes a run's frames use, in legend order.
std::vector<Class> ClassesInUse(const RunData& run) {
  const bool exact = run.class_source == "frames.csv" || run.class_source == "frame_classes.csv" ||
                     run.class_source == "metrics.json" || run.class_source == "recomputed";
  if (exact) return {Class::kTn, Class::kFn, Class::kTp, Class::kFp};
  if (run.has_truth) return {Class::kLearnt, Class::kRecalledNear, Class::kRecalledFar};
  return {Class::kLearnt, Class::kRecalled};
}

std::string ClassLegend(Class c, double tolerance_m) {
  switch (c) {
    case Class::kTn:
      return "TN: learnt, new place";
    case Class::kFn:
      return "FN: learnt, place seen before";
    case Class::kTp:
      return fmt::format("TP: recalled within {:g} m", tolerance_m);
    case Class::kFp:
      return fmt::format("FP: recalled beyond {:g} m", tolerance_m);
    case Class::kRecalledNear:
      return fmt::format("recalled within {:g} m", tolerance_m);
    case Class::kRecalledFar:
      return fmt::format("recalled beyond {:g} m", tolerance_m);
    default:
      return ClassName(c);
  }
}

std::string ClassSourceNote(const RunData& run) {
  if (run.class_source == "frames.csv") return "classes from frames.csv";
  if (run.class_source == "frame_classes.csv") return "seed 000 classes from frame_classes.csv";
  if (run.class_source == "metrics.json") return "classes from metrics.json";
  if (run.class_source == "recomputed")
    return "seed 000 classes recomputed from frames.csv, counts as in metrics.json";
  if (run.class_source == "tolerance")
    return "exact classes unavailable: recall error vs tolerance";
  return "no ground truth";
}

size_t Count(const RunData& run, Class c) {
  return static_cast<size_t>(std::count_if(run.frames.begin(), run.frames.end(),
                                           [&](const Frame& f) { return f.cls == c; }));
}

// Where each template was first learnt (truth position), by template id.
std::map<int, std::array<double, 2>> LearntAt(const RunData& run) {
  std::map<int, std::array<double, 2>> out;
  for (const auto& f : run.frames) {
    if (f.learnt && !f.corrupted && f.template_id >= 0 && f.has_truth() &&
        !out.count(f.template_id)) {
      out[f.template_id] = {f.gt_x_m, f.gt_y_m};
    }
  }
  return out;
}

void TruthPath(const RunData& run, std::vector<double>& x, std::vector<double>& y) {
  for (const auto& f : run.frames) {
    x.push_back(f.has_truth() ? f.gt_x_m : NAN);
    y.push_back(f.has_truth() ? f.gt_y_m : NAN);
  }
}

// 1. Ground truth with the aligned experience map and its loop closures.
cv::Mat TrajectoryFigure(const RunData& run) {
  cv::Mat img = Canvas(1000, 1000);
  std::vector<double> tx, ty, ex, ey;
  TruthPath(run, tx, ty);
  for (const auto& e : run.experiences) {
    const auto p = run.alignment.Apply(e.x_m, e.y_m);
    ex.push_back(p[0]), ey.push_back(p[1]);
  }
  std::string title =
      run.has_truth ? "ground truth and experience map" : "experience map (no ground truth)";
  if (run.alignment_source != "none") {
    title += fmt::format(", map aligned ({}: scale {:.3f}, rotation {:.1f} deg)",
                         run.alignment_source == "metrics.json" ? "metrics.json" : "fitted",
                         run.alignment.scale, run.alignment.angle_rad * 180 / kPi);
  }
  Chart c(img, {0, 0, 1000, 1000}, {title, "x (m)", "y (m)", /*equal_aspect=*/true});
  c.FitRange({&tx, &ex}, {&ty, &ey}, 0.04);
  c.DrawAxes();
  if (run.has_truth) c.Line(tx, ty, cv::Scalar(200, 200, 200), 5);
  // Truth places of the experiences, for judging loop-closure links.
  std::map<int64_t, const Frame*> by_frame;
  for (const auto& f : run.frames) by_frame[f.frame] = &f;
  auto truth_of = [&](int e) -> const Frame* {
    auto it = by_frame.find(run.experiences[size_t(e)].created_frame);
    return it != by_frame.end() && it->second->has_truth() ? it->second : nullptr;
  };
  int loops = 0, loops_ok = 0, loops_bad = 0;
  std::vector<std::array<int, 2>> loop_links;
  for (const auto& [a, b] : run.links) {
    const int64_t fa = run.experiences[size_t(a)].created_frame,
                  fb = run.experiences[size_t(b)].created_frame;
    const bool loop = fa >= 0 && fb >= 0 && std::abs(fa - fb) > run.loop_link_min_frames;
    if (loop) {
      loop_links.push_back({a, b});
      continue;
    }
    c.Segment(ex[size_t(a)], ey[size_t(a)], ex[size_t(b)], ey[size_t(b)], color::kBlue, 1);
  }
  c.Dots(ex, ey, color::kBlue, DotRadius(ex.size()));
  for (const auto& [a, b] : loop_links) {
    ++loops;
    cv::Scalar col = color::kPurple;
    const Frame *ta = truth_of(a), *tb = truth_of(b);
    if (ta && tb && run.link_tolerance_m > 0) {
      const bool ok =
          std::hypot(ta->gt_x_m - tb->gt_x_m, ta->gt_y_m - tb->gt_y_m) <= run.link_tolerance_m;
      col = ok ? color::kGreen : color::kRed;
      (ok ? loops_ok : loops_bad) += 1;
    }
    c.Segment(ex[size_t(a)], ey[size_t(a)], ex[size_t(b)], ey[size_t(b)], col, 3);
    c.Marker(ex[size_t(a)], ey[size_t(a)], col, 8, true);
    c.Marker(ex[size_t(b)], ey[size_t(b)], col, 8, true);
  }
  for (const auto& f : run.frames) {
    if (f.has_truth()) {
      c.Marker(f.gt_x_m, f.gt_y_m, color::kBlack, 7);
      c.Label(f.gt_x_m, f.gt_y_m, "start", color::kBlack, /*force=*/true);
      break;
    }
  }
  std::vector<Chart::LegendEntry> legend;
  if (run.has_truth) legend.push_back({"ground truth", cv::Scalar(200, 200, 200)});
  legend.push_back({fmt::format("experiences ({}) and links ({})", run.experiences.size(),
                                run.links.size() - loop_links.size()),
                    color::kBlue});
  if (loops_ok)
    legend.push_back({fmt::format("loop closures, correct ({})", loops_ok), color::kGreen});
  if (loops_bad)
    legend.push_back({fmt::format("loop closures, wrong ({})", loops_bad), color::kRed});
  if (loops - loops_ok - loops_bad) {
    legend.push_back(
        {fmt::format("loop closures ({})", loops - loops_ok - loops_bad), color::kPurple});
  }
  if (!loops) legend.push_back({"no loop closures", color::kLightGrey});
  c.Legend(legend);
  return img;
}

// 2. Template id, score and threshold over the frames; a strip of conditions below.
cv::Mat TemplatesFigure(const RunData& run) {
  bool any_corrupted = false, any_dark = false, any_fault = false;
  for (const auto& f : run.frames) {
    any_corrupted |= f.corrupted;
    any_dark |= f.lights_on == 0;
    any_fault |= !f.camera_fault.empty() && f.camera_fault != "none";
  }
  const bool strip =
      run.has_phases || run.has_lap || run.has_lights || run.has_fault || any_corrupted;
  // Strip rows: lap, lights off, camera fault (also shown empty when lights are known), corrupted.
  const int strip_rows = run.has_phases + run.has_lap + run.has_lights +
                         (run.has_fault || any_fault || run.has_lights) + 1;
  const int w = 1200, h1 = 440, h2 = 260, h3 = strip ? 62 + 22 * strip_rows : 0;
  cv::Mat img = Canvas(w, h1 + h2 + h3);
  std::vector<double> fx;
  for (const auto& f : run.frames) fx.push_back(double(f.frame));
  const double x0 = fx.front(), x1 = std::max(fx.back(), fx.front() + 1);

  // Template id per frame, one colour per class.
  std::vector<double> ids;
  for (const auto& f : run.frames) ids.push_back(f.template_id >= 0 ? f.template_id : NAN);
  std::string title = "template per frame";
  if (!run.has_truth)
    title += " (learnt / recalled)";
  else
    title += fmt::format(" ({})", ClassSourceNote(run));
  constexpr int kLeft = 110;  // the same for every panel, so their frame axes line up
  Chart a(img, {0, 0, w, h1}, {title, "", "template id", false, true, kLeft});
  double id_max = 0;
  for (double v : ids)
    if (std::isfinite(v)) id_max = std::max(id_max, v);
  a.SetRange(x0, x1, -0.02 * (id_max + 1), 1.02 * (id_max + 1));
  a.DrawAxes();
  DrawLaps(a, run, true);
  std::vector<Chart::LegendEntry> legend;
  for (Class k : ClassesInUse(run)) {
    std::vector<double> x, y;
    for (size_t i = 0; i < run.frames.size(); ++i) {
      if (run.frames[i].cls == k) x.push_back(fx[i]), y.push_back(ids[i]);
    }
    a.Dots(x, y, ClassColor(k), DotRadius(run.frames.size()));
    legend.push_back(
        {fmt::format("{} ({})", ClassLegend(k, run.tolerance_m), x.size()), ClassColor(k), true});
  }
  for (const bool scored : {true, false}) {
    std::vector<double> x, y;
    for (size_t i = 0; i < run.frames.size(); ++i) {
      const auto& f = run.frames[i];
      if (f.cls == Class::kSkipped && f.scored == scored && std::isfinite(ids[i]))
        x.push_back(fx[i]), y.push_back(ids[i]);
    }
    if (x.empty()) continue;
    const cv::Scalar col = scored ? color::kGrey : color::kLightGrey;
    a.Dots(x, y, col, DotRadius(run.frames.size()));
    legend.push_back(
        {fmt::format("{} ({})", scored ? "skipped" : "not scored: run first, history", x.size()),
         col, true});
  }
  a.Legend(legend);

  // Score D of the best template against its threshold T: learnt when D >= T.
  std::vector<double> score, thr;
  for (const auto& f : run.frames) score.push_back(f.score), thr.push_back(f.threshold);
  Chart b(img, {0, h1, w, h2},
          {"difference to the best template (D) and its threshold (T): learnt when D >= T",
           strip ? "" : "frame", "D, T", false, true, kLeft});
  b.FitRange({&fx}, {&score, &thr}, 0.05);
  b.SetRange(x0, x1, std::min(0.0, b.y0()), b.y1());
  b.DrawAxes();
  DrawLaps(b, run, false);
  b.Line(fx, score, color::kBlue, 1);
  b.Line(fx, thr, color::kOrange, 2);
  b.Legend({{"D (score)", color::kBlue}, {"T (threshold)", color::kOrange}});

  if (strip) {
    // Rows of the strip: lap, lights off, camera fault, corrupted.
    struct Row {
      std::string name;
      std::vector<std::pair<size_t, cv::Scalar>> marks;
    };
    std::vector<Row> rows;
    std::vector<std::pair<size_t, std::string>> phase_starts;
    if (run.has_phases) {
      Row r{"phase", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        if (i == 0 || run.frames[i].phase != run.frames[i - 1].phase)
          phase_starts.emplace_back(i, run.frames[i].phase);
        r.marks.emplace_back(
            i, phase_starts.size() % 2 ? cv::Scalar(225, 215, 200) : cv::Scalar(200, 185, 160));
      }
      rows.push_back(r);
    }
    if (run.has_lap) {
      Row r{"lap", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        r.marks.emplace_back(
            i, run.frames[i].lap % 2 ? cv::Scalar(200, 200, 200) : cv::Scalar(235, 235, 235));
      }
      rows.push_back(r);
    }
    if (run.has_lights) {
      Row r{"lights off", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        if (run.frames[i].lights_on == 0) r.marks.emplace_back(i, cv::Scalar(60, 40, 40));
      }
      rows.push_back(r);
    }
    std::vector<std::string> fault_kinds;
    if (run.has_fault || any_fault) {
      Row r{"camera fault", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        const std::string& k = run.frames[i].camera_fault;
        if (k.empty() || k == "none") continue;
        auto it = std::find(fault_kinds.begin(), fault_kinds.end(), k);
        if (it == fault_kinds.end()) it = fault_kinds.insert(fault_kinds.end(), k);
        r.marks.emplace_back(i, FaultColor(size_t(it - fault_kinds.begin())));
      }
      rows.push_back(r);
    } else if (run.has_lights) {
      rows.push_back({"camera fault", {}});
    }
    {
      Row r{"corrupted", {}};
      for (size_t i = 0; i < run.frames.size(); ++i) {
        if (run.frames[i].corrupted) r.marks.emplace_back(i, color::kBlack);
      }
      rows.push_back(r);
    }
    Chart s(img, {0, h1 + h2, w, h3}, {"", "frame", "", false, false, kLeft, false});
    s.SetRange(x0, x1, 0, double(rows.size()));
    s.DrawAxes();
    const cv::Rect pa = s.plot_area();
    for (size_t r = 0; r < rows.size(); ++r) {
      const int top = pa.y + int(std::lround(pa.height * r / double(rows.size())));
      const int bottom = pa.y + int(std::lround(pa.height * (r + 1) / double(rows.size())));
      for (const auto& [i, col] : rows[r].marks) {
        const double xa = fx[i], xb = i + 1 < fx.size() ? fx[i + 1] : fx[i] + 1;
        const int pxa = s.ToPx(xa, 0).x, pxb = std::max(pxa + 1, s.ToPx(xb, 0).x);
        cv::rectangle(img, cv::Rect(cv::Point(pxa, top + 2), cv::Point(pxb, bottom - 2)) & pa, col,
                      cv::FILLED);
      }
      if (r > 0) cv::line(img, {pa.x, top}, {pa.x + pa.width, top}, color::kLightGrey, 1);
      Text(img, rows[r].name, {pa.x - 8, (top + bottom) / 2 + 5}, kTickScale, color::kBlack,
           Align::kRight);
      if (rows[r].marks.empty()) {
        Text(img, "none", {pa.x + 6, (top + bottom) / 2 + 5}, kTickScale, color::kGrey);
      }
      if (rows[r].name == "phase") {
        for (const auto& [i, name] : phase_starts) {
          Text(img, name, {s.ToPx(fx[i], 0).x + 4, (top + bottom) / 2 + 5}, kTickScale,
               color::kBlack);
        }
      }
    }
    DrawLaps(s, run, false);
    if (!fault_kinds.empty()) {
      std::vector<Chart::LegendEntry> fl;
      for (size_t k = 0; k < fault_kinds.size(); ++k)
        fl.push_back({fault_kinds[k], FaultColor(k), true});
      int x = pa.x + pa.width;
      for (auto it = fl.rbegin(); it != fl.rend(); ++it) {
        x -= TextSize(it->name, kTickScale).width + 22;
        cv::circle(img, {x, pa.y + pa.height + 30}, 4, it->color, cv::FILLED, cv::LINE_AA);
        Text(img, it->name, {x + 8, pa.y + pa.height + 35}, kTickScale, color::kBlack);
      }
    }
  }
  return img;
}

// 3. Recall error per recalled frame against the tolerance, and its cumulative distribution.
cv::Mat RecallErrorFigure(const RunData& run) {
  const int w = 1200, h = 480, wl = 820;
  cv::Mat img = Canvas(w, h);
  std::vector<double> fx_in, e_in, fx_out, e_out, all, fx_history, e_history;
  for (const auto& f : run.frames) {
    if (!std::isfinite(f.recall_error_m)) continue;
    if (!f.scored) {
      fx_history.push_back(double(f.frame)), e_history.push_back(f.recall_error_m);
      continue;
    }
    all.push_back(f.recall_error_m);
    auto& x = f.recall_error_m <= run.tolerance_m ? fx_in : fx_out;
    auto& y = f.recall_error_m <= run.tolerance_m ? e_in : e_out;
    x.push_back(double(f.frame)), y.push_back(f.recall_error_m);
  }
  std::sort(all.begin(), all.end());
  double mean = 0;
  for (double v : all) mean += v;
  mean = all.empty() ? NAN : mean / double(all.size());
  // The y range shows the tolerance and most recalls; the rest are drawn on the top edge.
  const double p98 =
      all.empty() ? 0 : all[std::min(all.size() - 1, size_t(0.98 * double(all.size())))];
  const double top = std::max(1.6 * run.tolerance_m, 1.1 * p98);
  const double max = all.empty() ? 0 : all.back();
  const double ymax = max <= top ? std::max(1.1 * max, 1.3 * run.tolerance_m) : top;
  const std::string title =
      all.empty()
          ? "recall error: no recall with a known learning place"
          : fmt::format(
                "recall error: {} recalls, {} within {:g} m ({}), mean {:.2f} m, max {:.2f} m",
                all.size(), fx_in.size(), run.tolerance_m,
                Percent(double(fx_in.size()) / double(all.size())), mean, max);
  Chart a(img, {0, 0, wl, h}, {title, "frame", "distance to where the template was learnt (m)"});
  const double x0 = double(run.frames.front().frame),
               x1 = std::max(double(run.frames.back().frame), x0 + 1);
  a.SetRange(x0, x1, 0, ymax);
  a.DrawAxes();
  DrawLaps(a, run, true);
  a.HLine(run.tolerance_m, color::kBlack, fmt::format("tolerance {:g} m", run.tolerance_m), 1);
  std::vector<double> eh_clipped;
  for (double e : e_history) eh_clipped.push_back(std::min(e, ymax));
  a.Dots(fx_history, eh_clipped, color::kLightGrey, DotRadius(all.size()));
  a.Dots(fx_in, e_in, color::kGreen, DotRadius(all.size()));
  std::vector<double> clipped_x, clipped_y, far_x, far_y;
  for (size_t i = 0; i < e_out.size(); ++i) {
    (e_out[i] > ymax ? clipped_x : far_x).push_back(fx_out[i]);
    (e_out[i] > ymax ? clipped_y : far_y).push_back(e_out[i] > ymax ? ymax : e_out[i]);
  }
  a.Dots(far_x, far_y, color::kRed, DotRadius(all.size()));
  for (size_t i = 0; i < clipped_x.size(); ++i)
    a.Marker(clipped_x[i], ymax - 0.02 * ymax, color::kRed, 4);
  std::vector<Chart::LegendEntry> legend = {
      {fmt::format("within tolerance ({})", fx_in.size()), color::kGreen, true},
      {fmt::format("beyond tolerance ({})", fx_out.size()), color::kRed, true}};
  if (!fx_history.empty()) {
    legend.push_back({fmt::format("not scored: run first, history ({})", fx_history.size()),
                      color::kLightGrey, true});
  }
  if (!clipped_x.empty()) {
    legend.push_back({fmt::format("{} above {:.3g} m, drawn at the top", clipped_x.size(), ymax),
                      color::kRed, true});
  }
  a.Legend(legend);

  // Share of recalls with an error up to e.
  // Its own error range (up to the largest shown), so small errors keep their detail.
  Chart b(img, {wl, 0, w - wl, h}, {"recalls with error <= e", "e (m)", "share of recalls (%)"});
  b.SetRange(0, all.empty() ? ymax : std::min(ymax, std::max(1.05 * max, 1e-3)), 0, 100);
  b.DrawAxes();
  std::vector<double> cx, cy;
  for (size_t i = 0; i < all.size(); ++i) {
    cx.push_back(std::min(all[i], ymax));
    cy.push_back(100.0 * double(i + 1) / double(all.size()));
  }
  if (!all.empty()) cx.insert(cx.begin(), 0.0), cy.insert(cy.begin(), 0.0);
  b.Steps(cx, cy, color::kBlue, 2);
  b.VLine(run.tolerance_m, color::kBlack, 1);
  return img;
}

// 4. The frames' classes on the ground-truth path, one panel per class (revisits overlap, so one
// map would hide the first pass under the second); FP frames joined to where their template was
// learnt (seed 001 Fig. 8).
cv::Mat ClassMapFigure(const RunData& run) {
  const int side = 600, title_h = 40;
  cv::Mat img = Canvas(2 * side, 2 * side + title_h);
  CanvasTitle(img, fmt::format("frame classes on the ground truth ({})", ClassSourceNote(run)), 26);
  std::vector<double> tx, ty;
  TruthPath(run, tx, ty);
  const auto learnt_at = LearntAt(run);
  std::vector<Class> panels = ClassesInUse(run);
  for (size_t p = 0; p < 4; ++p) {
    const cv::Rect area(int(p % 2) * side, title_h + int(p / 2) * side, side, side);
    const bool all_panel = p >= panels.size();
    std::vector<double> x, y;
    for (const auto& f : run.frames) {
      if (!f.has_truth()) continue;
      if (all_panel ? f.cls != Class::kSkipped : f.cls == panels[p])
        x.push_back(f.gt_x_m), y.push_back(f.gt_y_m);
    }
    const std::string name = all_panel ? "all classes" : ClassLegend(panels[p], run.tolerance_m);
    // Every panel has the same labels, so all four get the same plot size and range.
    Chart c(img, area,
            {fmt::format("{}: {}", name, Frames(all_panel ? x.size() : Count(run, panels[p]))),
             "x (m)", "y (m)", true});
    c.FitRange({&tx}, {&ty}, 0.04);
    c.DrawAxes();
    c.Line(tx, ty, color::kLightGrey, 2);
    if (all_panel) {
      for (const auto& f : run.frames) {
        if (f.has_truth() && f.cls != Class::kSkipped)
          c.Dots({f.gt_x_m}, {f.gt_y_m}, ClassColor(f.cls), 2);
      }
      continue;
    }
    const Class k = panels[p];
    if (k == Class::kFp || k == Class::kRecalledFar) {
      for (const auto& f : run.frames) {
        auto it = learnt_at.find(f.template_id);
        if (f.cls != k || !f.has_truth() || it == learnt_at.end()) continue;
        c.Segment(f.gt_x_m, f.gt_y_m, it->second[0], it->second[1], cv::Scalar(150, 150, 240), 1);
        c.Marker(it->second[0], it->second[1], color::kBlack, 5, /*cross=*/true);
      }
    }
    c.Dots(x, y, ClassColor(k), 3);
    if ((k == Class::kFp || k == Class::kRecalledFar) && !x.empty()) {
      c.Legend({{"frame", ClassColor(k), true},
                {"to where (x) its template was learnt", cv::Scalar(150, 150, 240)}});
    }
  }
  return img;
}

}  // namespace

namespace {

// 5. Fusion (seed 002 Fig. 9): each sensor's weight and recognition rate per frame from
// fusion.csv, dark frames shaded, laps marked.
cv::Mat FusionWeightsFigure(const RunData& run, const fs::path& csv) {
  std::map<std::string, size_t> col;
  std::vector<std::string> sensors;
  std::vector<double> fx, lap, dark, chi;
  std::vector<std::vector<double>> weight, rate;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c : {"frame", "lap", "lights_on", "chi"}) {
      if (!col.count(c)) throw InputError(fmt::format("{}: line 1: no column '{}' in the header", csv.string(), c));
    }
    const std::string tail = "_weight";
    for (const auto& name : h) {
      if (name.size() > tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0) {
        const std::string sensor = name.substr(0, name.size() - tail.size());
        if (!col.count(sensor + "_r")) {
          throw InputError(fmt::format("{}: line 1: no column '{}_r' in the header", csv.string(), sensor));
        }
        sensors.push_back(sensor);
      }
    }
    if (sensors.empty()) throw InputError(csv.string() + ": line 1: no <sensor>_weight column");
    weight.resize(sensors.size());
    rate.resize(sensors.size());
  };
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto num = [&](const std::string& name) {
      const auto it = col.find(name);
      return Field{csv, line, it->first, v[it->second]}.Number();
    };
    fx.push_back(num("frame"));
    lap.push_back(num("lap"));
    dark.push_back(num("lights_on") == 0 ? 1 : 0);
    chi.push_back(num("chi"));
    for (size_t i = 0; i < sensors.size(); ++i) {
      weight[i].push_back(num(sensors[i] + "_weight"));
      rate[i].push_back(num(sensors[i] + "_r"));
    }
  };
  ReadCsv(csv, on_header, on_row);
  if (fx.empty()) throw InputError(csv.string() + ": line 2: no frames");
  const int w = 1200, h1 = 420, h2 = 300;
  cv::Mat img = Canvas(w, h1 + h2);
  const double x0 = fx.front(), x1 = std::max(fx.back(), fx.front() + 1);
  size_t n_dark = 0;
  for (double d : dark) n_dark += d > 0;
  constexpr int kLeft = 110;
  auto panel = [&](cv::Rect area, const std::string& title, const std::string& y_label,
                   const std::vector<std::vector<double>>& ys, const std::vector<std::string>& labels,
                   bool legend, bool with_chi) {
    Chart c(img, area, {title, area.y > 0 ? "frame" : "", y_label, false, true, kLeft});
    c.SetRange(x0, x1, -0.03, 1.05);
    // Dark frames as a light band behind everything (drawn before the axes' grid).
    const cv::Rect pa = c.plot_area();
    for (size_t i = 0; i < fx.size(); ++i) {
      if (dark[i] == 0) continue;
      size_t j = i;
      while (j + 1 < fx.size() && dark[j + 1] > 0) ++j;
      const int xa = std::max(pa.x, c.ToPx(fx[i], 0).x), xb = std::min(pa.x + pa.width, c.ToPx(fx[j], 0).x + 1);
      if (xb > xa) cv::rectangle(img, cv::Rect(xa, pa.y, xb - xa, pa.height), cv::Scalar(225, 225, 225), cv::FILLED);
      i = j;
    }
    c.DrawAxes();
    for (size_t i = 1; i < fx.size(); ++i) {
      if (lap[i] != lap[i - 1] && std::isfinite(lap[i])) {
        c.VLine(fx[i], color::kGrey, 1);
        c.Label(fx[i], c.y1(), fmt::format("lap {}", int(lap[i])), color::kGrey, /*force=*/true);
      }
    }
    std::vector<Chart::LegendEntry> entries;
    for (size_t i = 0; i < ys.size(); ++i) {
      c.Line(fx, ys[i], PaletteColor(i), 2);
      entries.push_back({labels[i], PaletteColor(i)});
    }
    if (with_chi) {
      c.Steps(fx, chi, color::kBlack, 1);
      entries.push_back({"chi (majority familiar)", color::kBlack});
    }
    if (legend || with_chi) {
      if (n_dark > 0) entries.push_back({"lights off (shaded)", cv::Scalar(200, 200, 200)});
      c.Legend(entries);
    }
  };
  // Legend names of the weight panel carry each sensor's mean weight in the dark (summary.json).
  std::vector<std::string> names = sensors;
  if (run.summary.is_object() && run.summary.contains("fusion")) {
    const json& mw = run.summary["fusion"]["dark"]["mean_weight"];
    for (size_t i = 0; i < sensors.size(); ++i) {
      if (mw.is_object() && mw.contains(sensors[i]) && mw[sensors[i]].is_number()) {
        names[i] += fmt::format(" (dark mean {:.2f})", mw[sensors[i]].get<double>());
      }
    }
  }
  const std::string title = fmt::format("sensor weights w per frame ({} frames, {} in the dark)", fx.size(), n_dark);
  panel({0, 0, w, h1}, title, "weight w", weight, names, true, false);
  panel({0, h1, w, h2}, "recognition rate r per frame (chi = 1 when most sensors have r > 0.5)", "r", rate, sensors,
        false, true);
  return img;
}

// 6. Super template graph (seed 002 Fig. 10/11): the super template each frame learnt or
// recalled, over frames, coloured by what the recall means: a template learnt in the light near
// where the vehicle is (recognised), one learnt in the light elsewhere, one learnt in the dark.
cv::Mat FusionSuperTemplatesFigure(const RunData& run, const fs::path& csv) {
  std::map<std::string, size_t> col;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c : {"frame", "lap", "lights_on", "super_id", "super_learnt"}) {
      if (!col.count(c)) throw InputError(fmt::format("{}: line 1: no column '{}' in the header", csv.string(), c));
    }
  };
  struct Row {
    double frame, lap;
    bool dark, learnt;
    int id;
  };
  std::vector<Row> rows;
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto num = [&](const char* name) {
      const auto it = col.find(name);
      return Field{csv, line, it->first, v[it->second]}.Number();
    };
    rows.push_back({num("frame"), num("lap"), num("lights_on") == 0, num("super_learnt") != 0,
                    static_cast<int>(num("super_id"))});
  };
  ReadCsv(csv, on_header, on_row);
  if (rows.empty()) throw InputError(csv.string() + ": line 2: no frames");
  std::map<int64_t, const Frame*> truth;
  for (const auto& f : run.frames) {
    if (f.has_truth()) truth[f.frame] = &f;
  }
  double tolerance_m = run.tolerance_m;
  if (run.summary.is_object() && run.summary.contains("fusion")) {
    tolerance_m = JsonNumber(run.summary, {"fusion", "tolerance_m"}, tolerance_m);
  }
  // Where and in which light each super template was learnt.
  struct Learnt {
    double x = NAN, y = NAN;
    bool dark = false;
  };
  std::map<int, Learnt> learnt;
  enum Kind { kLearntLit, kLearntDark, kNear, kFar, kDarkTemplate, kKinds };
  std::vector<std::vector<double>> xs(kKinds), ys(kKinds);
  int64_t dark_frames = 0, dark_near = 0;
  for (const Row& r : rows) {
    const auto t = truth.find(static_cast<int64_t>(r.frame));
    const double x = t != truth.end() ? t->second->gt_x_m : NAN, y = t != truth.end() ? t->second->gt_y_m : NAN;
    Kind k;
    if (r.learnt) {
      learnt[r.id] = {x, y, r.dark};
      k = r.dark ? kLearntDark : kLearntLit;
    } else {
      const auto it = learnt.find(r.id);
      if (it == learnt.end()) continue;  // learnt before this run's frames (a loaded map)
      if (it->second.dark) {
        k = kDarkTemplate;
      } else {
        k = std::hypot(x - it->second.x, y - it->second.y) <= tolerance_m ? kNear : kFar;
      }
    }
    if (r.dark) {
      ++dark_frames;
      dark_near += k == kNear;
    }
    xs[k].push_back(r.frame);
    ys[k].push_back(r.id);
  }
  const int w = 1200, h = 560;
  cv::Mat img = Canvas(w, h);
  const json* fusion = run.params.is_object() && run.params.contains("fusion") ? &run.params["fusion"] : nullptr;
  const bool weighted = !(fusion && fusion->is_object() && fusion->contains("dynamic_weights") &&
                          (*fusion)["dynamic_weights"] == false);
  const std::string weighting = weighted ? "weighted" : "unweighted";
  Chart c(img, {0, 0, w, h},
          {fmt::format("super templates, {}: {} learnt; dark frames on a lit template within {:g} m: {} / {}",
                       weighting, learnt.size(), tolerance_m, dark_near, dark_frames),
           "frame", "super template id", false, true, 110});
  double id_max = 1;
  for (const auto& [id, l] : learnt) id_max = std::max(id_max, double(id));
  c.SetRange(rows.front().frame, std::max(rows.back().frame, rows.front().frame + 1), -0.02 * id_max, 1.04 * id_max);
  const cv::Rect pa = c.plot_area();
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].dark) continue;
    size_t j = i;
    while (j + 1 < rows.size() && rows[j + 1].dark) ++j;
    const int xa = std::max(pa.x, c.ToPx(rows[i].frame, 0).x);
    const int xb = std::min(pa.x + pa.width, c.ToPx(rows[j].frame, 0).x + 1);
    if (xb > xa) cv::rectangle(img, cv::Rect(xa, pa.y, xb - xa, pa.height), cv::Scalar(225, 225, 225), cv::FILLED);
    i = j;
  }
  c.DrawAxes();
  for (size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].lap != rows[i - 1].lap && std::isfinite(rows[i].lap)) {
      c.VLine(rows[i].frame, color::kGrey, 1);
      c.Label(rows[i].frame, c.y1(), fmt::format("lap {}", int(rows[i].lap)), color::kGrey, /*force=*/true);
    }
  }
  const cv::Scalar colours[kKinds] = {color::kBlack, color::kPurple, color::kTp, color::kFp, color::kBlue};
  const char* names[kKinds] = {"learnt with the lights on", "learnt in the dark",
                               "recalls a lit template learnt near here", "recalls a lit template learnt elsewhere",
                               "recalls a template learnt in the dark"};
  std::vector<Chart::LegendEntry> entries;
  for (int k = 0; k < kKinds; ++k) {
    c.Dots(xs[k], ys[k], colours[k], k <= kLearntDark ? 2 : 1);
    entries.push_back({fmt::format("{} ({})", names[k], xs[k].size()), colours[k], true});
  }
  if (dark_frames > 0) entries.push_back({"lights off (shaded)", cv::Scalar(200, 200, 200)});
  c.Legend(entries);
  return img;
}

}  // namespace

// profile.csv (run --profile): resident memory, per-frame time and the map's size over frames.
cv::Mat ProfileFigure(const fs::path& csv) {
  std::map<std::string, size_t> col;
  std::vector<double> fx, wall, rss, templates, experiences;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c : {"frame", "wall_ms", "rss_mb", "templates", "experiences"}) {
      if (!col.count(c)) throw InputError(fmt::format("{}: line 1: no column '{}' in the header", csv.string(), c));
    }
  };
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto num = [&](const char* name) { return Field{csv, line, name, v[col.at(name)]}.Number(); };
    fx.push_back(num("frame"));
    wall.push_back(num("wall_ms"));
    rss.push_back(num("rss_mb"));
    templates.push_back(num("templates"));
    experiences.push_back(num("experiences"));
  };
  ReadCsv(csv, on_header, on_row);
  if (fx.empty()) throw InputError(csv.string() + ": line 2: no frames");
  // Per-frame time is noisy: the median and 95th percentile of windows of 1 % of the run.
  const size_t window = std::max<size_t>(1, fx.size() / 100);
  std::vector<double> wx, median, p95;
  for (size_t i = 0; i < fx.size(); i += window) {
    std::vector<double> w(wall.begin() + static_cast<std::ptrdiff_t>(i),
                          wall.begin() + static_cast<std::ptrdiff_t>(std::min(fx.size(), i + window)));
    std::sort(w.begin(), w.end());
    wx.push_back(fx[i + (w.size() - 1) / 2]);
    median.push_back(w[(w.size() - 1) / 2]);
    p95.push_back(w[std::min(w.size() - 1, w.size() * 95 / 100)]);
  }
  const int width = 1200, h = 300;
  cv::Mat img = Canvas(width, 3 * h);
  constexpr int kLeft = 100;
  const double x0 = fx.front(), x1 = std::max(fx.back(), fx.front() + 1);
  auto panel = [&](int row, const std::string& title, const std::string& y_label,
                   const std::vector<std::pair<const std::vector<double>*, const std::vector<double>*>>& curves,
                   const std::vector<Chart::LegendEntry>& legend, bool from_zero) {
    Chart c(img, cv::Rect(0, row * h, width, h), {title, row == 2 ? "frame" : "", y_label, false, true, kLeft});
    std::vector<const std::vector<double>*> xs, ys;
    for (const auto& [x, y] : curves) xs.push_back(x), ys.push_back(y);
    c.FitRange(xs, ys);
    c.SetRange(x0, x1, from_zero ? std::min(0.0, c.y0()) : c.y0(), c.y1());
    c.DrawAxes();
    for (size_t i = 0; i < curves.size(); ++i) c.Line(*curves[i].first, *curves[i].second, legend[i].color, 2);
    c.Legend(legend);
  };
  // Memory from its own minimum, so growth is visible; the others from zero.
  panel(0, "Resident memory", "MB", {{&fx, &rss}}, {{"resident set size", color::kBlue}}, false);
  panel(1, "Wall time per frame (simulation, slam, recording)", "ms", {{&wx, &median}, {&wx, &p95}},
        {{"median", color::kBlue}, {"95th percentile", color::kOrange}}, true);
  panel(2, "Map size", "count", {{&fx, &templates}, {&fx, &experiences}},
        {{"templates", color::kGreen}, {"experiences", color::kPurple}}, true);
  return img;
}

std::vector<fs::path> WriteRunPlots(const RunData& run, const fs::path& out_dir) {
  std::vector<fs::path> out;
  auto write = [&](const cv::Mat& img, const char* name) {
    WritePng(img, out_dir / name);
    out.push_back(out_dir / name);
  };
  write(TrajectoryFigure(run), "trajectory.png");
  write(TemplatesFigure(run), "templates.png");
  if (run.has_truth) {
    write(RecallErrorFigure(run), "recall_error.png");
    write(ClassMapFigure(run), "template_graph.png");
  }
  if (fs::exists(run.folder / "fusion.csv")) {
    write(FusionWeightsFigure(run, run.folder / "fusion.csv"), "fusion_weights.png");
    write(FusionSuperTemplatesFigure(run, run.folder / "fusion.csv"), "fusion_super_templates.png");
  }
  if (fs::exists(run.folder / "profile.csv")) write(ProfileFigure(run.folder / "profile.csv"), "profile.png");
  return out;
}

}  // namespace ratsim::plots

// ---- Sweep figures ----

namespace ratsim::plots {

std::vector<Trial> ReadTrials(const fs::path& trials_csv) {
  std::error_code ec;
  if (!fs::exists(trials_csv, ec)) throw InputError(trials_csv.string() + ": missing");
  std::map<std::string, size_t> col;
  std::vector<Trial> out;
  auto on_header = [&](const std::vector<std::string>& h) {
    for (size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    for (const char* c :
         {"label", "group", "td", "precision", "recall", "mean_error_m", "template_radius_m"}) {
      if (!col.count(c))
        throw InputError(
            fmt::format("{}: line 1: no column '{}' in the header", trials_csv.string(), c));
    }
  };
  auto on_row = [&](const std::vector<std::string>& v, int64_t line) {
    auto num = [&](const char* name) {
      const auto it = col.find(name);
      return Field{trials_csv, line, it->first, v[it->second]}.Number();
    };
    Trial t;
    t.label = v[col["label"]];
    t.group = v[col["group"]];
    t.td = num("td");
    t.precision = num("precision");
    t.recall = num("recall");
    t.mean_error_m = num("mean_error_m");
    t.template_radius_m = num("template_radius_m");
    out.push_back(std::move(t));
  };
  ReadCsv(trials_csv, on_header, on_row);
  if (out.empty()) throw InputError(trials_csv.string() + ": line 2: no trials");
  return out;
}

namespace {

// One curve per group through its trials in order of increasing td, arrows pointing that way.
cv::Mat SweepFigure(const std::vector<Trial>& trials, const std::string& title,
                    const std::string& y_label, double y_scale, double Trial::*y_field) {
  cv::Mat img = Canvas(900, 650);
  std::vector<std::string> groups;
  for (const auto& t : trials) {
    if (std::find(groups.begin(), groups.end(), t.group) == groups.end()) groups.push_back(t.group);
  }
  std::vector<double> xs, ys;
  for (const auto& t : trials) {
    if (std::isfinite(t.recall) && std::isfinite(t.*y_field))
      xs.push_back(100 * t.recall), ys.push_back(y_scale * t.*y_field);
  }
  Chart c(img, {0, 0, 900, 650}, {title, "recall (%)", y_label});
  c.FitRange({&xs}, {&ys}, 0.08);
  if (y_scale == 100)
    c.SetRange(c.x0(), c.x1(), c.y0(), std::min(c.y1(), 100.0 + 0.08 * (c.y1() - c.y0())));
  else
    c.SetRange(c.x0(), c.x1(), std::max(0.0, c.y0()), c.y1());
  c.DrawAxes();
  std::vector<Chart::LegendEntry> legend;
  std::vector<std::tuple<double, double, std::string, cv::Scalar>> labels;
  for (size_t g = 0; g < groups.size(); ++g) {
    std::vector<const Trial*> ts;
    for (const auto& t : trials) {
      if (t.group == groups[g] && std::isfinite(t.recall) && std::isfinite(t.*y_field))
        ts.push_back(&t);
    }
    std::stable_sort(ts.begin(), ts.end(),
                     [](const Trial* a, const Trial* b) { return a->td < b->td; });
    const cv::Scalar col = PaletteColor(g);
    std::vector<double> x, y;
    for (const auto* t : ts) x.push_back(100 * t->recall), y.push_back(y_scale * t->*y_field);
    c.Line(x, y, col, 2);
    cv::Mat roi = img(c.plot_area());
    for (size_t i = 1; i < x.size(); ++i) {
      // An arrow head halfway along each segment: the direction of increasing td.
      const cv::Point a = c.ToPx(x[i - 1], y[i - 1]) - c.plot_area().tl(),
                      b = c.ToPx(x[i], y[i]) - c.plot_area().tl();
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      if (len < 14) continue;
      const cv::Point2d m = 0.5 * (cv::Point2d(a) + cv::Point2d(b)),
                        u = (cv::Point2d(b) - cv::Point2d(a)) / len;
      cv::arrowedLine(roi, cv::Point(m - 5 * u), cv::Point(m + 5 * u), col, 2, cv::LINE_AA, 0, 1.2);
    }
    c.Dots(x, y, col, 4);
    for (const auto* t : ts) {
      const std::string text = std::isfinite(t->td) ? fmt::format("{:g}", t->td) : t->label;
      labels.emplace_back(100 * t->recall, y_scale * t->*y_field, text, col);
    }
    legend.push_back(
        {fmt::format("{} ({} trials)", groups[g].empty() ? "(no group)" : groups[g], ts.size()),
         col});
  }
  c.Legend(legend);
  // Labels last, each only where it overlaps no earlier one: sparse, never a smear.
  for (const auto& [x, y, text, col] : labels) c.Label(x, y, text, col);
  Text(img, "labels: TD; arrows: towards increasing TD", {8, img.rows - 10}, kTickScale,
       color::kGrey);
  return img;
}

}  // namespace

std::vector<fs::path> WriteSweepPlots(const fs::path& trials_csv, const fs::path& out_dir) {
  const auto trials = ReadTrials(trials_csv);
  std::vector<fs::path> out;
  auto write = [&](const cv::Mat& img, const char* name) {
    WritePng(img, out_dir / name);
    out.push_back(out_dir / name);
  };
  write(SweepFigure(trials, "precision-recall over the TD sweep (seed 001 Fig. 7, 11)",
                    "precision (%)", 100, &Trial::precision),
        "sweep_precision_recall.png");
  write(SweepFigure(trials, "mean recall error over recall (seed 000 Fig. 6)",
                    "mean recall error (m)", 1, &Trial::mean_error_m),
        "sweep_error_recall.png");
  write(SweepFigure(trials, "template radius over recall (seed 000 Fig. 7)",
                    "mean template radius (m)", 1, &Trial::template_radius_m),
        "sweep_radius_recall.png");
  return out;
}

}  // namespace ratsim::plots
