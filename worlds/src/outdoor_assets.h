// Helpers for generated outdoor worlds, generic enough for any world of the folder:
// - integer-hash value noise (no engine state, so any pixel can be computed in any order);
// - MeshBuilder: static scenery merged into one MuJoCo mesh with texture coordinates (flat
//   shaded: every face has its own vertices), with low-poly shapes (boxes, prisms, cones,
//   blobs, gable roofs);
// - texture writing (PNG into the asset folder, referenced by absolute path) and MJCF number
//   formatting that is identical on every run.
// All randomness is explicit: std::mt19937_64 seeded by the caller, sampled through
// ratsim::sim's portable Uniform01 / UniformIn (never std:: distributions).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "ratsim/sim/seeded_random.h"
#include "ratsim/text/number_text.h"

namespace ratsim::worlds::outdoor {

// --- numbers and text ------------------------------------------------------------------------
// Numbers in MJCF: TrimmedFixed4 (ratsim/text/number_text.h); a list of them space separated.
std::string TrimmedFixed4List(std::initializer_list<double> v);

// --- noise -----------------------------------------------------------------------------------
std::uint64_t Hash(std::uint64_t seed, std::int64_t x, std::int64_t y);
double Hash01(std::uint64_t seed, std::int64_t x, std::int64_t y);  // [0, 1)
// Smooth value noise in [0, 1) with unit lattice spacing.
double ValueNoise(std::uint64_t seed, double x, double y);
// Fractal sum of `octaves` value noises (frequency x2, amplitude x0.5), in [0, 1).
double Fbm(std::uint64_t seed, double x, double y, int octaves);

// --- textures --------------------------------------------------------------------------------
// Writes `image` (8-bit BGR) as asset_dir/file_name (PNG) and returns the absolute path.
std::string WriteTexture(const cv::Mat& image, const std::filesystem::path& asset_dir,
                         const std::string& file_name);
// A grid of `cells x cells` square swatches, `cell_px` each: swatch i has colour colours[i]
// (BGR, 0-255) with seeded mottling of +-`mottle` (0-1) of its brightness. Shapes of a merged
// mesh pick their colour by mapping their texture coordinates into one swatch (PaletteCell).
cv::Mat PaletteTexture(const std::vector<cv::Vec3d>& colours, int cells, int cell_px,
                       double mottle, std::uint64_t seed);

// --- planes ----------------------------------------------------------------------------------
struct PlaneSpan {
  double centre_m = 0, half_m = 0;
};
// Splits a plane's side [-half_m, half_m] into spans that MuJoCo draws as the whole plane:
// - a texuniform texture repeating every `period_m` starts from each plane's centre, so every
//   span's centre is a multiple of the period (the texture lies exactly where it lay);
// - with `same_grid`, also the whole plane's grid: a plane of half size a and grid spacing s (its
//   third size) is drawn as strips 2 s wide from -a when a / s is an even integer below
//   mjMAXPLANEGRID - 2, so every span's half size is an even multiple of s and starts on a grid
//   line of the whole (the vertices, hence the per-vertex lighting, are the whole plane's).
// Spans are as near `tiles` equal ones as that allows. Throws std::invalid_argument if the whole
// plane is not drawn that way itself (same_grid) or no split exists.
std::vector<PlaneSpan> PlaneSpans(double half_m, double spacing_m, double period_m, int tiles,
                                  bool same_grid = true);

// --- meshes ----------------------------------------------------------------------------------
struct V3 {
  double x = 0, y = 0, z = 0;
};
struct UvRect {  // a texture region; shapes map their faces into it
  double u0 = 0, v0 = 0, u1 = 1, v1 = 1;
};
// Swatch `index` of a PaletteTexture with `cells` per side, inset so mip levels bleed less.
UvRect PaletteCell(int index, int cells);

class MeshBuilder {
 public:
  // Counter-clockwise seen from outside (MuJoCo's outward normal).
  void Tri(V3 a, V3 b, V3 c, double ua, double va, double ub, double vb, double uc, double vc);
  // a-b-c-d counter-clockwise from outside; (u, v) per corner.
  void Quad(V3 a, V3 b, V3 c, V3 d, const double uv[8]);

  // Box standing on z0, centre (cx, cy), extents lx (along yaw) x ly x h. Walls get texture
  // coordinates u = distance along the wall * wall_u_per_m, v = height * wall_v_per_m (repeating
  // textures: window bays and floors), offset into `wall` when wall_u_per_m == 0 (then every wall
  // spans the whole rect). The top gets `top` spanning the whole face.
  void Box(double cx, double cy, double z0, double lx, double ly, double h, double yaw,
           UvRect wall, UvRect top, double wall_u_per_m = 0, double wall_v_per_m = 0,
           bool bottom = true);
  // Frustum of a regular `sides`-gon prism between z0 (radius r0) and z1 (radius r1, may be 0:
  // a cone), rotated by `rot`, faces mapped around `uv`.
  void Prism(double cx, double cy, double z0, double z1, double r0, double r1, int sides,
             double rot, UvRect uv);
  // Low-poly ellipsoid with radial jitter (0-1) of each lattice vertex, seeded.
  void Blob(double cx, double cy, double cz, double rx, double ry, double rz, int slices,
            int stacks, double jitter, std::uint64_t seed, UvRect uv);
  // Gable roof over a lx x ly footprint (ridge along lx) from z0 rising by `rise`, eaves
  // overhanging by `overhang`. Slopes map into `slope`, gable ends into `gable`.
  void GableRoof(double cx, double cy, double z0, double lx, double ly, double rise,
                 double overhang, double yaw, UvRect slope, UvRect gable);
  // Thin wall (panel fence, hedge) from (x0, y0) to (x1, y1), thickness t, height h; u along
  // the wall in metres * u_per_m (repeating), v 0..1 over the height.
  void Wall(double x0, double y0, double x1, double y1, double z0, double h, double t,
            double u_per_m, UvRect uv);

  // The triangles split into nx x ny tiles over [x0, x1] x [y0, y1] (tile index iy * nx + ix),
  // each shape whole (faces joined by a shared vertex or an equal vertex position) in the tile
  // holding the centre of its bounding box, clamped into the rectangle. Vertices, texture
  // coordinates and faces are copied unchanged and in order, so the tiles together draw exactly
  // this mesh's triangles, while a renderer can leave out the tiles outside its view.
  std::vector<MeshBuilder> SplitXY(double x0, double y0, double x1, double y1, int nx,
                                   int ny) const;

  bool empty() const { return faces_.empty(); }
  int triangles() const { return static_cast<int>(faces_.size() / 3); }
  const std::vector<double>& vertices() const { return vertices_; }    // x y z per vertex
  const std::vector<double>& texcoords() const { return texcoords_; }  // u v per vertex
  const std::vector<int>& faces() const { return faces_; }             // 3 vertex indices each
  // <mesh name=... vertex=... texcoord=... face=.../>
  std::string Asset(const std::string& name) const;

 private:
  int Vertex(V3 p, double u, double v);
  std::vector<double> vertices_;
  std::vector<double> texcoords_;
  std::vector<int> faces_;
};

}  // namespace ratsim::worlds::outdoor
