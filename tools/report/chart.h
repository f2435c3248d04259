// The figures' drawing kit: colours, round ticks, a chart in a rectangle of a canvas (axes,
// curves, labels that avoid each other, a legend) and text. OpenCV only; PNG files are written by
// common/png_file.h.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace ratsim::plots {

// Colours (BGR) shared by every figure.
namespace color {
const cv::Scalar kBlack(0, 0, 0), kGrey(150, 150, 150), kLightGrey(215, 215, 215);
const cv::Scalar kBlue(180, 119, 31), kOrange(14, 127, 255), kGreen(44, 160, 44);
const cv::Scalar kRed(40, 39, 214), kPurple(189, 103, 148), kBrown(75, 86, 140);
// Frame classes: TP green, FP red, TN blue, FN orange, skipped grey.
const cv::Scalar kTp = kGreen, kFp = kRed, kTn = kBlue, kFn = kOrange, kSkipped = kLightGrey;
}  // namespace color
// The i-th colour of a fixed palette (cycles), for one curve per group.
cv::Scalar PaletteColor(size_t i);

// Round tick positions covering [lo, hi]: steps of 1, 2 or 5 x 10^k, about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);
// A tick label with no more decimals than the step needs ("0.25", "1000", "-3").
std::string TickLabel(double v, double step);

// A chart drawn into a rectangle of a canvas: axes with round ticks and a light grid, axis
// labels, a title, curves and a legend. Data is clipped to the plot area.
class Chart {
 public:
  struct Options {
    std::string title, x_label, y_label;
    bool equal_aspect = false;  // one metre is as long on x as on y (maps)
    bool grid = true;
    int left_px = 0;      // room left of the plot; 0: enough for ticks and the y label
    bool y_ticks = true;  // false: no y ticks or tick labels (strips of rows)
  };
  Chart(cv::Mat& canvas, cv::Rect area, Options options);

  // Data ranges; a degenerate range is widened. With equal_aspect the shorter one grows.
  void SetRange(double x0, double x1, double y0, double y1);
  // The range covering every finite point of the sets (plus a margin of `pad` of the span).
  void FitRange(const std::vector<const std::vector<double>*>& xs,
                const std::vector<const std::vector<double>*>& ys, double pad = 0.03);
  double x0() const { return x0_; }
  double x1() const { return x1_; }
  double y0() const { return y0_; }
  double y1() const { return y1_; }
  // The plot area (inside the axes) in canvas pixels.
  cv::Rect plot_area() const { return plot_; }
  // Canvas pixel of a data point (not clipped).
  cv::Point ToPx(double x, double y) const;

  // Frame, grid, ticks, labels and title. Call after the range is set, before the data.
  void DrawAxes();
  // A polyline through the finite points; NaN breaks it.
  void Line(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& c,
            int thickness_px = 2);
  // A step line: y holds from each x to the next.
  void Steps(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& c,
             int thickness_px = 2);
  void Dots(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& c,
            int radius_px = 2);
  void Segment(double xa, double ya, double xb, double yb, const cv::Scalar& c,
               int thickness_px = 1);
  void Marker(double x, double y, const cv::Scalar& c, int size_px = 6, bool cross = false);
  // A horizontal reference line across the plot, labelled at its right end.
  void HLine(double y, const cv::Scalar& c, const std::string& label, int thickness_px = 1);
  void VLine(double x, const cv::Scalar& c, int thickness_px = 1);
  // A text next to a data point where it overlaps no earlier label and no drawn curve (with
  // `force`, curves may be covered); returns whether it was drawn.
  bool Label(double x, double y, const std::string& text, const cv::Scalar& c, bool force = false);

  struct LegendEntry {
    std::string name;
    cv::Scalar color;
    bool dot = false;  // a dot swatch instead of a line
  };
  // In the plot corner with the fewest drawn points under it.
  void Legend(const std::vector<LegendEntry>& entries);

 private:
  cv::Mat& canvas_;
  cv::Rect area_, plot_;
  Options o_;
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
  std::vector<cv::Point> drawn_;  // sample of drawn pixels, for legend placement
  std::vector<cv::Rect> labels_;  // placed labels, for Label()'s overlap test
  void Remember(cv::Point p);
};

// A white canvas.
cv::Mat Canvas(int width_px, int height_px);
// Text centred at the top of the canvas.
void CanvasTitle(cv::Mat& canvas, const std::string& text, int y_px = 24);

// Text in the figures' one font (OpenCV's Hershey simplex) at three sizes.
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.42, kLabelScale = 0.5, kTitleScale = 0.55;
enum class Align { kLeft, kCenter, kRight };
// Text with its baseline at org.y, aligned horizontally on org.x.
void Text(cv::Mat& img, const std::string& s, cv::Point org, double scale, const cv::Scalar& c,
          Align align = Align::kLeft, int thickness = 1);
cv::Size TextSize(const std::string& s, double scale, int thickness = 1);

}  // namespace ratsim::plots
