#include "ratsim/geometry/planar_fit.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <random>

namespace ratsim::geometry {

std::array<double, 2> Similarity2::Apply(double x, double y) const {
  const double c = scale * std::cos(angle_rad), s = scale * std::sin(angle_rad);
  return {c * x - s * y + tx, s * x + c * y + ty};
}

Similarity2 FitSimilarity(const std::vector<std::array<double, 2>>& a,
                          const std::vector<std::array<double, 2>>& b) {
  Similarity2 out;
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return out;
  // As complex numbers, b - mean_b = z (a - mean_a) with z = s e^{i angle}: least squares gives
  // z = sum conj(a') b' / sum |a'|^2.
  std::complex<double> ma, mb;
  for (size_t i = 0; i < n; ++i) {
    ma += std::complex<double>(a[i][0], a[i][1]);
    mb += std::complex<double>(b[i][0], b[i][1]);
  }
  ma /= double(n);
  mb /= double(n);
  std::complex<double> num;
  double den = 0;
  for (size_t i = 0; i < n; ++i) {
    const std::complex<double> pa = std::complex<double>(a[i][0], a[i][1]) - ma;
    const std::complex<double> pb = std::complex<double>(b[i][0], b[i][1]) - mb;
    num += std::conj(pa) * pb;
    den += std::norm(pa);
  }
  if (den < 1e-12 || std::abs(num) < 1e-12) return out;
  const std::complex<double> z = num / den;
  out.scale = std::abs(z);
  out.angle_rad = std::arg(z);
  const std::complex<double> t = mb - z * ma;
  out.tx = t.real();
  out.ty = t.imag();
  return out;
}

namespace {

using P = std::array<double, 2>;

bool Inside(const Circle& c, const P& p) {
  const double d = std::hypot(p[0] - c.cx, p[1] - c.cy);
  return d <= c.r + 1e-9 * std::max(1.0, c.r);
}

Circle FromTwo(const P& a, const P& b) {
  return {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * std::hypot(a[0] - b[0], a[1] - b[1])};
}

// Circle through three points; for (near-)collinear points the circle on the farthest pair,
// which then contains the third.
Circle FromThree(const P& a, const P& b, const P& c) {
  const double bx = b[0] - a[0], by = b[1] - a[1], cx = c[0] - a[0], cy = c[1] - a[1];
  const double d = 2 * (bx * cy - by * cx);
  const double scale = std::max({bx * bx + by * by, cx * cx + cy * cy, 1e-300});
  if (std::abs(d) <= 1e-12 * scale) {
    Circle best = FromTwo(a, b);
    for (const Circle& k : {FromTwo(a, c), FromTwo(b, c)}) {
      if (k.r > best.r) best = k;
    }
    return best;
  }
  const double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
  const double ux = (cy * b2 - by * c2) / d, uy = (bx * c2 - cx * b2) / d;
  return {a[0] + ux, a[1] + uy, std::hypot(ux, uy)};
}

}  // namespace

Circle MinBoundingCircle(std::vector<std::array<double, 2>> pts) {
  if (pts.empty()) return {};
  // Fixed seed: the same input always gives bit-identical output.
  std::mt19937_64 rng(0x5eed);
  std::shuffle(pts.begin(), pts.end(), rng);
  Circle c{pts[0][0], pts[0][1], 0};
  for (size_t i = 1; i < pts.size(); ++i) {
    if (Inside(c, pts[i])) continue;
    c = {pts[i][0], pts[i][1], 0};
    for (size_t j = 0; j < i; ++j) {
      if (Inside(c, pts[j])) continue;
      c = FromTwo(pts[i], pts[j]);
      for (size_t k = 0; k < j; ++k) {
        if (!Inside(c, pts[k])) c = FromThree(pts[i], pts[j], pts[k]);
      }
    }
  }
  return c;
}

}  // namespace ratsim::geometry
