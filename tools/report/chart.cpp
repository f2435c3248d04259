#include "report/chart.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ratsim::plots {

void Text(cv::Mat& img, const std::string& s, cv::Point org, double scale, const cv::Scalar& c,
          Align align, int thickness) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, thickness, &base);
  if (align == Align::kCenter) org.x -= sz.width / 2;
  if (align == Align::kRight) org.x -= sz.width;
  cv::putText(img, s, org, kFont, scale, c, thickness, cv::LINE_AA);
}

cv::Size TextSize(const std::string& s, double scale, int thickness) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &base);
}

namespace {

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

void CanvasTitle(cv::Mat& canvas, const std::string& text, int y_px) {
  Text(canvas, text, {canvas.cols / 2, y_px}, 0.65, color::kBlack, Align::kCenter);
}

}  // namespace ratsim::plots
