#include "outdoor_assets.h"

#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>

#include "ratsim/geometry/angles.h"

namespace ratsim::worlds::outdoor {

std::string TrimmedFixed4List(std::initializer_list<double> v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : " ") + TrimmedFixed4(x);
  return s;
}

std::uint64_t Hash(std::uint64_t seed, std::int64_t x, std::int64_t y) {
  return sim::MixSeed(seed, static_cast<std::uint64_t>(x), static_cast<std::uint64_t>(y));
}

double Hash01(std::uint64_t seed, std::int64_t x, std::int64_t y) {
  return static_cast<double>(Hash(seed, x, y) >> 11) * 0x1.0p-53;
}

double ValueNoise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const double a = Hash01(seed, ix, iy), b = Hash01(seed, ix + 1, iy);
  const double c = Hash01(seed, ix, iy + 1), d = Hash01(seed, ix + 1, iy + 1);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

double Fbm(std::uint64_t seed, double x, double y, int octaves) {
  double sum = 0, amp = 0.5, norm = 0, f = 1;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * ValueNoise(seed + 1013 * static_cast<std::uint64_t>(o), x * f, y * f);
    norm += amp;
    amp *= 0.5;
    f *= 2;
  }
  return sum / norm;
}

std::string WriteTexture(const cv::Mat& image, const std::filesystem::path& asset_dir,
                         const std::string& file_name) {
  std::filesystem::create_directories(asset_dir);
  const std::filesystem::path path = std::filesystem::absolute(asset_dir / file_name);
  // Deterministic bytes: fixed compression settings.
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 3})) {
    throw std::runtime_error("cannot encode texture " + path.string());
  }
  // Written under a name of this process and renamed over the file: another process building the
  // same world into the same folder may be loading it (it then sees the old or the new bytes,
  // which are the same, never a partly written file).
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path tmp = path.string() + "." + std::to_string(::getpid()) + "." +
                                    std::to_string(counter++) + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    if (!out) throw std::runtime_error("cannot write texture " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
  return path.string();
}

cv::Mat PaletteTexture(const std::vector<cv::Vec3d>& colours, int cells, int cell_px,
                       double mottle, std::uint64_t seed) {
  cv::Mat img(cells * cell_px, cells * cell_px, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int i = 0; i < cells * cells && i < static_cast<int>(colours.size()); ++i) {
    const int cx = (i % cells) * cell_px, cy = (i / cells) * cell_px;
    for (int y = 0; y < cell_px; ++y) {
      for (int x = 0; x < cell_px; ++x) {
        const double n = Fbm(seed + static_cast<std::uint64_t>(i), x / 6.0, y / 6.0, 3) - 0.5;
        const double g = 1 + 2 * mottle * n;
        cv::Vec3b& px = img.at<cv::Vec3b>(cy + y, cx + x);
        for (int k = 0; k < 3; ++k) px[k] = cv::saturate_cast<uint8_t>(colours[i][k] * g);
      }
    }
  }
  return img;
}

UvRect PaletteCell(int index, int cells) {
  const double c = 1.0 / cells;
  const double u = (index % cells) * c, v = (index / cells) * c;
  return {u + 0.2 * c, v + 0.2 * c, u + 0.8 * c, v + 0.8 * c};
}

std::vector<PlaneSpan> PlaneSpans(double half_m, double spacing_m, double period_m, int tiles,
                                  bool same_grid) {
  constexpr int kMaxStrips = 198;  // mjMAXPLANEGRID - 2: more and MuJoCo widens the strips
  if (!same_grid) spacing_m = period_m / 2;  // a lattice on which centres can be in phase
  const double units = half_m / spacing_m;
  const long h = std::lround(units);
  if (tiles < 1 || !(spacing_m > 0) || !(period_m > 0) || std::abs(units - h) > 1e-9 ||
      (same_grid && (h % 2 || h >= kMaxStrips))) {
    throw std::invalid_argument("PlaneSpans: half size " + TrimmedFixed4(half_m) + " is not " +
                                (same_grid ? "an even multiple of the grid spacing " +
                                                 TrimmedFixed4(spacing_m) + " below " +
                                                 std::to_string(kMaxStrips) + " strips"
                                           : "a multiple of half the texture period"));
  }
  // Boundaries k (in lattice steps from -half; with the same grid, on multiples of 4 so that every
  // span's half size is an even number of spacings). Cheapest chain from 0 to 2 h, cost: squared
  // deviation from the equal split; a span is allowed when its centre is in texture phase.
  const long n = 2 * h, step = same_grid ? 4 : 1;
  const double target = static_cast<double>(n) / tiles;
  auto centre_of = [&](long a, long b) { return -half_m + 0.5 * (a + b) * spacing_m; };
  auto in_phase = [&](double c) {
    const double q = c / period_m;
    return std::abs(q - std::round(q)) < 1e-9;
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(static_cast<size_t>(n / step + 1), inf);
  std::vector<long> from(cost.size(), -1);
  cost[0] = 0;
  for (long a = 0; a < n; a += step) {
    if (cost[static_cast<size_t>(a / step)] == inf) continue;
    for (long b = a + step; b <= n; b += step) {
      if (!in_phase(centre_of(a, b))) continue;
      const double c = cost[static_cast<size_t>(a / step)] + (b - a - target) * (b - a - target);
      if (c < cost[static_cast<size_t>(b / step)]) {
        cost[static_cast<size_t>(b / step)] = c;
        from[static_cast<size_t>(b / step)] = a;
      }
    }
  }
  if (cost.back() == inf) {
    throw std::invalid_argument("PlaneSpans: no split of half size " + TrimmedFixed4(half_m) +
                                " keeps the texture period " + TrimmedFixed4(period_m));
  }
  std::vector<PlaneSpan> spans;
  for (long b = n; b > 0; b = from[static_cast<size_t>(b / step)]) {
    const long a = from[static_cast<size_t>(b / step)];
    spans.push_back({centre_of(a, b), 0.5 * (b - a) * spacing_m});
  }
  std::reverse(spans.begin(), spans.end());
  return spans;
}

int MeshBuilder::Vertex(V3 p, double u, double v) {
  vertices_.insert(vertices_.end(), {p.x, p.y, p.z});
  texcoords_.insert(texcoords_.end(), {u, v});
  return static_cast<int>(vertices_.size() / 3) - 1;
}

void MeshBuilder::Tri(V3 a, V3 b, V3 c, double ua, double va, double ub, double vb, double uc,
                      double vc) {
  const int i = Vertex(a, ua, va), j = Vertex(b, ub, vb), k = Vertex(c, uc, vc);
  faces_.insert(faces_.end(), {i, j, k});
}

void MeshBuilder::Quad(V3 a, V3 b, V3 c, V3 d, const double uv[8]) {
  const int i = Vertex(a, uv[0], uv[1]), j = Vertex(b, uv[2], uv[3]);
  const int k = Vertex(c, uv[4], uv[5]), l = Vertex(d, uv[6], uv[7]);
  faces_.insert(faces_.end(), {i, j, k, i, k, l});
}

void MeshBuilder::Box(double cx, double cy, double z0, double lx, double ly, double h,
                      double yaw, UvRect wall, UvRect top, double wall_u_per_m,
                      double wall_v_per_m, bool bottom) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  auto P = [&](double a, double b, double z) {
    return V3{cx + c * a - s * b, cy + s * a + c * b, z};
  };
  const double hx = lx / 2, hy = ly / 2, z1 = z0 + h;
  // Footprint corners counter-clockwise seen from above.
  const V3 f[4] = {P(-hx, -hy, 0), P(hx, -hy, 0), P(hx, hy, 0), P(-hx, hy, 0)};
  const double len[4] = {lx, ly, lx, ly};
  for (int i = 0; i < 4; ++i) {
    const V3 a = f[i], b = f[(i + 1) % 4];
    const V3 a0{a.x, a.y, z0}, b0{b.x, b.y, z0}, b1{b.x, b.y, z1}, a1{a.x, a.y, z1};
    double u0 = wall.u0, u1 = wall.u1, v0 = wall.v0, v1 = wall.v1;
    if (wall_u_per_m > 0) {
      u0 = 0;
      u1 = len[i] * wall_u_per_m;
      v0 = 0;
      v1 = h * wall_v_per_m;
    }
    const double uv[8] = {u0, v0, u1, v0, u1, v1, u0, v1};
    Quad(a0, b0, b1, a1, uv);
  }
  const double tuv[8] = {top.u0, top.v0, top.u1, top.v0, top.u1, top.v1, top.u0, top.v1};
  Quad({f[0].x, f[0].y, z1}, {f[1].x, f[1].y, z1}, {f[2].x, f[2].y, z1}, {f[3].x, f[3].y, z1},
       tuv);
  if (bottom) {
    Quad({f[0].x, f[0].y, z0}, {f[3].x, f[3].y, z0}, {f[2].x, f[2].y, z0}, {f[1].x, f[1].y, z0},
         tuv);
  }
}

void MeshBuilder::Prism(double cx, double cy, double z0, double z1, double r0, double r1,
                        int sides, double rot, UvRect uv) {
  const double du = (uv.u1 - uv.u0) / sides;
  for (int i = 0; i < sides; ++i) {
    const double a = rot + 2 * geometry::kPi * i / sides, b = rot + 2 * geometry::kPi * (i + 1) / sides;
    const V3 p0{cx + r0 * std::cos(a), cy + r0 * std::sin(a), z0};
    const V3 p1{cx + r0 * std::cos(b), cy + r0 * std::sin(b), z0};
    const V3 q0{cx + r1 * std::cos(a), cy + r1 * std::sin(a), z1};
    const V3 q1{cx + r1 * std::cos(b), cy + r1 * std::sin(b), z1};
    const double ua = uv.u0 + du * i, ub = ua + du;
    if (r1 > 1e-6) {
      const double q[8] = {ua, uv.v0, ub, uv.v0, ub, uv.v1, ua, uv.v1};
      Quad(p0, p1, q1, q0, q);
      Tri({cx, cy, z1}, q0, q1, (ua + ub) / 2, uv.v1, ua, uv.v1, ub, uv.v1);
    } else {
      Tri(p0, p1, {cx, cy, z1}, ua, uv.v0, ub, uv.v0, (ua + ub) / 2, uv.v1);
    }
    Tri({cx, cy, z0}, p1, p0, (ua + ub) / 2, uv.v0, ub, uv.v0, ua, uv.v0);  // bottom cap
  }
}

void MeshBuilder::Blob(double cx, double cy, double cz, double rx, double ry, double rz,
                       int slices, int stacks, double jitter, std::uint64_t seed, UvRect uv) {
  // Lattice of (stacks + 1) rings; poles shared.
  std::vector<V3> p((stacks + 1) * slices);
  for (int j = 0; j <= stacks; ++j) {
    const double th = geometry::kPi * j / stacks;  // 0 at the top
    for (int i = 0; i < slices; ++i) {
      const double ph = 2 * geometry::kPi * (i + 0.5 * (j % 2)) / slices;
      const int pole_i = (j == 0 || j == stacks) ? 0 : i;
      const double r = 1 + jitter * (2 * Hash01(seed, j, pole_i) - 1);
      p[j * slices + i] = {cx + rx * r * std::sin(th) * std::cos(ph),
                           cy + ry * r * std::sin(th) * std::sin(ph), cz + rz * r * std::cos(th)};
    }
  }
  const double du = (uv.u1 - uv.u0) / slices, dv = (uv.v1 - uv.v0) / stacks;
  for (int j = 0; j < stacks; ++j) {
    for (int i = 0; i < slices; ++i) {
      const int i1 = (i + 1) % slices;
      const V3 a = p[j * slices + i], b = p[j * slices + i1];
      const V3 c = p[(j + 1) * slices + i], d = p[(j + 1) * slices + i1];
      const double u0 = uv.u0 + du * i, u1 = u0 + du, v0 = uv.v1 - dv * j, v1 = v0 - dv;
      // Rings go from the top down: outward order is a, c, d and a, d, b.
      if (j != 0) Tri(a, c, b, u0, v0, u0, v1, u1, v0);
      if (j != stacks - 1) Tri(b, c, d, u1, v0, u0, v1, u1, v1);
      if (j == 0) Tri(a, c, d, u0, v0, u0, v1, u1, v1);
      if (j == stacks - 1) Tri(a, c, b, u0, v0, u0, v1, u1, v0);
    }
  }
}

void MeshBuilder::GableRoof(double cx, double cy, double z0, double lx, double ly, double rise,
                            double overhang, double yaw, UvRect slope, UvRect gable) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  auto P = [&](double a, double b, double z) {
    return V3{cx + c * a - s * b, cy + s * a + c * b, z};
  };
  const double hx = lx / 2 + overhang * 0.5, hy = ly / 2 + overhang, z1 = z0 + rise;
  const double zl = z0 - overhang * rise / (ly / 2);  // eaves continue the slope down
  const V3 e0 = P(-hx, -hy, zl), e1 = P(hx, -hy, zl), e2 = P(hx, hy, zl), e3 = P(-hx, hy, zl);
  const V3 r0 = P(-hx, 0, z1), r1 = P(hx, 0, z1);
  const double q[8] = {slope.u0, slope.v0, slope.u1, slope.v0, slope.u1, slope.v1, slope.u0,
                       slope.v1};
  Quad(e0, e1, r1, r0, q);  // -y slope
  Quad(e2, e3, r0, r1, q);  // +y slope
  const double gm = (gable.u0 + gable.u1) / 2;
  Tri(e1, e2, r1, gable.u0, gable.v0, gable.u1, gable.v0, gm, gable.v1);
  Tri(e3, e0, r0, gable.u0, gable.v0, gable.u1, gable.v0, gm, gable.v1);
  // Underside, so the roof is closed.
  const double b[8] = {gable.u0, gable.v0, gable.u0, gable.v0, gable.u0, gable.v0, gable.u0,
                       gable.v0};
  Quad(e0, e3, e2, e1, b);
}

void MeshBuilder::Wall(double x0, double y0, double x1, double y1, double z0, double h, double t,
                       double u_per_m, UvRect uv) {
  const double dx = x1 - x0, dy = y1 - y0, len = std::hypot(dx, dy);
  if (len < 1e-6) return;
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2, yaw = std::atan2(dy, dx);
  const double co = std::cos(yaw), si = std::sin(yaw);
  auto P = [&](double a, double b, double z) {
    return V3{cx + co * a - si * b, cy + si * a + co * b, z};
  };
  const double hx = len / 2, hy = t / 2, z1 = z0 + h;
  const double U = uv.u0 + len * u_per_m;
  const double side[8] = {uv.u0, uv.v0, U, uv.v0, U, uv.v1, uv.u0, uv.v1};
  Quad(P(-hx, -hy, z0), P(hx, -hy, z0), P(hx, -hy, z1), P(-hx, -hy, z1), side);
  Quad(P(hx, hy, z0), P(-hx, hy, z0), P(-hx, hy, z1), P(hx, hy, z1), side);
  const double end[8] = {uv.u0, uv.v0, uv.u0 + t * u_per_m, uv.v0, uv.u0 + t * u_per_m, uv.v1,
                         uv.u0, uv.v1};
  Quad(P(hx, -hy, z0), P(hx, hy, z0), P(hx, hy, z1), P(hx, -hy, z1), end);
  Quad(P(-hx, hy, z0), P(-hx, -hy, z0), P(-hx, -hy, z1), P(-hx, hy, z1), end);
  const double top[8] = {uv.u0, uv.v1, U, uv.v1, U, uv.v1, uv.u0, uv.v1};
  Quad(P(-hx, -hy, z1), P(hx, -hy, z1), P(hx, hy, z1), P(-hx, hy, z1), top);
}

std::vector<MeshBuilder> MeshBuilder::SplitXY(double x0, double y0, double x1, double y1, int nx,
                                             int ny) const {
  if (nx < 1 || ny < 1 || !(x1 > x0) || !(y1 > y0)) {
    throw std::invalid_argument("MeshBuilder::SplitXY: need nx, ny >= 1 and a non-empty rectangle");
  }
  // Shapes: union-find over vertices joined by faces or by equal positions.
  const size_t nv = vertices_.size() / 3;
  std::vector<size_t> parent(nv);
  for (size_t i = 0; i < nv; ++i) parent[i] = i;
  auto find = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  auto join = [&](size_t a, size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (size_t f = 0; f + 2 < faces_.size(); f += 3) {
    join(static_cast<size_t>(faces_[f]), static_cast<size_t>(faces_[f + 1]));
    join(static_cast<size_t>(faces_[f]), static_cast<size_t>(faces_[f + 2]));
  }
  std::map<std::array<double, 3>, size_t> first_at;
  for (size_t i = 0; i < nv; ++i) {
    const auto [it, fresh] =
        first_at.try_emplace({vertices_[3 * i], vertices_[3 * i + 1], vertices_[3 * i + 2]}, i);
    if (!fresh) join(it->second, i);
  }
  // Each shape's tile from the centre of its xy bounding box.
  std::vector<std::array<double, 4>> box(nv, {1e300, 1e300, -1e300, -1e300});
  for (size_t i = 0; i < nv; ++i) {
    auto& b = box[find(i)];
    b[0] = std::min(b[0], vertices_[3 * i]);
    b[1] = std::min(b[1], vertices_[3 * i + 1]);
    b[2] = std::max(b[2], vertices_[3 * i]);
    b[3] = std::max(b[3], vertices_[3 * i + 1]);
  }
  auto tile_of = [&](size_t root) {
    const auto& b = box[root];
    const double cx = 0.5 * (b[0] + b[2]), cy = 0.5 * (b[1] + b[3]);
    const int ix = std::clamp(static_cast<int>(std::floor((cx - x0) / (x1 - x0) * nx)), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(std::floor((cy - y0) / (y1 - y0) * ny)), 0, ny - 1);
    return static_cast<size_t>(iy * nx + ix);
  };
  std::vector<MeshBuilder> tiles(static_cast<size_t>(nx * ny));
  std::vector<std::vector<int>> remap(tiles.size());
  for (size_t f = 0; f + 2 < faces_.size(); f += 3) {
    const size_t t = tile_of(find(static_cast<size_t>(faces_[f])));
    MeshBuilder& out = tiles[t];
    std::vector<int>& index = remap[t];
    if (index.empty()) index.assign(nv, -1);
    for (int k = 0; k < 3; ++k) {
      const size_t v = static_cast<size_t>(faces_[f + k]);
      if (index[v] < 0) {
        index[v] = static_cast<int>(out.vertices_.size() / 3);
        out.vertices_.insert(out.vertices_.end(), vertices_.begin() + 3 * v, vertices_.begin() + 3 * v + 3);
        out.texcoords_.insert(out.texcoords_.end(), texcoords_.begin() + 2 * v, texcoords_.begin() + 2 * v + 2);
      }
      out.faces_.push_back(index[v]);
    }
  }
  return tiles;
}

std::string MeshBuilder::Asset(const std::string& name) const {
  std::string s = "    <mesh name=\"" + name + "\" vertex=\"";
  s.reserve(vertices_.size() * 8 + faces_.size() * 5 + 64);
  for (size_t i = 0; i < vertices_.size(); ++i) s += (i ? " " : "") + TrimmedFixed4(vertices_[i]);
  s += "\" texcoord=\"";
  for (size_t i = 0; i < texcoords_.size(); ++i) s += (i ? " " : "") + TrimmedFixed4(texcoords_[i]);
  s += "\" face=\"";
  for (size_t i = 0; i < faces_.size(); ++i) s += (i ? " " : "") + std::to_string(faces_[i]);
  s += "\"/>\n";
  return s;
}

}  // namespace ratsim::worlds::outdoor
