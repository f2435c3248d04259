#include "ratsim/worlds/lab.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "indoor_mesh.h"
#include "ratsim/geometry/angles.h"
#include "ratsim/sim/lights.h"

namespace ratsim::worlds {
namespace {

using namespace indoor;

constexpr double kW = 16.0, kH = 11.0, kCeiling = 3.0;
constexpr double kLightDiffuse = 0.42, kLightSpecular = 0.08, kAmbient = 0.27;
constexpr double kPanelEmission = 0.9, kEmergencyDiffuse = 0.05;
constexpr int kCeilingLights = 6;
const double kLightX[3] = {3.0, 8.0, 13.0};
const double kLightY[2] = {3.0, 8.0};

struct Tiles {
  std::vector<int> wall_low, wall_high, posters, shelves;
  int plain, ceiling, desk_top, desk_side, modesty, pedestal, metal, chair, screen, plastic, wood,
      whiteboard, pinboard, door, door2, cabinet, cabinet2, locker, blinds, radiator, cardboard,
      scope, scope2, panel, exit_sign, leaves, pot, paper, bin, bench_top, divider, box_shelf;
};

// One wall of the room: inner surface from (x0, y0) along (dx, dy), inner normal (nx, ny).
struct Wall {
  double x0, y0, dx, dy, nx, ny;
};
const Wall kSouth{0, 0, 1, 0, 0, 1}, kNorth{0, kH, 1, 0, 0, -1}, kWest{0, 0, 0, 1, 1, 0},
    kEast{kW, 0, 0, 1, -1, 0};

class LabBuilder {
 public:
  LabBuilder(std::uint64_t seed, Atlas* atlas)
      : seed_(seed), atlas_(atlas), mesh_(atlas), ceiling_(atlas), panels_(atlas), exit_(atlas) {}

  std::string Build(const std::string& atlas_path, const std::string& floor_path, const Tiles& t);

 private:
  std::array<FaceTex, 6> Front(const FaceTex& front, const FaceTex& sides) const {
    return {front, sides, sides, sides, sides, sides};
  }
  // Alpha just above 0: mj_ray ignores geoms with alpha 0, and these boxes exist for the rays
  // (group 4 is never drawn).
  void Collide(const Vec3& c, const Vec3& h, double yaw) {
    collision_ += "    <geom type=\"box\" group=\"" + std::to_string(kCollisionGeomGroup) +
                  "\" rgba=\"0 0 0 0.004\" pos=\"" + Fmt3(c) + "\" size=\"" + Fmt3(h) +
                  "\" euler=\"0 0 " + FixedDecimals(yaw, 4) + "\"/>\n";
    ++collision_count_;
  }
  // A box against a wall: along = position of its centre along the wall, front facing the room.
  void OnWall(const Wall& w, double along, double z0, double width, double height, double depth,
              const FaceTex& front, const FaceTex& sides, bool collide) {
    const Vec3 c = {w.x0 + w.dx * along + w.nx * depth / 2, w.y0 + w.dy * along + w.ny * depth / 2,
                    z0 + height / 2};
    const double yaw = std::atan2(w.ny, w.nx);
    const Vec3 h = {depth / 2, width / 2, height / 2};
    mesh_.AddBox(c, h, yaw, Front(front, sides));
    if (collide) Collide(c, h, yaw);
  }
  void Walls(const Tiles& t);
  void Desks(const Tiles& t);
  void WallFurniture(const Tiles& t);
  void Ceiling(const Tiles& t);

  std::uint64_t seed_;
  Atlas* atlas_;
  // The ceiling and its light panels are geoms of their own in geom group 2, so views from above
  // (top views, maps) can leave them out.
  MeshBuilder mesh_, ceiling_, panels_, exit_;
  std::string collision_;
  int collision_count_ = 0;
};

void LabBuilder::Walls(const Tiles& t) {
  const FaceTex low = Repeat(t.wall_low, 1.0, 1.2, Hash(seed_, 11));
  const FaceTex high = Repeat(t.wall_high, 1.0, kCeiling - 1.2, Hash(seed_, 12));
  const FaceTex hidden = Stretch(t.plain);
  auto wall = [&](double x0, double x1, double y0, double y1, double z0, double z1) {
    const Vec3 c = {(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2};
    const Vec3 h = {(x1 - x0) / 2, (y1 - y0) / 2, (z1 - z0) / 2};
    if (z0 < 1.2 && z1 > 1.2) {  // split at the dado height: two texture bands
      mesh_.AddBox({c[0], c[1], (z0 + 1.2) / 2}, {h[0], h[1], (1.2 - z0) / 2}, 0, low, hidden);
      mesh_.AddBox({c[0], c[1], (1.2 + z1) / 2}, {h[0], h[1], (z1 - 1.2) / 2}, 0, high, hidden);
    } else {
      mesh_.AddBox(c, h, 0, z1 <= 1.2 ? low : high, hidden);
    }
    Collide(c, h, 0);
  };
  const double T = 0.2;
  // South wall with the doorway (x 2.5 - 3.6, 2.1 m high) into the short corridor.
  wall(-T, 2.5, -T, 0, 0, kCeiling);
  wall(3.6, kW + T, -T, 0, 0, kCeiling);
  const Vec3 lintel_c = {3.05, -0.1, (2.1 + kCeiling) / 2}, lintel_h = {0.55, 0.1, (kCeiling - 2.1) / 2};
  mesh_.AddBox(lintel_c, lintel_h, 0, high, hidden);
  wall(-T, kW + T, kH, kH + T, 0, kCeiling);  // north
  wall(-T, 0, 0, kH, 0, kCeiling);            // west
  wall(kW, kW + T, 0, kH, 0, kCeiling);       // east
  // Short corridor behind the doorway: x 0.8 - 6.0, y -2.2 - -0.2.
  wall(0.6, 0.8, -2.4, -T, 0, kCeiling);
  wall(6.0, 6.2, -2.4, -T, 0, kCeiling);
  wall(0.6, 6.2, -2.4, -2.2, 0, kCeiling);
  const Wall corridor{0.8, -2.2, 1, 0, 0, 1};
  OnWall(corridor, 2.2, 0, 1.0, 2.1, 0.05, Stretch(t.door2), Stretch(t.wood), false);
  OnWall(corridor, 4.0, 1.2, 0.6, 0.85, 0.01, Stretch(t.posters[9]), Stretch(t.plain), false);
  // Door frame of the doorway.
  const FaceTex frame = Stretch(t.metal);
  mesh_.AddBox({2.47, -0.1, 1.05}, {0.04, 0.13, 1.05}, 0, frame, frame);
  mesh_.AddBox({3.63, -0.1, 1.05}, {0.04, 0.13, 1.05}, 0, frame, frame);
  mesh_.AddBox({3.05, -0.1, 2.12}, {0.6, 0.13, 0.03}, 0, frame, frame);
}

void LabBuilder::Ceiling(const Tiles& t) {
  const FaceTex hidden = Stretch(t.plain);
  ceiling_.AddBox({kW / 2, (kH - 2.4) / 2, kCeiling + 0.05}, {kW / 2 + 0.4, (kH + 2.4) / 2 + 0.2, 0.05}, 0,
               {hidden, hidden, hidden, hidden, hidden, Repeat({t.ceiling}, 1.2, 1.2)});
  for (int i = 0; i < kCeilingLights; ++i) {
    const double x = kLightX[i % 3], y = kLightY[i / 3];
    panels_.AddBox({x, y, kCeiling - 0.02}, {0.6, 0.3, 0.02}, 0,
                   {Stretch(t.plain), Stretch(t.plain), Stretch(t.plain), Stretch(t.plain),
                    Stretch(t.plain), Stretch(t.panel)});
  }
  // Exit sign over the doorway (both faces) and the emergency light's housing.
  exit_.AddBox({3.05, 0.06, 2.33}, {0.18, 0.03, 0.08}, 0,
               {Stretch(t.plastic), Stretch(t.plastic), Stretch(t.exit_sign), Stretch(t.exit_sign),
                Stretch(t.plastic), Stretch(t.plastic)});
  mesh_.AddBox({3.05, 0.08, 2.6}, {0.15, 0.06, 0.05}, 0, Stretch(t.plastic), Stretch(t.plastic));
}

void LabBuilder::Desks(const Tiles& t) {
  Rng rng(Hash(seed_, 21));
  const FaceTex side = Stretch(t.desk_side), top = Stretch(t.desk_top), metal = Stretch(t.metal);
  const FaceTex chair = Stretch(t.chair), plastic = Stretch(t.plastic);
  // Two rows of five identical desks back to back (y 4.7 - 6.3), a fabric divider between them.
  for (int row = 0; row < 2; ++row) {
    const double s = row == 0 ? 1 : -1;  // row 0 faces south (sitter at smaller y)
    auto Y = [&](double y_row0) { return row == 0 ? y_row0 : kH - y_row0; };
    const double face_yaw = row == 0 ? -geometry::kPi / 2 : geometry::kPi / 2;  // box +x towards the sitter
    for (int i = 0; i < 5; ++i) {
      const double xc = 4.8 + 1.6 * i;
      mesh_.AddBox({xc, Y(5.1), 0.735}, {0.8, 0.4, 0.015}, 0, side, top);
      mesh_.AddBox({xc - 0.77, Y(5.1), 0.36}, {0.02, 0.38, 0.36}, 0, side, side);
      mesh_.AddBox({xc + 0.77, Y(5.1), 0.36}, {0.02, 0.38, 0.36}, 0, side, side);
      mesh_.AddBox({xc, Y(5.46), 0.5}, {0.75, 0.015, 0.22}, 0, Stretch(t.modesty), side);
      mesh_.AddBox({xc + 0.45, Y(5.1), 0.3}, {0.3, 0.2, 0.3}, face_yaw,
                   Front(Stretch(t.pedestal), side));
      // Monitor and stand.
      mesh_.AddBox({xc - 0.1, Y(5.3), 0.96}, {0.02, 0.28, 0.17}, face_yaw,
                   Front(Stretch(t.screen), plastic));
      mesh_.AddBox({xc - 0.1, Y(5.34), 0.8}, {0.03, 0.03, 0.05}, 0, plastic, plastic);
      mesh_.AddBox({xc - 0.1, Y(5.34), 0.755}, {0.1, 0.08, 0.005}, 0, plastic, plastic);
      // Keyboard, a paper pile on some desks (seeded).
      mesh_.AddBox({xc - 0.1, Y(4.95), 0.76}, {0.22, 0.07, 0.01}, 0, plastic, plastic);
      if (rng.Chance(0.5))
        mesh_.AddBox({xc + 0.45 + rng.In(-0.1, 0.1), Y(5.0), 0.76 + 0.02}, {0.15, 0.11, 0.025},
                     rng.In(-0.3, 0.3), Stretch(t.paper), Stretch(t.paper));
      // Chair, slightly turned and pushed (seeded), all of the same model.
      const double cx = xc + rng.In(-0.15, 0.15), cy = Y(4.35 + rng.In(-0.08, 0.08));
      const double yaw = rng.In(-0.35, 0.35);
      const double cyw = std::cos(yaw), syw = std::sin(yaw);
      mesh_.AddBox({cx, cy, 0.47}, {0.24, 0.23, 0.04}, yaw, chair, chair);
      const double bx = cx + syw * 0.22 * s, by = cy - cyw * 0.22 * s;
      mesh_.AddBox({bx, by, 0.8}, {0.22, 0.03, 0.25}, yaw, chair, chair);
      mesh_.AddBox({cx, cy, 0.24}, {0.025, 0.025, 0.2}, 0, metal, metal);
      mesh_.AddBox({cx, cy, 0.04}, {0.3, 0.04, 0.03}, yaw + 0.4, metal, metal);
      mesh_.AddBox({cx, cy, 0.04}, {0.04, 0.3, 0.03}, yaw + 0.4, metal, metal);
    }
  }
  mesh_.AddBox({8.0, 5.5, 1.0}, {4.0, 0.02, 0.25}, 0, Stretch(t.divider, 1.0), metal);
  Collide({8.0, 5.5, 0.6}, {4.05, 1.5, 0.6}, 0);  // desk block with its chairs
}

void LabBuilder::WallFurniture(const Tiles& t) {
  Rng rng(Hash(seed_, 31));
  const FaceTex wood = Stretch(t.wood), plain = Stretch(t.plain), metal = Stretch(t.metal);
  // Posters: each a distinct grey level, their placement shuffled by the seed.
  std::vector<int> poster = t.posters;
  for (size_t i = poster.size() - 1; i > 0; --i)
    std::swap(poster[i], poster[static_cast<size_t>(rng.Int(0, static_cast<int>(i)))]);
  size_t next_poster = 0;
  auto Poster = [&](const Wall& w, double along, double z0) {
    const double pw = rng.In(0.55, 0.75);
    OnWall(w, along, z0, pw, pw * 1.35, 0.01, Stretch(poster[next_poster++ % poster.size()]),
           plain, false);
  };
  // North wall: bookshelves, whiteboard, windows with blinds over a radiator.
  std::vector<int> shelves = t.shelves;
  for (size_t i = shelves.size() - 1; i > 0; --i)
    std::swap(shelves[i], shelves[static_cast<size_t>(rng.Int(0, static_cast<int>(i)))]);
  for (int k = 0; k < 4; ++k)
    OnWall(kNorth, 1.2 + 1.2 * k, 0, 1.18, 2.0, 0.4, Stretch(shelves[k]), wood, true);
  OnWall(kNorth, 7.5, 0.9, 3.0, 1.2, 0.03, Stretch(t.whiteboard), metal, false);
  OnWall(kNorth, 7.5, 0.86, 1.0, 0.04, 0.08, metal, metal, false);  // marker tray
  Poster(kNorth, 9.7, 1.3);
  for (int k = 0; k < 2; ++k) {
    OnWall(kNorth, 11.6 + 2.6 * k, 1.0, 2.2, 1.45, 0.05, Stretch(t.blinds), plain, false);
    OnWall(kNorth, 11.6 + 2.6 * k, 0.2, 1.6, 0.6, 0.1, Stretch(t.radiator), metal, false);
  }
  // South wall: cabinets with posters above, lab bench with instruments, pinboard, plant.
  OnWall(kSouth, 5.1, 0, 1.2, 1.0, 0.5, Stretch(t.cabinet), metal, true);
  OnWall(kSouth, 6.3, 0, 1.2, 1.0, 0.5, Stretch(t.cabinet2), metal, true);
  Poster(kSouth, 5.0, 1.35);
  Poster(kSouth, 6.5, 1.3);
  OnWall(kSouth, 10.0, 0, 4.0, 0.86, 0.7, Stretch(t.cabinet), metal, true);
  OnWall(kSouth, 10.0, 0.86, 4.05, 0.04, 0.72, Stretch(t.bench_top), Stretch(t.bench_top), false);
  double x = 8.2;
  while (x < 11.6) {
    const int kind = rng.Int(0, 2);
    const double w = rng.In(0.3, 0.55), h = rng.In(0.18, 0.4), d = rng.In(0.25, 0.45);
    const int tile = kind == 0 ? t.scope : kind == 1 ? t.scope2 : t.cardboard;
    OnWall(kSouth, x + w / 2, 0.9, w, h, d, Stretch(tile), kind == 2 ? Stretch(t.cardboard) : metal, false);
    x += w + rng.In(0.1, 0.5);
  }
  OnWall(kSouth, 13.5, 1.0, 2.0, 1.0, 0.02, Stretch(t.pinboard), wood, false);
  {
    const Vec3 pot = {15.35, 0.6, 0};
    mesh_.AddPrism(pot, 0.22, 0.4, 8, t.pot);
    mesh_.AddBicone({pot[0], pot[1], 0.95}, 0.45, 0.55, 0.45, 9, t.leaves, Hash(seed_, 41));
    Collide({pot[0], pot[1], 0.7}, {0.45, 0.45, 0.7}, 0);
  }
  // West wall: a row of identical lockers, posters.
  for (int k = 0; k < 8; ++k)
    OnWall(kWest, 3.25 + 0.5 * k, 0, 0.49, 1.9, 0.5, Stretch(t.locker), metal, false);
  Collide({0.25, 5.0, 0.95}, {0.25, 2.0, 0.95}, 0);
  Poster(kWest, 1.5, 1.3);
  Poster(kWest, 8.6, 1.35);
  Poster(kWest, 9.9, 1.25);
  OnWall(kWest, 8.0, 0, 0.35, 0.5, 0.35, Stretch(t.bin), Stretch(t.bin), true);
  // East wall: storage shelves with boxes, a door to the next room, a cabinet, posters.
  OnWall(kEast, 2.0, 0, 2.0, 1.8, 0.45, Stretch(t.box_shelf), wood, true);
  OnWall(kEast, 4.2, 0, 1.8, 1.8, 0.45, Stretch(t.shelves[4]), wood, true);
  Poster(kEast, 6.3, 1.3);
  OnWall(kEast, 8.0, 0, 1.0, 2.1, 0.05, Stretch(t.door), wood, false);
  Poster(kEast, 9.3, 1.4);
  OnWall(kEast, 10.3, 0, 0.9, 1.3, 0.5, Stretch(t.cabinet2), metal, true);
}

std::string LabBuilder::Build(const std::string& atlas_path, const std::string& floor_path,
                              const Tiles& t) {
  Walls(t);
  Ceiling(t);
  Desks(t);
  WallFurniture(t);

  std::string x;
  x += "<mujoco model=\"lab\">\n";
  x += "  <compiler angle=\"radian\" autolimits=\"true\"/>\n";
  x += "  <option timestep=\"0.002\"/>\n";
  x += "  <statistic extent=\"20\" center=\"8 5 1.5\"/>\n";
  x += "  <visual>\n    <headlight ambient=\"" + Fmt3({kAmbient, kAmbient, kAmbient}, 3) +
       "\" diffuse=\"0 0 0\" specular=\"0 0 0\"/>\n";
  x += "    <map znear=\"0.005\" zfar=\"5\"/>\n    <quality shadowsize=\"2048\"/>\n  </visual>\n";
  x += "  <asset>\n";
  x += "    <texture name=\"lab_atlas\" type=\"2d\" file=\"" + atlas_path + "\"/>\n";
  x += "    <texture name=\"lab_floor\" type=\"2d\" file=\"" + floor_path + "\"/>\n";
  x += "    <material name=\"lab_static\" texture=\"lab_atlas\" specular=\"0.15\" shininess=\"0.1\"/>\n";
  x += "    <material name=\"lab_panel\" texture=\"lab_atlas\" emission=\"" +
       FixedDecimals(kPanelEmission, 2) + "\" specular=\"0\"/>\n";
  x += "    <material name=\"lab_exit_sign\" texture=\"lab_atlas\" emission=\"0.8\" specular=\"0\"/>\n";
  x += "    <material name=\"lab_floor\" texture=\"lab_floor\" texrepeat=\"1 1\" specular=\"0.2\" shininess=\"0.3\"/>\n";
  x += "    " + mesh_.MeshElement("lab_static");
  x += "    " + ceiling_.MeshElement("lab_ceiling");
  x += "    " + panels_.MeshElement("lab_panels");
  x += "    " + exit_.MeshElement("lab_exit_sign");
  x += "  </asset>\n  <worldbody>\n";
  x += "    <geom name=\"floor\" type=\"plane\" pos=\"8 4.4 0\" size=\"8.4 7 0.5\" material=\"lab_floor\"/>\n";
  const std::string visual = "contype=\"0\" conaffinity=\"0\" group=\"0\"";
  x += "    <geom name=\"lab_static\" type=\"mesh\" mesh=\"lab_static\" material=\"lab_static\" " + visual + "/>\n";
  const std::string overhead = "contype=\"0\" conaffinity=\"0\" group=\"2\"";
  x += "    <geom name=\"lab_ceiling\" type=\"mesh\" mesh=\"lab_ceiling\" material=\"lab_static\" " + overhead + "/>\n";
  x += "    <geom name=\"lab_panels\" type=\"mesh\" mesh=\"lab_panels\" material=\"lab_panel\" " + overhead + "/>\n";
  x += "    <geom name=\"lab_exit_sign\" type=\"mesh\" mesh=\"lab_exit_sign\" material=\"lab_exit_sign\" " + visual + "/>\n";
  x += collision_;
  for (int i = 0; i < kCeilingLights; ++i) {
    x += "    <light name=\"lab_ceiling_" + std::to_string(i) + "\" pos=\"" +
         Fmt3({kLightX[i % 3], kLightY[i / 3], kCeiling - 0.05}) +
         "\" dir=\"0 0 -1\" directional=\"false\" cutoff=\"85\" exponent=\"1\" attenuation=\"1 0 0.03\" diffuse=\"" +
         Fmt3({kLightDiffuse, kLightDiffuse, kLightDiffuse * 0.95}, 3) + "\" specular=\"" +
         Fmt3({kLightSpecular, kLightSpecular, kLightSpecular}, 3) + "\" castshadow=\"" +
         (i == 1 || i == 4 ? "true" : "false") + "\"/>\n";
  }
  x += "    <light name=\"lab_emergency\" pos=\"3.05 0.2 2.5\" dir=\"0 1 -0.5\" directional=\"false\" cutoff=\"80\" exponent=\"1\" diffuse=\"" +
       Fmt3({kEmergencyDiffuse, kEmergencyDiffuse, kEmergencyDiffuse}, 3) +
       "\" specular=\"0 0 0\" castshadow=\"false\" active=\"false\"/>\n";
  x += "  </worldbody>\n</mujoco>\n";
  return x;
}

Tiles PaintTiles(std::uint64_t seed, Atlas& atlas) {
  Tiles t;
  auto paint = [&](auto&& f) {
    const int id = atlas.Allocate();
    Rng rng(Hash(seed, 1000 + static_cast<std::uint64_t>(id)));
    f(atlas.Tile(id), rng);
    return id;
  };
  const cv::Scalar wall(196, 205, 210);  // off-white, a little warm
  for (int k = 0; k < 5; ++k)
    t.wall_low.push_back(paint([&](cv::Mat roi, Rng& rng) {
      PaintPlaster(roi, wall, 7, rng);
      const int n = roi.rows;
      cv::rectangle(roi, cv::Point(0, n - n / 12), cv::Point(n - 1, n - 1), cv::Scalar(70, 70, 75), cv::FILLED);
      if (rng.Chance(0.6)) {  // double socket
        const int x = rng.Int(n / 8, n * 5 / 8), y = n * 3 / 4;
        cv::rectangle(roi, cv::Point(x, y), cv::Point(x + n / 6, y + n / 12), cv::Scalar(235, 235, 235), cv::FILLED);
        cv::rectangle(roi, cv::Point(x, y), cv::Point(x + n / 6, y + n / 12), cv::Scalar(150, 150, 150), 1);
      }
      if (rng.Chance(0.4)) {  // cable duct
        const int y = rng.Int(n / 3, n * 2 / 3);
        cv::rectangle(roi, cv::Point(0, y), cv::Point(n - 1, y + n / 20), cv::Scalar(225, 228, 230), cv::FILLED);
      }
      if (rng.Chance(0.5))  // scuff marks
        for (int i = 0; i < 6; ++i)
          cv::line(roi, cv::Point(rng.Int(0, n), rng.Int(n / 2, n)), cv::Point(rng.Int(0, n), rng.Int(n / 2, n)),
                   cv::Scalar(150, 158, 162), 1);
    }));
  for (int k = 0; k < 3; ++k)
    t.wall_high.push_back(paint([&](cv::Mat roi, Rng& rng) {
      PaintPlaster(roi, cv::Scalar(215, 222, 226), 6, rng);
      const int n = roi.rows;
      cv::line(roi, cv::Point(0, n - 2), cv::Point(n - 1, n - 2), cv::Scalar(150, 155, 160), 3);  // dado rail
      if (rng.Chance(0.3)) cv::rectangle(roi, cv::Point(n / 3, n / 8), cv::Point(n / 2, n / 4), cv::Scalar(180, 185, 190), cv::FILLED);
    }));
  t.plain = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(200, 200, 200), 4, rng); });
  t.ceiling = paint([&](cv::Mat roi, Rng& rng) { PaintCeilingTiles(roi, 2, rng); });
  t.desk_top = paint([&](cv::Mat roi, Rng& rng) { PaintWood(roi, cv::Scalar(150, 185, 210), rng); });
  t.desk_side = paint([&](cv::Mat roi, Rng& rng) { PaintWood(roi, cv::Scalar(120, 160, 190), rng); });
  t.modesty = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(95, 100, 105), 5, rng); });
  t.pedestal = paint([&](cv::Mat roi, Rng& rng) { PaintDrawers(roi, cv::Scalar(175, 178, 180), 3, 1, rng); });
  t.metal = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(120, 120, 125), 6, rng); });
  t.chair = paint([&](cv::Mat roi, Rng& rng) { PaintFabric(roi, cv::Scalar(90, 50, 40), rng); });
  t.screen = paint([&](cv::Mat roi, Rng& rng) { PaintScreen(roi, rng); });
  t.plastic = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(45, 45, 48), 4, rng); });
  t.wood = paint([&](cv::Mat roi, Rng& rng) { PaintWood(roi, cv::Scalar(70, 105, 140), rng); });
  t.whiteboard = paint([&](cv::Mat roi, Rng& rng) { PaintWhiteboard(roi, rng); });
  t.pinboard = paint([&](cv::Mat roi, Rng& rng) { PaintPinboard(roi, rng); });
  t.door = paint([&](cv::Mat roi, Rng& rng) { PaintDoor(roi, cv::Scalar(60, 100, 150), true, rng); });
  t.door2 = paint([&](cv::Mat roi, Rng& rng) { PaintDoor(roi, cv::Scalar(50, 60, 90), false, rng); });
  t.cabinet = paint([&](cv::Mat roi, Rng& rng) { PaintDrawers(roi, cv::Scalar(160, 160, 155), 4, 2, rng); });
  t.cabinet2 = paint([&](cv::Mat roi, Rng& rng) { PaintDrawers(roi, cv::Scalar(110, 150, 175), 2, 2, rng); });
  t.locker = paint([&](cv::Mat roi, Rng& rng) { PaintDrawers(roi, cv::Scalar(150, 120, 80), 2, 1, rng); });
  t.blinds = paint([&](cv::Mat roi, Rng& rng) { PaintWindowBlinds(roi, rng); });
  t.radiator = paint([&](cv::Mat roi, Rng&) {
    roi.setTo(cv::Scalar(225, 225, 225));
    for (int i = 0; i < 16; ++i) {
      const int x = i * roi.cols / 16;
      cv::line(roi, cv::Point(x, 0), cv::Point(x, roi.rows - 1), cv::Scalar(150, 150, 150), 3);
    }
  });
  t.cardboard = paint([&](cv::Mat roi, Rng& rng) {
    PaintPlaster(roi, cv::Scalar(90, 140, 175), 8, rng);
    cv::rectangle(roi, cv::Point(0, roi.rows / 2 - 6), cv::Point(roi.cols - 1, roi.rows / 2 + 6), cv::Scalar(60, 110, 150), cv::FILLED);
  });
  t.scope = paint([&](cv::Mat roi, Rng& rng) {
    PaintPlaster(roi, cv::Scalar(180, 180, 175), 4, rng);
    cv::rectangle(roi, cv::Point(roi.cols / 12, roi.rows / 8), cv::Point(roi.cols / 2, roi.rows * 3 / 4), cv::Scalar(40, 60, 30), cv::FILLED);
    for (int i = 0; i < 8; ++i)
      cv::circle(roi, cv::Point(roi.cols * (60 + 10 * (i % 4)) / 100, roi.rows * (25 + 20 * (i / 4)) / 100), roi.cols / 30, cv::Scalar(30, 30, 30), cv::FILLED);
  });
  t.scope2 = paint([&](cv::Mat roi, Rng& rng) {
    PaintPlaster(roi, cv::Scalar(60, 60, 65), 4, rng);
    cv::rectangle(roi, cv::Point(roi.cols / 10, roi.rows / 5), cv::Point(roi.cols * 4 / 10, roi.rows / 2), cv::Scalar(50, 200, 230), cv::FILLED);
    for (int i = 0; i < 5; ++i)
      cv::rectangle(roi, cv::Point(roi.cols * (55 + 8 * i) / 100, roi.rows * 6 / 10), cv::Point(roi.cols * (60 + 8 * i) / 100, roi.rows * 7 / 10), cv::Scalar(200, 200, 200), cv::FILLED);
  });
  t.panel = paint([&](cv::Mat roi, Rng&) {
    roi.setTo(cv::Scalar(250, 250, 250));
    for (int i = 1; i < 4; ++i)
      cv::line(roi, cv::Point(i * roi.cols / 4, 0), cv::Point(i * roi.cols / 4, roi.rows - 1), cv::Scalar(200, 200, 200), 4);
    cv::rectangle(roi, cv::Point(0, 0), cv::Point(roi.cols - 1, roi.rows - 1), cv::Scalar(160, 160, 160), 8);
  });
  t.exit_sign = paint([&](cv::Mat roi, Rng&) {
    roi.setTo(cv::Scalar(60, 170, 20));
    cv::putText(roi, "EXIT", cv::Point(roi.cols / 8, roi.rows * 2 / 3), cv::FONT_HERSHEY_SIMPLEX, roi.cols / 90.0,
                cv::Scalar(245, 255, 245), 8, cv::LINE_8);
  });
  t.leaves = paint([&](cv::Mat roi, Rng& rng) {
    roi.setTo(cv::Scalar(40, 110, 50));
    for (int i = 0; i < 500; ++i)
      cv::circle(roi, cv::Point(rng.Int(0, roi.cols - 1), rng.Int(0, roi.rows - 1)), rng.Int(2, 8),
                 cv::Scalar(rng.In(10, 80), rng.In(60, 170), rng.In(20, 90)), cv::FILLED);
  });
  t.pot = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(60, 80, 170), 8, rng); });
  t.paper = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(240, 240, 240), 5, rng); });
  t.bin = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(60, 60, 60), 10, rng); });
  t.bench_top = paint([&](cv::Mat roi, Rng& rng) { PaintPlaster(roi, cv::Scalar(40, 40, 40), 6, rng); });
  t.divider = paint([&](cv::Mat roi, Rng& rng) { PaintFabric(roi, cv::Scalar(120, 120, 110), rng); });
  t.box_shelf = paint([&](cv::Mat roi, Rng& rng) {
    PaintWood(roi, cv::Scalar(90, 120, 150), rng);
    for (int s = 0; s < 3; ++s) {
      const int y0 = roi.rows * s / 3 + 6, y1 = roi.rows * (s + 1) / 3 - 6;
      cv::rectangle(roi, cv::Point(6, y0), cv::Point(roi.cols - 7, y1), cv::Scalar(30, 30, 30), cv::FILLED);
      int x = 8;
      while (x < roi.cols - 40) {
        const int w = rng.Int(25, 60), h = rng.Int((y1 - y0) / 2, y1 - y0 - 2);
        const double g = rng.In(60, 230);
        cv::rectangle(roi, cv::Point(x, y1 - h), cv::Point(std::min(roi.cols - 8, x + w), y1),
                      cv::Scalar(g * 0.7, g * 0.85, g), cv::FILLED);
        x += w + rng.Int(2, 12);
      }
    }
  });
  for (int k = 0; k < 5; ++k)
    t.shelves.push_back(paint([&](cv::Mat roi, Rng& rng) { PaintBookshelf(roi, 5, rng); }));
  // Ten posters spread over the grey scale (distinct levels), in a seeded order.
  for (int k = 0; k < 10; ++k) {
    const double g = 30 + 21.0 * k;
    t.posters.push_back(paint([&](cv::Mat roi, Rng& rng) { PaintPoster(roi, g, rng); }));
  }
  return t;
}

}  // namespace

std::string LabMjcf(std::uint64_t seed, const std::filesystem::path& asset_dir) {
  Atlas atlas(256, 8, 8);
  const Tiles tiles = PaintTiles(seed, atlas);
  Rng floor_rng(Hash(seed, 2));
  const cv::Mat floor = PaintVinylFloor(16.8, 14.0, 96, 0.5, cv::Scalar(150, 165, 170), floor_rng);
  const std::string tag = "lab_" + std::to_string(seed);
  const std::string atlas_path = WriteTexturePng(asset_dir, tag + "_atlas.png", atlas.image());
  const std::string floor_path = WriteTexturePng(asset_dir, tag + "_floor.png", floor);
  LabBuilder builder(seed, &atlas);
  return builder.Build(atlas_path, floor_path, tiles);
}

WorldRoute LabRoute() {
  WorldRoute r;
  r.waypoints = {{2.2, 2.2, 0}, {13.8, 2.2, 0}, {13.8, 8.8, 0}, {2.2, 8.8, 0}};
  r.options.closed = true;
  r.options.corner_radius_m = 1.0;
  r.variation.lateral_offset_max_m = 0.25;
  r.variation.speed_factor_spread = 0.15;
  r.variation.heading_jitter_max_rad = 0.05;
  r.variation.correlation_length_m = 4.0;
  r.camera_height_m = 0.5;
  r.camera_fovy_deg = 45;
  r.place_tolerance_m = 1.0;
  r.frame_spacing_m = 0.07;
  r.speed_m_per_s = 0.4;
  return r;
}

namespace {
void SetPanelGlow(sim::World& world, double emission) {
  const int mat = mj_name2id(world.model(), mjOBJ_MATERIAL, "lab_panel");
  if (mat < 0) throw sim::SimError("LabLights: not a lab world (no material lab_panel)");
  world.model()->mat_emission[mat] = static_cast<float>(emission);
}
}  // namespace

void LabLightsOut(sim::World& world) {
  SetPanelGlow(world, 0.0);
  sim::SwitchOffAllLights(world);
  sim::LightState emergency;
  emergency.on = true;
  emergency.diffuse = {static_cast<float>(kEmergencyDiffuse), static_cast<float>(kEmergencyDiffuse),
                       static_cast<float>(kEmergencyDiffuse * 0.9)};
  sim::SetLight(world, world.LightId("lab_emergency"), emergency);
}

void LabLightsOn(sim::World& world) {
  SetPanelGlow(world, kPanelEmission);
  for (int i = 0; i < kCeilingLights; ++i) {
    sim::LightState s;
    s.on = true;
    s.diffuse = {static_cast<float>(kLightDiffuse), static_cast<float>(kLightDiffuse),
                 static_cast<float>(kLightDiffuse * 0.95)};
    s.specular = {static_cast<float>(kLightSpecular), static_cast<float>(kLightSpecular),
                  static_cast<float>(kLightSpecular)};
    sim::SetLight(world, world.LightId("lab_ceiling_" + std::to_string(i)), s);
  }
  sim::LightState emergency = sim::GetLight(world, world.LightId("lab_emergency"));
  emergency.on = false;
  sim::SetLight(world, world.LightId("lab_emergency"), emergency);
  sim::LightState head;
  head.ambient = {static_cast<float>(kAmbient), static_cast<float>(kAmbient), static_cast<float>(kAmbient)};
  sim::SetHeadlight(world, head);
}

}  // namespace ratsim::worlds

#include "catalog_entry.h"

namespace ratsim::worlds {
CatalogEntry LabEntry() {
  CatalogEntry e;
  e.name = "lab";
  e.mjcf = [](std::uint64_t seed, const std::filesystem::path& dir, const WorldOptions&) {
    return LabMjcf(seed, dir);
  };
  e.routes = {"loop"};
  e.route = [](const std::string&) { return LabRoute(); };
  return e;
}
}  // namespace ratsim::worlds
