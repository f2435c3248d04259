#include "indoor_mesh.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ratsim/geometry/angles.h"

namespace ratsim::worlds::indoor {

std::uint64_t Hash(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ull + (b + 1) * 0xBF58476D1CE4E5B9ull +
                    (c + 7) * 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double HashUnit(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return static_cast<double>(Hash(a, b, c) >> 11) * 0x1.0p-53;
}

double Rng::Unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
double Rng::In(double lo, double hi) { return lo + (hi - lo) * Unit(); }
int Rng::Int(int lo, int hi_inclusive) {
  const auto span = static_cast<std::uint64_t>(hi_inclusive - lo + 1);
  return lo + static_cast<int>(engine_() % span);
}

// --- Atlas -------------------------------------------------------------------------------------
Atlas::Atlas(int tile_px, int cols, int rows)
    : tile_px_(tile_px), cols_(cols), rows_(rows),
      image_(rows * tile_px, cols * tile_px, CV_8UC3, cv::Scalar(128, 128, 128)) {}

int Atlas::Allocate() {
  if (next_ >= cols_ * rows_) throw std::length_error("texture atlas full");
  return next_++;
}

cv::Mat Atlas::Tile(int index) {
  return image_(cv::Rect((index % cols_) * tile_px_, (index / cols_) * tile_px_, tile_px_, tile_px_));
}

std::array<double, 2> Atlas::Uv(int index, double u, double v) const {
  const double inset = 1.0 / tile_px_;
  u = inset + u * (1 - 2 * inset);
  v = inset + v * (1 - 2 * inset);
  return {((index % cols_) + u) / cols_, ((index / cols_) + v) / rows_};
}

// --- Mesh builder ------------------------------------------------------------------------------
namespace {
Vec3 Add(const Vec3& a, const Vec3& b, double s = 1) {
  return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
}
}  // namespace

int MeshBuilder::AddVertex(const Vec3& p, const std::array<double, 2>& uv) {
  vertices_.insert(vertices_.end(), p.begin(), p.end());
  texcoords_.push_back(uv[0]);
  texcoords_.push_back(uv[1]);
  return vertex_count() - 1;
}

void MeshBuilder::AddTriangle(int a, int b, int c) {
  faces_.push_back(a);
  faces_.push_back(b);
  faces_.push_back(c);
}

void MeshBuilder::AddRect(const Vec3& c, const Vec3& right, const Vec3& up, double width,
                          double height, const FaceTex& tex) {
  if (tex.tiles.empty() || width <= 0 || height <= 0) return;
  const bool stretch = tex.tile_w_m <= 0 || tex.tile_h_m <= 0;
  double cell_w = stretch ? width : tex.tile_w_m;
  double cell_h = stretch ? height : tex.tile_h_m;
  int nx = std::max(1, static_cast<int>(std::ceil(width / cell_w - 1e-6)));
  int ny = std::max(1, static_cast<int>(std::ceil(height / cell_h - 1e-6)));
  int sub_x = 1, sub_y = 1;  // extra cuts of a stretched face, for lighting
  if (stretch && tex.max_cell_m > 0) {
    sub_x = std::max(1, static_cast<int>(std::ceil(width / tex.max_cell_m)));
    sub_y = std::max(1, static_cast<int>(std::ceil(height / tex.max_cell_m)));
  }
  const Vec3 origin = Add(Add(c, right, -width / 2), up, -height / 2);  // bottom-left
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double x0 = ix * cell_w, x1 = std::min(width, (ix + 1) * cell_w);
      const double y0 = iy * cell_h, y1 = std::min(height, (iy + 1) * cell_h);
      const int tile = tex.tiles[tex.tiles.size() == 1
                                     ? 0
                                     : Hash(tex.variant_seed, static_cast<std::uint64_t>(ix),
                                            static_cast<std::uint64_t>(iy)) %
                                           tex.tiles.size()];
      for (int sy = 0; sy < sub_y; ++sy) {
        for (int sx = 0; sx < sub_x; ++sx) {
          const double a0 = x0 + (x1 - x0) * sx / sub_x, a1 = x0 + (x1 - x0) * (sx + 1) / sub_x;
          const double b0 = y0 + (y1 - y0) * sy / sub_y, b1 = y0 + (y1 - y0) * (sy + 1) / sub_y;
          // Tile fractions: u across, v from the tile's top (the cell's top edge is b = cell top).
          auto uv = [&](double a, double b) {
            const double fu = (a - x0) / cell_w;
            const double fv = 1.0 - (b - y0) / cell_h;
            return atlas_->Uv(tile, fu, fv);
          };
          auto at = [&](double a, double b) { return Add(Add(origin, right, a), up, b); };
          const int v0 = AddVertex(at(a0, b0), uv(a0, b0));
          const int v1 = AddVertex(at(a1, b0), uv(a1, b0));
          const int v2 = AddVertex(at(a1, b1), uv(a1, b1));
          const int v3 = AddVertex(at(a0, b1), uv(a0, b1));
          AddTriangle(v0, v1, v2);
          AddTriangle(v0, v2, v3);
        }
      }
    }
  }
}

void MeshBuilder::AddBox(const Vec3& c, const Vec3& h, double yaw,
                         const std::array<FaceTex, 6>& faces) {
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const Vec3 ex = {cy, sy, 0}, ey = {-sy, cy, 0}, ez = {0, 0, 1};
  const Vec3 nex = {-cy, -sy, 0}, ney = {sy, -cy, 0}, nez = {0, 0, -1};
  // Vertical faces: right = (-n) x z.
  AddRect(Add(c, ex, h[0]), ey, ez, 2 * h[1], 2 * h[2], faces[kPosX]);
  AddRect(Add(c, ex, -h[0]), ney, ez, 2 * h[1], 2 * h[2], faces[kNegX]);
  AddRect(Add(c, ey, h[1]), nex, ez, 2 * h[0], 2 * h[2], faces[kPosY]);
  AddRect(Add(c, ey, -h[1]), ex, ez, 2 * h[0], 2 * h[2], faces[kNegY]);
  AddRect(Add(c, ez, h[2]), ex, ey, 2 * h[0], 2 * h[1], faces[kTop]);
  AddRect(Add(c, ez, -h[2]), ex, ney, 2 * h[0], 2 * h[1], faces[kBottom]);
  (void)nez;
}

void MeshBuilder::AddBox(const Vec3& c, const Vec3& h, double yaw, const FaceTex& sides,
                         const FaceTex& top) {
  AddBox(c, h, yaw, {sides, sides, sides, sides, top, FaceTex{}});
}

void MeshBuilder::AddPrism(const Vec3& base, double radius, double height, int sides, int tile) {
  const Vec3 top = Add(base, {0, 0, 1}, height);
  const int ct = AddVertex(top, atlas_->Uv(tile, 0.5, 0.05));
  std::vector<int> ring_b, ring_t;
  for (int i = 0; i <= sides; ++i) {
    const double a = 2 * geometry::kPi * i / sides;
    const Vec3 d = {radius * std::cos(a), radius * std::sin(a), 0};
    const double u = static_cast<double>(i) / sides;
    ring_b.push_back(AddVertex(Add(base, d), atlas_->Uv(tile, u, 1)));
    ring_t.push_back(AddVertex(Add(top, d), atlas_->Uv(tile, u, 0)));
  }
  for (int i = 0; i < sides; ++i) {
    AddTriangle(ring_b[i], ring_b[i + 1], ring_t[i + 1]);
    AddTriangle(ring_b[i], ring_t[i + 1], ring_t[i]);
    AddTriangle(ct, ring_t[i], ring_t[i + 1]);
  }
  // Closed at the bottom too (MuJoCo computes a volume for every mesh).
  const int cb = AddVertex(base, atlas_->Uv(tile, 0.5, 0.95));
  for (int i = 0; i < sides; ++i) AddTriangle(cb, ring_b[i + 1], ring_b[i]);
}

void MeshBuilder::AddBicone(const Vec3& centre, double radius, double up, double down, int sides,
                            int tile, std::uint64_t shape_seed) {
  const int top = AddVertex(Add(centre, {0, 0, 1}, up), atlas_->Uv(tile, 0.5, 0.0));
  const int bottom = AddVertex(Add(centre, {0, 0, 1}, -down), atlas_->Uv(tile, 0.5, 1.0));
  std::vector<int> ring;
  for (int i = 0; i <= sides; ++i) {
    const int k = i % sides;
    const double a = 2 * geometry::kPi * k / sides;
    const double r = radius * (0.85 + 0.3 * HashUnit(shape_seed, static_cast<std::uint64_t>(k)));
    const double dz = (HashUnit(shape_seed, static_cast<std::uint64_t>(k), 1) - 0.5) * 0.3 * radius;
    ring.push_back(AddVertex(Add(centre, {r * std::cos(a), r * std::sin(a), dz}),
                             atlas_->Uv(tile, static_cast<double>(i) / sides, 0.5)));
  }
  for (int i = 0; i < sides; ++i) {
    AddTriangle(top, ring[i], ring[i + 1]);
    AddTriangle(bottom, ring[i + 1], ring[i]);
  }
}

std::string MeshBuilder::MeshElement(const std::string& name) const {
  std::string s;
  s.reserve(vertices_.size() * 9 + texcoords_.size() * 8 + faces_.size() * 6 + 128);
  s += "<mesh name=\"" + name + "\" vertex=\"";
  char buf[32];
  for (size_t i = 0; i < vertices_.size(); ++i) {
    std::snprintf(buf, sizeof buf, i ? " %.4f" : "%.4f", vertices_[i]);
    s += buf;
  }
  s += "\" texcoord=\"";
  for (size_t i = 0; i < texcoords_.size(); ++i) {
    std::snprintf(buf, sizeof buf, i ? " %.5f" : "%.5f", texcoords_[i]);
    s += buf;
  }
  s += "\" face=\"";
  for (size_t i = 0; i < faces_.size(); ++i) {
    std::snprintf(buf, sizeof buf, i ? " %d" : "%d", faces_[i]);
    s += buf;
  }
  s += "\"/>\n";
  return s;
}

// --- Formatting --------------------------------------------------------------------------------
std::string Fmt3(const Vec3& v, int decimals) {
  return FixedDecimals(v[0], decimals) + " " + FixedDecimals(v[1], decimals) + " " +
         FixedDecimals(v[2], decimals);
}
std::string FmtRgba(double r, double g, double b, double a) {
  return FixedDecimals(r, 3) + " " + FixedDecimals(g, 3) + " " + FixedDecimals(b, 3) + " " +
         FixedDecimals(a, 3);
}

std::string WriteTexturePng(const std::filesystem::path& dir, const std::string& file,
                            const cv::Mat& bgr) {
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = std::filesystem::absolute(dir / file);
  if (!cv::imwrite(path.string(), bgr, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw std::runtime_error("cannot write texture " + path.string());
  return path.string();
}

// --- Painters ----------------------------------------------------------------------------------
namespace {
cv::Scalar Grey(double g) { return cv::Scalar(g, g, g); }
cv::Scalar Tone(const cv::Scalar& c, double d) { return cv::Scalar(c[0] + d, c[1] + d, c[2] + d); }
int Px(double f, int n) { return static_cast<int>(std::lround(f * n)); }
void Rect(cv::Mat& roi, double x0, double y0, double x1, double y1, const cv::Scalar& c,
          int thickness = cv::FILLED) {
  cv::rectangle(roi, cv::Point(Px(x0, roi.cols), Px(y0, roi.rows)),
                cv::Point(Px(x1, roi.cols) - 1, Px(y1, roi.rows) - 1), c, thickness, cv::LINE_8);
}
}  // namespace

cv::Mat SmoothNoise(int width, int height, int cells, Rng& rng) {
  cv::Mat small(cells + 1, cells + 1, CV_32F);
  for (int r = 0; r < small.rows; ++r)
    for (int c = 0; c < small.cols; ++c) small.at<float>(r, c) = static_cast<float>(rng.In(-1, 1));
  cv::Mat big;
  cv::resize(small, big, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  return big;
}

void PaintPlaster(cv::Mat roi, const cv::Scalar& base, double amplitude, Rng& rng) {
  roi.setTo(base);
  cv::Mat n = SmoothNoise(roi.cols, roi.rows, 6, rng);
  cv::Mat n3;
  cv::Mat ch[] = {n, n, n};
  cv::merge(ch, 3, n3);
  cv::Mat f;
  roi.convertTo(f, CV_32FC3);
  f += n3 * amplitude;
  f.convertTo(roi, CV_8UC3);
  PaintSpeckle(roi, amplitude * 0.6, 0.08, rng);
}

void PaintSpeckle(cv::Mat roi, double amplitude, double density, Rng& rng) {
  const int count = static_cast<int>(roi.rows * roi.cols * density);
  for (int i = 0; i < count; ++i) {
    const int r = rng.Int(0, roi.rows - 1), c = rng.Int(0, roi.cols - 1);
    const double d = rng.In(-amplitude, amplitude);
    cv::Vec3b& p = roi.at<cv::Vec3b>(r, c);
    for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<uchar>(p[k] + d);
  }
}

void PaintPoster(cv::Mat roi, double g, Rng& rng) {
  // Paper with a tinted background at grey level g, a picture block, a title and text bars.
  const cv::Scalar tint(g * rng.In(0.85, 1.1), g * rng.In(0.85, 1.1), g * rng.In(0.85, 1.1));
  roi.setTo(tint);
  const double contrast = g > 128 ? -1 : 1;
  const cv::Scalar ink = Tone(tint, contrast * rng.In(70, 120));
  Rect(roi, 0.08, 0.06, 0.92, 0.16, ink);  // title band
  const int layout = rng.Int(0, 2);
  if (layout == 0) {  // big picture with circles
    Rect(roi, 0.1, 0.22, 0.9, 0.6, Tone(tint, contrast * 40));
    for (int i = 0; i < 4; ++i)
      cv::circle(roi, cv::Point(Px(rng.In(0.2, 0.8), roi.cols), Px(rng.In(0.3, 0.52), roi.rows)),
                 Px(rng.In(0.04, 0.12), roi.cols), Tone(tint, contrast * rng.In(60, 130)), cv::FILLED);
  } else if (layout == 1) {  // bar chart
    for (int i = 0; i < 6; ++i) {
      const double h = rng.In(0.1, 0.38);
      Rect(roi, 0.12 + i * 0.13, 0.6 - h, 0.21 + i * 0.13, 0.6, Tone(tint, contrast * rng.In(50, 130)));
    }
  } else {  // two pictures side by side
    Rect(roi, 0.08, 0.22, 0.48, 0.58, Tone(tint, contrast * rng.In(50, 120)));
    Rect(roi, 0.52, 0.22, 0.92, 0.58, Tone(tint, contrast * rng.In(20, 70)));
  }
  for (int line = 0; line < 9; ++line) {
    const double y = 0.64 + line * 0.035;
    double x = 0.08;
    while (x < 0.9) {
      const double w = rng.In(0.03, 0.12);
      Rect(roi, x, y, std::min(0.92, x + w), y + 0.018, Tone(tint, contrast * 80));
      x += w + 0.02;
    }
  }
  cv::rectangle(roi, cv::Point(0, 0), cv::Point(roi.cols - 1, roi.rows - 1), Grey(235), 2);
}

void PaintBookshelf(cv::Mat roi, int shelves, Rng& rng) {
  const cv::Scalar frame(60, 80, 110);
  roi.setTo(frame);
  const double margin = 0.04, board = 0.025;
  const double row_h = (1.0 - 2 * margin) / shelves;
  for (int s = 0; s < shelves; ++s) {
    const double y0 = margin + s * row_h, y1 = y0 + row_h - board;
    Rect(roi, margin, y0, 1 - margin, y1, Grey(25));  // shadowed back
    double x = margin;
    while (x < 1 - margin - 0.02) {
      const double w = rng.In(0.015, 0.05);
      if (rng.Chance(0.08)) { x += w * 2; continue; }  // gap
      const double h = rng.In(0.6, 0.95) * (y1 - y0);
      const double grey = rng.In(30, 230);
      const cv::Scalar c(grey * rng.In(0.6, 1.2), grey * rng.In(0.6, 1.2), grey * rng.In(0.6, 1.2));
      Rect(roi, x, y1 - h, std::min(1 - margin, x + w), y1, c);
      if (rng.Chance(0.5)) Rect(roi, x, y1 - h * 0.7, std::min(1 - margin, x + w), y1 - h * 0.65, Tone(c, 60));
      x += w + 0.002;
    }
  }
}

void PaintDoor(cv::Mat roi, const cv::Scalar& wood, bool window, Rng& rng) {
  PaintWood(roi, wood, rng);
  cv::rectangle(roi, cv::Point(0, 0), cv::Point(roi.cols - 1, roi.rows - 1), Grey(200), Px(0.05, roi.cols));
  if (window) Rect(roi, 0.3, 0.12, 0.7, 0.45, Grey(40));
  Rect(roi, 0.78, 0.5, 0.88, 0.54, Grey(210));  // handle
  Rect(roi, 0.35, 0.05, 0.65, 0.09, Grey(235)); // number plate
  cv::putText(roi, std::to_string(rng.Int(100, 399)), cv::Point(Px(0.38, roi.cols), Px(0.088, roi.rows)),
              cv::FONT_HERSHEY_SIMPLEX, roi.cols / 400.0, Grey(20), 1, cv::LINE_8);
}

void PaintWhiteboard(cv::Mat roi, Rng& rng) {
  roi.setTo(Grey(232));
  cv::rectangle(roi, cv::Point(0, 0), cv::Point(roi.cols - 1, roi.rows - 1), Grey(150), Px(0.03, roi.cols));
  for (int i = 0; i < 14; ++i) {
    std::vector<cv::Point> pts;
    double x = rng.In(0.1, 0.7), y = rng.In(0.15, 0.85);
    for (int k = 0; k < 8; ++k) {
      pts.emplace_back(Px(x, roi.cols), Px(y, roi.rows));
      x += rng.In(0.0, 0.05);
      y += rng.In(-0.03, 0.03);
    }
    const cv::Scalar pen = rng.Chance(0.5) ? cv::Scalar(140, 40, 30) : cv::Scalar(30, 30, 30);
    cv::polylines(roi, pts, false, pen, 2, cv::LINE_8);
  }
}

void PaintPinboard(cv::Mat roi, Rng& rng) {
  roi.setTo(cv::Scalar(70, 110, 150));
  PaintSpeckle(roi, 25, 0.2, rng);
  for (int i = 0; i < 12; ++i) {
    const double x = rng.In(0.03, 0.75), y = rng.In(0.03, 0.75);
    const double g = rng.In(150, 250);
    Rect(roi, x, y, x + rng.In(0.1, 0.22), y + rng.In(0.12, 0.25), Grey(g));
  }
  cv::rectangle(roi, cv::Point(0, 0), cv::Point(roi.cols - 1, roi.rows - 1), Grey(90), Px(0.03, roi.cols));
}

void PaintDrawers(cv::Mat roi, const cv::Scalar& base, int rows, int cols, Rng& rng) {
  PaintPlaster(roi, base, 5, rng);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x0 = static_cast<double>(c) / cols, y0 = static_cast<double>(r) / rows;
      const double x1 = x0 + 1.0 / cols, y1 = y0 + 1.0 / rows;
      Rect(roi, x0 + 0.01, y0 + 0.01, x1 - 0.01, y1 - 0.01, Tone(base, -45), 2);
      Rect(roi, x0 + 0.35 / cols, y0 + 0.15 / rows, x0 + 0.65 / cols, y0 + 0.25 / rows, Tone(base, -70));
    }
  }
}

void PaintWood(cv::Mat roi, const cv::Scalar& base, Rng& rng) {
  roi.setTo(base);
  cv::Mat n = SmoothNoise(4, roi.rows, 3, rng);
  for (int r = 0; r < roi.rows; ++r) {
    for (int c = 0; c < roi.cols; ++c) {
      const double grain = 10 * std::sin(r * 0.35 + 4 * n.at<float>(r, (c * 4) / roi.cols) + c * 0.01);
      cv::Vec3b& p = roi.at<cv::Vec3b>(r, c);
      for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<uchar>(p[k] + grain);
    }
  }
}

void PaintFabric(cv::Mat roi, const cv::Scalar& base, Rng& rng) {
  roi.setTo(base);
  PaintSpeckle(roi, 18, 0.5, rng);
}

void PaintScreen(cv::Mat roi, Rng& rng) {
  roi.setTo(Grey(30));
  Rect(roi, 0.05, 0.07, 0.95, 0.9, cv::Scalar(60, 45, 35));
  for (int i = 0; i < 3; ++i) {
    const double x = rng.In(0.08, 0.5), y = rng.In(0.1, 0.55);
    Rect(roi, x, y, x + rng.In(0.2, 0.4), y + rng.In(0.15, 0.3), Grey(rng.In(90, 200)));
  }
}

void PaintCeilingTiles(cv::Mat roi, int n, Rng& rng) {
  PaintPlaster(roi, Grey(215), 4, rng);
  PaintSpeckle(roi, 30, 0.15, rng);
  for (int i = 0; i <= n; ++i) {
    const int p = Px(static_cast<double>(i) / n, roi.cols);
    cv::line(roi, cv::Point(p, 0), cv::Point(p, roi.rows - 1), Grey(165), 3);
    cv::line(roi, cv::Point(0, p), cv::Point(roi.cols - 1, p), Grey(165), 3);
  }
}

void PaintWindowBlinds(cv::Mat roi, Rng& rng) {
  roi.setTo(Grey(235));
  const int slats = 24;
  for (int i = 0; i < slats; ++i) {
    const int y = Px((i + 0.85) / slats, roi.rows);
    cv::line(roi, cv::Point(0, y), cv::Point(roi.cols - 1, y), Grey(175 + rng.In(-10, 10)), 2);
  }
  cv::rectangle(roi, cv::Point(0, 0), cv::Point(roi.cols - 1, roi.rows - 1), Grey(120), Px(0.04, roi.cols));
  cv::line(roi, cv::Point(roi.cols / 2, 0), cv::Point(roi.cols / 2, roi.rows - 1), Grey(120), Px(0.03, roi.cols));
}

cv::Mat PaintVinylFloor(double w_m, double h_m, double px_per_m, double tile_m,
                        const cv::Scalar& base, Rng& rng) {
  const int W = static_cast<int>(std::lround(w_m * px_per_m));
  const int H = static_cast<int>(std::lround(h_m * px_per_m));
  cv::Mat img(H, W, CV_8UC3, base);
  const int tiles_x = static_cast<int>(std::ceil(w_m / tile_m)), tiles_y = static_cast<int>(std::ceil(h_m / tile_m));
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const double d = rng.In(-22, 22);
      const cv::Point p0(static_cast<int>(tx * tile_m * px_per_m), static_cast<int>(ty * tile_m * px_per_m));
      const cv::Point p1(static_cast<int>((tx + 1) * tile_m * px_per_m) - 1,
                         static_cast<int>((ty + 1) * tile_m * px_per_m) - 1);
      cv::rectangle(img, p0, p1, Tone(base, d), cv::FILLED);
      cv::rectangle(img, p0, p1, Tone(base, -35), 1);
    }
  }
  PaintSpeckle(img, 30, 0.12, rng);
  for (int i = 0; i < static_cast<int>(w_m * h_m / 3); ++i) {  // scuffs and marks
    const cv::Point c(rng.Int(0, W - 1), rng.Int(0, H - 1));
    cv::ellipse(img, c, cv::Size(rng.Int(3, 18), rng.Int(1, 5)), rng.In(0, 180), 0, 360,
                Tone(base, rng.In(-50, -20)), cv::FILLED);
  }
  return img;
}

}  // namespace ratsim::worlds::indoor
