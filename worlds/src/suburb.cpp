// suburb (Milford & Wyeth 2010): a 6 x 4 grid of blocks (~780 x 400 m, 6.7 km of streets, 35
// intersections) whose road layout does not depend on the seed; the seed places houses (six
// facade styles, gable roofs of four tones), front fences and hedges, garden and street trees,
// sheds and parked cars. Parked cars have their own seed stream: variant "weeks_later" moves
// every one of them and changes nothing else. Static scenery is merged into one mesh per
// material (about 15 geoms for the whole suburb); road markings, paving and facades are
// textures.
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

constexpr int kNx = 7, kNy = 5;            // intersections per row / column
constexpr double kBlockX = 130, kBlockY = 100;
constexpr double kGrassRepeat = 0.25;  // texrepeat of the ground's grass
constexpr double kRoadHalf = 5.5;          // carriageway half width (two lanes + parking)
constexpr double kWalkOuter = 7.5;         // sidewalk from kRoadHalf to here
constexpr double kLane = 1.8;              // driving lane centre, right of the centreline
constexpr double kParkLane = 4.4;         // parked cars' centre line
constexpr double kJunctionHalf = 6.5;
constexpr double kCameraHeight = 1.3;

std::uint64_t Mix(std::uint64_t s, std::uint64_t k, std::uint64_t i = 0) {
  return sim::MixSeed(s, k, i);
}

struct P2 {
  double x = 0, y = 0;
};
P2 operator+(P2 a, P2 b) { return {a.x + b.x, a.y + b.y}; }
P2 operator-(P2 a, P2 b) { return {a.x - b.x, a.y - b.y}; }
P2 operator*(double k, P2 a) { return {k * a.x, k * a.y}; }
double Dot(P2 a, P2 b) { return a.x * b.x + a.y * b.y; }
double Len(P2 a) { return std::hypot(a.x, a.y); }
P2 Unit(P2 a) { return (1 / Len(a)) * a; }
P2 Left(P2 a) { return {-a.y, a.x}; }

// Intersection (i, j): a fixed jittered grid centred on the origin (not seeded).
P2 Node(int i, int j) {
  const std::uint64_t k = 0x5b5b5b;
  return {(i - (kNx - 1) / 2.0) * kBlockX + 20 * (Hash01(k, i, j) - 0.5),
          (j - (kNy - 1) / 2.0) * kBlockY + 16 * (Hash01(k + 1, i, j) - 0.5)};
}

constexpr int kTiles = 6;  // 3 x 2 tiles of 2 x 2 blocks
int TileOf(P2 p) {
  const int tx = std::clamp(static_cast<int>(std::floor((p.x + 3 * kBlockX) / (2 * kBlockX))), 0, 2);
  const int ty = std::clamp(static_cast<int>(std::floor((p.y + 2 * kBlockY) / (2 * kBlockY))), 0, 1);
  return ty * 3 + tx;
}

struct Edge {
  P2 a, b;
};
std::vector<Edge> Edges() {
  std::vector<Edge> e;
  for (int j = 0; j < kNy; ++j)
    for (int i = 0; i + 1 < kNx; ++i) e.push_back({Node(i, j), Node(i + 1, j)});
  for (int i = 0; i < kNx; ++i)
    for (int j = 0; j + 1 < kNy; ++j) e.push_back({Node(i, j), Node(i, j + 1)});
  return e;
}

// A slab (closed box) over the quad a-b-c-d (counter-clockwise from above) from z0 to z1, top
// texture coordinates per corner, sides mapped to the first corner's.
void Slab(MeshBuilder& m, P2 a, P2 b, P2 c, P2 d, double z0, double z1, const double uv[8]) {
  const P2 q[4] = {a, b, c, d};
  m.Quad({a.x, a.y, z1}, {b.x, b.y, z1}, {c.x, c.y, z1}, {d.x, d.y, z1}, uv);
  const double s[8] = {uv[0], uv[1], uv[0], uv[1], uv[0], uv[1], uv[0], uv[1]};
  for (int i = 0; i < 4; ++i) {
    const P2 p = q[i], n = q[(i + 1) % 4];
    m.Quad({p.x, p.y, z0}, {n.x, n.y, z0}, {n.x, n.y, z1}, {p.x, p.y, z1}, s);
  }
  m.Quad({a.x, a.y, z0}, {d.x, d.y, z0}, {c.x, c.y, z0}, {b.x, b.y, z0}, s);
}

// Strip along a->b between lateral offsets d0 < d1 (left positive), shortened by cut0 / cut1.
void Strip(MeshBuilder& m, P2 a, P2 b, double d0, double d1, double cut0, double cut1, double z0,
           double z1, double u_per_m, double v0, double v1) {
  const P2 t = Unit(b - a), n = Left(t);
  const P2 s = a + cut0 * t, e = b - cut1 * t;
  const double L = Len(e - s) * u_per_m;
  const double uv[8] = {0, v0, L, v0, L, v1, 0, v1};
  Slab(m, s + d0 * n, e + d0 * n, e + d1 * n, s + d1 * n, z0, z1, uv);
}

cv::Mat RoadTexture(std::uint64_t seed) {
  // u: 8 m along the road (512 px), v: the 11 m carriageway (176 px) from the right edge.
  const int W = 512, H = 176;
  cv::Mat img(H, W, CV_8UC3);
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      double g = 72 + 22 * (ValueNoise(seed, c / 14.0, r / 14.0) - 0.5) +
                 26 * (Hash01(seed, c, r) - 0.5);
      const double d = (r + 0.5) / H * 11 - 5.5;  // lateral position
      if (std::abs(std::abs(d) - 5.35) < 0.15) g *= 0.75;  // gutter
      if (std::abs(d) < 0.06 && c < 192) g = 205 + 20 * (Hash01(seed + 1, c, r) - 0.5);
      if (std::abs(std::abs(d) - 3.5) < 0.06) g = 190 + 20 * (Hash01(seed + 2, c, r) - 0.5);
      img.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uint8_t>(g + 3),
                                          cv::saturate_cast<uint8_t>(g + 1),
                                          cv::saturate_cast<uint8_t>(g));
    }
  }
  return img;
}

cv::Mat PlainTexture(std::uint64_t seed, int n, double base, double noise, double grain,
                     cv::Vec3d tint, int joints_px) {
  cv::Mat img(n, n, CV_8UC3);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      double g = base + noise * (Fbm(seed, c / 16.0, r / 16.0, 3) - 0.5) +
                 grain * (Hash01(seed, c, r) - 0.5);
      if (joints_px > 0 && (c % joints_px < 2 || r % joints_px < 2)) g *= 0.72;
      img.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uint8_t>(g * tint[0]),
                                          cv::saturate_cast<uint8_t>(g * tint[1]),
                                          cv::saturate_cast<uint8_t>(g * tint[2]));
    }
  }
  return img;
}

// Parked car with its rear-axle-free centre at (x, y), facing yaw.
void AddCar(MeshBuilder& m, double x, double y, double yaw, int paint, double len) {
  const UvRect body = PaletteCell(paint, kPaletteCells);
  const UvRect dark = PaletteCell(kBlack, kPaletteCells);
  const UvRect glass = PaletteCell(kDarkMetal, kPaletteCells);
  m.Box(x, y, 0.02, len - 0.5, 1.6, 0.3, yaw, dark, dark);
  m.Box(x, y, 0.3, len, 1.8, 0.55, yaw, body, body);
  const double c = std::cos(yaw), s = std::sin(yaw);
  m.Box(x - 0.1 * len * c, y - 0.1 * len * s, 0.85, len * 0.5, 1.55, 0.45, yaw, glass,
        body);
}

struct Lot {
  P2 front;  // centre of the house front
  P2 t, n;   // along the street, into the block
  double width, depth;
};

std::string SuburbMjcf(std::uint64_t seed, const std::filesystem::path& dir,
                       const WorldOptions& options) {
  const bool weeks_later = options.variant == "weeks_later";
  const std::string tag = "suburb_" + std::to_string(seed) + "_";
  std::mt19937_64 rng(Mix(seed, 1));

  // Roads, junctions and sidewalks are one mesh each; everything else is merged per tile of
  // 2 x 2 blocks (6 tiles), so ray casts (range sensors) skip far tiles by their bounding
  // spheres while the suburb stays at a few dozen geoms.
  MeshBuilder roads, junctions, walks;
  struct Tile {
    MeshBuilder roofs, veg, fences, props, cars;
    MeshBuilder walls[6];
  };
  std::vector<Tile> tiles(kTiles);
  auto tile_at = [&](P2 p) -> Tile& { return tiles[TileOf(p)]; };
  const std::vector<Edge> edges = Edges();
  for (const Edge& e : edges) {
    Strip(roads, e.a, e.b, -kRoadHalf, kRoadHalf, kJunctionHalf - 0.3, kJunctionHalf - 0.3, -0.2,
          0.02, 1 / 8.0, 0, 1);
    Strip(walks, e.a, e.b, kRoadHalf, kWalkOuter, kWalkOuter, kWalkOuter, -0.2, 0.12, 0.5, 0, 1);
    Strip(walks, e.a, e.b, -kWalkOuter, -kRoadHalf, kWalkOuter, kWalkOuter, -0.2, 0.12, 0.5, 0, 1);
  }
  for (int i = 0; i < kNx; ++i) {
    for (int j = 0; j < kNy; ++j) {
      const P2 c = Node(i, j);
      const double h = kJunctionHalf + 0.6;
      const double uv[8] = {0, 0, 2 * h / 8, 0, 2 * h / 8, 2 * h / 8, 0, 2 * h / 8};
      Slab(junctions, {c.x - h, c.y - h}, {c.x + h, c.y - h}, {c.x + h, c.y + h},
           {c.x - h, c.y + h}, -0.2, 0.03, uv);
      // Sidewalk corners.
      for (int q = 0; q < 4; ++q) {
        const double sx = q % 2 ? 1 : -1, sy = q / 2 ? 1 : -1;
        const double a = kRoadHalf + 0.6, b = kWalkOuter + 0.5;
        const double u[8] = {0, 0, 1, 0, 1, 1, 0, 1};
        P2 p0{c.x + sx * a, c.y + sy * a}, p1{c.x + sx * b, c.y + sy * a};
        P2 p2{c.x + sx * b, c.y + sy * b}, p3{c.x + sx * a, c.y + sy * b};
        if (sx * sy > 0) {
          Slab(walks, p0, p1, p2, p3, -0.2, 0.12, u);
        } else {
          Slab(walks, p0, p3, p2, p1, -0.2, 0.12, u);
        }
      }
      // A street lamp at one corner.
      const double lx = c.x + 6.0, ly = c.y + 6.0;
      MeshBuilder& props = tile_at(c).props;
      props.Prism(lx, ly, 0, 6.5, 0.1, 0.07, 6, 0, PaletteCell(kDarkMetal, kPaletteCells));
      props.Box(lx - 0.6, ly - 0.6, 6.4, 1.6, 0.25, 0.15, geometry::kPi / 4, PaletteCell(kDarkMetal, kPaletteCells),
                PaletteCell(kDarkMetal, kPaletteCells));
    }
  }

  // Lots along one side of a street from a to b, houses on its left: fences, trees, sheds.
  const int styles = 6;
  std::vector<P2> tree_spots;
  auto place_side = [&](std::mt19937_64& g, P2 a, P2 b, int block_style, Tile& tile) {
    MeshBuilder& roofs = tile.roofs;
    MeshBuilder& veg = tile.veg;
    MeshBuilder& fences = tile.fences;
    MeshBuilder* walls = tile.walls;
    const P2 t = Unit(b - a), n = Left(t);  // n points to the lots
    const double L = Len(b - a);
    double s = 30 + UniformIn(g, 0, 4);
    while (s < L - 27) {
      const double lot = UniformIn(g, 17, 25);
      if (s + lot > L - 22) break;
      const double w = UniformIn(g, 8, 12.5), d = UniformIn(g, 8, 11);
      const double setback = kWalkOuter + UniformIn(g, 5, 9);
      const double mid = s + lot / 2 + UniformIn(g, -1.5, 1.5);
      const P2 front = a + mid * t + setback * n;
      const P2 c = front + (d / 2) * n;
      const double yaw = std::atan2(t.y, t.x);
      const int style = Uniform01(g) < 0.5 ? block_style : static_cast<int>(Uniform01(g) * styles);
      const bool two = Uniform01(g) < 0.45;
      const double hw = two ? 5.8 : 3.0;
      walls[style].Box(c.x, c.y, -0.1, w, d, hw + 0.1, yaw, {}, {0.02, 0.02, 0.05, 0.05},
                       1 / 3.0, 1 / 2.9);
      const int roof = kRoofDark + static_cast<int>(Uniform01(g) * 4);
      const bool ridge_along = Uniform01(g) < 0.7;
      roofs.GableRoof(c.x, c.y, hw, ridge_along ? w : d, ridge_along ? d : w,
                      UniformIn(g, 1.8, 3.2), 0.5, ridge_along ? yaw : yaw + geometry::kPi / 2,
                      PaletteCell(roof, kPaletteCells), PaletteCell(kWhite, kPaletteCells));
      // Garage or porch box beside some houses.
      if (Uniform01(g) < 0.4) {
        const double side_sign = Uniform01(g) < 0.5 ? -1 : 1;
        const P2 annex = c + (side_sign * (w / 2 + 2)) * t + 1.0 * n;
        walls[style].Box(annex.x, annex.y, -0.1, 4, 6, 2.9, yaw, {}, {0.02, 0.02, 0.05, 0.05}, 1 / 3.0,
                         1 / 2.9);
        roofs.Box(annex.x, annex.y, 2.8, 4.3, 6.3, 0.2, yaw, PaletteCell(kRoofGrey, kPaletteCells),
                  PaletteCell(kRoofGrey, kPaletteCells));
      }
      // Front boundary: nothing, picket, hedge or panel fence, with a gap for the path.
      const double f = Uniform01(g);
      const P2 f0 = a + (s + 0.5) * t + (kWalkOuter + 0.6) * n;
      const P2 f1 = a + (mid - 1.2) * t + (kWalkOuter + 0.6) * n;
      const P2 f2 = a + (mid + 1.2) * t + (kWalkOuter + 0.6) * n;
      const P2 f3 = a + (s + lot - 0.5) * t + (kWalkOuter + 0.6) * n;
      if (f < 0.3) {
        fences.Wall(f0.x, f0.y, f1.x, f1.y, 0, 0.9, 0.08, 0, PaletteCell(kWhite, kPaletteCells));
        fences.Wall(f2.x, f2.y, f3.x, f3.y, 0, 0.9, 0.08, 0, PaletteCell(kWhite, kPaletteCells));
      } else if (f < 0.55) {
        const int hl = static_cast<int>(Uniform01(g) * 3);
        veg.Wall(f0.x, f0.y, f1.x, f1.y, 0, 1.3, 0.8, 0, PaletteCell(kLeaf0 + hl, kPaletteCells));
        veg.Wall(f2.x, f2.y, f3.x, f3.y, 0, 1.3, 0.8, 0, PaletteCell(kLeaf0 + hl, kPaletteCells));
      } else if (f < 0.7) {
        fences.Wall(f0.x, f0.y, f1.x, f1.y, 0, 1.7, 0.06, 0, PaletteCell(kWood, kPaletteCells));
        fences.Wall(f2.x, f2.y, f3.x, f3.y, 0, 1.7, 0.06, 0, PaletteCell(kWood, kPaletteCells));
      }
      // Side fence between lots (towards the back).
      const P2 b0 = a + (s + lot) * t + (setback + 2) * n, b1 = b0 + 22.0 * n;
      if (Uniform01(g) < 0.7) {
        fences.Wall(b0.x, b0.y, b1.x, b1.y, 0, 1.6, 0.06, 0, PaletteCell(kWood, kPaletteCells));
      }
      // Trees: one in the front yard (often), a few behind.
      if (Uniform01(g) < 0.65) {
        tree_spots.push_back(a + (s + UniformIn(g, 2, lot - 2)) * t +
                             (kWalkOuter + UniformIn(g, 2.5, setback - kWalkOuter - 1)) * n);
      }
      const int back = static_cast<int>(Uniform01(g) * 3);
      for (int k = 0; k < back; ++k) {
        tree_spots.push_back(a + (s + UniformIn(g, 2, lot - 2)) * t +
                             (setback + d + UniformIn(g, 4, 18)) * n);
      }
      s += lot;
    }
  };

  // Blocks: lots along each side, houses, fences, trees.
  for (int bi = 0; bi + 1 < kNx; ++bi) {
    for (int bj = 0; bj + 1 < kNy; ++bj) {
      const P2 q[4] = {Node(bi, bj), Node(bi + 1, bj), Node(bi + 1, bj + 1), Node(bi, bj + 1)};
      P2 centre{0, 0};
      for (const P2& p : q) centre = centre + 0.25 * p;
      const int block_style = static_cast<int>(Uniform01(rng) * styles);
      Tile& tile = tile_at(centre);
      for (int side = 0; side < 4; ++side) {
        const P2 a = q[side], b = q[(side + 1) % 4];
        const P2 t = Unit(b - a), n = Left(t);  // counter-clockwise: left is inside
        place_side(rng, a, b, block_style, tile);
        // Street trees on the block's corners.
        if (Uniform01(rng) < 0.7) tree_spots.push_back(a + 16.0 * t + 12.0 * n);
      }
    }
  }
  // The outer side of the perimeter streets gets lots too, from a stream of its own (the blocks'
  // houses stay where they were): without them a car driving towards the town's edge sees open
  // ground, and those views look alike all round the town (they were most of the tour's false
  // recalls). Clockwise round the grid, so the left of each street is outside.
  {
    std::mt19937_64 orng(Mix(seed, 3));
    std::vector<std::pair<int, int>> ring;
    for (int i = 0; i < kNx - 1; ++i) ring.push_back({i, kNy - 1});       // north edge, west to east
    for (int j = kNy - 1; j > 0; --j) ring.push_back({kNx - 1, j});       // east edge, southwards
    for (int i = kNx - 1; i > 0; --i) ring.push_back({i, 0});             // south edge, westwards
    for (int j = 0; j < kNy - 1; ++j) ring.push_back({0, j});             // west edge, northwards
    for (size_t k = 0; k < ring.size(); ++k) {
      const P2 a = Node(ring[k].first, ring[k].second);
      const P2 b = Node(ring[(k + 1) % ring.size()].first, ring[(k + 1) % ring.size()].second);
      const int style = static_cast<int>(Uniform01(orng) * styles);
      place_side(orng, a, b, style, tile_at(0.5 * (a + b)));
    }
  }
  for (size_t k = 0; k < tree_spots.size(); ++k) {
    std::mt19937_64 trng(Mix(seed, 50, k));
    TreeShape t = RandomTree(trng);
    t.crown_radius_m = std::min(t.crown_radius_m, 3.5);
    // Keep crowns clear of the carriageway's lowest 4.5 m (fronts are >= 8.5 m from the kerb).
    MeshBuilder& veg = tile_at(tree_spots[k]).veg;
    AddTree(veg, t, tree_spots[k].x, tree_spots[k].y, 0, Mix(seed, 51, k));
    if (Uniform01(rng) < 0.5) {
      AddBush(veg, tree_spots[k].x + 2.5, tree_spots[k].y + 1, 0, UniformIn(rng, 0.6, 1.2),
              UniformIn(rng, 0.6, 1.3), static_cast<int>(Uniform01(rng) * kLeafCount), Mix(seed, 52, k));
    }
  }

  // Parked cars: their own seed stream per variant.
  std::mt19937_64 crng(Mix(seed, weeks_later ? 902 : 901));
  const int paints[8] = {kWhite, kSilver, kBlack, kRed, kBlue, kDarkRed, kGreenPaint, kDarkMetal};
  for (const Edge& e : edges) {
    const P2 t = Unit(e.b - e.a), n = Left(t);
    const double L = Len(e.b - e.a);
    for (int side : {-1, 1}) {
      double s = 13 + UniformIn(crng, 0, 25);
      while (s < L - 13) {
        const P2 p = e.a + s * t + (side * kParkLane) * n;
        // Right-hand traffic: cars on the right (side -1) face along t.
        AddCar(tile_at(p).cars, p.x, p.y, std::atan2(t.y, t.x) + (side < 0 ? 0 : geometry::kPi),
               paints[static_cast<int>(Uniform01(crng) * 8)], UniformIn(crng, 4.0, 4.8));
        s += UniformIn(crng, 6, 45);
      }
    }
  }

  const std::string road_png = WriteTexture(RoadTexture(Mix(seed, 10)), dir, tag + "road.png");
  const std::string asphalt_png = WriteTexture(PlainTexture(Mix(seed, 11), 256, 78, 20, 26, {1.04, 1.02, 1}, 0), dir, tag + "asphalt.png");
  const std::string walk_png = WriteTexture(PlainTexture(Mix(seed, 12), 256, 165, 25, 20, {1, 1, 1.02}, 128), dir, tag + "paving.png");
  const std::string grass_png = WriteTexture(PlainTexture(Mix(seed, 13), 512, 120, 60, 50, {0.5, 1.05, 0.7}, 0), dir, tag + "grass.png");
  const std::string palette_png = WriteTexture(OutdoorPalette(Mix(seed, 14)), dir, tag + "palette.png");
  const FacadeStyle fs[styles] = {
      {215, {1.0, 1.0, 1.0}, 60, 0.42, 0.45, 240, 8, false},    // white siding
      {150, {0.8, 0.95, 1.15}, 50, 0.4, 0.45, 235, 8, false},   // beige siding
      {110, {0.7, 0.8, 1.25}, 45, 0.38, 0.45, 220, 0, false},   // red brick
      {90, {1.05, 1.0, 0.95}, 140, 0.45, 0.5, 230, 8, false},   // dark grey siding
      {185, {1.1, 1.05, 0.9}, 55, 0.5, 0.5, 90, 0, false},      // light blue-grey render
      {135, {0.8, 1.05, 1.0}, 60, 0.4, 0.45, 240, 8, false},    // sage siding
  };

  std::string x = "<mujoco model=\"suburb\">\n  <compiler angle=\"radian\"/>\n"
                  "  <option timestep=\"0.002\"/>\n";
  x += SkyAndQuality(100, 0.002, 8, 1.2);
  x += "  <asset>\n"
       "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.5 0.66 0.87\" "
       "rgb2=\"0.92 0.94 0.97\" width=\"256\" height=\"256\"/>\n";
  auto tex = [&](const std::string& n, const std::string& file) {
    x += "    <texture name=\"" + n + "\" type=\"2d\" file=\"" + file + "\"/>\n";
  };
  tex("road", road_png);
  tex("asphalt", asphalt_png);
  tex("paving", walk_png);
  tex("grass", grass_png);
  tex("palette", palette_png);
  x += "    <material name=\"road\" texture=\"road\" specular=\"0.05\"/>\n";
  x += "    <material name=\"asphalt\" texture=\"asphalt\" specular=\"0.05\"/>\n";
  x += "    <material name=\"paving\" texture=\"paving\" specular=\"0.05\"/>\n";
  x += "    <material name=\"grass\" texture=\"grass\" texrepeat=\"" +
       TrimmedFixed4List({kGrassRepeat, kGrassRepeat}) +
       "\" texuniform=\"true\" specular=\"0.02\"/>\n";
  x += "    <material name=\"palette\" texture=\"palette\" specular=\"0.05\" shininess=\"0.1\"/>\n";
  for (int i = 0; i < styles; ++i) {
    const std::string n = "facade" + std::to_string(i);
    tex(n, WriteTexture(FacadeTile(fs[i], 64, Mix(seed, 20, i)), dir, tag + n + ".png"));
    x += "    <material name=\"" + n + "\" texture=\"" + n + "\" specular=\"0.1\"/>\n";
  }
  x += roads.Asset("roads") + junctions.Asset("junctions") + walks.Asset("sidewalks");
  for (int k = 0; k < kTiles; ++k) {
    const std::string n = "_" + std::to_string(k);
    Tile& t = tiles[k];
    for (int i = 0; i < styles; ++i) {
      if (!t.walls[i].empty()) x += t.walls[i].Asset("houses" + std::to_string(i) + n);
    }
    for (auto [mesh, name] : {std::pair{&t.roofs, "roofs"}, {&t.veg, "vegetation"},
                              {&t.fences, "fences"}, {&t.props, "props"}, {&t.cars, "parked_cars"}}) {
      if (!mesh->empty()) x += mesh->Asset(name + n);
    }
  }
  x += "  </asset>\n  <worldbody>\n";
  x += SunLight(55, 200);
  // The ground: 1400 x 1000 m of grass, one plane for physics (group 4, the wheels roll on it) and
  // 7 x 5 drawn planes of about 200 m with the whole plane's texture phase, so a view of a part of
  // the town draws only that part of the ground. (MuJoCo cannot draw the pieces with the whole
  // plane's grid, its strips being 7.1 x 5.1 m; the pieces' 6 m strips would change only the
  // per-vertex specular light, 0.02 on grass: the images are the same bytes.)
  x += "    <geom name=\"ground\" type=\"plane\" size=\"700 500 1\" group=\"4\"/>\n";
  const std::vector<PlaneSpan> gx = PlaneSpans(700, 0, 2 / kGrassRepeat, 7, false);
  const std::vector<PlaneSpan> gy = PlaneSpans(500, 0, 2 / kGrassRepeat, 5, false);
  for (size_t j = 0; j < gy.size(); ++j) {
    for (size_t i = 0; i < gx.size(); ++i) {
      x += "    <geom name=\"ground_" + std::to_string(j * gx.size() + i) +
           "\" type=\"plane\" size=\"" + TrimmedFixed4List({gx[i].half_m, gy[j].half_m, 3}) +
           "\" pos=\"" + TrimmedFixed4List({gx[i].centre_m, gy[j].centre_m, 0}) +
           "\" material=\"grass\" contype=\"0\" conaffinity=\"0\"/>\n";
    }
  }
  const std::string scenery = "contype=\"0\" conaffinity=\"0\" group=\"1\"";
  auto geom = [&](const std::string& n, const std::string& mat) {
    x += "    <geom name=\"" + n + "\" type=\"mesh\" mesh=\"" + n + "\" material=\"" + mat +
         "\" " + scenery + "/>\n";
  };
  geom("roads", "road");
  geom("junctions", "asphalt");
  geom("sidewalks", "paving");
  for (int k = 0; k < kTiles; ++k) {
    const std::string n = "_" + std::to_string(k);
    Tile& t = tiles[k];
    for (int i = 0; i < styles; ++i) {
      if (!t.walls[i].empty()) geom("houses" + std::to_string(i) + n, "facade" + std::to_string(i));
    }
    for (auto [mesh, name] : {std::pair{&t.roofs, "roofs"}, {&t.veg, "vegetation"},
                              {&t.fences, "fences"}, {&t.props, "props"}, {&t.cars, "parked_cars"}}) {
      if (!mesh->empty()) geom(name + n, "palette");
    }
  }
  const P2 o = Node(1, 1);
  x += "    <camera name=\"overview\" pos=\"" + TrimmedFixed4List({o.x - 30, o.y - 30, 25}) +
       "\" xyaxes=\"0.707 -0.707 0 0.45 0.45 0.77\" fovy=\"60\"/>\n";
  x += "  </worldbody>\n</mujoco>\n";
  return x;
}

// Right-lane polyline through intersections (i, j) in order (closed).
std::vector<sim::Waypoint> LaneRoute(const std::vector<std::pair<int, int>>& nodes) {
  std::vector<sim::Waypoint> w;
  const size_t n = nodes.size();
  for (size_t k = 0; k < n; ++k) {
    const P2 p = Node(nodes[(k + n - 1) % n].first, nodes[(k + n - 1) % n].second);
    const P2 c = Node(nodes[k].first, nodes[k].second);
    const P2 q = Node(nodes[(k + 1) % n].first, nodes[(k + 1) % n].second);
    const P2 r1 = -1.0 * Left(Unit(c - p)), r2 = -1.0 * Left(Unit(q - c));  // right normals
    const P2 off = (kLane / (1 + Dot(r1, r2))) * (r1 + r2);
    w.push_back({c.x + off.x, c.y + off.y, kCameraHeight});
  }
  return w;
}

// A closed path given by its turning intersections -> every intersection it passes (streets are
// straight only between neighbouring intersections).
std::vector<std::pair<int, int>> Corners(const std::vector<std::pair<int, int>>& v) {
  std::vector<std::pair<int, int>> out;
  for (size_t k = 0; k < v.size(); ++k) {
    auto [i, j] = v[k];
    const auto [i1, j1] = v[(k + 1) % v.size()];
    while (i != i1 || j != j1) {
      out.push_back({i, j});
      i += (i1 > i) - (i1 < i);
      j += (j1 > j) - (j1 < j);
    }
  }
  return out;
}

WorldRoute SuburbRoute(const std::string& name) {
  WorldRoute r;
  if (name == "loop") {
    // Two blocks by one: 4 turns, ~720 m.
    r.waypoints = LaneRoute(Corners({{1, 1}, {3, 1}, {3, 2}, {1, 2}}));
  } else {
    // A figure with two self-crossings and eight turns, ~2.8 km.
    r.waypoints = LaneRoute(Corners({{0, 0}, {4, 0}, {4, 4}, {6, 4}, {6, 1}, {2, 1}, {2, 3}, {0, 3}}));
  }
  r.options.closed = true;
  r.options.corner_radius_m = 6;
  r.variation.lateral_offset_max_m = 0.3;
  r.variation.speed_factor_spread = 0.15;
  r.variation.heading_jitter_max_rad = 2 * geometry::kPi / 180;
  r.variation.correlation_length_m = 60;
  r.camera_height_m = kCameraHeight;
  r.camera_fovy_deg = 46;  // 62 x 46 deg at 4:3
  r.place_tolerance_m = 25;
  r.speed_m_per_s = 10;
  r.frame_spacing_m = 10 / 15.0;
  return r;
}

}  // namespace

CatalogEntry SuburbEntry() {
  CatalogEntry e;
  e.name = "suburb";
  e.mjcf = SuburbMjcf;
  e.routes = {"tour", "loop"};
  e.route = SuburbRoute;
  e.variants = {"day1", "weeks_later"};
  return e;
}

}  // namespace ratsim::worlds
