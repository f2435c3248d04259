// Helpers shared by the indoor worlds (lab, campus): a texture atlas painted at generation time,
// a mesh builder that merges boxes, prisms and quads of static scenery into one MJCF <mesh>
// (vertex / texcoord / face inline) with atlas texture coordinates, and small MJCF formatting
// utilities. Large faces are cut into cells of at most one texture tile, so the renderer's
// per-vertex lighting varies across walls and textures repeat without stretching.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "ratsim/text/number_text.h"

namespace ratsim::worlds::indoor {

using Vec3 = std::array<double, 3>;

// Deterministic integer hash (splitmix64) and a uniform [0, 1) from it.
std::uint64_t Hash(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0);
double HashUnit(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0);

// Seeded random numbers from raw engine output (no std:: distributions).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double Unit();                       // [0, 1)
  double In(double lo, double hi);     // [lo, hi)
  int Int(int lo, int hi_inclusive);   // uniform integer
  bool Chance(double p) { return Unit() < p; }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

// A square grid of square tiles in one BGR image.
class Atlas {
 public:
  Atlas(int tile_px, int cols, int rows);
  int Allocate();                 // next free tile; throws std::length_error when full
  cv::Mat Tile(int index);        // ROI into the image
  // Atlas texture coordinates of a point (u, v) in [0, 1]^2 of tile `index`; v = 0 is the
  // tile's top row. Inset by one texel so neighbours do not bleed at full resolution.
  std::array<double, 2> Uv(int index, double u, double v) const;
  const cv::Mat& image() const { return image_; }
  int tile_px() const { return tile_px_; }

 private:
  int tile_px_, cols_, rows_, next_ = 0;
  cv::Mat image_;
};

// How a face is textured: cells of tile_w_m x tile_h_m, each showing one of `tiles` (picked by
// a hash of the cell and `variant_seed`), cropped, never stretched, at the face's right / top
// edge. tile_w_m or tile_h_m <= 0: the whole face shows one tile stretched over it (one cell).
struct FaceTex {
  std::vector<int> tiles;
  double tile_w_m = 0;
  double tile_h_m = 0;
  std::uint64_t variant_seed = 0;
  // Cut cells this big at most even when stretched (for lighting); <= 0: no cut.
  double max_cell_m = 0;
};
inline FaceTex Stretch(int tile, double max_cell_m = 0) { return {{tile}, 0, 0, 0, max_cell_m}; }
inline FaceTex Repeat(std::vector<int> tiles, double w_m, double h_m, std::uint64_t seed = 0) {
  return {std::move(tiles), w_m, h_m, seed, 0};
}

// Faces of a box: +x, -x, +y, -y, +z (top), -z (bottom), in the box's own (yawed) frame.
enum BoxFace { kPosX = 0, kNegX, kPosY, kNegY, kTop, kBottom };

class MeshBuilder {
 public:
  explicit MeshBuilder(const Atlas* atlas) : atlas_(atlas) {}

  // A rectangle centred at c spanned by unit vectors right and up (normal = right x up),
  // width along right, height along up. Texture: top of the tile at +up.
  void AddRect(const Vec3& c, const Vec3& right, const Vec3& up, double width, double height,
               const FaceTex& tex);
  // Axis-aligned box in a frame rotated by yaw about z; centre c, half sizes h.
  // A face with an empty FaceTex is left out (e.g. the bottom of furniture on the floor).
  void AddBox(const Vec3& c, const Vec3& h, double yaw, const std::array<FaceTex, 6>& faces);
  // Same texture on all side faces, another on top and bottom.
  void AddBox(const Vec3& c, const Vec3& h, double yaw, const FaceTex& sides, const FaceTex& top);
  // Vertical n-sided prism (e.g. a trunk or a lamp post) and a double cone (a tree crown).
  void AddPrism(const Vec3& base, double radius, double height, int sides, int tile);
  void AddBicone(const Vec3& centre, double radius, double half_height_up,
                 double half_height_down, int sides, int tile, std::uint64_t shape_seed);

  int vertex_count() const { return static_cast<int>(vertices_.size() / 3); }
  int face_count() const { return static_cast<int>(faces_.size() / 3); }
  bool empty() const { return faces_.empty(); }
  // <mesh name=... vertex=... texcoord=... face=.../>, numbers in fixed precision so the text is
  // a pure function of the inputs.
  std::string MeshElement(const std::string& name) const;

 private:
  int AddVertex(const Vec3& p, const std::array<double, 2>& uv);
  void AddTriangle(int a, int b, int c);

  const Atlas* atlas_;
  std::vector<double> vertices_, texcoords_;
  std::vector<int> faces_;
};

// "x y z" and "r g b a" in MJCF, each number with fixed decimals (FixedDecimals,
// ratsim/text/number_text.h).
std::string Fmt3(const Vec3& v, int decimals = 4);
std::string FmtRgba(double r, double g, double b, double a = 1);

// Writes a generated texture as a PNG (zlib level 1) into `dir` (created if missing) and returns
// its absolute path, for the MJCF that references it.
std::string WriteTexturePng(const std::filesystem::path& dir, const std::string& file,
                            const cv::Mat& bgr);

// --- Texture painters (BGR, in place, deterministic for a given Rng state) ----------------------
// Smooth noise in [-1, 1], `cells` control points across the image.
cv::Mat SmoothNoise(int width, int height, int cells, Rng& rng);
void PaintPlaster(cv::Mat roi, const cv::Scalar& base_bgr, double amplitude, Rng& rng);
void PaintSpeckle(cv::Mat roi, double amplitude, double density, Rng& rng);
// Poster: a base grey level (0..255) with blocks, bars of "text", a picture frame.
void PaintPoster(cv::Mat roi, double base_grey, Rng& rng);
void PaintBookshelf(cv::Mat roi, int shelves, Rng& rng);
void PaintDoor(cv::Mat roi, const cv::Scalar& wood_bgr, bool window, Rng& rng);
void PaintWhiteboard(cv::Mat roi, Rng& rng);
void PaintPinboard(cv::Mat roi, Rng& rng);
void PaintDrawers(cv::Mat roi, const cv::Scalar& base_bgr, int rows, int cols, Rng& rng);
void PaintWood(cv::Mat roi, const cv::Scalar& base_bgr, Rng& rng);
void PaintFabric(cv::Mat roi, const cv::Scalar& base_bgr, Rng& rng);
void PaintScreen(cv::Mat roi, Rng& rng);
void PaintCeilingTiles(cv::Mat roi, int tiles_per_side, Rng& rng);
void PaintWindowBlinds(cv::Mat roi, Rng& rng);
// Floor of w x h metres at px_per_m: vinyl tiles of tile_m with per-tile tone and scuffs.
cv::Mat PaintVinylFloor(double w_m, double h_m, double px_per_m, double tile_m,
                        const cv::Scalar& base_bgr, Rng& rng);

}  // namespace ratsim::worlds::indoor
