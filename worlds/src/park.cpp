// park (Milford et al. 2011's setting): ~90 x 60 m of gently rolling grass (129^2 heightfield) with
// gravel paths, flower beds, a pond and a playground painted into one non-repeating ground texture;
// groves of low-poly trees of varied crown brightness and scrub merged into one mesh; lamps,
// benches, a monument and a pavilion in another; buildings with window facades around the
// edges (one mesh per facade style); a radio mast with site "base_station".
// For the renderer's frustum culling everything drawn comes in pieces with the same triangles:
// each mesh in 4 x 4 tiles, the streets in 5 x 5 planes, the terrain in 4 strips (drawn only;
// physics and rays keep the whole height field).
// Variant "aliased" (docs/aliased_park.md) keeps the terrain, the loop, the lamps, benches and mast,
// and replaces the rest by repetition: a tiled grass texture, identical trees on a grid and along
// the loop, identical buildings.
// The flight loop (~100 m around the middle, 3 m above the path) does not depend on the seed:
// terrain near it follows a fixed profile and nothing tall stands within reach of it.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "catalog_entry.h"
#include "outdoor_assets.h"
#include "outdoor_scenery.h"
#include "ratsim/geometry/angles.h"

namespace ratsim::worlds {
namespace {

using namespace outdoor;
using sim::Uniform01;
using sim::UniformIn;

constexpr double kHalfX = 45, kHalfY = 30;  // heightfield half extents
constexpr int kGrid = 129;
constexpr double kMaxHeight = 6;           // heightfield elevation scale
constexpr double kFlightAltitude = 3;      // above the loop path
constexpr int kTexW = 2048, kTexH = 1366;  // ground texture over the heightfield
// The terrain is drawn as strips along x, each a height field of its columns of the grid with its
// columns of the ground texture plus kStripBorderPx of each neighbour (so filtering at the seams
// sees what it saw in the whole texture, and mip levels up to log2(kStripBorderPx) hold the same
// texels); the whole terrain stays for physics and rays, undrawn.
constexpr int kTerrainStrips = 4;
constexpr int kStripPx = kTexW / kTerrainStrips, kStripBorderPx = 256;
static_assert(kTexW % kTerrainStrips == 0 && (kGrid - 1) % kTerrainStrips == 0 &&
                  kStripPx % kStripBorderPx == 0,
              "terrain strips must split the grid and the ground texture on mip-aligned columns");
constexpr int kTiles = 4;                  // scenery meshes: kTiles x kTiles tiles each
constexpr double kPavementRepeat = 0.25;   // texrepeat of the streets' pavement
constexpr double kBuiltX = 75, kBuiltY = 60;  // half extents of the ring of buildings

std::uint64_t MixSeed(std::uint64_t s, std::uint64_t k) { return sim::MixSeed(s, k); }

// The loop: a closed, irregular curve around the park's middle, scaled to ~100 m.
std::vector<sim::Waypoint> LoopXY() {
  // Few corners, rounded with 5 m arcs: RoutePlan keeps offsets constant on intervals between
  // curvature jumps shorter than half its correlation length, so a finely sampled curve would
  // get no lap-to-lap variation at all.
  std::vector<sim::Waypoint> w;
  const int n = 10;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * geometry::kPi * i / n;
    const double x = 19.95 * std::cos(t) + 2.85 * std::cos(2 * t + 0.7) - 2;
    const double y = 11.4 * std::sin(t) + 2.0 * std::sin(3 * t + 0.3) + 1;
    w.push_back({x, y, 0});
  }
  return w;
}

// Fixed (seed-independent) ground profile near the loop.
double PathProfile(double x, double y) { return 0.8 + 0.35 * std::sin(x / 9) * std::cos(y / 7); }

double DistToLoop(double x, double y) {
  static const std::vector<sim::Waypoint> loop = LoopXY();
  double best = 1e9;
  for (size_t i = 0; i < loop.size(); ++i) {
    const auto& a = loop[i];
    const auto& b = loop[(i + 1) % loop.size()];
    const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
    double t = ((x - a.x_m) * dx + (y - a.y_m) * dy) / (dx * dx + dy * dy);
    t = std::clamp(t, 0.0, 1.0);
    best = std::min(best, std::hypot(x - a.x_m - t * dx, y - a.y_m - t * dy));
  }
  return best;
}

double Smooth01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Terrain height (m above the surrounding streets) at (x, y).
double TerrainHeight(std::uint64_t seed, double x, double y) {
  const double hills = 0.3 + 3.2 * Fbm(MixSeed(seed, 11), x / 28 + 50, y / 28 + 50, 3) *
                                 Smooth01((std::hypot(x + 10, y - 5) - 5) / 25 + 0.6);
  const double near = Smooth01((DistToLoop(x, y) - 3) / 7);  // 0 on the path, 1 beyond 10 m
  const double h = PathProfile(x, y) * (1 - near) + hills * near;
  // Down to street level at the edges.
  const double edge = std::min(kHalfX - std::abs(x), kHalfY - std::abs(y));
  return std::max(0.0, h * Smooth01(edge / 6));
}

struct Placed {
  double x, y, r;
};

bool Clear(const std::vector<Placed>& v, double x, double y, double r) {
  for (const Placed& p : v) {
    if (std::hypot(p.x - x, p.y - y) < p.r + r) return false;
  }
  return true;
}

struct Layout {
  std::vector<std::vector<cv::Point2d>> paths;  // ground-texture paths (m)
  std::vector<Placed> trees;                    // trunks / crowns (for shade and spacing)
  std::vector<TreeShape> shapes;
  std::vector<Placed> bushes;
  std::vector<Placed> beds;
  Placed pond{0, 0, 0};
  Placed sand{0, 0, 0};
  cv::Point2d mast{38.5, -24.5};
};

Layout MakeLayout(std::uint64_t seed) {
  Layout L;
  std::mt19937_64 rng(MixSeed(seed, 1));
  // The loop path, then spokes to the edges with a seeded wobble.
  {
    std::vector<cv::Point2d> loop;
    for (const auto& w : LoopXY()) loop.push_back({w.x_m, w.y_m});
    loop.push_back(loop.front());
    L.paths.push_back(loop);
  }
  const cv::Point2d ends[5] = {{-kHalfX, UniformIn(rng, -15, 15)},
                               {kHalfX, UniformIn(rng, -15, 15)},
                               {UniformIn(rng, -30, 30), -kHalfY},
                               {UniformIn(rng, -30, 30), kHalfY},
                               {-kHalfX, -kHalfY}};
  for (const cv::Point2d& e : ends) {
    std::vector<cv::Point2d> p;
    const cv::Point2d s{-2 + 0.55 * e.x, 1 + 0.4 * e.y};
    const double wob = UniformIn(rng, -4, 4);
    for (int i = 0; i <= 12; ++i) {
      const double t = i / 12.0;
      const double off = wob * std::sin(geometry::kPi * t);
      const cv::Point2d d = e - s;
      const cv::Point2d nrm{-d.y / cv::norm(d), d.x / cv::norm(d)};
      p.push_back(s + t * d + off * nrm);
    }
    L.paths.push_back(p);
  }
  auto on_path = [&](double x, double y, double margin) {
    for (const auto& p : L.paths) {
      for (size_t i = 0; i + 1 < p.size(); ++i) {
        const cv::Point2d a = p[i], d = p[i + 1] - p[i];
        double t = ((x - a.x) * d.x + (y - a.y) * d.y) / d.dot(d);
        t = std::clamp(t, 0.0, 1.0);
        if (std::hypot(x - a.x - t * d.x, y - a.y - t * d.y) < margin) return true;
      }
    }
    return false;
  };
  // Pond and playground away from the loop.
  for (int k = 0; k < 200; ++k) {
    const double x = UniformIn(rng, -38, 38), y = UniformIn(rng, -24, 24);
    if (DistToLoop(x, y) > 9 && !on_path(x, y, 7)) {
      L.pond = {x, y, UniformIn(rng, 4, 6)};
      break;
    }
  }
  for (int k = 0; k < 200; ++k) {
    const double x = UniformIn(rng, -38, 38), y = UniformIn(rng, -24, 24);
    if (DistToLoop(x, y) > 7 && !on_path(x, y, 5) && std::hypot(x - L.pond.x, y - L.pond.y) > 14) {
      L.sand = {x, y, UniformIn(rng, 3, 4.5)};
      break;
    }
  }
  std::vector<Placed> used = {L.pond, L.sand, {L.mast.x, L.mast.y, 3}};
  // Flower beds near the paths (ground texture only).
  for (int k = 0; k < 400 && L.beds.size() < 9; ++k) {
    const double x = UniformIn(rng, -40, 40), y = UniformIn(rng, -26, 26);
    const double r = UniformIn(rng, 1.2, 2.5);
    if (on_path(x, y, r + 0.8) || !on_path(x, y, r + 4) || !Clear(used, x, y, r)) continue;
    L.beds.push_back({x, y, r});
    used.push_back({x, y, r});
  }
  // Groves: cluster centres, trees around them; singles elsewhere.
  std::vector<cv::Point2d> groves;
  for (int k = 0; k < 9; ++k) groves.push_back({UniformIn(rng, -42, 42), UniformIn(rng, -27, 27)});
  for (int k = 0; k < 3000 && L.trees.size() < 130; ++k) {
    double x, y;
    if (Uniform01(rng) < 0.7) {
      const cv::Point2d g = groves[static_cast<size_t>(Uniform01(rng) * groves.size())];
      x = g.x + UniformIn(rng, -9, 9);
      y = g.y + UniformIn(rng, -9, 9);
    } else {
      x = UniformIn(rng, -43, 43);
      y = UniformIn(rng, -28.5, 28.5);
    }
    std::mt19937_64 shape_rng(MixSeed(seed, 100 + static_cast<std::uint64_t>(k)));
    const TreeShape t = RandomTree(shape_rng);
    const double r = t.crown_radius_m;
    if (std::abs(x) > kHalfX - 1.5 || std::abs(y) > kHalfY - 1.5) continue;
    if (DistToLoop(x, y) < r + 3.0 || on_path(x, y, 1.5)) continue;
    if (!Clear(used, x, y, 0.8 * r)) continue;
    used.push_back({x, y, 0.8 * r});
    L.trees.push_back({x, y, r});
    L.shapes.push_back(t);
  }
  // Scrub: low bushes, some close to the loop (below the flight level), some in groups.
  for (int k = 0; k < 3000 && L.bushes.size() < 110; ++k) {
    const double x = UniformIn(rng, -43, 43), y = UniformIn(rng, -28.5, 28.5);
    const double r = UniformIn(rng, 0.5, 1.4);
    if (on_path(x, y, r + 0.4) || DistToLoop(x, y) < r + 1.2) continue;
    if (!Clear(used, x, y, r * 0.9)) continue;
    used.push_back({x, y, r * 0.9});
    L.bushes.push_back({x, y, r});
  }
  return L;
}

// Variant "aliased": the real park's poverty of landmarks. Nothing but identical trees (one shape,
// one seed, so every crown has the same triangles) on a regular grid and in an avenue along the
// loop, the loop's lamps and benches, and the mast; no pond, playground, flower beds, scrub,
// monument or pavilion. Identical trees are what aliased a plain matcher most in the measurements
// that chose these worlds' content (docs/aliased_park.md).
constexpr double kGridDxM = 5, kGridDyM = 6;  // tree grid spacing
constexpr double kAvenueMinM = 4, kAvenueMaxM = 11, kAvenueOffsetM = 4.5;
TreeShape AliasedTree() {
  TreeShape t;
  t.kind = TreeKind::kRound;
  t.crown_radius_m = 2;
  t.height_m = 7;
  t.trunk_height_m = 2.5;
  t.leaf = 1;  // dark crowns against the sky
  return t;
}

Layout MakeAliasedLayout(std::uint64_t seed) {
  Layout L;
  const TreeShape t = AliasedTree();
  std::vector<Placed> used = {{L.mast.x, L.mast.y, 3}};
  // An avenue along the loop: on each side, a tree every kAvenueMinM-kAvenueMaxM of path (seeded
  // gaps), kAvenueOffsetM from the path. Every tree looks the same, so single views alias, but
  // the gaps differ, so a sequence of views does not repeat (a fixed spacing would make the whole
  // avenue look the same one period further on, docs/aliased_park.md).
  const std::vector<sim::Waypoint> loop = LoopXY();
  std::mt19937_64 rng(MixSeed(seed, 5));
  for (double side : {-1.0, 1.0}) {
    double next = UniformIn(rng, 0, kAvenueMaxM);  // path length to the next tree
    for (size_t i = 0; i < loop.size(); ++i) {
      const auto& a = loop[i];
      const auto& b = loop[(i + 1) % loop.size()];
      const double len = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
      const double ux = (b.x_m - a.x_m) / len, uy = (b.y_m - a.y_m) / len;
      for (; next < len; next += UniformIn(rng, kAvenueMinM, kAvenueMaxM)) {
        const double x = a.x_m + next * ux - side * kAvenueOffsetM * uy;
        const double y = a.y_m + next * uy + side * kAvenueOffsetM * ux;
        if (DistToLoop(x, y) < kAvenueOffsetM - 0.1 || !Clear(used, x, y, t.crown_radius_m)) continue;
        used.push_back({x, y, t.crown_radius_m});
        L.trees.push_back({x, y, t.crown_radius_m});
        L.shapes.push_back(t);
      }
      next -= len;
    }
  }
  for (double y = -27; y <= 27 + 1e-9; y += kGridDyM) {
    for (double x = -42.5; x <= 42.5 + 1e-9; x += kGridDxM) {
      if (DistToLoop(x, y) < kAvenueOffsetM + 2 * t.crown_radius_m) continue;  // the avenue's room
      if (!Clear(used, x, y, t.crown_radius_m)) continue;
      used.push_back({x, y, t.crown_radius_m});
      L.trees.push_back({x, y, t.crown_radius_m});
      L.shapes.push_back(t);
    }
  }
  return L;
}

// A 3.75 m square of grass repeated over the terrain (6 x 16 times per strip): periodic noise
// only (whole waves per tile, per-pixel grain), so the tiles meet without seams and every tile
// looks the same.
constexpr int kGrassTilePx = 256;
constexpr double kGrassTileM = 3.75;
cv::Mat GrassTile(std::uint64_t seed) {
  const int n = kGrassTilePx;
  std::mt19937_64 rng(MixSeed(seed, 25));
  struct Wave {
    int kx, ky;
    double phase, amp;
  };
  std::vector<Wave> waves;
  for (int k = 0; k < 12; ++k) {
    const int kx = static_cast<int>(UniformIn(rng, -6, 7));
    const int ky = static_cast<int>(UniformIn(rng, -6, 7));
    waves.push_back({kx, ky, UniformIn(rng, 0, 2 * geometry::kPi), UniformIn(rng, 0.02, 0.06)});
  }
  cv::Mat img(n, n, CV_8UC3);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      double l = 0.62;
      for (const Wave& w : waves) {
        l += w.amp * std::sin(2 * geometry::kPi * (w.kx * c + w.ky * r) / n + w.phase);
      }
      l *= 0.85 + 0.3 * Hash01(MixSeed(seed, 26), c, r);
      const cv::Vec3d col = cv::Vec3d(55, 135, 75) * l;
      img.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uint8_t>(col[0]),
                                          cv::saturate_cast<uint8_t>(col[1]),
                                          cv::saturate_cast<uint8_t>(col[2]));
    }
  }
  return img;
}

cv::Point2f ToTex(double x, double y) {
  return {static_cast<float>((x + kHalfX) / (2 * kHalfX) * kTexW),
          static_cast<float>((kHalfY - y) / (2 * kHalfY) * kTexH)};
}

cv::Mat GroundTexture(std::uint64_t seed, const Layout& L) {
  cv::Mat img(kTexH, kTexW, CV_8UC3);
  const std::uint64_t s1 = MixSeed(seed, 21), s2 = MixSeed(seed, 22), s3 = MixSeed(seed, 23);
  const double mpp = 2 * kHalfX / kTexW;
  for (int r = 0; r < kTexH; ++r) {
    for (int c = 0; c < kTexW; ++c) {
      const double x = -kHalfX + c * mpp, y = kHalfY - r * mpp;
      const double big = Fbm(s1, x / 14, y / 14, 3);
      const double mid = ValueNoise(s2, x / 2.5, y / 2.5);
      const double fine = Hash01(s3, c, r);
      const double dry = Smooth01((Fbm(s2, x / 20 + 9, y / 20 + 3, 2) - 0.5) * 4);
      const double l = (0.62 + 0.6 * (big - 0.5) + 0.2 * (mid - 0.5)) * (0.82 + 0.36 * fine);
      const cv::Vec3d green(55, 135, 75), straw(85, 160, 165);
      const cv::Vec3d col = (green * (1 - dry) + straw * dry) * l;
      img.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uint8_t>(col[0]),
                                          cv::saturate_cast<uint8_t>(col[1]),
                                          cv::saturate_cast<uint8_t>(col[2]));
    }
  }
  const double ppm = kTexW / (2 * kHalfX);
  auto px = [&](double m) { return std::max(1, static_cast<int>(std::lround(m * ppm))); };
  // Tree shade (soft, darker grass under the crowns), pond, sand.
  cv::Mat shade(kTexH, kTexW, CV_8UC1, cv::Scalar(0));
  for (const Placed& t : L.trees) cv::circle(shade, ToTex(t.x + 0.8, t.y + 0.5), px(t.r * 0.9), 110, -1, cv::LINE_AA);
  for (const Placed& b : L.bushes) cv::circle(shade, ToTex(b.x + 0.3, b.y + 0.2), px(b.r * 1.1), 90, -1, cv::LINE_AA);
  cv::GaussianBlur(shade, shade, cv::Size(0, 0), ppm * 0.8);
  for (int r = 0; r < kTexH; ++r) {
    for (int c = 0; c < kTexW; ++c) {
      const double k = 1 - shade.at<uint8_t>(r, c) / 255.0 * 0.6;
      cv::Vec3b& p = img.at<cv::Vec3b>(r, c);
      for (int i = 0; i < 3; ++i) p[i] = cv::saturate_cast<uint8_t>(p[i] * k);
    }
  }
  cv::ellipse(img, ToTex(L.pond.x, L.pond.y), cv::Size(px(L.pond.r * 1.4), px(L.pond.r)), 20, 0, 360,
              cv::Scalar(120, 130, 120), -1, cv::LINE_AA);
  cv::ellipse(img, ToTex(L.pond.x, L.pond.y), cv::Size(px(L.pond.r * 1.3), px(L.pond.r * 0.9)), 20, 0,
              360, cv::Scalar(95, 80, 55), -1, cv::LINE_AA);
  cv::rectangle(img, cv::Rect(cv::Point(ToTex(L.sand.x - L.sand.r, L.sand.y + L.sand.r)),
                              cv::Point(ToTex(L.sand.x + L.sand.r, L.sand.y - L.sand.r))),
                cv::Scalar(150, 195, 215), -1, cv::LINE_AA);
  // Paths: a darker edge, gravel, then grain.
  for (size_t i = 0; i < L.paths.size(); ++i) {
    std::vector<cv::Point> pts;
    for (const auto& p : L.paths[i]) {
      const cv::Point2f t = ToTex(p.x, p.y);
      pts.push_back({static_cast<int>(t.x), static_cast<int>(t.y)});
    }
    const double w = i == 0 ? 2.6 : 1.8;
    cv::polylines(img, pts, false, cv::Scalar(70, 95, 100), px(w + 0.35), cv::LINE_AA);
    cv::polylines(img, pts, false, i == 0 ? cv::Scalar(150, 175, 190) : cv::Scalar(135, 150, 160),
                  px(w), cv::LINE_AA);
  }
  // Flower beds: dark soil with coloured speckles.
  std::mt19937_64 rng(MixSeed(seed, 24));
  const cv::Scalar flowers[4] = {{40, 40, 200}, {200, 200, 230}, {40, 200, 230}, {170, 60, 150}};
  for (const Placed& b : L.beds) {
    cv::circle(img, ToTex(b.x, b.y), px(b.r), cv::Scalar(35, 50, 70), -1, cv::LINE_AA);
    const cv::Scalar fc = flowers[static_cast<int>(Uniform01(rng) * 4)];
    for (int k = 0; k < static_cast<int>(b.r * b.r * 60); ++k) {
      const double a = Uniform01(rng) * 2 * geometry::kPi, d = std::sqrt(Uniform01(rng)) * b.r * 0.92;
      cv::circle(img, ToTex(b.x + d * std::cos(a), b.y + d * std::sin(a)), px(0.06), fc, -1);
    }
  }
  // Grain over everything that is not grass: +-8 % per pixel.
  for (int r = 0; r < kTexH; ++r) {
    for (int c = 0; c < kTexW; ++c) {
      const double g = 0.92 + 0.16 * Hash01(s3 + 5, c, r);
      cv::Vec3b& p = img.at<cv::Vec3b>(r, c);
      for (int i = 0; i < 3; ++i) p[i] = cv::saturate_cast<uint8_t>(p[i] * g);
    }
  }
  return img;
}

// Strip k's texture: columns [k kStripPx - kStripBorderPx, (k + 1) kStripPx + kStripBorderPx) of
// the ground texture, wrapping round as GL_REPEAT does.
cv::Mat GroundStrip(const cv::Mat& ground, int k) {
  const int w = kStripPx + 2 * kStripBorderPx;
  cv::Mat out(ground.rows, w, ground.type());
  for (int c = 0; c < w; ++c) {
    const int src = ((k * kStripPx - kStripBorderPx + c) % kTexW + kTexW) % kTexW;
    ground.col(src).copyTo(out.col(c));
  }
  return out;
}

cv::Mat PavementTexture(std::uint64_t seed) {
  const int n = 256;  // 4 x 4 m
  cv::Mat img(n, n, CV_8UC3);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      double g = 105 + 30 * (ValueNoise(seed, c / 9.0, r / 9.0) - 0.5) + 20 * (Hash01(seed, c, r) - 0.5);
      if (c % 64 < 2 || r % 64 < 2) g *= 0.7;  // 1 m slabs
      img.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uint8_t>(g + 4),
                                          cv::saturate_cast<uint8_t>(g + 2),
                                          cv::saturate_cast<uint8_t>(g));
    }
  }
  return img;
}

std::string ParkMjcf(std::uint64_t seed, const std::filesystem::path& dir, const WorldOptions& options) {
  const bool aliased = options.variant == "aliased";
  const Layout L = aliased ? MakeAliasedLayout(seed) : MakeLayout(seed);
  // The variant's own file names: both variants may share an asset directory.
  const std::string tag = std::string(aliased ? "park_aliased_" : "park_") + std::to_string(seed) + "_";
  std::vector<std::string> strip_png;
  std::string grass_png;
  if (aliased) {
    grass_png = WriteTexture(GrassTile(seed), dir, tag + "grass.png");
  } else {
    const cv::Mat ground = GroundTexture(seed, L);
    for (int k = 0; k < kTerrainStrips; ++k) {
      strip_png.push_back(WriteTexture(GroundStrip(ground, k), dir, tag + "ground_" + std::to_string(k) + ".png"));
    }
  }
  const std::string pave_png = WriteTexture(PavementTexture(MixSeed(seed, 31)), dir, tag + "pavement.png");
  const std::string palette_png = WriteTexture(OutdoorPalette(MixSeed(seed, 32)), dir, tag + "palette.png");

  auto H = [&](double x, double y) { return TerrainHeight(seed, x, y); };

  // Vegetation: trees, then scrub.
  MeshBuilder veg;
  for (size_t i = 0; i < L.trees.size(); ++i) {
    const Placed& t = L.trees[i];
    AddTree(veg, L.shapes[i], t.x, t.y, H(t.x, t.y), MixSeed(seed, aliased ? 200 : 200 + i));
  }
  std::mt19937_64 rng(MixSeed(seed, 3));
  for (size_t i = 0; i < L.bushes.size(); ++i) {
    const Placed& b = L.bushes[i];
    const double h = std::min(1.1, UniformIn(rng, 0.5, 1.0) * b.r * 1.3);
    AddBush(veg, b.x, b.y, H(b.x, b.y), b.r, h, static_cast<int>(Uniform01(rng) * kLeafCount),
            MixSeed(seed, 500 + i));
  }

  // Props: lamps and benches beside the loop (fixed places), monument, pavilion, mast.
  MeshBuilder props;
  const std::vector<sim::Waypoint> loop = LoopXY();
  for (size_t i = 0; i < loop.size(); ++i) {
    const auto& a = loop[i];
    const auto& b = loop[(i + 1) % loop.size()];
    const double hd = std::atan2(b.y_m - a.y_m, b.x_m - a.x_m);
    const double side = i % 2 ? 1 : -1;
    const double x = a.x_m - side * 2.9 * std::sin(hd), y = a.y_m + side * 2.9 * std::cos(hd);
    const double z = H(x, y);
    props.Prism(x, y, z - 0.1, z + 4.2, 0.07, 0.05, 6, 0, PaletteCell(kDarkMetal, kPaletteCells));
    props.Box(x, y, z + 4.2, 0.5, 0.3, 0.18, hd, PaletteCell(kBlack, kPaletteCells),
              PaletteCell(kBlack, kPaletteCells));
    if (i % 2 == 0) {  // a bench next to every other lamp
      const double bx = x + 1.4 * std::cos(hd), by = y + 1.4 * std::sin(hd);
      props.Box(bx, by, H(bx, by) + 0.4, 1.8, 0.5, 0.08, hd, PaletteCell(kWood, kPaletteCells),
                PaletteCell(kWood, kPaletteCells));
      props.Box(bx - side * 0.25 * std::sin(hd), by + side * 0.25 * std::cos(hd), H(bx, by) + 0.45,
                1.8, 0.06, 0.45, hd, PaletteCell(kWood, kPaletteCells), PaletteCell(kWood, kPaletteCells));
      props.Box(bx, by, H(bx, by) - 0.05, 1.5, 0.45, 0.45, hd, PaletteCell(kDarkMetal, kPaletteCells),
                PaletteCell(kDarkMetal, kPaletteCells));
    }
  }
  if (!aliased) {  // Monument in the loop's middle: a stone plinth and a dark figure-like column.
    const double x = -3, y = 1, z = H(x, y);
    props.Box(x, y, z - 0.2, 2.4, 2.4, 1.6, 0.3, PaletteCell(kStone, kPaletteCells), PaletteCell(kStone, kPaletteCells));
    props.Prism(x, y, z + 1.4, z + 5.5, 0.55, 0.3, 6, 0.1, PaletteCell(kDarkMetal, kPaletteCells));
    props.Blob(x, y, z + 5.9, 0.6, 0.6, 0.7, 6, 4, 0.1, seed, PaletteCell(kDarkMetal, kPaletteCells));
  }
  if (!aliased) {  // Pavilion near the sand pit: six posts and a roof cone.
    const double x = L.sand.x + L.sand.r + 4, y = L.sand.y, z = H(x, y);
    for (int k = 0; k < 6; ++k) {
      const double a = k * geometry::kPi / 3;
      props.Prism(x + 2.6 * std::cos(a), y + 2.6 * std::sin(a), z - 0.1, z + 2.6, 0.1, 0.1, 4, 0,
                  PaletteCell(kWhite, kPaletteCells));
    }
    props.Prism(x, y, z + 2.6, z + 4.4, 3.4, 0, 6, 0, PaletteCell(kRoofRed, kPaletteCells));
    // Playground frame in the sand.
    props.Box(L.sand.x, L.sand.y, H(L.sand.x, L.sand.y), 0.15, 2.5, 2.2, 0.2, PaletteCell(kRed, kPaletteCells), PaletteCell(kRed, kPaletteCells));
    props.Box(L.sand.x + 1.5, L.sand.y, H(L.sand.x, L.sand.y), 1.2, 1.2, 1.0, 0.2, PaletteCell(kYellow, kPaletteCells), PaletteCell(kBlue, kPaletteCells));
  }
  // Radio mast: tapering lattice-grey tower with antenna panels.
  const double mz = H(L.mast.x, L.mast.y), mast_h = 18;
  props.Prism(L.mast.x, L.mast.y, mz - 0.2, mz + mast_h, 0.9, 0.25, 4, geometry::kPi / 4, PaletteCell(kSilver, kPaletteCells));
  for (int k = 0; k < 3; ++k) {
    const double a = k * 2 * geometry::kPi / 3;
    props.Box(L.mast.x + 0.45 * std::cos(a), L.mast.y + 0.45 * std::sin(a), mz + mast_h - 2.5, 0.15,
              0.5, 1.8, a, PaletteCell(kWhite, kPaletteCells), PaletteCell(kWhite, kPaletteCells));
  }
  props.Box(L.mast.x + 1.8, L.mast.y, mz, 2.2, 1.6, 2.2, 0, PaletteCell(kConcrete, kPaletteCells), PaletteCell(kConcrete, kPaletteCells));

  // Buildings around the edges, one mesh per facade style.
  const FacadeStyle styles[5] = {
      {225, {1.0, 1.0, 1.0}, 60, 0.5, 0.55, 245, 0, false},     // white plaster
      {120, {0.75, 0.85, 1.25}, 45, 0.45, 0.5, 200, 0, false},  // brick
      {75, {1.0, 1.0, 1.0}, 150, 0.6, 0.6, 110, 0, false},      // dark concrete, light glass
      {180, {0.85, 1.0, 1.1}, 85, 0.4, 0.5, 235, 0, false},     // beige
      {110, {1.15, 1.05, 0.95}, 165, 0.85, 0.8, 90, 0, false},  // glass office
  };
  MeshBuilder buildings[5];
  std::mt19937_64 brng(MixSeed(seed, 4));
  auto row = [&](double along0, double along1, double offset, bool x_axis, double sign) {
    // Aliased: one block, repeated (same size, style and gaps all round).
    double a = along0 + (aliased ? 1.5 : UniformIn(brng, 0, 3));
    while (a < along1) {
      const double w = aliased ? 16 : UniformIn(brng, 10, 24);
      const double d = aliased ? 15 : UniformIn(brng, 12, 18);
      const double h = 3.2 * (aliased ? 4 : std::floor(UniformIn(brng, 3, 9.99)));
      const int st = aliased ? 0 : static_cast<int>(Uniform01(brng) * 5);
      const double c = std::min(a + w / 2, along1 - w / 2);
      const double o = offset + sign * (d / 2 + (aliased ? 1 : UniformIn(brng, 0, 2)));
      const UvRect top{0.02, 0.02, 0.06, 0.06};
      if (x_axis) {
        buildings[st].Box(c, o, -0.5, w, d, h + 0.5, 0, {}, top, 1 / 3.5, 1 / 3.2);
      } else {
        buildings[st].Box(o, c, -0.5, d, w, h + 0.5, 0, {}, top, 1 / 3.5, 1 / 3.2);
      }
      a += w + (aliased ? 3 : UniformIn(brng, 0.5, 5));
    }
  };
  row(-62, 62, kHalfY + 8, true, 1);
  row(-62, 62, -kHalfY - 8, true, -1);
  row(-kHalfY - 4, kHalfY + 4, kHalfX + 8, false, 1);
  row(-kHalfY - 4, kHalfY + 4, -kHalfX - 8, false, -1);

  std::string x = "<mujoco model=\"park\">\n  <compiler angle=\"radian\"/>\n"
                  "  <option timestep=\"0.002\"/>\n";
  x += SkyAndQuality(100, 0.001, 3, 0.7);
  x += "  <asset>\n"
       "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.52 0.68 0.88\" "
       "rgb2=\"0.93 0.95 0.98\" width=\"256\" height=\"256\"/>\n";
  if (aliased) {
    // Every strip shows the same grass tile a whole number of times across it.
    x += "    <texture name=\"grass\" type=\"2d\" file=\"" + grass_png + "\"/>\n";
    for (int k = 0; k < kTerrainStrips; ++k) {
      x += "    <material name=\"ground_" + std::to_string(k) + "\" texture=\"grass\" texrepeat=\"" +
           TrimmedFixed4List({2 * kHalfX / kTerrainStrips / kGrassTileM, 2 * kHalfY / kGrassTileM}) +
           "\" specular=\"0.05\"/>\n";
    }
  } else {
    for (int k = 0; k < kTerrainStrips; ++k) {
      const std::string n = "ground_" + std::to_string(k);
      x += "    <texture name=\"" + n + "\" type=\"2d\" file=\"" + strip_png[static_cast<size_t>(k)] + "\"/>\n";
      // The strip's own columns are the middle kStripPx of the crop.
      x += "    <material name=\"" + n + "\" texture=\"" + n + "\" texrepeat=\"" +
           TrimmedFixed4List({static_cast<double>(kStripPx) / (kStripPx + 2 * kStripBorderPx), 1}) +
           "\" specular=\"0.05\"/>\n";
    }
  }
  x += "    <texture name=\"pavement\" type=\"2d\" file=\"" + pave_png + "\"/>\n";
  x += "    <texture name=\"palette\" type=\"2d\" file=\"" + palette_png + "\"/>\n";
  x += "    <material name=\"pavement\" texture=\"pavement\" texrepeat=\"" +
       TrimmedFixed4List({kPavementRepeat, kPavementRepeat}) +
       "\" texuniform=\"true\" specular=\"0.05\"/>\n";
  x += "    <material name=\"palette\" texture=\"palette\" specular=\"0.05\" shininess=\"0.1\"/>\n";
  for (int i = 0; i < 5; ++i) {
    const std::string n = "facade" + std::to_string(i);
    x += "    <texture name=\"" + n + "\" type=\"2d\" file=\"" +
         WriteTexture(FacadeTile(styles[i], 64, MixSeed(seed, 40 + i)), dir, tag + n + ".png") + "\"/>\n";
    x += "    <material name=\"" + n + "\" texture=\"" + n + "\" specular=\"0.15\"/>\n";
  }
  x += "    <hfield name=\"terrain\" nrow=\"" + std::to_string(kGrid) + "\" ncol=\"" +
       std::to_string(kGrid) + "\" size=\"" + TrimmedFixed4List({kHalfX, kHalfY, kMaxHeight, 1}) +
       "\"/>\n";
  for (int k = 0; k < kTerrainStrips; ++k) {
    x += "    <hfield name=\"terrain_" + std::to_string(k) + "\" nrow=\"" + std::to_string(kGrid) +
         "\" ncol=\"" + std::to_string((kGrid - 1) / kTerrainStrips + 1) + "\" size=\"" +
         TrimmedFixed4List({kHalfX / kTerrainStrips, kHalfY, kMaxHeight, 1}) + "\"/>\n";
  }
  // Scenery meshes in tiles (triangles unchanged), so a renderer can leave out the tiles outside
  // a view: vegetation and props over the park, buildings over the ring of streets around it.
  struct Tiled {
    std::string name, material;
    std::vector<MeshBuilder> tiles;
  };
  std::vector<Tiled> scenery_meshes;
  scenery_meshes.push_back({"vegetation", "palette",
                            veg.SplitXY(-kHalfX, -kHalfY, kHalfX, kHalfY, kTiles, kTiles)});
  scenery_meshes.push_back({"props", "palette",
                            props.SplitXY(-kHalfX, -kHalfY, kHalfX, kHalfY, kTiles, kTiles)});
  for (int i = 0; i < 5; ++i) {
    scenery_meshes.push_back({"buildings" + std::to_string(i), "facade" + std::to_string(i),
                              buildings[i].SplitXY(-kBuiltX, -kBuiltY, kBuiltX, kBuiltY, kTiles, kTiles)});
  }
  for (const Tiled& t : scenery_meshes) {
    for (size_t k = 0; k < t.tiles.size(); ++k) {
      if (!t.tiles[k].empty()) x += t.tiles[k].Asset(t.name + "_" + std::to_string(k));
    }
  }
  x += "  </asset>\n  <worldbody>\n";
  x += SunLight(60, 225);
  // Physics and rays: the whole terrain, in the undrawn collision group 4. Drawn: the strips
  // (mj_ray tests every height field whatever its group; they are the same surface).
  x += "    <geom name=\"terrain\" type=\"hfield\" hfield=\"terrain\" group=\"4\"/>\n";
  for (int k = 0; k < kTerrainStrips; ++k) {
    const std::string n = "terrain_" + std::to_string(k);
    x += "    <geom name=\"" + n + "\" type=\"hfield\" hfield=\"" + n + "\" pos=\"" +
         TrimmedFixed4List({-kHalfX + (2 * k + 1) * kHalfX / kTerrainStrips, 0, 0}) +
         "\" material=\"ground_" + std::to_string(k) + "\" contype=\"0\" conaffinity=\"0\"/>\n";
  }
  // The streets: a 300 m square of pavement, one plane for physics (group 4) and 5 x 5 drawn ones
  // with the whole square's grid and texture phase (MuJoCo repeats a texuniform plane texture every
  // 2 / texrepeat metres), so views of a part of it draw only that part.
  x += "    <geom name=\"streets\" type=\"plane\" size=\"150 150 1\" pos=\"0 0 -0.02\" group=\"4\"/>\n";
  const std::vector<PlaneSpan> streets = PlaneSpans(150, 1, 2 / kPavementRepeat, 5);
  for (size_t j = 0; j < streets.size(); ++j) {
    for (size_t i = 0; i < streets.size(); ++i) {
      x += "    <geom name=\"streets_" + std::to_string(j * streets.size() + i) +
           "\" type=\"plane\" size=\"" +
           TrimmedFixed4List({streets[i].half_m, streets[j].half_m, 1}) + "\" pos=\"" +
           TrimmedFixed4List({streets[i].centre_m, streets[j].centre_m, -0.02}) +
           "\" material=\"pavement\" contype=\"0\" conaffinity=\"0\"/>\n";
    }
  }
  const std::string scenery = "contype=\"0\" conaffinity=\"0\" group=\"1\"";
  for (const Tiled& t : scenery_meshes) {
    for (size_t k = 0; k < t.tiles.size(); ++k) {
      if (t.tiles[k].empty()) continue;
      const std::string n = t.name + "_" + std::to_string(k);
      x += "    <geom name=\"" + n + "\" type=\"mesh\" mesh=\"" + n + "\" material=\"" +
           t.material + "\" " + scenery + "/>\n";
    }
  }
  x += "    <site name=\"base_station\" pos=\"" +
       TrimmedFixed4List({L.mast.x, L.mast.y, mz + mast_h}) +
       "\" size=\"0.3\" rgba=\"1 0 0 1\" group=\"4\"/>\n";
  x += "    <camera name=\"overview\" pos=\"-38 -30 20\" xyaxes=\"0.655 -0.755 0 0.279 0.242 0.929\" fovy=\"60\"/>\n";
  x += "  </worldbody>\n</mujoco>\n";
  return x;
}

void ParkFinish(sim::World& world, std::uint64_t seed) {
  mjModel* m = world.model();
  const int id = world.model() ? mj_name2id(m, mjOBJ_HFIELD, "terrain") : -1;
  if (id < 0) throw sim::SimError("park: no heightfield 'terrain'");
  const int nr = m->hfield_nrow[id], nc = m->hfield_ncol[id];
  const double sx = m->hfield_size[4 * id], sy = m->hfield_size[4 * id + 1];
  const double sz = m->hfield_size[4 * id + 2];
  float* data = m->hfield_data + m->hfield_adr[id];
  for (int r = 0; r < nr; ++r) {
    for (int c = 0; c < nc; ++c) {
      const double x = -sx + 2 * sx * c / (nc - 1), y = -sy + 2 * sy * r / (nr - 1);
      data[r * nc + c] = static_cast<float>(TerrainHeight(seed, x, y) / sz);
    }
  }
  // The drawn strips: their columns of the same samples (neighbours share the seam column).
  for (int k = 0; k < kTerrainStrips; ++k) {
    const std::string name = "terrain_" + std::to_string(k);
    const int sid = mj_name2id(m, mjOBJ_HFIELD, name.c_str());
    if (sid < 0) throw sim::SimError("park: no heightfield '" + name + "'");
    const int snc = m->hfield_ncol[sid];
    if (m->hfield_nrow[sid] != nr || (snc - 1) * kTerrainStrips != nc - 1) {
      throw sim::SimError("park: heightfield '" + name + "' does not split 'terrain'");
    }
    float* strip = m->hfield_data + m->hfield_adr[sid];
    for (int r = 0; r < nr; ++r) {
      for (int c = 0; c < snc; ++c) strip[r * snc + c] = data[r * nc + k * (snc - 1) + c];
    }
  }
  mj_forward(m, world.data());
}

WorldRoute ParkRoute(const std::string&) {
  WorldRoute r;
  for (sim::Waypoint w : LoopXY()) {
    w.z_m = PathProfile(w.x_m, w.y_m) + kFlightAltitude;
    r.waypoints.push_back(w);
  }
  r.options.closed = true;
  r.options.corner_radius_m = 5.0;
  r.variation.lateral_offset_max_m = 1.0;
  r.variation.altitude_offset_max_m = 0.5;
  r.variation.speed_factor_spread = 0.1;
  r.variation.heading_jitter_max_rad = 5 * geometry::kPi / 180;
  r.variation.correlation_length_m = 10;
  r.camera_height_m = kFlightAltitude;
  r.camera_fovy_deg = 90;
  r.place_tolerance_m = 5;
  r.speed_m_per_s = 3;
  r.frame_spacing_m = 0.25;  // 12 fps at 3 m/s
  return r;
}

}  // namespace

CatalogEntry ParkEntry() {
  CatalogEntry e;
  e.name = "park";
  e.mjcf = ParkMjcf;
  e.finish = ParkFinish;
  e.routes = {"loop"};
  e.route = ParkRoute;
  e.variants = {"aliased"};
  return e;
}

}  // namespace ratsim::worlds
