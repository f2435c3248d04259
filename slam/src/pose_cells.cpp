#include "ratslam/pose_cells.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "ratslam/angles.h"

namespace ratslam {
namespace {

int Wrap(int i, int n) {
  const int m = i % n;
  return m < 0 ? m + n : m;
}

double WrapReal(double v, double n) {
  double m = std::fmod(v, n);
  if (m < 0) m += n;
  return m >= n ? 0.0 : m;  // fmod of a tiny negative can round up to n
}

// Normalised 1-D Gaussian of odd size. The 3-D kernel of RatSLAM is the product of three of
// these (an isotropic Gaussian on a cube is separable), so a 7^3 kernel costs 3 x 7 taps.
std::vector<double> Gaussian(int size, double sigma) {
  std::vector<double> k(size);
  const int c = size / 2;
  for (int i = 0; i < size; ++i) k[i] = std::exp(-double((i - c) * (i - c)) / (2 * sigma * sigma));
  const double sum = std::accumulate(k.begin(), k.end(), 0.0);
  for (double& v : k) v /= sum;
  return k;
}

// Circular mean of a coordinate on a ring of n cells, weighted by w.
double CircularMean(double sum_sin, double sum_cos, int n) {
  double a = std::atan2(sum_sin, sum_cos);
  if (a < 0) a += 2 * kPi;
  return WrapReal(a * n / (2 * kPi), n);
}

}  // namespace

PoseCellNetwork::PoseCellNetwork(const PoseCellParams& params) : params_(params) {
  if (params_.dim_xy < 3 || params_.dim_th < 3 || params_.excite_dim % 2 == 0 ||
      params_.inhibit_dim % 2 == 0) {
    throw std::invalid_argument("pose cells: dims must be >= 3 and kernel sizes odd");
  }
  const size_t n = static_cast<size_t>(params_.dim_xy) * params_.dim_xy * params_.dim_th;
  cells_.assign(n, 0.0);
  buffer_a_.assign(n, 0.0);
  buffer_b_.assign(n, 0.0);
  buffer_c_.assign(n, 0.0);
  excite_kernel_ = Gaussian(params_.excite_dim, params_.excite_sigma_cells);
  inhibit_kernel_ = Gaussian(params_.inhibit_dim, params_.inhibit_sigma_cells);
  Reset({std::floor(params_.dim_xy / 2.0), std::floor(params_.dim_xy / 2.0),
         std::floor(params_.dim_th / 2.0)});
}

void PoseCellNetwork::Reset(const PoseCellPose& pose) {
  std::fill(cells_.begin(), cells_.end(), 0.0);
  Inject(pose, 1.0);
}

void PoseCellNetwork::Inject(const PoseCellPose& pose, double energy) {
  const int x = Wrap(static_cast<int>(std::lround(pose.x)), params_.dim_xy);
  const int y = Wrap(static_cast<int>(std::lround(pose.y)), params_.dim_xy);
  const int th = Wrap(static_cast<int>(std::lround(pose.th)), params_.dim_th);
  cells_[Index(x, y, th)] += energy;
}

// Activity is a small packet: most rows and theta planes are exactly zero. Every value is >= 0
// and every weight > 0, so a zero row only ever adds +0.0, and x + 0.0 == x: skipping the rows
// and planes known to be zero leaves every bit of the result as the full loops would give it.
// The additions that remain run in the same order as in the plain loops. Wrapped neighbours come
// from index tables instead of a modulo per tap.
void PoseCellNetwork::Convolve(const std::vector<double>& src, const std::vector<double>& kernel,
                               std::vector<double>* dst) {
  const int nx = params_.dim_xy, ny = params_.dim_xy, nt = params_.dim_th;
  const int half = static_cast<int>(kernel.size()) / 2;
  const int taps = static_cast<int>(kernel.size());
  std::vector<double>& tmp = buffer_c_;
  // wrap_xy[i] = Wrap(i - half, n): the cell tap k of output x reads is wrap[x + k].
  std::vector<int>& wrap_xy = wrap_xy_;
  std::vector<int>& wrap_th = wrap_th_;
  wrap_xy.resize(nx + taps - 1);
  wrap_th.resize(nt + taps - 1);
  for (int i = 0; i < nx + taps - 1; ++i) wrap_xy[i] = Wrap(i - half, nx);
  for (int i = 0; i < nt + taps - 1; ++i) wrap_th[i] = Wrap(i - half, nt);
  std::vector<char>& live_x = live_rows_a_;  // rows of the x-pass output that may be nonzero
  std::vector<char>& live_y = live_rows_b_;  // rows of the y-pass output that may be nonzero
  live_x.assign(static_cast<size_t>(nt) * ny, 0);
  live_y.assign(static_cast<size_t>(nt) * ny, 0);
  std::vector<double>& row = row_buffer_;
  row.resize(nx + taps - 1);
  std::vector<int>& row_lo = row_lo_;
  std::vector<int>& row_hi = row_hi_;
  row_lo.resize(static_cast<size_t>(nt) * ny);
  row_hi.resize(static_cast<size_t>(nt) * ny);
  std::vector<int>& plane_lo = plane_lo_;
  std::vector<int>& plane_hi = plane_hi_;
  plane_lo.assign(nt, ny);
  plane_hi.assign(nt, -1);

  // x: rows are contiguous. A row of src that is all zero gives a zero row.
  for (int t = 0; t < nt; ++t) {
    for (int y = 0; y < ny; ++y) {
      const double* in = &src[Index(0, y, t)];
      double* out = &(*dst)[Index(0, y, t)];
      bool any = false;
      for (int x = 0; x < nx; ++x) any |= in[x] != 0;
      if (!any) continue;  // not live: the y pass never reads it
      live_x[t * ny + y] = 1;
      for (int i = 0; i < nx + taps - 1; ++i) row[i] = in[wrap_xy[i]];
      int lo = nx, hi = -1;
      for (int x = 0; x < nx; ++x) {
        double acc = 0;
        for (int k = 0; k < taps; ++k) acc += kernel[k] * row[x + k];
        out[x] = acc;
        if (acc != 0) lo = std::min(lo, x), hi = x;
      }
      row_lo[t * ny + y] = lo;
      row_hi[t * ny + y] = hi;
    }
  }
  // y: whole rows at a time, so the inner loop runs over contiguous x, and only over the span
  // of the input row that may be nonzero (outside it every product is +0.0).
  for (int t = 0; t < nt; ++t) {
    for (int y = 0; y < ny; ++y) {
      double* out = &tmp[Index(0, y, t)];
      for (int k = 0; k < taps; ++k) {
        const int yy = wrap_xy[y + k];
        if (!live_x[t * ny + yy]) continue;
        if (!live_y[t * ny + y]) std::fill(out, out + nx, 0.0);  // rows not live are never read
        live_y[t * ny + y] = 1;
        plane_lo[t] = std::min(plane_lo[t], y);
        plane_hi[t] = y;
        const double* in = &(*dst)[Index(0, yy, t)];
        const double w = kernel[k];
        const int hi = row_hi[t * ny + yy];
        for (int x = row_lo[t * ny + yy]; x <= hi; ++x) out[x] += w * in[x];
      }
    }
  }
  // theta: whole planes at a time.
  const size_t plane = static_cast<size_t>(nx) * ny;
  std::vector<char>& live_plane = live_planes_;
  live_plane.assign(nt, 0);
  for (int t = 0; t < nt; ++t) {
    for (int y = 0; y < ny; ++y) live_plane[t] |= live_y[t * ny + y];
  }
  for (int t = 0; t < nt; ++t) {
    double* out = &(*dst)[t * plane];
    std::fill(out, out + plane, 0.0);
    for (int k = 0; k < taps; ++k) {
      const int tt = wrap_th[t + k];
      if (!live_plane[tt]) continue;
      const double* in = &tmp[tt * plane];
      const double w = kernel[k];
      // Only the live rows of the input plane (the others are zero and were not written).
      for (int y = plane_lo[tt]; y <= plane_hi[tt]; ++y) {
        if (!live_y[tt * ny + y]) continue;
        const size_t begin = static_cast<size_t>(y) * nx;
        for (size_t i = begin; i < begin + nx; ++i) out[i] += w * in[i];
      }
    }
  }
}

void PoseCellNetwork::Step() {
  // Local excitation, then local inhibition of the excited state by a wider Gaussian of itself,
  // then global inhibition; negative activity is clamped to zero.
  Convolve(cells_, excite_kernel_, &buffer_a_);
  Convolve(buffer_a_, inhibit_kernel_, &buffer_b_);
  const double g = params_.global_inhibition;
  for (size_t i = 0; i < cells_.size(); ++i) {
    cells_[i] = std::max(0.0, buffer_a_[i] - buffer_b_[i] - g);
  }
  Normalise();
}

void PoseCellNetwork::Normalise() {
  const double sum = Sum();
  if (sum <= 0 || !std::isfinite(sum)) {
    // The packet died (e.g. a flat state fully inhibited): restart it where it was best.
    const PoseCellPose keep = BestPose();
    Reset(keep);
    return;
  }
  // 0 / sum is +0: blocks of zeros are left as they are.
  for (size_t i = 0; i < cells_.size(); i += 8) {
    const size_t end = std::min(cells_.size(), i + 8);
    bool any = false;
    for (size_t j = i; j < end; ++j) any |= cells_[j] != 0;
    if (!any) continue;
    for (size_t j = i; j < end; ++j) cells_[j] /= sum;
  }
}

double PoseCellNetwork::Sum() const {
  // The same left-to-right sum as std::accumulate(begin, end, 0.0), but blocks of exact zeros
  // are skipped: adding +/-0.0 to a sum that starts at +0.0 never changes it.
  constexpr size_t kBlock = 8;
  const double* v = cells_.data();
  const size_t n = cells_.size();
  double sum = 0.0;
  size_t i = 0;
  for (; i + kBlock <= n; i += kBlock) {
    bool any = false;
    for (size_t j = 0; j < kBlock; ++j) any |= v[i + j] != 0;
    if (!any) continue;
    for (size_t j = 0; j < kBlock; ++j) sum += v[i + j];
  }
  for (; i < n; ++i) sum += v[i];
  return sum;
}

void PoseCellNetwork::PathIntegrate(double translation_m, double rotation_rad) {
  const int nx = params_.dim_xy, nt = params_.dim_th;
  const size_t plane = static_cast<size_t>(nx) * nx;
  // Planes that are all zero stay zero under both shifts (bilinear weights are >= 0 and cell
  // values are never negative or -0.0), so they are filled instead of computed: same bits.
  std::vector<char>& live = live_planes_;
  live.assign(nt, 0);
  for (int t = 0; t < nt; ++t) {
    const double* in = &cells_[t * plane];
    bool any = false;
    for (size_t i = 0; i < plane; ++i) any |= in[i] != 0;
    live[t] = any;
  }
  const double d = translation_m / params_.cell_size_m;
  if (d != 0.0) {
    std::vector<int>& xs0 = wrap_xy_;  // column tables: Wrap(x - ix, nx), Wrap(x - ix - 1, nx)
    std::vector<int>& xs1 = wrap_th_;
    xs0.resize(nx);
    xs1.resize(nx);
    for (int t = 0; t < nt; ++t) {
      double* out = &buffer_a_[t * plane];
      if (!live[t]) {
        std::fill(out, out + plane, 0.0);
        continue;
      }
      const double heading = HeadingRad(t);
      const double sx = d * std::cos(heading), sy = d * std::sin(heading);
      // Activity moves by (sx, sy): out(x, y) = sum over the 4 source cells around
      // (x - sx, y - sy) with bilinear weights.
      const double fx = std::floor(sx), fy = std::floor(sy);
      const double ax = sx - fx, ay = sy - fy;
      const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
      const double w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay,
                   w11 = ax * ay;
      const double* in = &cells_[t * plane];
      for (int x = 0; x < nx; ++x) {
        xs0[x] = Wrap(x - ix, nx);
        xs1[x] = Wrap(x - ix - 1, nx);
      }
      for (int y = 0; y < nx; ++y) {
        const double* r0 = in + Wrap(y - iy, nx) * nx;
        const double* r1 = in + Wrap(y - iy - 1, nx) * nx;
        for (int x = 0; x < nx; ++x) {
          const int x0 = xs0[x], x1 = xs1[x];
          out[y * nx + x] = w00 * r0[x0] + w10 * r0[x1] + w01 * r1[x0] + w11 * r1[x1];
        }
      }
    }
    cells_.swap(buffer_a_);
  }
  const double r = rotation_rad / (2 * kPi) * nt;  // in theta cells
  if (r != 0.0) {
    const double fr = std::floor(r);
    const double a = r - fr;
    const int ir = static_cast<int>(fr);
    for (int t = 0; t < nt; ++t) {
      const int t0 = Wrap(t - ir, nt), t1 = Wrap(t - ir - 1, nt);
      double* out = &buffer_a_[t * plane];
      if (!live[t0] && !live[t1]) {
        std::fill(out, out + plane, 0.0);
        continue;
      }
      const double* in0 = &cells_[t0 * plane];
      const double* in1 = &cells_[t1 * plane];
      for (size_t i = 0; i < plane; ++i) out[i] = (1 - a) * in0[i] + a * in1[i];
    }
    cells_.swap(buffer_a_);
  }
}

PoseCellPose PoseCellNetwork::BestPose() const {
  const int nx = params_.dim_xy, nt = params_.dim_th;
  const size_t peak = static_cast<size_t>(
      std::max_element(cells_.begin(), cells_.end()) - cells_.begin());
  const int px = static_cast<int>(peak % nx);
  const int py = static_cast<int>((peak / nx) % nx);
  const int pt = static_cast<int>(peak / (static_cast<size_t>(nx) * nx));
  const int r = params_.decode_radius_cells;
  double sx = 0, cx = 0, sy = 0, cy = 0, st = 0, ct = 0;
  for (int dt = -r; dt <= r; ++dt) {
    const int t = Wrap(pt + dt, nt);
    for (int dy = -r; dy <= r; ++dy) {
      const int y = Wrap(py + dy, nx);
      for (int dx = -r; dx <= r; ++dx) {
        const int x = Wrap(px + dx, nx);
        const double w = cells_[Index(x, y, t)];
        if (w == 0) continue;
        const double ax = 2 * kPi * x / nx, ay = 2 * kPi * y / nx, at = 2 * kPi * t / nt;
        sx += w * std::sin(ax); cx += w * std::cos(ax);
        sy += w * std::sin(ay); cy += w * std::cos(ay);
        st += w * std::sin(at); ct += w * std::cos(at);
      }
    }
  }
  if (sx == 0 && cx == 0) return {double(px), double(py), double(pt)};
  return {CircularMean(sx, cx, nx), CircularMean(sy, cy, nx), CircularMean(st, ct, nt)};
}

double PoseCellNetwork::Distance(const PoseCellPose& a, const PoseCellPose& b) const {
  auto ring = [](double u, double v, double n) {
    const double d = std::fabs(WrapReal(u, n) - WrapReal(v, n));
    return std::min(d, n - d);
  };
  const double dx = ring(a.x, b.x, params_.dim_xy);
  const double dy = ring(a.y, b.y, params_.dim_xy);
  const double dt = ring(a.th, b.th, params_.dim_th);
  return std::sqrt(dx * dx + dy * dy + dt * dt);
}

double PoseCellNetwork::HeadingRad(double th) const {
  return WrapReal(th, params_.dim_th) * 2 * kPi / params_.dim_th;
}

void PoseCellNetwork::Save(BinaryWriter& w) const {
  w.Tag("PC01");
  w.WriteVector(cells_);
}

void PoseCellNetwork::Load(BinaryReader& r) {
  r.ExpectTag("PC01");
  std::vector<double> cells = r.ReadVector<double>();
  if (cells.size() != cells_.size()) {
    throw std::runtime_error("map state corrupt: pose cell grid size differs from parameters");
  }
  cells_ = std::move(cells);
}

}  // namespace ratslam
