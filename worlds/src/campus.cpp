#include "ratsim/worlds/campus.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "catalog_entry.h"
#include "indoor_mesh.h"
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

struct Tiles {
  std::vector<int> wall_low, wall_high, posters, facades, leaves;
  int plain, ceiling, door, notice, notice2, panel, paving, trunk, hedge, bench, metal, glass_door,
      facade_own, roof, bin, lamp_head, floor;
};

void PaintFacade(cv::Mat roi, double wall_grey, double glass_grey, Rng& rng) {
  // One bay of 3 x 3.5 m: wall, a window with frame and sill.
  const cv::Scalar wall(wall_grey * rng.In(0.9, 1.05), wall_grey * rng.In(0.95, 1.05), wall_grey * rng.In(0.95, 1.1));
  PaintPlaster(roi, wall, 8, rng);
  const int n = roi.rows;
  const cv::Point a(n * 15 / 100, n * 25 / 100), b(n * 85 / 100, n * 80 / 100);
  cv::rectangle(roi, a, b, cv::Scalar(glass_grey, glass_grey * 1.05, glass_grey * 0.95), cv::FILLED);
  cv::rectangle(roi, a, b, cv::Scalar(wall_grey * 0.5, wall_grey * 0.5, wall_grey * 0.5), 6);
  cv::line(roi, cv::Point(n / 2, a.y), cv::Point(n / 2, b.y), cv::Scalar(wall_grey * 0.5, wall_grey * 0.5, wall_grey * 0.5), 5);
  cv::rectangle(roi, cv::Point(a.x - 6, b.y), cv::Point(b.x + 6, b.y + 10), cv::Scalar(200, 200, 200), cv::FILLED);
  if (rng.Chance(0.4))  // blinds drawn in some windows
    cv::rectangle(roi, cv::Point(a.x + 4, a.y + 4), cv::Point(b.x - 4, a.y + static_cast<int>((b.y - a.y) * rng.In(0.2, 0.9))),
                  cv::Scalar(200, 205, 210), cv::FILLED);
}

class CampusBuilder {
 public:
  CampusBuilder(std::uint64_t seed, Atlas* atlas)
      : seed_(seed), in_(atlas), out_(atlas), ceiling_(atlas), panels_(atlas), rng_(Hash(seed, 77)) {}
  std::string Build(const std::string& atlas_path, const std::string& grass_path, const Tiles& t);

 private:
  void Collide(const Vec3& c, const Vec3& h, double yaw) {
    collision_ += "    <geom type=\"box\" group=\"" + std::to_string(kCollisionGeomGroup) +
                  "\" rgba=\"0 0 0 0\" pos=\"" + Fmt3(c) + "\" size=\"" + Fmt3(h) +
                  "\" euler=\"0 0 " + Fmt(yaw) + "\"/>\n";
  }
  void WallBox(double x0, double x1, double y0, double y1, const Tiles& t, bool collide = true) {
    const FaceTex low = Repeat(t.wall_low, 1.0, 1.1, Hash(seed_, static_cast<std::uint64_t>(x0 * 10), static_cast<std::uint64_t>(y0 * 10)));
    const FaceTex high = Repeat(t.wall_high, 1.0, kCeil - 1.1, Hash(seed_, 5));
    const Vec3 c = {(x0 + x1) / 2, (y0 + y1) / 2, 0};
    const Vec3 h = {(x1 - x0) / 2, (y1 - y0) / 2, 0};
    in_.AddBox({c[0], c[1], 0.55}, {h[0], h[1], 0.55}, 0, low, Stretch(t.plain));
    in_.AddBox({c[0], c[1], 1.1 + (kCeil - 1.1) / 2}, {h[0], h[1], (kCeil - 1.1) / 2}, 0, high, Stretch(t.plain));
    if (collide) Collide({c[0], c[1], kCeil / 2}, {h[0], h[1], kCeil / 2}, 0);
  }
  // A thin item on a wall face at x (along the wall) whose room side is +ny (1 or -1).
  void OnWallY(double y_face, double ny, double x, double z0, double w, double hgt, double d, int tile) {
    const Vec3 c = {x, y_face + ny * d / 2, z0 + hgt / 2};
    in_.AddBox(c, {d / 2, w / 2, hgt / 2}, std::atan2(ny, 0.0),
               {Stretch(tile), Stretch(t_->plain), Stretch(t_->plain), Stretch(t_->plain), Stretch(t_->plain), Stretch(t_->plain)});
  }
  void Building(const Tiles& t);
  void Courtyard(const Tiles& t);
  void Path(double x0, double y0, double x1, double y1, double width, const Tiles& t);
  void Tree(double x, double y, double scale, const Tiles& t);

  std::uint64_t seed_;
  // The corridor ceiling and its light panels are geoms of their own in geom group 2, so views
  // from above (top views, maps) can leave them out.
  MeshBuilder in_, out_, ceiling_, panels_;
  Rng rng_;
  const Tiles* t_ = nullptr;
  std::string collision_;
};

void CampusBuilder::Building(const Tiles& t) {
  // Outer walls (0.2 m) of the building x 0 - 44, y -1.2 - 11.2; doorways in the east wall.
  WallBox(-0.2, 44.2, -1.4, -1.2, t);
  WallBox(-0.2, 44.2, 11.2, 11.4, t);
  WallBox(-0.2, 0, -1.2, 11.2, t);
  WallBox(44.0, 44.2, 1.1, 8.9, t);
  // Door lintels over the two doorways (y -1.2 - 1.1 and 8.9 - 11.2).
  in_.AddBox({44.1, -0.05, 2.55}, {0.1, 1.15, 0.25}, 0, Stretch(t.plain), Stretch(t.plain));
  in_.AddBox({44.1, 10.05, 2.55}, {0.1, 1.15, 0.25}, 0, Stretch(t.plain), Stretch(t.plain));
  // Office block between the corridors, lobby open at x 40 - 44.
  WallBox(2.4, 40.0, 1.2, 8.8, t);
  // Floor of the building (over the lawn plane).
  in_.AddBox({22, 5, 0.004}, {22.1, 6.3, 0.004}, 0,
             {Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain),
              Repeat({t.floor}, 1.2, 1.2), FaceTex{}});
  // Ceiling slab and roof.
  ceiling_.AddBox({22, 5, kCeil + 0.1}, {22.2, 6.4, 0.1}, 0,
             {Stretch(t.roof), Stretch(t.roof), Stretch(t.roof), Stretch(t.roof), Stretch(t.roof),
              Repeat({t.ceiling}, 1.2, 1.2)});
  // Own facade seen from the courtyard (east face) and a band above it.
  out_.AddBox({44.25, 5, 1.6}, {0.05, 3.9, 1.6}, 0,
              {Repeat({t.facade_own}, 3.0, 3.2), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain)});
  out_.AddBox({44.25, 5, 4.2}, {0.05, 6.5, 1.0}, 0,
              {Repeat({t.facade_own}, 3.0, 2.0), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain)});
  // Identical office doors every 4 m on both corridor faces, posters and notice boards between.
  std::vector<int> posters = t.posters;
  for (double x = 4.5; x < 39; x += 4.0) {
    OnWallY(1.2, -1, x, 0, 0.95, 2.1, 0.04, t.door);       // corridor A, office side
    OnWallY(-1.2, 1, x + 1.2, 0, 0.95, 2.1, 0.04, t.door);  // corridor A, outer side
    OnWallY(8.8, 1, x + 0.6, 0, 0.95, 2.1, 0.04, t.door);   // corridor B, office side
    OnWallY(11.2, -1, x + 2.0, 0, 0.95, 2.1, 0.04, t.door); // corridor B, outer side
    const int pick = rng_.Int(0, 4);
    const double px = x + 2.2 + rng_.In(-0.3, 0.3);
    if (pick <= 2) OnWallY(1.2, -1, px, 1.2, 0.6, 0.82, 0.01, posters[static_cast<size_t>(rng_.Int(0, static_cast<int>(posters.size()) - 1))]);
    if (pick >= 3) OnWallY(1.2, -1, px, 1.0, 1.2, 0.9, 0.02, pick == 3 ? t.notice : t.notice2);
    const int pick2 = rng_.Int(0, 4);
    if (pick2 <= 2) OnWallY(8.8, 1, px - 1.0, 1.2, 0.6, 0.82, 0.01, posters[static_cast<size_t>(rng_.Int(0, static_cast<int>(posters.size()) - 1))]);
    if (pick2 >= 3) OnWallY(8.8, 1, px - 1.0, 1.0, 1.2, 0.9, 0.02, pick2 == 3 ? t.notice : t.notice2);
    // Ceiling light panels (emissive).
    panels_.AddBox({x, 0, kCeil - 0.02}, {0.3, 0.6, 0.02}, 0, Stretch(t.plain), Stretch(t.panel));
    panels_.AddBox({x, 10, kCeil - 0.02}, {0.3, 0.6, 0.02}, 0, Stretch(t.plain), Stretch(t.panel));
  }
  panels_.AddBox({1.2, 5, kCeil - 0.02}, {0.6, 0.3, 0.02}, 0, Stretch(t.plain), Stretch(t.panel));
  panels_.AddBox({42, 5, kCeil - 0.02}, {0.6, 0.6, 0.02}, 0, Stretch(t.plain), Stretch(t.panel));
  // Cross corridor and lobby furnishings: notice boards, a sofa block, plants.
  in_.AddBox({0.05, 5, 1.5}, {0.03, 1.0, 0.5}, 0, Stretch(t.notice), Stretch(t.plain));
  in_.AddBox({42.0, 5.0, 0.4}, {0.5, 1.4, 0.4}, 0, Stretch(t.bench), Stretch(t.bench));
  Collide({42.0, 5.0, 0.4}, {0.5, 1.4, 0.4}, 0);
  in_.AddBox({40.2, 5.0, 1.5}, {0.03, 1.5, 0.7}, 0, Stretch(t.posters[0]), Stretch(t.plain));
}

void CampusBuilder::Path(double x0, double y0, double x1, double y1, double width, const Tiles& t) {
  const double len = std::hypot(x1 - x0, y1 - y0), yaw = std::atan2(y1 - y0, x1 - x0);
  out_.AddBox({(x0 + x1) / 2, (y0 + y1) / 2, 0.005}, {len / 2 + width / 2, width / 2, 0.005}, yaw,
              {Stretch(t.paving), Stretch(t.paving), Stretch(t.paving), Stretch(t.paving),
               Repeat({t.paving}, 1.5, 1.5), FaceTex{}});
}

void CampusBuilder::Tree(double x, double y, double s, const Tiles& t) {
  out_.AddPrism({x, y, 0}, 0.15 * s, 2.2 * s, 6, t.trunk);
  const int leaves = t.leaves[static_cast<size_t>(rng_.Int(0, static_cast<int>(t.leaves.size()) - 1))];
  out_.AddBicone({x, y, 3.2 * s}, 1.5 * s, 1.8 * s, 1.2 * s, 9, leaves, Hash(seed_, static_cast<std::uint64_t>(x * 100), static_cast<std::uint64_t>(y * 100)));
  Collide({x, y, 1.1 * s}, {0.2 * s, 0.2 * s, 1.1 * s}, 0);
}

void CampusBuilder::Courtyard(const Tiles& t) {
  // Paths along the route's outdoor legs.
  const double pts[6][2] = {{44.2, 0}, {60, -10}, {85, -10}, {85, 20}, {60, 20}, {44.2, 10}};
  for (int i = 0; i < 5; ++i) Path(pts[i][0], pts[i][1], pts[i + 1][0], pts[i + 1][1], 3.0, t);
  // Buildings around the courtyard: facades of distinct tones, seeded heights.
  struct B { double x0, y0, x1, y1; };
  const B blocks[] = {{48, -32, 66, -20}, {68, -34, 80, -21}, {82, -30, 100, -20},
                      {97, -18, 108, 4},  {98, 6, 110, 28},   {80, 31, 100, 42},
                      {58, 32, 78, 44},   {46, 24, 56, 36},   {30, 16, 44, 24}};
  int k = 0;
  for (const B& b : blocks) {
    const double h = 3.5 * rng_.Int(2, 4);
    const int facade = t.facades[static_cast<size_t>(k++) % t.facades.size()];
    const FaceTex f = Repeat({facade}, 3.0, 3.5);
    out_.AddBox({(b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2, h / 2}, {(b.x1 - b.x0) / 2, (b.y1 - b.y0) / 2, h / 2}, 0,
                {f, f, f, f, Stretch(t.roof), FaceTex{}});
  }
  // Trees: inside the loop and along its outside, kept 2.5 m from the paths.
  auto near_path = [&](double x, double y) {
    for (int i = 0; i < 5; ++i) {
      const double ax = pts[i][0], ay = pts[i][1], bx = pts[i + 1][0], by = pts[i + 1][1];
      const double l2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay);
      double u = ((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / l2;
      u = u < 0 ? 0 : u > 1 ? 1 : u;
      if (std::hypot(x - ax - u * (bx - ax), y - ay - u * (by - ay)) < 3.5) return true;
    }
    return x < 47;  // keep the building front clear
  };
  int placed = 0, tries = 0;
  while (placed < 34 && tries < 2000) {
    ++tries;
    const double x = rng_.In(46, 96), y = rng_.In(-19, 30);
    if (near_path(x, y)) continue;
    Tree(x, y, rng_.In(0.8, 1.4), t);
    ++placed;
  }
  // Hedges, benches, bins, lamp posts along the paths (outside the 1.5 m half width + margin).
  for (int i = 0; i < 6; ++i) {
    const double x = 62 + 4 * i + rng_.In(-0.5, 0.5);
    out_.AddBox({x, -12.6, 0.4}, {1.4, 0.4, 0.4}, 0, Repeat({t.hedge}, 1, 0.8), Repeat({t.hedge}, 1, 1));
    Collide({x, -12.6, 0.4}, {1.4, 0.4, 0.4}, 0);
  }
  for (int i = 0; i < 4; ++i) {
    const double y = -4 + 6 * i + rng_.In(-0.5, 0.5);
    out_.AddBox({87.4, y, 0.25}, {0.3, 0.9, 0.25}, 0, Stretch(t.bench), Stretch(t.bench));
    Collide({87.4, y, 0.25}, {0.3, 0.9, 0.25}, 0);
  }
  for (int i = 0; i < 3; ++i) {
    const double x = 66 + 6 * i;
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
  t.plain = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(190, 190, 190), 4, rng); });
  t.ceiling = paint([&](cv::Mat roi, Rng& rng) { PaintCeilingTiles(roi, 2, rng); });
  t.door = paint([&](cv::Mat roi, Rng& rng) { PaintDoor(roi, cv::Scalar(40, 80, 130), true, rng); });
  t.notice = paint([&](cv::Mat roi, Rng& rng) { PaintPinboard(roi, rng); });
  t.notice2 = paint([&](cv::Mat roi, Rng& rng) { PaintWhiteboard(roi, rng); });
  t.panel = paint([&](cv::Mat roi, Rng&) { roi.setTo(cv::Scalar(250, 250, 250)); });
  t.paving = paint([&](cv::Mat roi, Rng& rng) {
    roi.setTo(cv::Scalar(150, 155, 160));
    const int n = roi.rows;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 3; ++c) {
        const int off = (r % 2) * n / 6;
        const cv::Point a(c * n / 3 + off, r * n / 6), b(a.x + n / 3 - 3, a.y + n / 6 - 3);
        const double g = rng.In(115, 195);
        cv::rectangle(roi, a, b, cv::Scalar(g, g * 1.02, g * 1.05), cv::FILLED);
      }
    PaintSpeckle(roi, 25, 0.2, rng);
  });
  t.trunk = paint([&](cv::Mat roi, Rng& rng) { PaintWood(roi, cv::Scalar(40, 60, 80), rng); });
  for (int k = 0; k < 3; ++k)
    t.leaves.push_back(paint([&](cv::Mat roi, Rng& rng) {
      const double g = 0.6 + 0.35 * k;
      roi.setTo(cv::Scalar(30 * g, 90 * g, 45 * g));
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
  t.glass_door = paint([&](cv::Mat roi, Rng&) { roi.setTo(cv::Scalar(90, 80, 60)); });
  t.facade_own = paint([&](cv::Mat roi, Rng& rng) { PaintFacade(roi, 150, 60, rng); });
  t.roof = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(90, 90, 95), 8, rng); });
  t.bin = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(40, 90, 40), 8, rng); });
  t.floor = paint([&](cv::Mat roi, Rng& rng) {
    const cv::Mat f = PaintVinylFloor(1.2, 1.2, roi.cols / 1.2, 0.4, cv::Scalar(120, 140, 150), rng);
    f.copyTo(roi);
  });
  t.lamp_head = paint([&](cv::Mat roi, Rng&) { roi.setTo(cv::Scalar(200, 230, 240)); });
  // Facades of distinct wall and glass tones (grey-level variety against the sky).
  const double walls[6] = {215, 95, 175, 135, 60, 195}, glass[6] = {70, 150, 40, 200, 120, 95};
  for (int k = 0; k < 6; ++k)
    t.facades.push_back(paint([&](cv::Mat roi, Rng& rng) { PaintFacade(roi, walls[k], glass[k], rng); }));
  for (int k = 0; k < 8; ++k) {
    const double g = 35 + 27.0 * k;
    t.posters.push_back(paint([&](cv::Mat roi, Rng& rng) { PaintPoster(roi, g, rng); }));
  }
  return t;
}

}  // namespace

std::string CampusMjcf(std::uint64_t seed, const std::filesystem::path& asset_dir) {
  Atlas atlas(256, 8, 8);
  const Tiles tiles = PaintTiles(seed, atlas);
  Rng grass_rng(Hash(seed, 3));
  cv::Mat grass(512, 512, CV_8UC3, cv::Scalar(50, 120, 75));
  PaintSpeckle(grass, 40, 0.6, grass_rng);
  cv::GaussianBlur(grass, grass, cv::Size(3, 3), 0.8);
  const std::string tag = "campus_" + std::to_string(seed);
  const std::string atlas_path = WritePng(asset_dir, tag + "_atlas.png", atlas.image());
  const std::string grass_path = WritePng(asset_dir, tag + "_grass.png", grass);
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
