// The outdoor worlds' tiling helpers: MeshBuilder::SplitXY keeps every triangle (vertices, texture
// coordinates, order) and every shape whole; PlaneSpans splits a plane so MuJoCo draws the pieces
// with the whole plane's grid and texture phase.
#include "outdoor_assets.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace ratsim::worlds::outdoor {
namespace {

using Triangle = std::array<double, 15>;  // three times x y z u v

std::vector<Triangle> Triangles(const MeshBuilder& m) {
  std::vector<Triangle> out;
  const auto& v = m.vertices();
  const auto& t = m.texcoords();
  const auto& f = m.faces();
  for (size_t i = 0; i + 2 < f.size(); i += 3) {
    Triangle tri;
    for (int k = 0; k < 3; ++k) {
      const size_t j = static_cast<size_t>(f[i + k]);
      for (int c = 0; c < 3; ++c) tri[5 * k + c] = v[3 * j + c];
      tri[5 * k + 3] = t[2 * j];
      tri[5 * k + 4] = t[2 * j + 1];
    }
    out.push_back(tri);
  }
  return out;
}

TEST(MeshSplit, KeepsEveryTriangleInOrderAndEveryShapeWhole) {
  MeshBuilder m;
  const UvRect uv{0.1, 0.2, 0.3, 0.4};
  // Boxes (quads share vertices), one straddling the tile boundary x = 0, prisms and a blob.
  m.Box(-7, -3, 0, 2, 1, 3, 0.3, uv, uv);
  m.Box(-0.4, 2, 0, 2, 2, 1, 0, uv, uv);  // centre at x = -0.4: tile 0 although it reaches x = 0.6
  m.Prism(6, -4, 0, 5, 1, 0.5, 6, 0.2, uv);
  m.Blob(4, 4, 2, 1.5, 1, 1, 7, 4, 0.2, 42, uv);
  m.Box(30, 30, 0, 1, 1, 1, 0, uv, uv);  // outside the rectangle: clamped into the last tile
  const std::vector<MeshBuilder> tiles = m.SplitXY(-10, -5, 10, 5, 2, 2);
  ASSERT_EQ(tiles.size(), 4u);
  const std::vector<Triangle> whole = Triangles(m);
  // Triangles of each tile in order are a subsequence of the whole; together, all of them once.
  size_t total = 0;
  std::vector<int> owner(whole.size(), -1);
  for (size_t t = 0; t < tiles.size(); ++t) {
    const std::vector<Triangle> part = Triangles(tiles[t]);
    total += part.size();
    size_t at = 0;
    for (const Triangle& tri : part) {
      while (at < whole.size() && whole[at] != tri) ++at;
      ASSERT_LT(at, whole.size()) << "tile " << t
                                  << " has a triangle out of order or not in the mesh";
      EXPECT_EQ(owner[at], -1);
      owner[at] = static_cast<int>(t);
      ++at;
    }
  }
  EXPECT_EQ(total, whole.size());
  // Shapes whole: box 1 (12 triangles) in tile 0 (x < 0, y < 0), box 2 in tile 2 (x < 0, y >= 0),
  // the prism in tile 1, the blob and the far box in tile 3.
  const int box = 12;
  for (int i = 0; i < box; ++i) EXPECT_EQ(owner[static_cast<size_t>(i)], 0);
  for (int i = box; i < 2 * box; ++i) EXPECT_EQ(owner[static_cast<size_t>(i)], 2);
  EXPECT_EQ(owner[2 * box], 1);
  EXPECT_EQ(owner.back(), 3);
  EXPECT_THROW(m.SplitXY(0, 0, 0, 1, 2, 2), std::invalid_argument);
}

TEST(PlaneSpans, SameGridAndTexturePhaseAsTheWholePlane) {
  // The park's streets: half size 150, spacing 1, pavement repeating every 8 m.
  const std::vector<PlaneSpan> s = PlaneSpans(150, 1, 8, 5);
  ASSERT_GE(s.size(), 4u);
  double edge = -150;
  for (const PlaneSpan& p : s) {
    EXPECT_DOUBLE_EQ(p.centre_m - p.half_m, edge);  // contiguous
    edge = p.centre_m + p.half_m;
    EXPECT_DOUBLE_EQ(std::fmod(p.half_m, 2.0), 0.0) << "half size " << p.half_m;  // even strips
    EXPECT_DOUBLE_EQ(std::fmod(p.centre_m - p.half_m + 150, 2.0), 0.0);           // on a grid line
    EXPECT_DOUBLE_EQ(std::remainder(p.centre_m, 8.0), 0.0) << "centre " << p.centre_m;
    EXPECT_GT(p.half_m, 15);
    EXPECT_LT(p.half_m, 45);
  }
  EXPECT_DOUBLE_EQ(edge, 150);
  // Without the grid: only the texture phase.
  const std::vector<PlaneSpan> g = PlaneSpans(700, 0, 8, 7, false);
  edge = -700;
  for (const PlaneSpan& p : g) {
    EXPECT_DOUBLE_EQ(p.centre_m - p.half_m, edge);
    edge = p.centre_m + p.half_m;
    EXPECT_DOUBLE_EQ(std::remainder(p.centre_m, 8.0), 0.0) << "centre " << p.centre_m;
  }
  EXPECT_DOUBLE_EQ(edge, 700);
  EXPECT_EQ(g.size(), 7u);
  // A plane MuJoCo does not draw in 2 s strips from its edge (odd half size), or one it draws
  // with wider strips (more than 198 of them), cannot keep its grid.
  EXPECT_THROW(PlaneSpans(151, 1, 8, 5), std::invalid_argument);
  EXPECT_THROW(PlaneSpans(700, 1, 8, 5), std::invalid_argument);
}

}  // namespace
}  // namespace ratsim::worlds::outdoor
