// Scenery pieces shared by the outdoor worlds: facade window tiles, trees and bushes on a
// palette texture, the sky and the sun.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <random>
#include <string>

#include "outdoor_assets.h"
#include "ratsim/worlds/outdoor_sun.h"

namespace ratsim::worlds::outdoor {

// One bay x one floor of a facade (repeated with texture coordinates in metres / bay size):
// wall of grey level `wall` (0-255, tinted by `tint` BGR factors), a window of grey level
// `glass` covering `window_w` x `window_h` of the tile, a frame, mottling.
struct FacadeStyle {
  double wall = 180;
  cv::Vec3d tint = {1, 1, 1};
  double glass = 70;
  double window_w = 0.5, window_h = 0.55;
  double frame = 230;
  int siding_lines = 0;  // horizontal clapboard lines (houses)
  bool door = false;     // bottom-centre door instead of a window (houses, ground floor)
};
cv::Mat FacadeTile(const FacadeStyle& style, int px, std::uint64_t seed);

// Palette swatches for vegetation and props, in this order (see PaletteTexture):
// kLeaf0..kLeaf9 greens from dark to light, bark, dark bark, then the props' colours.
enum Swatch {
  kLeaf0 = 0, kLeafCount = 10,
  kBark = 10, kDarkBark = 11, kMetal = 12, kDarkMetal = 13, kWood = 14, kStone = 15,
  kWhite = 16, kRed = 17, kBlue = 18, kYellow = 19, kBlack = 20, kSilver = 21, kDarkRed = 22,
  kGreenPaint = 23, kRoofDark = 24, kRoofRed = 25, kRoofBrown = 26, kRoofGrey = 27,
  kConcrete = 28, kHedge = 29, kSwatchCount = 30
};
constexpr int kPaletteCells = 6;  // 6 x 6 swatches
cv::Mat OutdoorPalette(std::uint64_t seed);

enum class TreeKind { kRound, kConifer, kPoplar, kMultiCrown };
struct TreeShape {
  TreeKind kind = TreeKind::kRound;
  double crown_radius_m = 3;
  double height_m = 8;        // to the top of the crown
  double trunk_height_m = 2.5;
  int leaf = 4;               // swatch kLeaf0 + leaf
};
// A random tree shape (kinds by weight, sizes by kind); consumes rng.
TreeShape RandomTree(std::mt19937_64& rng);
// Adds the tree standing at (x, y, ground z).
void AddTree(MeshBuilder& mesh, const TreeShape& t, double x, double y, double z,
             std::uint64_t seed);
// A bush / scrub blob of at most `height_m`.
void AddBush(MeshBuilder& mesh, double x, double y, double z, double radius_m, double height_m,
             int leaf, std::uint64_t seed);

// <visual>, skybox texture and the sun; `sun_elevation_deg` / `sun_azimuth_deg` (0 = from +x,
// counter-clockwise) give the default direction.
std::string SkyAndQuality(double extent_m, double znear, double zfar, double shadowclip);
std::string SunLight(double elevation_deg, double azimuth_deg);
// SunDirection (the direction it shines along) is public: ratsim/worlds/outdoor_sun.h.

}  // namespace ratsim::worlds::outdoor
