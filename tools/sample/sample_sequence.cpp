#include "sample/sample_sequence.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <fstream>
#include <limits>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/png_file.h"
#include "ratsim/geometry/angles.h"
#include "ratslam/params.h"
#include "ratslam/visual_odometry.h"

#if defined(_WIN32)
#include <process.h>
#define RATSIM_GETPID _getpid
#else
#include <unistd.h>
#define RATSIM_GETPID getpid
#endif

namespace ratsim {
namespace {

// T_D for this world, from a `ratsim replay` sweep of 0.015 - 0.06 (docs/replay.md):
// 0.06 (the aerial preset) lets far-apart places match; 0.03 recalls every lap-2 frame.
constexpr double kSampleDefaultThreshold = 0.03;

namespace fs = std::filesystem;

using ratsim::geometry::kPi;
constexpr double kDeg = kPi / 180.0;

// ---------------------------------------------------------------------------------------------
// World constants. Arena x in [-25, 25], y in [-20, 20]; the route is a rounded rectangle
// centred on the origin, 7 m from every wall, driven counter-clockwise.
constexpr double kArenaHalfX = 25.0, kArenaHalfY = 20.0;
constexpr double kWallHeight = 3.5;
constexpr double kPanelWidth = 5.0;  // 50 and 40 m walls divide evenly: 36 panels
constexpr int kPanels = static_cast<int>(2 * (2 * kArenaHalfX + 2 * kArenaHalfY) / kPanelWidth);
constexpr double kRouteHalfX = 18.0, kRouteHalfY = 13.0, kRouteRadius = 8.0;
constexpr double kStraightX = kRouteHalfX - kRouteRadius;  // 10: half length of the x straights
constexpr double kStraightY = kRouteHalfY - kRouteRadius;  // 5: half length of the y straights
constexpr double kCornerLength = kPi * kRouteRadius / 2;
constexpr double kLap = 4 * kStraightX + 4 * kStraightY + 4 * kCornerLength;

// Camera: forward-facing pinhole on the vehicle.
constexpr double kCameraHeight = 1.2;
constexpr double kCameraPitch = 15.0 * kDeg;  // down
constexpr double kHorizontalFov = 90.0 * kDeg;
// Ground shift per frame the speed patch is placed for (VO searches +-10 px).
constexpr double kTargetGroundShiftPx = 6.0;

// ---------------------------------------------------------------------------------------------
// Hashing, value noise. Everything random is a function of the seed.

inline uint64_t Mix(uint64_t z) {  // splitmix64 finaliser
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
inline double Unit(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }
inline uint64_t Key(uint64_t seed, uint64_t layer) { return Mix(Mix(seed) ^ (layer * 0xD1B54A32D192ED03ULL)); }

// Lattice values: a 32-bit integer hash (lowbias32) of the key and the cell.
inline double Lattice32(uint32_t h) {
  h ^= h >> 16;
  h *= 0x7FEB352DU;
  h ^= h >> 15;
  h *= 0x846CA68BU;
  h ^= h >> 16;
  return static_cast<double>(h) * 0x1.0p-32;
}
inline double Lattice(uint64_t key, int64_t ix, int64_t iy) {
  return Lattice32(static_cast<uint32_t>(key) ^ (static_cast<uint32_t>(ix) * 0x9E3779B1U) ^
                   (static_cast<uint32_t>(iy) * 0x85EBCA77U));
}
inline double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
inline double Lerp(double a, double b, double t) { return a + (b - a) * t; }
inline double Clamp01(double v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }
inline double SmoothStep(double e0, double e1, double x) {
  const double t = Clamp01((x - e0) / (e1 - e0));
  return t * t * (3 - 2 * t);
}

// floor() as an integer without a libm call (baseline x86-64 has no SSE4.1 round).
inline int32_t FloorInt(double x) {
  const auto i = static_cast<int32_t>(x);
  return x < i ? i - 1 : i;
}

// 2D value noise in [0, 1), unit lattice.
inline double ValueNoise(uint64_t key, double x, double y) {
  const int32_t ix = FloorInt(x), iy = FloorInt(y);
  const double fx = ix, fy = iy;
  const uint32_t k = static_cast<uint32_t>(key);
  const uint32_t ax = static_cast<uint32_t>(ix) * 0x9E3779B1U;
  const uint32_t ay = static_cast<uint32_t>(iy) * 0x85EBCA77U;
  const uint32_t bx = ax + 0x9E3779B1U, by = ay + 0x85EBCA77U;
  const double u = Fade(x - fx), v = Fade(y - fy);
  const double a = Lattice32(k ^ ax ^ ay), b = Lattice32(k ^ bx ^ ay);
  const double c = Lattice32(k ^ ax ^ by), d = Lattice32(k ^ bx ^ by);
  return Lerp(Lerp(a, b, u), Lerp(c, d, u), v);
}

// 1D value noise in [-1, 1], unit lattice.
double ValueNoise1(uint64_t key, double x) {
  const double fx = std::floor(x);
  const auto ix = static_cast<int64_t>(fx);
  return 2 * Lerp(Lattice(key, ix, 0), Lattice(key, ix + 1, 0), Fade(x - fx)) - 1;
}

// Weight of a texture component of wavelength lambda seen through a pixel of footprint fp:
// 1 when well resolved, fading to 0 before it would alias.
inline double Resolve(double fp, double lambda) {
  const double r = fp / lambda;
  return r <= 0.2 ? 1.0 : (r >= 0.5 ? 0.0 : 1.0 - SmoothStep(0.2, 0.5, r));
}

// Band-limited fractal noise, roughly in [-1, 1]: octaves from `lambda` down by halves; octaves
// the footprint cannot resolve fade to their mean (contrast drops instead of aliasing).
double Fbm(uint64_t key, double x, double y, double lambda, int octaves, double gain, double fp) {
  double sum = 0, norm = 0, amp = 1, inv = 1.0 / lambda;
  for (int k = 0; k < octaves; ++k) {
    norm += amp;
    const double w = Resolve(fp, lambda);
    if (w > 0) {
      const double ox = 17.31 * k, oy = -9.77 * k;  // decorrelate the octaves' lattices
      sum += amp * w * (2 * ValueNoise(key + 0x632BE5ABULL * static_cast<uint64_t>(k), x * inv + ox, y * inv + oy) - 1);
    }
    amp *= gain;
    lambda *= 0.5;
    inv *= 2.0;
  }
  return sum / norm;
}

// Square-ish wave of wavelength lambda at phase position x, in [0, 1], softened as the footprint
// grows so that it never aliases (mean 0.5 when unresolved).
inline double Wave(double x, double lambda, double fp) {
  const double sharp = std::min(4.0, 0.3 * lambda / std::max(fp, 1e-6));
  return 0.5 + 0.5 * std::clamp(std::sin(2 * kPi * x / lambda) * sharp, -1.0, 1.0);
}

struct Rgb {
  double r = 0, g = 0, b = 0;
};
inline Rgb operator*(Rgb c, double s) { return {c.r * s, c.g * s, c.b * s}; }
inline Rgb Mixc(Rgb a, Rgb b, double t) {
  return {Lerp(a.r, b.r, t), Lerp(a.g, b.g, t), Lerp(a.b, b.b, t)};
}
Rgb Hsv(double h, double s, double v) {
  h = std::fmod(h, 1.0) * 6;
  const int i = static_cast<int>(h);
  const double f = h - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

// Seeded stream of uniform doubles in [0, 1) (portable: no std distributions).
class Random {
 public:
  explicit Random(uint64_t seed) : rng_(seed) {}
  double Uniform() { return Unit(rng_()); }
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  int Index(int n) { return std::min(n - 1, static_cast<int>(Uniform() * n)); }
  double Gaussian() {  // Box-Muller
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
  }

 private:
  std::mt19937_64 rng_;
};

// ---------------------------------------------------------------------------------------------
// Route: rounded rectangle, arc length s from the middle of the south straight, CCW.

struct RoutePoint {
  double x, y, heading;
};

RoutePoint RouteAt(double s) {
  s = std::fmod(s, kLap);
  if (s < 0) s += kLap;
  const double R = kRouteRadius;
  // Segments in order: S straight (half), SE corner, E straight, NE corner, N straight,
  // NW corner, W straight, SW corner, S straight (half).
  struct Corner {
    double cx, cy, a0;
  };
  const double straights[5] = {kStraightX, 2 * kStraightY, 2 * kStraightX, 2 * kStraightY,
                               kStraightX};
  const Corner corners[4] = {{kStraightX, -kStraightY, -kPi / 2},
                             {kStraightX, kStraightY, 0},
                             {-kStraightX, kStraightY, kPi / 2},
                             {-kStraightX, -kStraightY, kPi}};
  // Straight starts and directions.
  const double sx[5] = {0, kRouteHalfX, kStraightX, -kRouteHalfX, -kStraightX};
  const double sy[5] = {-kRouteHalfY, -kStraightY, kRouteHalfY, kStraightY, -kRouteHalfY};
  const double sh[5] = {0, kPi / 2, kPi, -kPi / 2, 0};
  for (int i = 0; i < 5; ++i) {
    if (s < straights[i] || i == 4) {
      return {sx[i] + s * std::cos(sh[i]), sy[i] + s * std::sin(sh[i]), sh[i]};
    }
    s -= straights[i];
    if (s < kCornerLength) {
      const double a = corners[i].a0 + s / R;
      return {corners[i].cx + R * std::cos(a), corners[i].cy + R * std::sin(a), a + kPi / 2};
    }
    s -= kCornerLength;
  }
  return {0, -kRouteHalfY, 0};  // unreachable
}

// Signed distance to the route centre line's rounded rectangle (negative inside).
inline double RouteSdf(double x, double y) {
  const double qx = std::abs(x) - kStraightX, qy = std::abs(y) - kStraightY;
  const double mx = std::max(qx, 0.0), my = std::max(qy, 0.0);
  return std::sqrt(mx * mx + my * my) + std::min(std::max(qx, qy), 0.0) - kRouteRadius;
}

// Smooth per-run variations along the total distance driven (continuous across laps, and a
// different stretch of noise on every lap).
struct Variation {
  uint64_t lateral_key, speed_key;
  double jitter;
  double Lateral(double d) const {
    return jitter * 0.5 * (ValueNoise1(lateral_key, d / 14.0) + ValueNoise1(lateral_key + 1, d / 37.0));
  }
  double SpeedFactor(double d) const {
    return 1.0 + 0.04 * ValueNoise1(speed_key, d / 25.0) + 0.03 * ValueNoise1(speed_key + 1, d / 90.0);
  }
  void Position(double d, double* x, double* y) const {
    const RoutePoint p = RouteAt(d);
    const double o = Lateral(d);  // to the left of the direction of travel
    *x = p.x - o * std::sin(p.heading);
    *y = p.y + o * std::cos(p.heading);
  }
};

void Validate(const SampleOptions& o) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("sample: " + what); };
  if (o.laps < 1 || o.laps > 1000) fail(fmt::format("laps must be in [1, 1000], got {}", o.laps));
  if (o.width_px < 64 || o.height_px < 64 || o.width_px > 4096 || o.height_px > 4096) {
    fail(fmt::format("image size must be in [64, 4096] px, got {}x{}", o.width_px, o.height_px));
  }
  if (!(o.frame_rate_hz > 0.1 && o.frame_rate_hz <= 1000)) {
    fail(fmt::format("frame_rate_hz must be in (0.1, 1000], got {}", o.frame_rate_hz));
  }
  if (!(o.speed_m_per_s > 0.01 && o.speed_m_per_s <= 50)) {
    fail(fmt::format("speed_m_per_s must be in (0.01, 50], got {}", o.speed_m_per_s));
  }
  if (!(o.lateral_jitter_m >= 0 && o.lateral_jitter_m <= 2)) {
    fail(fmt::format("lateral_jitter_m must be in [0, 2], got {}", o.lateral_jitter_m));
  }
  if (!(o.odometry_noise >= 0 && o.odometry_noise <= 1)) {
    fail(fmt::format("odometry_noise must be in [0, 1], got {}", o.odometry_noise));
  }
  if (o.laps * kLap / (o.speed_m_per_s / o.frame_rate_hz) > 2e6) fail("too many frames (> 2e6)");
}

// ---------------------------------------------------------------------------------------------
// Camera geometry and the VO gains that match it.

struct Camera {
  int width, height;
  double f, cx, cy;
  explicit Camera(const SampleOptions& o)
      : width(o.width_px),
        height(o.height_px),
        f(0.5 * o.width_px / std::tan(kHorizontalFov / 2)),
        cx(0.5 * o.width_px),
        cy(0.5 * o.height_px) {}
  double HorizonRow() const { return cy - f * std::tan(kCameraPitch); }
  // Metres of forward travel per pixel of downward ground shift, u px below the centre.
  double MetresPerPixel(double u) const {
    const double beta = kCameraPitch + std::atan(u / f);
    const double s = std::sin(beta);
    return kCameraHeight / (s * s) * f / (f * f + u * u);
  }
};

SampleSequence Gains(const SampleOptions& o) {
  const Camera cam(o);
  constexpr int kPatch = 32, kRange = 10;  // the presets' VO patch size and offset range
  SampleSequence g;
  // Patch A: on the walls just above the horizon (its lower quarter sees far ground, which
  // shifts the same way under a pure rotation). Gain = d(yaw)/d(column) at the image centre
  // column of that row, for a rotation about the vertical axis of the pitched camera.
  const double row_a = std::clamp(std::round(cam.HorizonRow() - 0.25 * kPatch),
                                  kPatch / 2.0 + kRange, cam.height - kPatch / 2.0 - kRange);
  const double theta = std::atan((cam.cy - row_a) / cam.f);  // above the optical axis
  const double elevation = theta - kCameraPitch;
  g.yaw_gain_deg_per_px = std::cos(theta) / (cam.f * std::cos(elevation)) / kDeg;
  g.patch_a_center_y = row_a / cam.height;
  // Patch B: on the ground, at the row where the nominal step shifts the ground by about
  // kTargetGroundShiftPx (inside the VO search range with room for speed changes). Its top
  // stays below the image centre row (ground closer than ~4.5 m), its bottom inside the image.
  const double step = o.speed_m_per_s / o.frame_rate_hz;
  const double u_lo = kPatch / 2.0, u_hi = cam.height - cam.cy - kPatch / 2.0 - kRange - 1;
  double lo = u_lo, hi = std::max(u_lo, u_hi);
  // MetresPerPixel decreases with u: find u with MetresPerPixel(u) * target = step.
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (cam.MetresPerPixel(mid) * kTargetGroundShiftPx > step) lo = mid; else hi = mid;
  }
  const double row_b = std::round(cam.cy + 0.5 * (lo + hi));
  g.speed_gain_m_per_px = cam.MetresPerPixel(row_b - cam.cy);
  g.patch_b_center_y = row_b / cam.height;
  g.lap_length_m = kLap;
  return g;
}

// ---------------------------------------------------------------------------------------------
// The world and the ray caster.

struct PanelDesign {
  int pattern;
  Rgb c1, c2;
  double lambda, lambda2, phase, slope;
};

struct Pillar {
  double x, y, r, height;
  Rgb c1, c2;
  int pattern;
  double lambda;
};

struct RayDir {  // camera ray in the vehicle frame (forward, left, up), unit length
  double fwd, left, up;
  double omega;  // angular size of the pixel, rad
};

class Renderer {
 public:
  explicit Renderer(const SampleOptions& o) : cam_(o) {
    const uint64_t seed = o.seed;
    key_mask_ = Key(seed, 1);
    key_detail_ = Key(seed, 2);
    key_path_ = Key(seed, 3);
    key_disc_ = Key(seed, 4);
    key_wall_ = Key(seed, 5);
    key_cloud_ = Key(seed, 6);
    key_pillar_ = Key(seed, 7);
    BuildWorld(seed);
  }

  void Render(double x, double y, double yaw, cv::Mat* out) const {
    out->create(cam_.height, cam_.width, CV_8UC3);
    const double c = std::cos(yaw), s = std::sin(yaw);
    // Pillars in front of the camera, with per-frame constants of the ray-circle test.
    struct Near {
      const Pillar* p;
      double fx, fy, cc;
    };
    std::array<Near, 32> near{};
    int n_near = 0;
    for (const Pillar& p : pillars_) {
      const double fx = x - p.x, fy = y - p.y;
      if (-(fx * c + fy * s) < -p.r - 1.0) continue;  // behind the camera
      if (n_near < static_cast<int>(near.size())) near[n_near++] = {&p, fx, fy, fx * fx + fy * fy - p.r * p.r};
    }
    // Camera axes in the vehicle frame: optical (cp, 0, -sp), right (0, -1, 0), down (-sp, 0, -cp).
    const double sp = std::sin(kCameraPitch), cp = std::cos(kCameraPitch);
    for (int row = 0; row < cam_.height; ++row) {
      auto* px = out->ptr<uint8_t>(row);
      const double down = (row + 0.5 - cam_.cy) / cam_.f;
      const double fwd0 = cp - down * sp, up0 = -sp - down * cp, down2 = 1.0 + down * down;
      for (int col = 0; col < cam_.width; ++col, px += 3) {
        const double a = (col + 0.5 - cam_.cx) / cam_.f;  // right
        const double len = std::sqrt(down2 + a * a);
        const double inv = 1.0 / len;
        const RayDir r{fwd0 * inv, -a * inv, up0 * inv, inv / cam_.f};
        const RayDir* ray = &r;
        const double dx = c * ray->fwd - s * ray->left;
        const double dy = s * ray->fwd + c * ray->left;
        const double dz = ray->up;
        Rgb colour;
        double t = std::numeric_limits<double>::infinity();
        // Pillars.
        const Near* hit_p = nullptr;
        const double a2 = dx * dx + dy * dy;
        for (int i = 0; i < n_near; ++i) {
          const Near& n = near[i];
          const double b = n.fx * dx + n.fy * dy;
          if (b >= 0) continue;
          const double disc = b * b - a2 * n.cc;
          if (disc < 0) continue;
          const double th = (-b - std::sqrt(disc)) / a2;
          if (th <= 0 || th >= t) continue;
          const double z = kCameraHeight + th * dz;
          if (z < 0 || z > n.p->height) continue;
          t = th;
          hit_p = &n;
        }
        // Walls (the camera is always inside the arena) and ground.
        const double tx = dx > 1e-12 ? (kArenaHalfX - x) / dx
                          : dx < -1e-12 ? (-kArenaHalfX - x) / dx
                                        : std::numeric_limits<double>::infinity();
        const double ty = dy > 1e-12 ? (kArenaHalfY - y) / dy
                          : dy < -1e-12 ? (-kArenaHalfY - y) / dy
                                        : std::numeric_limits<double>::infinity();
        const double tw = std::min(tx, ty);
        const double tg = dz < -1e-12 ? kCameraHeight / -dz : std::numeric_limits<double>::infinity();
        if (hit_p && t < tw && t < tg) {
          colour = PillarColour(*hit_p->p, x + t * dx, y + t * dy, kCameraHeight + t * dz, dx, dy,
                                t * ray->omega);
        } else if (tg < tw) {
          t = tg;
          colour = GroundColour(x + t * dx, y + t * dy, t * ray->omega / std::sqrt(-dz));
        } else {
          const double z = kCameraHeight + tw * dz;
          if (z <= kWallHeight) {
            t = tw;
            const double hx = x + t * dx, hy = y + t * dy;
            const bool x_wall = tx < ty;
            const double cosi = std::max(0.05, std::abs(x_wall ? dx : dy));
            colour = WallColour(hx, hy, z, x_wall, dx > 0, dy > 0, t * ray->omega / std::sqrt(cosi));
          } else {
            colour = SkyColour(x, y, dx, dy, dz, ray->omega);
            t = std::numeric_limits<double>::infinity();
          }
        }
        // Light haze with distance.
        if (std::isfinite(t)) colour = Mixc(colour, haze_, 1.0 - std::exp(-t / 160.0));
        px[0] = ToByte(colour.b);
        px[1] = ToByte(colour.g);
        px[2] = ToByte(colour.r);
      }
    }
  }

 private:
  static uint8_t ToByte(double v) {
    const double s = std::clamp(v, 0.0, 1.0) * 255.0 + 0.5;
    return static_cast<uint8_t>(s);
  }

  void BuildWorld(uint64_t seed) {
    Random rnd(Mix(seed ^ 0x5A3F1E2D4C6B7A89ULL));
    // Ground materials: grass, dirt, gravel (slight seeded tint variation), track sand.
    grass_ = Hsv(rnd.Uniform(0.22, 0.30), rnd.Uniform(0.45, 0.6), rnd.Uniform(0.42, 0.52));
    dirt_ = Hsv(rnd.Uniform(0.06, 0.10), rnd.Uniform(0.45, 0.6), rnd.Uniform(0.40, 0.50));
    gravel_ = Hsv(rnd.Uniform(0.0, 1.0), rnd.Uniform(0.03, 0.10), rnd.Uniform(0.50, 0.60));
    sand_ = Hsv(rnd.Uniform(0.09, 0.13), rnd.Uniform(0.25, 0.35), rnd.Uniform(0.66, 0.74));
    haze_ = {0.78, 0.82, 0.86};
    // Wall panel designs: a pool smaller than the panel count, so designs repeat (aliasing).
    constexpr int kDesigns = 15;
    std::vector<PanelDesign> pool;
    for (int i = 0; i < kDesigns; ++i) {
      PanelDesign d;
      d.pattern = i < 9 ? i : rnd.Index(9);  // every pattern at least once
      const double hue = rnd.Uniform();
      d.c1 = Hsv(hue, rnd.Uniform(0.3, 0.8), rnd.Uniform(0.25, 0.55));
      d.c2 = Hsv(std::fmod(hue + rnd.Uniform(0.05, 0.5), 1.0), rnd.Uniform(0.1, 0.6),
                 rnd.Uniform(0.65, 0.95));
      d.lambda = rnd.Uniform(0.5, 1.4);
      d.lambda2 = rnd.Uniform(0.6, 1.6);
      d.phase = rnd.Uniform();
      d.slope = rnd.Uniform(0.5, 1.5) * (rnd.Uniform() < 0.5 ? -1 : 1);
      pool.push_back(d);
    }
    panels_.resize(kPanels);
    for (int i = 0; i < kPanels; ++i) {
      int pick = rnd.Index(kDesigns);
      if (i > 0 && pick == panel_index_.back()) pick = (pick + 1) % kDesigns;  // no twins side by side
      panel_index_.push_back(pick);
    }
    // One run of three panels copied elsewhere: a strong alias between two places.
    const int from = rnd.Index(kPanels);
    const int to = (from + kPanels / 2 + rnd.Index(5) - 2 + kPanels) % kPanels;
    for (int k = 0; k < 3; ++k) panel_index_[(to + k) % kPanels] = panel_index_[(from + k) % kPanels];
    for (int i = 0; i < kPanels; ++i) panels_[i] = pool[panel_index_[i]];
    // Pillars: off the route (>= 3.5 m from the centre line, never in the forward view close
    // ahead of the vehicle) and away from the walls.
    std::vector<RoutePoint> route;
    for (double rs = 0; rs < kLap; rs += 0.5) route.push_back(RouteAt(rs));
    int tries = 0;
    while (pillars_.size() < 12 && tries++ < 10000) {
      Pillar p;
      p.x = rnd.Uniform(-kArenaHalfX + 2, kArenaHalfX - 2);
      p.y = rnd.Uniform(-kArenaHalfY + 2, kArenaHalfY - 2);
      p.r = rnd.Uniform(0.25, 0.7);
      p.height = rnd.Uniform(2.5, 6.0);
      const double hue = rnd.Uniform();
      p.c1 = Hsv(hue, rnd.Uniform(0.5, 0.9), rnd.Uniform(0.35, 0.7));
      p.c2 = Hsv(std::fmod(hue + 0.5, 1.0), rnd.Uniform(0.0, 0.3), rnd.Uniform(0.75, 0.95));
      p.pattern = rnd.Index(3);
      p.lambda = rnd.Uniform(0.3, 0.9);
      if (std::abs(RouteSdf(p.x, p.y)) < 3.5 + p.r) continue;
      bool ok = true;
      for (const Pillar& q : pillars_) {
        if (std::hypot(p.x - q.x, p.y - q.y) < 3.0 + p.r + q.r) ok = false;
      }
      for (size_t k = 0; ok && k < route.size(); ++k) {
        const RoutePoint& rp = route[k];
        const double ex = p.x - rp.x, ey = p.y - rp.y;
        const double fwd = ex * std::cos(rp.heading) + ey * std::sin(rp.heading);
        const double lat = -ex * std::sin(rp.heading) + ey * std::cos(rp.heading);
        if (fwd > 0 && fwd < 8.0 && std::abs(lat) < 2.5 + p.r) ok = false;
      }
      if (ok) pillars_.push_back(p);
    }
  }

  Rgb GroundColour(double x, double y, double fp) const {
    // Large material patches.
    const double m = 0.5 + 0.8 * Fbm(key_mask_, x, y, 14.0, 2, 0.5, fp);
    const double w_grass = SmoothStep(0.54, 0.64, m);
    const double w_dirt = SmoothStep(0.44, 0.34, m);
    Rgb base = Mixc(Mixc(gravel_, grass_, w_grass), dirt_, w_dirt);
    const double detail = Fbm(key_detail_, x, y, 2.0, 4, 0.75, fp);
    base = base * (1.0 + 0.55 * detail);
    // Gravel track along the route.
    const double dr = std::abs(RouteSdf(x, y));
    const double edge = std::max(0.1, fp);
    const double wobble = 0.25 * (2 * ValueNoise(key_path_, x / 3.0, y / 3.0) - 1);
    const double w_path = 1.0 - SmoothStep(1.4 - edge, 1.4 + edge, dr + wobble);
    if (w_path > 0) {
      const double grit = Fbm(key_path_ + 10, x, y, 0.4, 3, 0.9, fp);
      base = Mixc(base, sand_ * (1.0 + 0.35 * detail + 0.55 * grit), w_path);
    }
    // Scattered discs (puddles, plates): at most one per 6 m cell, inside the cell, off the track.
    constexpr double kCell = 6.0;
    const double fx = std::floor(x / kCell), fy = std::floor(y / kCell);
    const uint64_t h = Mix(key_disc_ ^ (static_cast<uint64_t>(static_cast<int64_t>(fx)) * 0x9E3779B97F4A7C15ULL) ^
                           (static_cast<uint64_t>(static_cast<int64_t>(fy)) * 0xC2B2AE3D27D4EB4FULL));
    if (Unit(h) < 0.5) {
      const uint64_t h2 = Mix(h), h3 = Mix(h2), h4 = Mix(h3);
      const double r = 0.5 + 1.3 * Unit(h2);
      const double ccx = fx * kCell + r + (kCell - 2 * r) * Unit(h3);
      const double ccy = fy * kCell + r + (kCell - 2 * r) * Unit(h4);
      const double dist = std::sqrt((x - ccx) * (x - ccx) + (y - ccy) * (y - ccy));
      const double w = 1.0 - SmoothStep(r - edge, r + edge, dist);
      // Beside the track, not on it: nothing big and dark rushes under the camera.
      if (w > 0 && std::abs(RouteSdf(ccx, ccy)) > r + 2.0) {
        const double kind = Unit(Mix(h4));
        const Rgb tint = kind < 0.4 ? Rgb{0.18, 0.2, 0.24} : (kind < 0.7 ? Rgb{0.75, 0.72, 0.62} : Rgb{0.55, 0.25, 0.2});
        base = Mixc(base, tint * (1.0 + 0.3 * detail), w);
      }
    }
    // Darker near the walls (ambient occlusion).
    const double dw = std::min(kArenaHalfX - std::abs(x), kArenaHalfY - std::abs(y));
    return base * (1.0 - 0.4 * std::exp(-std::max(dw, 0.0) / 0.8));
  }

  Rgb WallColour(double x, double y, double z, bool x_wall, bool pos_x, bool pos_y, double fp) const {
    // Perimeter coordinate, CCW from the south-west corner.
    double p, shade;
    if (!x_wall && !pos_y) {
      p = x + kArenaHalfX;
      shade = 0.95;  // south wall, faces north (towards the sun's side)
    } else if (x_wall && pos_x) {
      p = 2 * kArenaHalfX + (y + kArenaHalfY);
      shade = 0.7;
    } else if (!x_wall) {
      p = 2 * kArenaHalfX + 2 * kArenaHalfY + (kArenaHalfX - x);
      shade = 0.55;
    } else {
      p = 4 * kArenaHalfX + 2 * kArenaHalfY + (kArenaHalfY - y);
      shade = 0.85;
    }
    const int idx = std::clamp(static_cast<int>(p / kPanelWidth), 0, kPanels - 1);
    const double u = p - idx * kPanelWidth;
    const PanelDesign& d = panels_[idx];
    double v = 0.5;
    switch (d.pattern) {
      case 0: v = Wave(z + d.phase * d.lambda, d.lambda, fp); break;            // horizontal bands
      case 1: v = Wave(u + d.phase * d.lambda, d.lambda * 0.7, fp); break;      // vertical stripes
      case 2:                                                                    // checker
        v = 0.5 + (Wave(u, d.lambda, fp) - 0.5) * (Wave(z, d.lambda, fp) - 0.5) * 4.0;
        break;
      case 3: v = Wave(u + z * d.slope, d.lambda, fp); break;                   // diagonal
      case 4: {                                                                  // windows
        const double a = Wave(u + 0.25 * d.lambda2, d.lambda2, fp);
        const double b = Wave(z - 0.6 + 0.25 * d.lambda, d.lambda, fp);
        v = (z > 0.6 && z < 3.0) ? std::min(a, b) : 0.0;
        break;
      }
      case 5: {                                                                  // round emblem
        const double r = std::sqrt((u - 2.5) * (u - 2.5) + (z - 1.8) * (z - 1.8)) - (0.8 + 0.5 * d.phase);
        v = 1.0 - SmoothStep(-std::max(0.05, fp), std::max(0.05, fp), r);
        break;
      }
      case 6: {                                                                  // diamond
        const double r = std::abs(u - 2.5) + std::abs(z - 1.7) - (1.0 + 0.6 * d.phase);
        v = 1.0 - SmoothStep(-std::max(0.05, fp), std::max(0.05, fp), r);
        break;
      }
      case 7: v = Clamp01(0.5 + 0.9 * Fbm(key_wall_ + 20, p, z, 1.6, 3, 0.6, fp)); break;  // blotches
      default: {                                                                 // two-tone split
        const double e = std::max(0.05, fp);
        v = SmoothStep(-e, e, z - (1.0 + 1.5 * d.phase) - 0.3 * std::sin(2 * kPi * u / 5.0 * d.slope));
        break;
      }
    }
    Rgb col = Mixc(d.c1, d.c2, v);
    col = col * (1.0 + 0.3 * Fbm(key_wall_, p, z, 0.8, 3, 0.7, fp));
    // Baseboard and top cap, common to all panels.
    const double e = std::max(0.03, fp);
    col = Mixc(Rgb{0.2, 0.2, 0.21}, col, SmoothStep(0.3 - e, 0.3 + e, z));
    col = Mixc(col, Rgb{0.82, 0.82, 0.8}, SmoothStep(3.3 - e, 3.3 + e, z));
    // Dark seams between panels.
    const double seam = std::min(u, kPanelWidth - u);
    const double se = std::max(0.03, fp);
    col = col * (0.35 + 0.65 * SmoothStep(0.08 - se, 0.08 + se, seam));
    return col * shade;
  }

  Rgb PillarColour(const Pillar& p, double hx, double hy, double z, double dx, double dy,
                   double fp) const {
    const double nx = (hx - p.x) / p.r, ny = (hy - p.y) / p.r;
    const double cosi = std::max(0.1, std::abs(nx * dx + ny * dy));
    fp /= std::sqrt(cosi);
    const double ang = std::atan2(ny, nx);
    const double u = ang * p.r;
    double v;
    switch (p.pattern) {
      case 0: v = Wave(z, p.lambda, fp); break;                               // rings
      case 1: v = Wave(ang / (2 * kPi) * 6.0, 1.0, fp / (2 * kPi * p.r / 6.0)); break;  // 6 stripes
      default: v = z > p.height * 0.6 ? 1.0 : 0.0; break;                     // two-tone
    }
    Rgb col = Mixc(p.c1, p.c2, v);
    col = col * (1.0 + 0.25 * Fbm(key_pillar_, u, z, 0.5, 3, 0.7, fp));
    // Sun from azimuth 35 deg, elevation 50 deg; wraparound diffuse plus ambient.
    const double sx = std::cos(50 * kDeg) * std::cos(35 * kDeg), sy = std::cos(50 * kDeg) * std::sin(35 * kDeg);
    const double lambert = std::max(0.0, (nx * sx + ny * sy) / std::cos(50 * kDeg));
    return col * (0.45 + 0.6 * lambert);
  }

  Rgb SkyColour(double x, double y, double dx, double dy, double dz, double omega) const {
    const double e = std::max(dz, 0.0);
    Rgb col = Mixc(Rgb{0.80, 0.85, 0.90}, Rgb{0.30, 0.50, 0.85}, std::sqrt(e));
    if (dz > 0.03) {
      constexpr double kCloudHeight = 60.0;
      const double t = (kCloudHeight - kCameraHeight) / dz;
      const double c = Fbm(key_cloud_, x + t * dx, y + t * dy, 40.0, 3, 0.5, t * omega / std::sqrt(dz));
      col = Mixc(col, Rgb{0.95, 0.95, 0.96}, 0.8 * SmoothStep(0.05, 0.45, c) * SmoothStep(0.03, 0.15, dz));
    }
    return col;
  }

  Camera cam_;
  uint64_t key_mask_, key_detail_, key_path_, key_disc_, key_wall_, key_cloud_, key_pillar_;
  Rgb grass_, dirt_, gravel_, sand_, haze_;
  std::vector<PanelDesign> panels_;
  std::vector<int> panel_index_;
  std::vector<Pillar> pillars_;
};

// The speed gain, measured. The formula at patch B's centre row is exact for that row only:
// the ground under the 32 px patch is 2 to 4.5 m away, so a forward step moves its top rows
// about four times less than its bottom rows, and SAD matching settles on a shift below the
// centre row's. So the gain is fitted to what the project's visual odometry measures on
// rendered forward steps (several places around the route, steps around the nominal one):
// gain = sum(step * dy) / sum(dy^2). Deterministic like everything else.
void CalibrateSpeedGain(const SampleOptions& o, const Renderer& renderer, SampleSequence* g) {
  ratslam::VisualOdometryParams vp = ratslam::AerialPreset().odometry;
  vp.image_width_px = o.width_px;
  vp.image_height_px = o.height_px;
  vp.patch_a_center_y = g->patch_a_center_y;
  vp.patch_b_center_y = g->patch_b_center_y;
  const double nominal = o.speed_m_per_s / o.frame_rate_hz;
  double sxy = 0, syy = 0;
  cv::Mat bgr, base, moved;
  constexpr int kPlaces = 8;
  for (int k = 0; k < kPlaces; ++k) {
    const RoutePoint p = RouteAt((k + 0.5) * kLap / kPlaces);
    renderer.Render(p.x, p.y, p.heading, &bgr);
    cv::cvtColor(bgr, base, cv::COLOR_BGR2GRAY);
    for (const double f : {0.6, 0.8, 1.0, 1.2}) {
      const double step = f * nominal;
      renderer.Render(p.x + step * std::cos(p.heading), p.y + step * std::sin(p.heading), p.heading, &bgr);
      cv::cvtColor(bgr, moved, cv::COLOR_BGR2GRAY);
      ratslam::VisualOdometry vo(vp);
      vo.Process(base);
      const ratslam::VisualOdometryResult r = vo.Process(moved);
      sxy += step * r.patch_b_dy_px;
      syy += static_cast<double>(r.patch_b_dy_px) * r.patch_b_dy_px;
    }
  }
  g->speed_gain_formula_m_per_px = g->speed_gain_m_per_px;
  if (syy > 0 && sxy > 0) g->speed_gain_m_per_px = sxy / syy;
}

// ---------------------------------------------------------------------------------------------
// Files.

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw std::runtime_error("sample: cannot write " + path.string());
}

std::string Readme(const SampleOptions& o, const SampleSequence& s) {
  const Camera cam(o);
  return fmt::format(
      "ratsim built-in sample sequence\n"
      "===============================\n"
      "\n"
      "A synthetic image sequence for `ratsim replay`, rendered by ray casting without a\n"
      "simulator. Same options and seed give byte-identical files.\n"
      "\n"
      "Options: seed {seed}, laps {laps}, {w}x{h} px, {rate} Hz, nominal speed {speed} m/s,\n"
      "lateral jitter {jit} m, odometry noise {noise}.\n"
      "Frames: {frames}; lap length {lap:.3f} m (centre line); route driven {route:.3f} m.\n"
      "\n"
      "World\n"
      "  Arena 50 x 40 m (x in [-25, 25], y in [-20, 20]) with 3.5 m walls of 5 m panels\n"
      "  (seeded designs drawn from a smaller pool, so similar panels recur; one run of three\n"
      "  panels is copied to a second place). Ground: seeded multi-scale value noise, grass /\n"
      "  dirt / gravel patches, a gravel track along the route, scattered discs. A dozen seeded\n"
      "  pillars stand at least 3.5 m off the route. Sky gradient with faint clouds.\n"
      "  Route: rounded rectangle 36 x 26 m, corner radius 8 m, centred on the origin, driven\n"
      "  counter-clockwise from (0, -13) heading +x. Every lap follows it with a different\n"
      "  smooth lateral offset (up to the jitter) and slightly different speed (a few %).\n"
      "\n"
      "Camera\n"
      "  Forward-facing pinhole, 1.2 m above the ground, pitched down 15 deg, horizontal field\n"
      "  of view 90 deg (focal length {f:.3f} px, principal point at the image centre, square\n"
      "  pixels). The horizon is at row {hor:.1f}.\n"
      "\n"
      "Files\n"
      "  images/NNNNNN.png   8-bit BGR PNG, one per frame, at timestamp NNNNNN / rate.\n"
      "  groundtruth.txt     TUM format \"timestamp tx ty tz qx qy qz qw\": the vehicle frame on\n"
      "                      the ground (tz = 0, x forward, z up), yaw-only quaternion; metres,\n"
      "                      seconds. The camera is 1.2 m above it.\n"
      "  odometry.csv        timestamp_s,translation_m,rotation_rad: wheel odometry since the\n"
      "                      previous frame (first row 0,0), noisy: translation * (1 + n1 * noise),\n"
      "                      rotation * (1 + n2 * noise) + n3 * noise * 0.05 rad/m * translation,\n"
      "                      n1..n3 standard normal (seeded).\n"
      "  params.json         visual odometry settings matching the camera, to layer over the\n"
      "                      aerial preset: yaw gain {yaw:.6f} deg/px at patch A (row {ra:.0f},\n"
      "                      on the walls just above the horizon), speed gain {spd:.6f} m/px at\n"
      "                      patch B (row {rb:.0f}, on the ground; the nominal step moves it\n"
      "                      about {shift:.0f} px). The speed gain is measured with the project's\n"
      "                      visual odometry on rendered forward steps: the ground under the\n"
      "                      patch is 2 to 4.5 m away, so its rows move by different amounts and\n"
      "                      the matched shift is below the centre row's. The centre-row formula\n"
      "                      h / sin^2(beta) * f / (f^2 + u^2) gives {spf:.6f} m/px.\n"
      "                      templates.default_threshold {td:g}: on this world, lap 2 recalls\n"
      "                      lap 1 at every frame with expectation (0.85 without) and no recall\n"
      "                      lands more than 5 m from where its template was learnt.\n"
      "\n"
      "The route's corners turn about {turn:.1f} deg per frame at the nominal speed; the visual\n"
      "odometry searches +-10 px, so keep speed / rate below about 0.6 m per frame.\n",
      fmt::arg("seed", o.seed), fmt::arg("laps", o.laps), fmt::arg("w", o.width_px),
      fmt::arg("h", o.height_px), fmt::arg("rate", o.frame_rate_hz),
      fmt::arg("speed", o.speed_m_per_s), fmt::arg("jit", o.lateral_jitter_m),
      fmt::arg("noise", o.odometry_noise), fmt::arg("frames", s.frames),
      fmt::arg("lap", s.lap_length_m), fmt::arg("route", s.route_length_m), fmt::arg("f", cam.f),
      fmt::arg("hor", cam.HorizonRow()), fmt::arg("yaw", s.yaw_gain_deg_per_px),
      fmt::arg("ra", s.patch_a_center_y * o.height_px), fmt::arg("spd", s.speed_gain_m_per_px),
      fmt::arg("spf", s.speed_gain_formula_m_per_px),
      fmt::arg("rb", s.patch_b_center_y * o.height_px), fmt::arg("td", kSampleDefaultThreshold),
      fmt::arg("shift", o.speed_m_per_s / o.frame_rate_hz / s.speed_gain_m_per_px),
      fmt::arg("turn", o.speed_m_per_s / o.frame_rate_hz / kRouteRadius / kDeg));
}

fs::path PartialDir(const fs::path& out_dir) {
  static std::atomic<unsigned> counter{0};
  for (;;) {
    const fs::path p = out_dir / fmt::format(".partial-{:x}-{:x}", static_cast<unsigned long>(RATSIM_GETPID()),
                                             counter.fetch_add(1));
    if (!fs::exists(p)) return p;
  }
}

}  // namespace

SampleSequence SampleCameraGains(const SampleOptions& options) {
  Validate(options);
  SampleSequence g = Gains(options);
  CalibrateSpeedGain(options, Renderer(options), &g);
  g.route_length_m = options.laps * kLap;
  return g;
}

SamplePose SampleRoutePose(double s_m) {
  const RoutePoint p = RouteAt(s_m);
  SamplePose pose;
  pose.x_m = p.x;
  pose.y_m = p.y;
  pose.yaw_rad = ratsim::geometry::WrapAngle(p.heading);
  pose.distance_m = s_m;
  return pose;
}

std::vector<SamplePose> SampleTrajectory(const SampleOptions& options) {
  Validate(options);
  const Variation var{Key(options.seed, 100), Key(options.seed, 101), options.lateral_jitter_m};
  const double total = options.laps * kLap;
  const double dt = 1.0 / options.frame_rate_hz;
  std::vector<SamplePose> poses;
  double d = 0;
  for (int64_t i = 0; d < total; ++i) {
    SamplePose p;
    p.timestamp_s = static_cast<double>(i) * dt;
    p.distance_m = d;
    var.Position(d, &p.x_m, &p.y_m);
    double xa, ya, xb, yb;  // heading along the actual (offset) path
    var.Position(d - 0.05, &xa, &ya);
    var.Position(d + 0.05, &xb, &yb);
    p.yaw_rad = std::atan2(yb - ya, xb - xa);
    poses.push_back(p);
    // Midpoint step of the speed profile.
    const double v0 = options.speed_m_per_s * var.SpeedFactor(d);
    d += options.speed_m_per_s * var.SpeedFactor(d + 0.5 * v0 * dt) * dt;
  }
  return poses;
}

struct SampleRenderer::Impl {
  explicit Impl(const SampleOptions& o) : renderer((Validate(o), o)) {}
  Renderer renderer;
};
SampleRenderer::SampleRenderer(const SampleOptions& options) : impl_(std::make_unique<Impl>(options)) {}
SampleRenderer::~SampleRenderer() = default;
SampleRenderer::SampleRenderer(SampleRenderer&&) noexcept = default;
SampleRenderer& SampleRenderer::operator=(SampleRenderer&&) noexcept = default;
void SampleRenderer::Render(double x_m, double y_m, double yaw_rad, cv::Mat* out) const {
  impl_->renderer.Render(x_m, y_m, yaw_rad, out);
}
cv::Mat SampleRenderer::Render(double x_m, double y_m, double yaw_rad) const {
  cv::Mat image;
  impl_->renderer.Render(x_m, y_m, yaw_rad, &image);
  return image;
}

cv::Mat RenderSampleFrame(const SampleOptions& options, double x_m, double y_m, double yaw_rad) {
  return SampleRenderer(options).Render(x_m, y_m, yaw_rad);
}

SampleSequence WriteSample(const SampleOptions& options, const fs::path& out_dir) {
  Validate(options);
  const std::vector<SamplePose> poses = SampleTrajectory(options);
  SampleSequence seq = Gains(options);
  seq.frames = static_cast<int>(poses.size());
  seq.route_length_m = options.laps * kLap;

  std::error_code ec;
  const bool created = !fs::exists(out_dir);
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw std::runtime_error("sample: cannot create directory " + out_dir.string() +
                             (ec ? ": " + ec.message() : ""));
  }
  const fs::path partial = PartialDir(out_dir);
  const char* const kEntries[] = {"images", "groundtruth.txt", "odometry.csv", "params.json",
                                  "README.txt"};
  try {
    fs::create_directories(partial / "images");

    // Images, rendered by a few threads (each frame depends on its pose only).
    const Renderer renderer(options);
    CalibrateSpeedGain(options, renderer, &seq);
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const int workers = static_cast<int>(std::min<unsigned>(std::min(hw, 8u), static_cast<unsigned>(poses.size())));
    std::atomic<int> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto work = [&] {
      cv::Mat image;
      for (int i = next++; i < seq.frames && !failed; i = next++) {
        try {
          renderer.Render(poses[i].x_m, poses[i].y_m, poses[i].yaw_rad, &image);
          WritePng(partial / "images" / fmt::format("{:06d}.png", i), image, {/*compression=*/3});
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
          failed = true;
        }
      }
    };
    std::vector<std::thread> threads;
    for (int k = 1; k < workers; ++k) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
    if (error) std::rethrow_exception(error);

    // Ground truth.
    std::string gt = "# timestamp tx ty tz qx qy qz qw\n";
    for (const SamplePose& p : poses) {
      gt += fmt::format("{:.6f} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}\n", p.timestamp_s,
                        p.x_m, p.y_m, 0.0, 0.0, 0.0, std::sin(p.yaw_rad / 2), std::cos(p.yaw_rad / 2));
    }
    WriteText(partial / "groundtruth.txt", gt);

    // Noisy wheel odometry.
    Random rnd(Mix(options.seed ^ 0x0D0E7E11A5C0FFEEULL));
    std::string odo = "timestamp_s,translation_m,rotation_rad\n";
    for (size_t i = 0; i < poses.size(); ++i) {
      double trans = 0, rot = 0;
      if (i > 0) {
        const double n1 = rnd.Gaussian(), n2 = rnd.Gaussian(), n3 = rnd.Gaussian();
        const double dtr = std::hypot(poses[i].x_m - poses[i - 1].x_m, poses[i].y_m - poses[i - 1].y_m);
        const double drot = ratsim::geometry::WrapAngle(poses[i].yaw_rad - poses[i - 1].yaw_rad);
        trans = dtr * (1 + options.odometry_noise * n1);
        rot = drot * (1 + options.odometry_noise * n2) + options.odometry_noise * 0.05 * dtr * n3;
      }
      odo += fmt::format("{:.6f},{:.9f},{:.9f}\n", poses[i].timestamp_s, trans, rot);
    }
    WriteText(partial / "odometry.csv", odo);

    WriteText(partial / "params.json",
              fmt::format("{{\n  \"odometry\": {{\n"
                          "    \"image_width_px\": {},\n"
                          "    \"image_height_px\": {},\n"
                          "    \"yaw_gain_deg_per_px\": {:.9g},\n"
                          "    \"speed_gain_m_per_px\": {:.9g},\n"
                          "    \"patch_a_center_x\": 0.5,\n"
                          "    \"patch_a_center_y\": {:.9g},\n"
                          "    \"patch_b_center_x\": 0.5,\n"
                          "    \"patch_b_center_y\": {:.9g}\n"
                          "  }},\n"
                          "  \"templates\": {{\n"
                          "    \"default_threshold\": {:.9g}\n"
                          "  }}\n}}\n",
                          options.width_px, options.height_px, seq.yaw_gain_deg_per_px,
                          seq.speed_gain_m_per_px, seq.patch_a_center_y, seq.patch_b_center_y,
                          kSampleDefaultThreshold));
    WriteText(partial / "README.txt", Readme(options, seq));

    // Move into place, replacing an earlier sample.
    for (const char* name : kEntries) {
      fs::remove_all(out_dir / name);
      fs::rename(partial / name, out_dir / name);
    }
    fs::remove(partial);
  } catch (...) {
    fs::remove_all(partial, ec);
    if (created) fs::remove(out_dir, ec);  // only if empty
    throw;
  }
  return seq;
}

}  // namespace ratsim
