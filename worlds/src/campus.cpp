#include "ratsim/worlds/campus.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "catalog_entry.h"
#include "indoor_mesh.h"
#include "ratsim/geometry/angles.h"
#include "ratsim/sim/lights.h"
#include "ratsim/worlds/lab.h"

namespace ratsim::worlds {
namespace {

using namespace indoor;

constexpr double kCeil = 2.8;
constexpr double kSun = 0.75, kIndoor = 0.45, kLamp = 0.6, kDayAmbient = 0.36, kNightAmbient = 0.06;
// Corridor lights (x, y): two per long corridor, one in the lobby.
const double kIndoorLights[5][2] = {{11, 0}, {29, 0}, {11, 10}, {29, 10}, {42, 5}};
const double kLamps[2][2] = {{56, -4}, {72, 22}};

// Tones with hue tints; their luminances are spread so grayscale templates tell them apart.
const cv::Scalar kTints[8] = {{0.8, 1.0, 1.25}, {1.25, 1.0, 0.8}, {0.85, 1.15, 0.85}, {1, 1, 1},
                              {1.2, 0.95, 0.95}, {0.75, 0.95, 1.3}, {1.1, 1.1, 0.8}, {0.9, 0.9, 1.1}};
cv::Scalar Grey(double g) { return cv::Scalar(g, g, g); }
cv::Scalar Tint(double lum, const cv::Scalar& tint) {  // BGR of luminance ~lum with a hue tint
  const double l = 0.114 * tint[0] + 0.587 * tint[1] + 0.299 * tint[2];
  return cv::Scalar(std::min(255.0, lum * tint[0] / l), std::min(255.0, lum * tint[1] / l), std::min(255.0, lum * tint[2] / l));
}
cv::Scalar Tint(double lum, int tint) { return Tint(lum, kTints[static_cast<size_t>(tint % 8)]); }
// A random tinted tone (two draws, in order).
cv::Scalar RandomTone(Rng& rng, double lo, double hi) {
  const double lum = rng.In(lo, hi);
  return Tint(lum, rng.Int(0, 7));
}
struct Tiles {
  std::vector<int> wall_low, wall_high, posters, facades, leaves, doors, floors, ceilings, pavings, windows, art;
  std::vector<std::array<int, 2>> sections;  // per corridor section palette: dado with colour band, upper wall
  int plain, notice, notice2, panel, trunk, hedge, bench, metal, facade_own, roof, bin, lamp_head;
  int vending, coffee, extinguisher, display, kiosk, awning, stone, water, bronze, mulch, flowers, map_board, flag;
};

void PaintFacade(cv::Mat roi, double wall_grey, double glass_grey, Rng& rng, int style = 0) {
  // One bay of 3 x 3.5 m: wall, a window with frame and sill (style 1: a wide ribbon window,
  // style 2: two narrow windows).
  const cv::Scalar wall(wall_grey * rng.In(0.9, 1.05), wall_grey * rng.In(0.95, 1.05), wall_grey * rng.In(0.95, 1.1));
  PaintPlaster(roi, wall, 8, rng);
  const int n = roi.rows;
  const cv::Scalar frame(wall_grey * 0.5, wall_grey * 0.5, wall_grey * 0.5);
  const cv::Scalar glass(glass_grey, glass_grey * 1.05, glass_grey * 0.95);
  auto window = [&](cv::Point a, cv::Point b) {
    cv::rectangle(roi, a, b, glass, cv::FILLED);
    cv::rectangle(roi, a, b, frame, 6);
    cv::rectangle(roi, cv::Point(a.x - 6, b.y), cv::Point(b.x + 6, b.y + 10), cv::Scalar(200, 200, 200), cv::FILLED);
    if (rng.Chance(0.4))  // blinds drawn in some windows
      cv::rectangle(roi, cv::Point(a.x + 4, a.y + 4), cv::Point(b.x - 4, a.y + static_cast<int>((b.y - a.y) * rng.In(0.2, 0.9))),
                    cv::Scalar(200, 205, 210), cv::FILLED);
  };
  if (style == 1) {
    window(cv::Point(0, n * 30 / 100), cv::Point(n - 1, n * 75 / 100));
  } else if (style == 2) {
    window(cv::Point(n * 10 / 100, n * 20 / 100), cv::Point(n * 40 / 100, n * 85 / 100));
    window(cv::Point(n * 60 / 100, n * 20 / 100), cv::Point(n * 90 / 100, n * 85 / 100));
  } else {
    const cv::Point a(n * 15 / 100, n * 25 / 100), b(n * 85 / 100, n * 80 / 100);
    window(a, b);
    cv::line(roi, cv::Point(n / 2, a.y), cv::Point(n / 2, b.y), frame, 5);
  }
}

class CampusBuilder {
 public:
  CampusBuilder(std::uint64_t seed, Atlas* atlas)
      : seed_(seed), in_(atlas), out_(atlas), ceiling_(atlas), panels_(atlas), rng_(Hash(seed, 77)) {}
  std::string Build(const std::string& atlas_path, const std::string& grass_path, const Tiles& t);

 private:
  struct Section { double x0, x1; int palette; };
  struct Keep { double x, y, r; };  // discs kept free of trees

  void Collide(const Vec3& c, const Vec3& h, double yaw) {
    collision_ += "    <geom type=\"box\" group=\"" + std::to_string(kCollisionGeomGroup) +
                  "\" rgba=\"0 0 0 0.004\" pos=\"" + Fmt3(c) + "\" size=\"" + Fmt3(h) +
                  "\" euler=\"0 0 " + FixedDecimals(yaw, 4) + "\"/>\n";
  }
  // A wall box; `skip` faces (corridor sides) are left out and painted by Sections instead.
  void WallBox(double x0, double x1, double y0, double y1, const Tiles& t, int skip_a = -1, int skip_b = -1) {
    const FaceTex low = Repeat(t.wall_low, 1.0, 1.1, Hash(seed_, static_cast<std::uint64_t>(x0 * 10), static_cast<std::uint64_t>(y0 * 10)));
    const FaceTex high = Repeat(t.wall_high, 1.0, kCeil - 1.1, Hash(seed_, 5));
    const Vec3 c = {(x0 + x1) / 2, (y0 + y1) / 2, 0};
    const Vec3 h = {(x1 - x0) / 2, (y1 - y0) / 2, 0};
    std::array<FaceTex, 6> lf = {low, low, low, low, Stretch(t.plain), Stretch(t.plain)};
    std::array<FaceTex, 6> hf = {high, high, high, high, Stretch(t.plain), Stretch(t.plain)};
    for (int s : {skip_a, skip_b})
      if (s >= 0) lf[static_cast<size_t>(s)] = hf[static_cast<size_t>(s)] = FaceTex{};
    in_.AddBox({c[0], c[1], 0.55}, {h[0], h[1], 0.55}, 0, lf);
    in_.AddBox({c[0], c[1], 1.1 + (kCeil - 1.1) / 2}, {h[0], h[1], (kCeil - 1.1) / 2}, 0, hf);
    Collide({c[0], c[1], kCeil / 2}, {h[0], h[1], kCeil / 2}, 0);
  }
  // The corridor face of a wall at y_face (room side +ny), painted section by section between x0 and x1.
  void SectionFace(double y_face, double ny, std::vector<Section> secs, double x0, double x1, const Tiles& t) {
    const Vec3 right = {-ny, 0, 0}, up = {0, 0, 1};
    for (Section s : secs) {
      s.x0 = std::max(s.x0, x0);
      s.x1 = std::min(s.x1, x1);
      if (s.x1 <= s.x0) continue;
      const auto& p = t.sections[static_cast<size_t>(s.palette)];
      const double cx = (s.x0 + s.x1) / 2, w = s.x1 - s.x0;
      in_.AddRect({cx, y_face, 0.55}, right, up, w, 1.1, Repeat({p[0]}, 1.0, 1.1));
      in_.AddRect({cx, y_face, 1.1 + (kCeil - 1.1) / 2}, right, up, w, kCeil - 1.1, Repeat({p[1]}, 1.0, kCeil - 1.1));
    }
  }
  // A thin item on a wall face at x (along the wall) whose room side is +ny (1 or -1).
  void OnWallY(double y_face, double ny, double x, double z0, double w, double hgt, double d, int tile) {
    const Vec3 c = {x, y_face + ny * d / 2, z0 + hgt / 2};
    in_.AddBox(c, {d / 2, w / 2, hgt / 2}, std::atan2(ny, 0.0),
               {Stretch(tile), Stretch(t_->plain), Stretch(t_->plain), Stretch(t_->plain), Stretch(t_->plain), Stretch(t_->plain)});
  }
  void OnWallX(double x_face, double nx, double y, double z0, double w, double hgt, double d, int tile) {
    const Vec3 c = {x_face + nx * d / 2, y, z0 + hgt / 2};
    in_.AddBox(c, {d / 2, w / 2, hgt / 2}, nx > 0 ? 0.0 : geometry::kPi,
               {Stretch(tile), Stretch(t_->plain), Stretch(t_->plain), Stretch(t_->plain), Stretch(t_->plain), Stretch(t_->plain)});
  }
  // A free-standing cabinet against a wall (vending machine, display case), with a collision box.
  void Cabinet(double y_face, double ny, double x, double w, double depth, double hgt, int front, int body) {
    const Vec3 c = {x, y_face + ny * depth / 2, hgt / 2};
    in_.AddBox(c, {depth / 2, w / 2, hgt / 2}, std::atan2(ny, 0.0),
               {Stretch(front), Stretch(body), Stretch(body), Stretch(body), Stretch(body), FaceTex{}});
    Collide(c, {w / 2, depth / 2, hgt / 2}, 0);
  }
  std::vector<Section> Sections(double x0, double x1, const std::vector<int>& order, size_t& next) {
    std::vector<Section> s;
    double x = x0;
    while (x < x1) {
      double e = x + rng_.In(7, 12);
      if (e > x1 - 4) e = x1;
      s.push_back({x, e, order[next++ % order.size()]});
      x = e;
    }
    return s;
  }
  void Building(const Tiles& t);
  void Courtyard(const Tiles& t);
  void Path(double x0, double y0, double x1, double y1, double width, int k, const Tiles& t);
  void Tree(double x, double y, double scale, const Tiles& t);

  std::uint64_t seed_;
  // The corridor ceiling and its light panels are geoms of their own in geom group 2, so views
  // from above (top views, maps) can leave them out.
  MeshBuilder in_, out_, ceiling_, panels_;
  Rng rng_;
  const Tiles* t_ = nullptr;
  std::string collision_;
};

template <class T>
void Shuffle(std::vector<T>& v, Rng& rng) {
  for (int i = static_cast<int>(v.size()) - 1; i > 0; --i) std::swap(v[static_cast<size_t>(i)], v[static_cast<size_t>(rng.Int(0, i))]);
}

void CampusBuilder::Building(const Tiles& t) {
  // Outer walls (0.2 m) of the building x 0 - 44, y -1.2 - 11.2; doorways in the east wall.
  WallBox(-0.2, 44.2, -1.4, -1.2, t, kPosY);
  WallBox(-0.2, 44.2, 11.2, 11.4, t, kNegY);
  WallBox(-0.2, 0, -1.2, 11.2, t);
  WallBox(44.0, 44.2, 1.1, 8.9, t);
  // Door lintels over the two doorways (y -1.2 - 1.1 and 8.9 - 11.2).
  in_.AddBox({44.1, -0.05, 2.55}, {0.1, 1.15, 0.25}, 0, Stretch(t.plain), Stretch(t.plain));
  in_.AddBox({44.1, 10.05, 2.55}, {0.1, 1.15, 0.25}, 0, Stretch(t.plain), Stretch(t.plain));
  // Office block between the corridors, lobby open at x 40 - 44.
  WallBox(2.4, 40.0, 1.2, 8.8, t, kNegY, kPosY);
  // Corridor sections of 7-12 m, each with its own dado tone, colour band and upper wall tone
  // (both sides of a corridor alike, as in a colour-coded wing).
  std::vector<int> order(t.sections.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  Shuffle(order, rng_);
  size_t next = 0;
  const std::vector<Section> sec_a = Sections(0, 44, order, next), sec_b = Sections(0, 44, order, next);
  SectionFace(-1.2, 1, sec_a, -0.2, 44.2, t);
  SectionFace(1.2, -1, sec_a, 2.4, 40.0, t);
  SectionFace(8.8, 1, sec_b, 2.4, 40.0, t);
  SectionFace(11.2, -1, sec_b, -0.2, 44.2, t);
  // Floor of the building (over the lawn plane): vinyl tiles of four variants, picked per cell.
  in_.AddBox({22, 5, 0.004}, {22.1, 6.3, 0.004}, 0,
             {Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain),
              Repeat(t.floors, 1.2, 1.2, Hash(seed_, 11)), FaceTex{}});
  // Ceiling slab and roof.
  ceiling_.AddBox({22, 5, kCeil + 0.1}, {22.2, 6.4, 0.1}, 0,
             {Stretch(t.roof), Stretch(t.roof), Stretch(t.roof), Stretch(t.roof), Stretch(t.roof),
              Repeat(t.ceilings, 1.2, 1.2, Hash(seed_, 12))});
  // Own facade seen from the courtyard (east face) and a band above it.
  out_.AddBox({44.25, 5, 1.6}, {0.05, 3.9, 1.6}, 0,
              {Repeat({t.facade_own}, 3.0, 3.2), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain)});
  out_.AddBox({44.25, 5, 4.2}, {0.05, 6.5, 1.0}, 0,
              {Repeat({t.facade_own}, 3.0, 2.0), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain)});
  // Office doors every 4 m on both corridor faces (seeded paint, window or not, +-0.25 m), and
  // per bay a seeded item between them: posters of distinct grey levels, notice boards,
  // whiteboards, windows in the outer walls, and one-off landmarks (vending and coffee machines,
  // display cases, fire extinguisher cabinets).
  const int bays = 9;
  std::vector<int> bay_a(bays), bay_b(bays);
  for (int i = 0; i < bays; ++i) bay_a[static_cast<size_t>(i)] = bay_b[static_cast<size_t>(i)] = i;
  Shuffle(bay_a, rng_);
  Shuffle(bay_b, rng_);
  auto door = [&] { return t.doors[static_cast<size_t>(rng_.Int(0, static_cast<int>(t.doors.size()) - 1))]; };
  auto poster = [&] { return t.posters[static_cast<size_t>(rng_.Int(0, static_cast<int>(t.posters.size()) - 1))]; };
  for (int k = 0; k < bays; ++k) {
    const double x = 4.5 + 4.0 * k;
    // Corridor A office side, A outer side, B office side, B outer side.
    const double door_y[4] = {1.2, -1.2, 8.8, 11.2}, door_n[4] = {-1, 1, 1, -1}, door_dx[4] = {0, 1.2, 0.6, 2.0};
    for (int d = 0; d < 4; ++d) {
      const double dx = x + door_dx[d] + rng_.In(-0.25, 0.25);
      OnWallY(door_y[d], door_n[d], dx, 0, 0.95, 2.1, 0.04, door());
    }
    // Office sides: posters, notice boards, whiteboards; an extinguisher cabinet in one bay each.
    for (int side = 0; side < 2; ++side) {
      const double yf = side ? 8.8 : 1.2, ny = side ? 1 : -1;
      const double px = x + (side ? 2.6 : 2.2) + rng_.In(-0.3, 0.3);
      const int landmark = side ? bay_b[0] : bay_a[0];
      const int pick = rng_.Int(0, 5);
      if (k == landmark) {
        OnWallY(yf, ny, px, 0.7, 0.5, 0.75, 0.18, t.extinguisher);
      } else if (pick <= 2) {
        OnWallY(yf, ny, px, 1.15, 0.7, 0.95, 0.01, poster());
        if (pick == 0) {
          const double sx = px + (rng_.Chance(0.5) ? 0.6 : -0.6);
          OnWallY(yf, ny, sx, 1.3, 0.45, 0.6, 0.01, poster());
        }
      } else if (pick <= 4) {
        OnWallY(yf, ny, px, 0.95, 1.3, 0.95, 0.02, pick == 3 ? t.notice : t.notice2);
      }
    }
    // Outer sides: windows onto the grounds, landmarks, posters.
    for (int side = 0; side < 2; ++side) {
      const double yf = side ? 11.2 : -1.2, ny = side ? -1 : 1;
      const double px = x + (side ? 4.0 : 3.2) + rng_.In(-0.2, 0.2);
      const std::vector<int>& order_k = side ? bay_b : bay_a;
      if (k == order_k[1]) {
        Cabinet(yf, ny, px, 0.95, 0.5, 1.85, side ? t.coffee : t.vending, t.metal);
      } else if (k == order_k[2]) {
        Cabinet(yf, ny, px, 1.5, 0.4, 1.8, t.display, t.bench);
      } else if (rng_.Chance(0.55)) {
        OnWallY(yf, ny, px, 0.85, 1.7, 1.35, 0.03, t.windows[static_cast<size_t>(rng_.Int(0, static_cast<int>(t.windows.size()) - 1))]);
      } else if (rng_.Chance(0.6)) {
        OnWallY(yf, ny, px, 1.1, 0.8, 1.0, 0.01, poster());
      }
    }
    // Ceiling light panels (emissive), jittered, of three layouts, a few missing.
    for (int side = 0; side < 2; ++side) {
      const double y = side ? 10 : 0;
      if (rng_.Chance(0.12)) continue;
      const double px = x + rng_.In(-0.8, 0.8);
      const int layout = rng_.Int(0, 2);
      if (layout == 0) panels_.AddBox({px, y, kCeil - 0.02}, {0.3, 0.6, 0.02}, 0, Stretch(t.plain), Stretch(t.panel));
      if (layout == 1) panels_.AddBox({px, y, kCeil - 0.02}, {0.6, 0.3, 0.02}, 0, Stretch(t.plain), Stretch(t.panel));
      if (layout == 2)
        for (double dx : {-0.5, 0.5}) panels_.AddBox({px + dx, y, kCeil - 0.02}, {0.3, 0.3, 0.02}, 0, Stretch(t.plain), Stretch(t.panel));
    }
  }
  panels_.AddBox({1.2, 5, kCeil - 0.02}, {0.6, 0.3, 0.02}, 0, Stretch(t.plain), Stretch(t.panel));
  panels_.AddBox({42, 5, kCeil - 0.02}, {0.6, 0.6, 0.02}, 0, Stretch(t.plain), Stretch(t.panel));
  // Corridor ends: large artworks where the route looks at a wall (west end of corridor B, the
  // cross corridor's south end), a notice board in the cross corridor.
  OnWallX(0.0, 1, 10.0, 0.5, 1.8, 1.6, 0.03, t.art[0]);
  OnWallY(-1.2, 1, 1.2, 0.5, 1.8, 1.6, 0.03, t.art[1]);
  OnWallX(0.0, 1, 5.0, 1.0, 2.0, 1.0, 0.03, t.notice);
  // Lobby: sofa block, a large artwork on the office block, a reception counter.
  in_.AddBox({42.0, 5.0, 0.4}, {0.5, 1.4, 0.4}, 0, Stretch(t.bench), Stretch(t.bench));
  Collide({42.0, 5.0, 0.4}, {0.5, 1.4, 0.4}, 0);
  OnWallX(40.0, 1, 5.0, 0.8, 3.0, 1.4, 0.03, t.art[2]);
}

void CampusBuilder::Path(double x0, double y0, double x1, double y1, double width, int k, const Tiles& t) {
  const double len = std::hypot(x1 - x0, y1 - y0), yaw = std::atan2(y1 - y0, x1 - x0);
  out_.AddBox({(x0 + x1) / 2, (y0 + y1) / 2, 0.005}, {len / 2 + width / 2, width / 2, 0.005}, yaw,
              {Stretch(t.pavings[0]), Stretch(t.pavings[0]), Stretch(t.pavings[0]), Stretch(t.pavings[0]),
               Repeat(t.pavings, 1.5, 1.5, Hash(seed_, 40, static_cast<std::uint64_t>(k))), FaceTex{}});
}

void CampusBuilder::Tree(double x, double y, double s, const Tiles& t) {
  out_.AddPrism({x, y, 0}, 0.15 * s, 2.2 * s, 6, t.trunk);
  const int leaves = t.leaves[static_cast<size_t>(rng_.Int(0, static_cast<int>(t.leaves.size()) - 1))];
  const std::uint64_t shape = Hash(seed_, static_cast<std::uint64_t>(x * 100), static_cast<std::uint64_t>(y * 100));
  const int kind = rng_.Int(0, 3);
  if (kind == 0)  // conifer
    out_.AddBicone({x, y, 2.4 * s}, 1.1 * s, 3.2 * s, 0.8 * s, 7, leaves, shape);
  else if (kind == 1)  // wide, flat crown
    out_.AddBicone({x, y, 3.3 * s}, 2.1 * s, 1.3 * s, 1.0 * s, 10, leaves, shape);
  else
    out_.AddBicone({x, y, 3.2 * s}, 1.5 * s, 1.8 * s, 1.2 * s, 9, leaves, shape);
  Collide({x, y, 1.1 * s}, {0.2 * s, 0.2 * s, 1.1 * s}, 0);
}

void CampusBuilder::Courtyard(const Tiles& t) {
  // Paths along the route's outdoor legs, paved in slabs of four seeded patterns.
  const double pts[6][2] = {{44.2, 0}, {60, -10}, {85, -10}, {85, 20}, {60, 20}, {44.2, 10}};
  for (int i = 0; i < 5; ++i) Path(pts[i][0], pts[i][1], pts[i + 1][0], pts[i + 1][1], 3.0, i, t);
  // Buildings around the courtyard: two facade styles per building (front and sides) of ten
  // distinct wall and glass tones, seeded heights; a tall tower to the east.
  struct B { double x0, y0, x1, y1; };
  const B blocks[] = {{48, -32, 66, -20}, {68, -34, 80, -21}, {82, -30, 100, -20},
                      {97, -18, 108, 4},  {98, 6, 110, 28},   {80, 31, 100, 42},
                      {58, 32, 78, 44},   {46, 24, 56, 36},   {30, 16, 44, 24},
                      {110, -12, 118, -3}, {30, -26, 46, -14}};
  std::vector<int> styles = t.facades;
  Shuffle(styles, rng_);
  int k = 0;
  for (const B& b : blocks) {
    const double h = k == 9 ? 24.5 : 3.5 * rng_.Int(2, 5);
    const int fa = styles[static_cast<size_t>(k) % styles.size()], fb = styles[static_cast<size_t>(k + 3) % styles.size()];
    ++k;
    const FaceTex f = Repeat({fa}, 3.0, 3.5), g = Repeat({fb}, 3.0, 3.5);
    out_.AddBox({(b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2, h / 2}, {(b.x1 - b.x0) / 2, (b.y1 - b.y0) / 2, h / 2}, 0,
                {g, g, f, f, Stretch(t.roof), FaceTex{}});
    // A darker roof band (cornice) on every building.
    out_.AddBox({(b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2, h + 0.3}, {(b.x1 - b.x0) / 2 + 0.15, (b.y1 - b.y0) / 2 + 0.15, 0.3}, 0,
                Stretch(t.roof, 3.0), Stretch(t.roof));
  }
  std::vector<Keep> keep;
  // Landmarks along the path, each once: a sculpture on the first diagonal, a bike rack and a
  // kiosk on the south leg, a fountain and a campus map on the east leg, a stone sculpture and
  // flag poles on the way back.
  {  // bronze sculpture on a stone plinth
    const double x = 53.2, y = -2.2;
    out_.AddBox({x, y, 0.3}, {0.45, 0.45, 0.3}, 0.4, Stretch(t.stone), Stretch(t.stone));
    out_.AddBox({x, y, 1.4}, {0.12, 0.5, 0.8}, 0.9, Stretch(t.bronze), Stretch(t.bronze));
    out_.AddBox({x + 0.1, y, 2.1}, {0.6, 0.1, 0.12}, 0.2, Stretch(t.bronze), Stretch(t.bronze));
    out_.AddBicone({x, y, 2.5}, 0.3, 0.4, 0.2, 6, t.bronze, Hash(seed_, 91));
    Collide({x, y, 0.5}, {0.5, 0.5, 0.5}, 0.4);
    keep.push_back({x, y, 2.0});
  }
  {  // bike rack with parked bikes, north side of the south leg
    const double x0 = 64.5 + rng_.In(-1, 1), y = -7.3;
    for (int i = 0; i < 6; ++i) {
      const double x = x0 + 0.55 * i;
      out_.AddBox({x, y, 0.4}, {0.03, 0.35, 0.4}, 0, Stretch(t.metal), Stretch(t.metal));
      if (rng_.Chance(0.7)) {
        const int paint = t.doors[static_cast<size_t>(rng_.Int(0, static_cast<int>(t.doors.size()) - 1))];
        out_.AddBox({x + 0.12, y, 0.55}, {0.03, 0.55, 0.12}, 0, Stretch(paint), Stretch(paint));
        for (double dy : {-0.45, 0.45}) out_.AddBox({x + 0.12, y + dy, 0.33}, {0.02, 0.32, 0.32}, 0.0, Stretch(t.metal), Stretch(t.metal));
      }
    }
    Collide({x0 + 1.4, y, 0.45}, {1.6, 0.8, 0.45}, 0);
    keep.push_back({x0 + 1.4, y, 2.5});
  }
  {  // kiosk with an awning
    const double x = 77.5 + rng_.In(-1, 1), y = -6.2;
    out_.AddBox({x, y, 1.25}, {1.4, 1.1, 1.25}, 0,
                {Stretch(t.kiosk), Stretch(t.kiosk), Stretch(t.kiosk), Stretch(t.kiosk, 1.0), Stretch(t.roof), FaceTex{}});
    out_.AddBox({x, y - 1.25, 2.2}, {1.5, 0.3, 0.06}, 0, Stretch(t.awning), Stretch(t.awning));
    Collide({x, y, 1.25}, {1.4, 1.1, 1.25}, 0);
    keep.push_back({x, y, 3.0});
  }
  {  // fountain west of the east leg
    const double x = 80.2, y = 3.0 + rng_.In(-2, 2);
    out_.AddPrism({x, y, 0}, 1.9, 0.45, 8, t.stone);
    out_.AddPrism({x, y, 0}, 1.7, 0.47, 8, t.water);
    out_.AddPrism({x, y, 0}, 0.3, 1.3, 6, t.stone);
    out_.AddBicone({x, y, 1.4}, 0.8, 0.1, 0.25, 8, t.stone, Hash(seed_, 92));
    out_.AddBicone({x, y, 1.75}, 0.12, 0.5, 0.2, 6, t.water, Hash(seed_, 93));
    Collide({x, y, 0.3}, {1.5, 1.5, 0.3}, 0);
    keep.push_back({x, y, 3.5});
  }
  {  // campus map board east of the east leg
    const double x = 87.6, y = 5.0 + rng_.In(-0.4, 0.4);
    out_.AddBox({x, y, 1.45}, {0.05, 0.8, 0.55}, 0, Stretch(t.map_board), Stretch(t.metal));
    for (double dy : {-0.7, 0.7}) out_.AddPrism({x, y + dy, 0}, 0.04, 0.9, 4, t.metal);
    Collide({x, y, 0.5}, {0.1, 0.8, 0.5}, 0);
    keep.push_back({x, y, 1.5});
  }
  {  // stone sculpture inside the north leg: stacked blocks
    const double x = 79.0 + rng_.In(-1.5, 1.5), y = 16.8;
    double z = 0;
    for (int i = 0; i < 4; ++i) {
      const double hs = 0.25 + 0.15 * rng_.Unit(), hh = 0.2 + 0.2 * rng_.Unit();
      out_.AddBox({x, y, z + hh}, {hs + 0.1 * (3 - i), hs, hh}, rng_.In(0, 1.5), Stretch(i % 2 ? t.bronze : t.stone), Stretch(t.stone));
      z += 2 * hh;
    }
    Collide({x, y, 0.4}, {0.8, 0.8, 0.4}, 0);
    keep.push_back({x, y, 2.0});
  }
  {  // three flag poles outside the last diagonal
    const double x = 53.5, y = 19.0;
    for (int i = 0; i < 3; ++i) {
      out_.AddPrism({x - 1.2 * i, y - 0.76 * i, 0}, 0.05, 6.5, 6, t.metal);
      out_.AddBox({x - 1.2 * i + 0.5, y - 0.76 * i, 5.9}, {0.5, 0.02, 0.32}, 0, Stretch(t.flag), Stretch(t.flag));
    }
    Collide({x - 1.2, y - 0.76, 1.0}, {1.5, 0.25, 1.0}, std::atan2(0.76, 1.2));
    keep.push_back({x - 1.2, y - 0.76, 2.5});
  }
  // Trees: inside the loop and along its outside, kept 3.5 m from the paths and off the landmarks.
  auto near_path = [&](double x, double y) {
    for (int i = 0; i < 5; ++i) {
      const double ax = pts[i][0], ay = pts[i][1], bx = pts[i + 1][0], by = pts[i + 1][1];
      const double l2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay);
      double u = ((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / l2;
      u = u < 0 ? 0 : u > 1 ? 1 : u;
      if (std::hypot(x - ax - u * (bx - ax), y - ay - u * (by - ay)) < 3.5) return true;
    }
    for (const Keep& q : keep)
      if (std::hypot(x - q.x, y - q.y) < q.r) return true;
    return x < 47;  // keep the building front clear
  };
  int placed = 0, tries = 0;
  while (placed < 34 && tries < 2000) {
    ++tries;
    const double x = rng_.In(46, 96), y = rng_.In(-19, 30);
    if (near_path(x, y)) continue;
    Tree(x, y, rng_.In(0.7, 1.5), t);
    ++placed;
  }
  // Flower and mulch beds beside the paths (flat).
  for (int i = 0; i < 5; ++i) {
    const double ax = pts[i][0], ay = pts[i][1], bx = pts[i + 1][0], by = pts[i + 1][1];
    const double len = std::hypot(bx - ax, by - ay), yaw = std::atan2(by - ay, bx - ax);
    for (double u = 0.15 + 0.1 * rng_.Unit(); u < 0.9; u += 0.2 + 0.15 * rng_.Unit()) {
      const double side = rng_.Chance(0.5) ? 1 : -1, off = 2.4 + 0.4 * rng_.Unit();
      const double cx = ax + u * (bx - ax) - side * off * (by - ay) / len, cy = ay + u * (by - ay) + side * off * (bx - ax) / len;
      bool clear = true;
      for (const Keep& q : keep) clear = clear && std::hypot(cx - q.x, cy - q.y) > q.r;
      if (std::fabs(cx - 87.4) < 1.5 && i == 2) clear = false;  // benches
      const int tile = rng_.Chance(0.5) ? t.flowers : t.mulch;
      const double hl = 0.6 + 0.8 * rng_.Unit();
      if (clear) out_.AddBox({cx, cy, 0.003}, {hl, 0.5, 0.003}, yaw, {FaceTex{}, FaceTex{}, FaceTex{}, FaceTex{}, Repeat({tile}, 1.0, 1.0), FaceTex{}});
    }
  }
  // Hedges, benches, bins, lamp posts along the paths (outside the 1.5 m half width + margin).
  double hx = 61.5;
  for (int i = 0; i < 6 && hx < 83; ++i) {
    const double hl = rng_.In(0.8, 1.7), hh = rng_.In(0.3, 0.6);
    const double x = hx + hl;
    if (x + hl > 84.5) break;
    out_.AddBox({x, -12.6, hh}, {hl, 0.4, hh}, 0, Repeat({t.hedge}, 1, 0.8), Repeat({t.hedge}, 1, 1));
    Collide({x, -12.6, hh}, {hl, 0.4, hh}, 0);
    hx = x + hl + rng_.In(0.6, 2.0);
  }
  for (int i = 0; i < 4; ++i) {
    const double y = -4 + 6 * i + rng_.In(-0.8, 0.8);
    const int wood = i % 2 ? t.bench : t.trunk;
    out_.AddBox({87.4, y, 0.25}, {0.3, 0.9, 0.25}, 0, Stretch(wood), Stretch(wood));
    if (rng_.Chance(0.6)) out_.AddBox({87.75, y, 0.6}, {0.05, 0.9, 0.2}, 0, Stretch(wood), Stretch(wood));  // back rest
    Collide({87.5, y, 0.3}, {0.4, 0.9, 0.3}, 0);
  }
  for (int i = 0; i < 3; ++i) {
    const double x = (i == 0 ? 65.0 : i == 1 ? 69.5 : 77.0) + rng_.In(-0.8, 0.8);
    out_.AddBox({x, 22.2, 0.4}, {0.25, 0.25, 0.4}, 0, Stretch(t.bin), Stretch(t.bin));
    Collide({x, 22.2, 0.4}, {0.25, 0.25, 0.4}, 0);
  }
  for (const auto& l : kLamps) {
    out_.AddPrism({l[0], l[1], 0}, 0.07, 4.0, 6, t.metal);
    out_.AddBox({l[0], l[1], 4.05}, {0.25, 0.25, 0.1}, 0, Stretch(t.lamp_head), Stretch(t.lamp_head));
    Collide({l[0], l[1], 2}, {0.1, 0.1, 2}, 0);
  }
}

std::string CampusBuilder::Build(const std::string& atlas_path, const std::string& grass_path, const Tiles& t) {
  t_ = &t;
  Building(t);
  Courtyard(t);
  std::string x;
  x += "<mujoco model=\"campus\">\n  <compiler angle=\"radian\" autolimits=\"true\"/>\n  <option timestep=\"0.002\"/>\n";
  x += "  <statistic extent=\"100\" center=\"50 5 2\"/>\n";
  x += "  <visual>\n    <headlight ambient=\"" + Fmt3({kDayAmbient, kDayAmbient, kDayAmbient}, 3) +
       "\" diffuse=\"0 0 0\" specular=\"0 0 0\"/>\n    <map znear=\"0.001\" zfar=\"3\"/>\n    <quality shadowsize=\"2048\"/>\n  </visual>\n";
  x += "  <asset>\n";
  x += "    <texture name=\"campus_sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.55 0.7 0.9\" rgb2=\"0.95 0.95 1\" width=\"256\" height=\"256\"/>\n";
  x += "    <texture name=\"campus_atlas\" type=\"2d\" file=\"" + atlas_path + "\"/>\n";
  x += "    <texture name=\"campus_grass\" type=\"2d\" file=\"" + grass_path + "\"/>\n";
  x += "    <material name=\"campus_static\" texture=\"campus_atlas\" specular=\"0.1\" shininess=\"0.1\"/>\n";
  x += "    <material name=\"campus_panel\" texture=\"campus_atlas\" emission=\"0.9\" specular=\"0\"/>\n";
  x += "    <material name=\"campus_ground\" texture=\"campus_grass\" texrepeat=\"60 60\" specular=\"0\"/>\n";
  x += "    <material name=\"campus_floor\" texture=\"campus_atlas\" specular=\"0.2\"/>\n";
  x += "    " + in_.MeshElement("campus_indoor");
  x += "    " + out_.MeshElement("campus_outdoor");
  x += "    " + ceiling_.MeshElement("campus_ceiling");
  x += "    " + panels_.MeshElement("campus_panels");
  x += "  </asset>\n  <worldbody>\n";
  x += "    <geom name=\"floor\" type=\"plane\" pos=\"60 0 0\" size=\"120 120 2\" material=\"campus_ground\"/>\n";
  const std::string visual = "contype=\"0\" conaffinity=\"0\" group=\"0\"";
  x += "    <geom name=\"campus_indoor\" type=\"mesh\" mesh=\"campus_indoor\" material=\"campus_static\" " + visual + "/>\n";
  x += "    <geom name=\"campus_outdoor\" type=\"mesh\" mesh=\"campus_outdoor\" material=\"campus_static\" " + visual + "/>\n";
  const std::string overhead = "contype=\"0\" conaffinity=\"0\" group=\"2\"";
  x += "    <geom name=\"campus_ceiling\" type=\"mesh\" mesh=\"campus_ceiling\" material=\"campus_static\" " + overhead + "/>\n";
  x += "    <geom name=\"campus_panels\" type=\"mesh\" mesh=\"campus_panels\" material=\"campus_panel\" " + overhead + "/>\n";
  x += collision_;
  x += "    <light name=\"campus_sun\" directional=\"true\" pos=\"60 0 50\" dir=\"-0.45 -0.3 -0.84\" diffuse=\"" +
       Fmt3({kSun, kSun, kSun * 0.95}, 3) + "\" specular=\"0.1 0.1 0.1\" castshadow=\"true\"/>\n";
  for (int i = 0; i < 5; ++i)
    x += "    <light name=\"campus_indoor_" + std::to_string(i) + "\" pos=\"" +
         Fmt3({kIndoorLights[i][0], kIndoorLights[i][1], kCeil - 0.1}) +
         "\" dir=\"0 0 -1\" directional=\"false\" cutoff=\"88\" exponent=\"1\" attenuation=\"1 0 0.006\" diffuse=\"" +
         Fmt3({kIndoor, kIndoor, kIndoor * 0.95}, 3) + "\" specular=\"0.05 0.05 0.05\" castshadow=\"false\"/>\n";
  for (int i = 0; i < 2; ++i)
    x += "    <light name=\"campus_lamp_" + std::to_string(i) + "\" pos=\"" + Fmt3({kLamps[i][0], kLamps[i][1], 3.9}) +
         "\" dir=\"0 0 -1\" directional=\"false\" cutoff=\"75\" exponent=\"2\" attenuation=\"1 0 0.01\" diffuse=\"" +
         Fmt3({kLamp, kLamp * 0.85, kLamp * 0.6}, 3) + "\" specular=\"0 0 0\" castshadow=\"false\" active=\"false\"/>\n";
  x += "  </worldbody>\n</mujoco>\n";
  return x;
}

Tiles PaintTiles(std::uint64_t seed, Atlas& atlas) {
  Tiles t;
  auto paint = [&](auto&& f) {
    const int id = atlas.Allocate();
    Rng rng(Hash(seed, 2000 + static_cast<std::uint64_t>(id)));
    f(atlas.Tile(id), rng);
    return id;
  };
  for (int k = 0; k < 4; ++k)
    t.wall_low.push_back(paint([&](cv::Mat roi, Rng& rng) {
      PaintPlaster(roi, cv::Scalar(170, 190, 200), 8, rng);
      const int n = roi.rows;
      cv::rectangle(roi, cv::Point(0, n - n / 10), cv::Point(n - 1, n - 1), cv::Scalar(60, 65, 70), cv::FILLED);
      if (rng.Chance(0.5)) cv::rectangle(roi, cv::Point(n / 3, n * 3 / 5), cv::Point(n / 2, n * 2 / 3), cv::Scalar(235, 235, 235), cv::FILLED);
      cv::line(roi, cv::Point(0, 3), cv::Point(n - 1, 3), cv::Scalar(110, 120, 130), 5);  // handrail
    }));
  for (int k = 0; k < 2; ++k)
    t.wall_high.push_back(paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(215, 220, 222), 6, rng); }));
  // Corridor section palettes: dado luminance, colour band and upper wall luminance all differ.
  const double dado[8] = {60, 200, 95, 165, 130, 230, 80, 180}, band[8] = {210, 50, 190, 70, 230, 90, 160, 40},
               upper[8] = {225, 175, 240, 195, 160, 215, 205, 235};
  for (int k = 0; k < 8; ++k) {
    const int low = paint([&](cv::Mat roi, Rng& rng) {
      PaintPlaster(roi, Tint(dado[k], kTints[k]), 8, rng);
      const int n = roi.rows;
      cv::rectangle(roi, cv::Point(0, n - n / 10), cv::Point(n - 1, n - 1), Grey(dado[k] * 0.4), cv::FILLED);  // skirting
      cv::rectangle(roi, cv::Point(0, 0), cv::Point(n - 1, n / 7), Tint(band[k], kTints[(k + 3) % 8]), cv::FILLED);
      cv::line(roi, cv::Point(0, n / 7 + 3), cv::Point(n - 1, n / 7 + 3), Grey(110), 5);  // handrail
      if (k % 2) cv::rectangle(roi, cv::Point(n / 3, n * 3 / 5), cv::Point(n / 2, n * 2 / 3), Grey(235), cv::FILLED);
    });
    const int high = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, Tint(upper[k], kTints[(k + 5) % 8]), 6, rng); });
    t.sections.push_back({low, high});
  }
  t.plain = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(190, 190, 190), 4, rng); });
  for (int k = 0; k < 2; ++k) t.ceilings.push_back(paint([&](cv::Mat roi, Rng& rng) { PaintCeilingTiles(roi, 2, rng); }));
  // Doors of seven paints (dark to light), some with a window.
  const cv::Scalar door_paint[7] = {{30, 50, 80}, {110, 160, 200}, {215, 215, 210}, {40, 40, 150},
                                    {130, 80, 40}, {90, 120, 95}, {45, 45, 45}};
  for (int k = 0; k < 7; ++k)
    t.doors.push_back(paint([&](cv::Mat roi, Rng& rng) { PaintDoor(roi, door_paint[k], k % 3 != 1, rng); }));
  t.notice = paint([&](cv::Mat roi, Rng& rng) { PaintPinboard(roi, rng); });
  t.notice2 = paint([&](cv::Mat roi, Rng& rng) { PaintWhiteboard(roi, rng); });
  t.panel = paint([&](cv::Mat roi, Rng&) { roi.setTo(cv::Scalar(250, 250, 250)); });
  for (int k = 0; k < 4; ++k)
    t.pavings.push_back(paint([&](cv::Mat roi, Rng& rng) {
      roi.setTo(cv::Scalar(150, 155, 160));
      const int n = roi.rows;
      const int rows = k < 2 ? 6 : 3, cols = k < 2 ? 3 : 2;
      for (int r = 0; r < rows; ++r)
        for (int c = -1; c < cols; ++c) {
          const int off = (r % 2) * n / (2 * cols);
          const cv::Point a(c * n / cols + off, r * n / rows), b(a.x + n / cols - 3, a.y + n / rows - 3);
          const double g = rng.Chance(0.15) ? rng.In(70, 100) : rng.In(115, 215);
          cv::rectangle(roi, a, b, cv::Scalar(g, g * 1.02, g * 1.05), cv::FILLED);
        }
      PaintSpeckle(roi, 25, 0.2, rng);
    }));
  t.trunk = paint([&](cv::Mat roi, Rng& rng) { PaintWood(roi, cv::Scalar(40, 60, 80), rng); });
  for (int k = 0; k < 5; ++k)
    t.leaves.push_back(paint([&](cv::Mat roi, Rng& rng) {
      const double g = 0.5 + 0.22 * k;
      roi.setTo(cv::Scalar(30 * g, 90 * g, 45 * g + 10 * (k % 2)));
      for (int i = 0; i < 600; ++i)
        cv::circle(roi, cv::Point(rng.Int(0, roi.cols - 1), rng.Int(0, roi.rows - 1)), rng.Int(2, 9),
                   cv::Scalar(rng.In(10, 70) * g, rng.In(60, 170) * g, rng.In(20, 80) * g), cv::FILLED);
    }));
  t.hedge = paint([&](cv::Mat roi, Rng& rng) {
    roi.setTo(cv::Scalar(30, 70, 35));
    for (int i = 0; i < 900; ++i)
      cv::circle(roi, cv::Point(rng.Int(0, roi.cols - 1), rng.Int(0, roi.rows - 1)), rng.Int(1, 5),
                 cv::Scalar(rng.In(10, 60), rng.In(50, 130), rng.In(20, 70)), cv::FILLED);
  });
  t.bench = paint([&](cv::Mat roi, Rng& rng) { PaintWood(roi, cv::Scalar(60, 100, 140), rng); });
  t.metal = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(70, 70, 75), 5, rng); });
  t.facade_own = paint([&](cv::Mat roi, Rng& rng) { PaintFacade(roi, 150, 60, rng); });
  t.roof = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(90, 90, 95), 8, rng); });
  t.bin = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(40, 90, 40), 8, rng); });
  // Vinyl floors of four variants; some tiles much lighter or darker (repairs, patterns).
  const cv::Scalar floor_base[4] = {{120, 140, 150}, {105, 125, 140}, {135, 150, 155}, {115, 130, 135}};
  for (int k = 0; k < 4; ++k)
    t.floors.push_back(paint([&](cv::Mat roi, Rng& rng) {
      const cv::Mat f = PaintVinylFloor(1.2, 1.2, roi.cols / 1.2, 0.4, floor_base[k], rng);
      f.copyTo(roi);
      const int n = roi.rows;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          if (rng.Chance(0.3)) {
            cv::Mat cell = roi(cv::Rect(c * n / 3 + 1, r * n / 3 + 1, n / 3 - 2, n / 3 - 2));
            cell += rng.Chance(0.5) ? cv::Scalar(45, 45, 45) : cv::Scalar(-45, -45, -45);
          }
    }));
  t.lamp_head = paint([&](cv::Mat roi, Rng&) { roi.setTo(cv::Scalar(200, 230, 240)); });
  // Facades of distinct wall and glass tones (grey-level variety against the sky).
  const double walls[10] = {215, 95, 175, 135, 60, 195, 240, 115, 155, 80},
               glass[10] = {70, 150, 40, 200, 120, 95, 60, 210, 30, 170};
  for (int k = 0; k < 10; ++k)
    t.facades.push_back(paint([&](cv::Mat roi, Rng& rng) { PaintFacade(roi, walls[k], glass[k], rng, k % 3); }));
  for (int k = 0; k < 10; ++k) {
    const double g = 30 + 22.0 * k;
    t.posters.push_back(paint([&](cv::Mat roi, Rng& rng) { PaintPoster(roi, g, rng); }));
  }
  // Windows in the corridors' outer walls: frame, sky and trees outside.
  for (int k = 0; k < 2; ++k)
    t.windows.push_back(paint([&](cv::Mat roi, Rng& rng) {
      const int n = roi.rows;
      roi.setTo(cv::Scalar(235, 220, 205));
      for (int i = 0; i < 40; ++i)
        cv::circle(roi, cv::Point(rng.Int(0, n - 1), rng.Int(n / 3, n)), rng.Int(n / 12, n / 5),
                   cv::Scalar(rng.In(30, 70), rng.In(90, 150), rng.In(40, 80)), cv::FILLED);
      if (k == 1) cv::rectangle(roi, cv::Point(n / 2, n / 5), cv::Point(n - 1, n - 1), cv::Scalar(150, 160, 170), cv::FILLED);
      cv::rectangle(roi, cv::Point(0, 0), cv::Point(n - 1, n - 1), Grey(225), n / 14);
      cv::line(roi, cv::Point(n / 2, 0), cv::Point(n / 2, n - 1), Grey(225), n / 24);
      cv::rectangle(roi, cv::Point(0, n - n / 12), cv::Point(n - 1, n - 1), Grey(245), cv::FILLED);  // sill
    }));
  // Large artworks: bold blocks of contrasting tones.
  for (int k = 0; k < 3; ++k)
    t.art.push_back(paint([&](cv::Mat roi, Rng& rng) {
      const int n = roi.rows;
      roi.setTo(Grey(k == 1 ? 40 : 235));
      for (int i = 0; i < 6; ++i) {
        const cv::Point a(rng.Int(0, n * 2 / 3), rng.Int(0, n * 2 / 3));
        const cv::Scalar c = RandomTone(rng, 20, 250);
        if (rng.Chance(0.5)) cv::rectangle(roi, a, a + cv::Point(rng.Int(n / 8, n / 3), rng.Int(n / 8, n / 3)), c, cv::FILLED);
        else cv::circle(roi, a, rng.Int(n / 10, n / 4), c, cv::FILLED);
      }
      cv::rectangle(roi, cv::Point(0, 0), cv::Point(n - 1, n - 1), Grey(30), n / 30);
    }));
  t.vending = paint([&](cv::Mat roi, Rng& rng) {  // dark body, lit window with rows of cans
    const int n = roi.rows;
    roi.setTo(cv::Scalar(40, 40, 170));
    cv::rectangle(roi, cv::Point(n / 10, n / 12), cv::Point(n * 68 / 100, n * 75 / 100), Grey(235), cv::FILLED);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c)
        cv::rectangle(roi, cv::Point(n / 10 + 4 + c * n / 11, n / 12 + 6 + r * n / 9), cv::Point(n / 10 + c * n / 11 + n / 14, n / 12 + r * n / 9 + n / 14),
                      RandomTone(rng, 40, 200), cv::FILLED);
    cv::rectangle(roi, cv::Point(n * 74 / 100, n / 5), cv::Point(n * 92 / 100, n * 45 / 100), Grey(20), cv::FILLED);
    cv::rectangle(roi, cv::Point(n / 10, n * 82 / 100), cv::Point(n * 68 / 100, n * 92 / 100), Grey(15), cv::FILLED);
  });
  t.coffee = paint([&](cv::Mat roi, Rng& rng) {  // light body, dark panel with buttons
    const int n = roi.rows;
    PaintPlaster(roi, cv::Scalar(220, 225, 230), 4, rng);
    cv::rectangle(roi, cv::Point(n / 8, n / 10), cv::Point(n * 7 / 8, n / 2), Grey(30), cv::FILLED);
    for (int i = 0; i < 8; ++i)
      cv::circle(roi, cv::Point(n / 5 + (i % 4) * n / 6, n / 5 + (i / 4) * n / 7), n / 28, cv::Scalar(60, 140, 230), cv::FILLED);
    cv::rectangle(roi, cv::Point(n / 3, n * 6 / 10), cv::Point(n * 2 / 3, n * 8 / 10), Grey(60), cv::FILLED);
  });
  t.extinguisher = paint([&](cv::Mat roi, Rng&) {
    const int n = roi.rows;
    roi.setTo(cv::Scalar(30, 30, 200));
    cv::rectangle(roi, cv::Point(n / 8, n / 8), cv::Point(n * 7 / 8, n * 7 / 8), cv::Scalar(200, 210, 215), cv::FILLED);
    cv::rectangle(roi, cv::Point(n * 35 / 100, n / 5), cv::Point(n * 65 / 100, n * 8 / 10), cv::Scalar(20, 20, 190), cv::FILLED);
  });
  t.display = paint([&](cv::Mat roi, Rng& rng) {  // glass case: dark interior, shelves of bright objects
    const int n = roi.rows;
    roi.setTo(cv::Scalar(40, 70, 100));
    cv::rectangle(roi, cv::Point(n / 20, n / 20), cv::Point(n * 19 / 20, n * 95 / 100), cv::Scalar(50, 45, 40), cv::FILLED);
    for (int s = 1; s < 4; ++s) {
      const int y = n * s / 4;
      cv::line(roi, cv::Point(n / 20, y), cv::Point(n * 19 / 20, y), Grey(200), 4);
      for (int i = 0; i < 4; ++i) {
        const int x = n / 10 + i * n / 5 + rng.Int(0, n / 20), h = rng.Int(n / 14, n / 6);
        cv::rectangle(roi, cv::Point(x, y - h), cv::Point(x + n / 12, y - 2), RandomTone(rng, 150, 250), cv::FILLED);
      }
    }
  });
  t.kiosk = paint([&](cv::Mat roi, Rng& rng) {  // painted wood with a serving hatch and a sign
    const int n = roi.rows;
    PaintWood(roi, cv::Scalar(60, 170, 220), rng);
    cv::rectangle(roi, cv::Point(n / 6, n / 3), cv::Point(n * 5 / 6, n * 2 / 3), Grey(35), cv::FILLED);
    cv::rectangle(roi, cv::Point(n / 8, n / 20), cv::Point(n * 7 / 8, n / 5), Grey(245), cv::FILLED);
  });
  t.awning = paint([&](cv::Mat roi, Rng&) {
    const int n = roi.rows;
    for (int i = 0; i < 8; ++i)
      cv::rectangle(roi, cv::Point(i * n / 8, 0), cv::Point((i + 1) * n / 8 - 1, n - 1), i % 2 ? Grey(240) : cv::Scalar(40, 40, 180), cv::FILLED);
  });
  t.stone = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(185, 195, 200), 12, rng); });
  t.water = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(150, 110, 70), 15, rng); });
  t.bronze = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(35, 60, 85), 10, rng); });
  t.mulch = paint([&](cv::Mat roi, Rng& rng) {
    roi.setTo(cv::Scalar(35, 50, 70));
    PaintSpeckle(roi, 30, 0.5, rng);
  });
  t.flowers = paint([&](cv::Mat roi, Rng& rng) {
    roi.setTo(cv::Scalar(40, 100, 60));
    for (int i = 0; i < 500; ++i)
      cv::circle(roi, cv::Point(rng.Int(0, roi.cols - 1), rng.Int(0, roi.rows - 1)), rng.Int(3, 8),
                 RandomTone(rng, 170, 250), cv::FILLED);
  });
  t.map_board = paint([&](cv::Mat roi, Rng& rng) {
    const int n = roi.rows;
    roi.setTo(cv::Scalar(120, 60, 20));
    cv::rectangle(roi, cv::Point(n / 12, n / 5), cv::Point(n * 11 / 12, n * 11 / 12), Grey(235), cv::FILLED);
    for (int i = 0; i < 8; ++i) {
      const cv::Point a(rng.Int(n / 10, n * 3 / 4), rng.Int(n / 4, n * 3 / 4));
      cv::rectangle(roi, a, a + cv::Point(rng.Int(n / 20, n / 6), rng.Int(n / 20, n / 8)), Grey(rng.In(80, 180)), cv::FILLED);
    }
  });
  t.flag = paint([&](cv::Mat roi, Rng&) {
    const int n = roi.rows;
    roi.setTo(cv::Scalar(140, 40, 20));
    cv::rectangle(roi, cv::Point(0, n / 3), cv::Point(n - 1, n * 2 / 3), Grey(240), cv::FILLED);
  });
  return t;
}

}  // namespace

std::string CampusMjcf(std::uint64_t seed, const std::filesystem::path& asset_dir) {
  Atlas atlas(256, 8, 12);
  const Tiles tiles = PaintTiles(seed, atlas);
  Rng grass_rng(Hash(seed, 3));
  cv::Mat grass(512, 512, CV_8UC3, cv::Scalar(50, 120, 75));
  PaintSpeckle(grass, 40, 0.6, grass_rng);
  cv::GaussianBlur(grass, grass, cv::Size(3, 3), 0.8);
  const std::string tag = "campus_" + std::to_string(seed);
  const std::string atlas_path = WriteTexturePng(asset_dir, tag + "_atlas.png", atlas.image());
  const std::string grass_path = WriteTexturePng(asset_dir, tag + "_grass.png", grass);
  CampusBuilder b(seed, &atlas);
  return b.Build(atlas_path, grass_path, tiles);
}

WorldRoute CampusRoute() {
  WorldRoute r;
  r.waypoints = {{1.2, 0, 0},   {46, 0, 0},   {60, -10, 0}, {85, -10, 0},
                 {85, 20, 0},   {60, 20, 0},  {46, 10, 0},  {1.2, 10, 0}};
  r.options.closed = true;
  r.options.corner_radius_m = 0.9;
  r.variation.lateral_offset_max_m = 0.25;
  r.variation.speed_factor_spread = 0.15;
  r.variation.heading_jitter_max_rad = 0.05;
  r.variation.correlation_length_m = 6.0;
  r.camera_height_m = 0.5;
  r.camera_fovy_deg = 45;
  r.place_tolerance_m = 1.0;
  r.frame_spacing_m = 0.15;
  r.speed_m_per_s = 0.5;
  return r;
}

namespace {
void SetAmbient(sim::World& w, double a) {
  sim::LightState h;
  h.ambient = {static_cast<float>(a), static_cast<float>(a), static_cast<float>(a)};
  sim::SetHeadlight(w, h);
}
}  // namespace

void CampusNight(sim::World& world) {
  sim::SetLightOn(world, world.LightId("campus_sun"), false);
  for (int i = 0; i < 2; ++i) sim::SetLightOn(world, world.LightId("campus_lamp_" + std::to_string(i)), true);
  SetAmbient(world, kNightAmbient);
}

void CampusDay(sim::World& world) {
  auto set = [&](const std::string& light, double r, double g, double b, double spec) {
    sim::LightState s;
    s.on = true;
    s.diffuse = {static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)};
    s.specular = {static_cast<float>(spec), static_cast<float>(spec), static_cast<float>(spec)};
    sim::SetLight(world, world.LightId(light), s);
  };
  set("campus_sun", kSun, kSun, kSun * 0.95, 0.1);
  for (int i = 0; i < 5; ++i) set("campus_indoor_" + std::to_string(i), kIndoor, kIndoor, kIndoor * 0.95, 0.05);
  for (int i = 0; i < 2; ++i) sim::SetLightOn(world, world.LightId("campus_lamp_" + std::to_string(i)), false);
  SetAmbient(world, kDayAmbient);
}

CatalogEntry CampusEntry() {
  CatalogEntry e;
  e.name = "campus";
  e.mjcf = [](std::uint64_t seed, const std::filesystem::path& dir, const WorldOptions&) {
    return CampusMjcf(seed, dir);
  };
  e.routes = {"loop"};
  e.route = [](const std::string&) { return CampusRoute(); };
  return e;
}

}  // namespace ratsim::worlds
