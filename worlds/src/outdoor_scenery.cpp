#include "outdoor_scenery.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "ratsim/geometry/angles.h"

namespace ratsim::worlds::outdoor {

using sim::Uniform01;
using sim::UniformIn;

cv::Mat FacadeTile(const FacadeStyle& s, int px, std::uint64_t seed) {
  cv::Mat img(px, px, CV_8UC3);
  const double ww = s.window_w * px, wh = s.window_h * px;
  const double x0 = (px - ww) / 2, x1 = x0 + ww;
  double y0 = (px - wh) * 0.45, y1 = y0 + wh;
  if (s.door) {
    y0 = px * 0.22;
    y1 = px;
  }
  const double fw = std::max(1.0, px * 0.035);
  for (int y = 0; y < px; ++y) {
    for (int x = 0; x < px; ++x) {
      const double n = Fbm(seed, x / 5.0, y / 5.0, 3) - 0.5;
      double g = s.wall * (1 + 0.25 * n);
      cv::Vec3d tint = s.tint;
      if (s.siding_lines > 0) {
        const double ph = std::fmod(y * s.siding_lines / static_cast<double>(px), 1.0);
        if (ph > 0.82) g *= 0.78;
      }
      const bool in_frame = x >= x0 - fw && x < x1 + fw && y >= y0 - fw && y < y1 + fw;
      const bool in_glass = x >= x0 && x < x1 && y >= y0 && y < y1;
      if (in_frame) {
        g = s.frame * (1 + 0.05 * n);
        tint = {1, 1, 1};
      }
      if (in_glass) {
        // Sky reflection: lighter at the top of the pane, a mullion cross.
        const double t = (y - y0) / (y1 - y0);
        g = s.glass * (1.25 - 0.5 * t) * (1 + 0.1 * n);
        tint = {1.08, 1.0, 0.94};
        if (s.door) {
          g = s.wall * 0.45 + 10;
          tint = {0.85, 0.95, 1.1};
        } else if (std::abs(x - (x0 + x1) / 2) < fw * 0.6 ||
                   std::abs(y - (y0 + 0.4 * (y1 - y0))) < fw * 0.6) {
          g = s.frame;
        }
      }
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<uint8_t>(g * tint[k]);
    }
  }
  return img;
}

cv::Mat OutdoorPalette(std::uint64_t seed) {
  std::vector<cv::Vec3d> c(kPaletteCells * kPaletteCells, cv::Vec3d(128, 128, 128));
  // Greens from dark to light (BGR), hue drifting from blue-green to yellow-green.
  for (int i = 0; i < kLeafCount; ++i) {
    const double t = i / (kLeafCount - 1.0);
    const double l = 45 + 140 * t;
    c[kLeaf0 + i] = cv::Vec3d(l * (0.45 - 0.15 * t), l * 1.0, l * (0.55 + 0.25 * t));
  }
  c[kBark] = {45, 70, 95};
  c[kDarkBark] = {30, 40, 50};
  c[kMetal] = {150, 150, 145};
  c[kDarkMetal] = {60, 60, 62};
  c[kWood] = {70, 110, 150};
  c[kStone] = {175, 180, 185};
  c[kWhite] = {235, 235, 235};
  c[kRed] = {40, 40, 190};
  c[kBlue] = {170, 90, 40};
  c[kYellow] = {40, 190, 225};
  c[kBlack] = {28, 28, 30};
  c[kSilver] = {195, 195, 190};
  c[kDarkRed] = {35, 30, 110};
  c[kGreenPaint] = {60, 110, 40};
  c[kRoofDark] = {60, 60, 66};
  c[kRoofRed] = {50, 70, 150};
  c[kRoofBrown] = {50, 80, 110};
  c[kRoofGrey] = {120, 122, 125};
  c[kConcrete] = {150, 155, 160};
  c[kHedge] = {40, 95, 50};
  return PaletteTexture(c, kPaletteCells, 64, 0.3, seed);
}

TreeShape RandomTree(std::mt19937_64& rng) {
  TreeShape t;
  const double k = Uniform01(rng);
  t.kind = k < 0.45 ? TreeKind::kRound
         : k < 0.70 ? TreeKind::kConifer
         : k < 0.82 ? TreeKind::kPoplar
                    : TreeKind::kMultiCrown;
  switch (t.kind) {
    case TreeKind::kRound:
      t.crown_radius_m = UniformIn(rng, 2.0, 4.0);
      t.trunk_height_m = UniformIn(rng, 2.2, 3.5);
      t.height_m = t.trunk_height_m + t.crown_radius_m * UniformIn(rng, 1.6, 2.1);
      break;
    case TreeKind::kConifer:
      t.crown_radius_m = UniformIn(rng, 1.6, 3.0);
      t.trunk_height_m = UniformIn(rng, 0.8, 1.5);
      t.height_m = t.trunk_height_m + t.crown_radius_m * UniformIn(rng, 3.0, 4.5);
      break;
    case TreeKind::kPoplar:
      t.crown_radius_m = UniformIn(rng, 1.0, 1.6);
      t.trunk_height_m = UniformIn(rng, 1.5, 2.5);
      t.height_m = t.trunk_height_m + UniformIn(rng, 8, 13);
      break;
    case TreeKind::kMultiCrown:
      t.crown_radius_m = UniformIn(rng, 3.5, 5.5);
      t.trunk_height_m = UniformIn(rng, 2.5, 3.5);
      t.height_m = t.trunk_height_m + t.crown_radius_m * UniformIn(rng, 1.3, 1.7);
      break;
  }
  // Crown brightness: conifers dark, the rest anywhere.
  t.leaf = t.kind == TreeKind::kConifer ? static_cast<int>(Uniform01(rng) * 4)
                                        : static_cast<int>(Uniform01(rng) * kLeafCount);
  return t;
}

void AddTree(MeshBuilder& mesh, const TreeShape& t, double x, double y, double z,
             std::uint64_t seed) {
  const UvRect leaf = PaletteCell(kLeaf0 + t.leaf, kPaletteCells);
  const UvRect bark = PaletteCell(t.leaf < 3 ? kDarkBark : kBark, kPaletteCells);
  const double rot = Hash01(seed, 1, 0) * 2 * geometry::kPi;
  const double trunk_r = 0.12 + 0.05 * t.crown_radius_m;
  switch (t.kind) {
    case TreeKind::kRound: {
      mesh.Prism(x, y, z - 0.2, z + t.trunk_height_m + 0.5, trunk_r, trunk_r * 0.7, 5, rot, bark);
      const double rz = (t.height_m - t.trunk_height_m) / 2;
      mesh.Blob(x, y, z + t.trunk_height_m + rz, t.crown_radius_m, t.crown_radius_m * 0.95, rz,
                8, 5, 0.18, seed, leaf);
      break;
    }
    case TreeKind::kConifer: {
      mesh.Prism(x, y, z - 0.2, z + t.trunk_height_m + 0.3, trunk_r, trunk_r, 5, rot, bark);
      const double h = t.height_m - t.trunk_height_m;
      const int tiers = 3;
      for (int i = 0; i < tiers; ++i) {
        const double z0 = z + t.trunk_height_m + h * 0.28 * i;
        const double r = t.crown_radius_m * (1 - 0.25 * i);
        mesh.Prism(x, y, z0, z0 + h * (0.5 - 0.04 * i) + (i == tiers - 1 ? h * 0.2 : 0), r, 0,
                   8, rot + i * 0.4, leaf);
      }
      break;
    }
    case TreeKind::kPoplar: {
      mesh.Prism(x, y, z - 0.2, z + t.trunk_height_m + 0.5, trunk_r, trunk_r * 0.8, 5, rot, bark);
      const double rz = (t.height_m - t.trunk_height_m) / 2;
      mesh.Blob(x, y, z + t.trunk_height_m + rz, t.crown_radius_m, t.crown_radius_m, rz, 7, 6,
                0.12, seed, leaf);
      break;
    }
    case TreeKind::kMultiCrown: {
      mesh.Prism(x, y, z - 0.2, z + t.trunk_height_m + 1.0, trunk_r * 1.3, trunk_r, 6, rot, bark);
      const double rz = (t.height_m - t.trunk_height_m) / 2;
      const double r = t.crown_radius_m;
      mesh.Blob(x, y, z + t.trunk_height_m + rz * 1.1, r * 0.7, r * 0.7, rz * 0.9, 8, 5, 0.2,
                seed, leaf);
      for (int i = 0; i < 3; ++i) {
        const double a = rot + i * 2.1;
        mesh.Blob(x + 0.45 * r * std::cos(a), y + 0.45 * r * std::sin(a),
                  z + t.trunk_height_m + rz * (0.8 + 0.2 * i), r * 0.55, r * 0.55, rz * 0.7, 7, 4,
                  0.2, seed + 7 + static_cast<std::uint64_t>(i), leaf);
      }
      break;
    }
  }
}

void AddBush(MeshBuilder& mesh, double x, double y, double z, double radius_m, double height_m,
             int leaf, std::uint64_t seed) {
  const double rz = height_m / 2 + 0.1;
  mesh.Blob(x, y, z + height_m - rz, radius_m, radius_m * 0.85, rz, 7, 4, 0.22, seed,
            PaletteCell(kLeaf0 + leaf, kPaletteCells));
}

void SunDirection(double elevation_deg, double azimuth_deg, double dir[3]) {
  const double el = elevation_deg * geometry::kPi / 180, az = azimuth_deg * geometry::kPi / 180;
  // From the sun towards the ground.
  dir[0] = -std::cos(el) * std::cos(az);
  dir[1] = -std::cos(el) * std::sin(az);
  dir[2] = -std::sin(el);
}

std::string SkyAndQuality(double extent_m, double znear, double zfar, double shadowclip) {
  return "  <statistic extent=\"" + TrimmedFixed4(extent_m) +
         "\" center=\"0 0 0\"/>\n"
         "  <visual>\n"
         "    <quality shadowsize=\"2048\"/>\n"
         "    <map znear=\"" +
         TrimmedFixed4(znear) + "\" zfar=\"" + TrimmedFixed4(zfar) + "\" shadowclip=\"" +
         TrimmedFixed4(shadowclip) +
         "\"/>\n"
         "    <headlight ambient=\"0.08 0.08 0.08\" diffuse=\"0.12 0.12 0.12\" specular=\"0 0 "
         "0\"/>\n"
         "  </visual>\n";
}

std::string SunLight(double elevation_deg, double azimuth_deg) {
  double d[3];
  SunDirection(elevation_deg, azimuth_deg, d);
  return "    <light name=\"sun\" directional=\"true\" castshadow=\"true\" pos=\"" +
         TrimmedFixed4List({-d[0] * 60, -d[1] * 60, -d[2] * 60}) + "\" dir=\"" +
         TrimmedFixed4List({d[0], d[1], d[2]}) +
         "\" diffuse=\"0.78 0.76 0.72\" ambient=\"0.36 0.37 0.40\" specular=\"0.08 0.08 0.08\"/>\n";
}

}  // namespace ratsim::worlds::outdoor
