#include "ratsim/sim/route.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "ratsim/geometry/angles.h"
#include "ratsim/sim/seeded_random.h"

namespace ratsim::sim {
namespace {

using geometry::kPi;

// Quintic smootherstep: C2, monotone, so values between two knots stay between them.
void Smoother(double t, double& s, double& ds, double& dds) {
  s = t * t * t * (10 + t * (-15 + 6 * t));
  ds = 30 * t * t * (1 - t) * (1 - t);
  dds = 60 * t * (1 - t) * (1 - 2 * t);
}

}  // namespace

Route::Route(std::vector<Waypoint> waypoints, RouteOptions options) : closed_(options.closed) {
  // Drop repeated points (and a closing duplicate of the first): they have no direction.
  for (const Waypoint& w : waypoints) {
    if (!waypoints_.empty() && std::hypot(w.x_m - waypoints_.back().x_m,
                                          w.y_m - waypoints_.back().y_m) < 1e-9) {
      continue;
    }
    waypoints_.push_back(w);
  }
  if (closed_ && waypoints_.size() > 1 &&
      std::hypot(waypoints_.front().x_m - waypoints_.back().x_m,
                 waypoints_.front().y_m - waypoints_.back().y_m) < 1e-9) {
    waypoints_.pop_back();
  }
  const size_t n = waypoints_.size();
  if (n < (closed_ ? 3u : 2u)) {
    throw std::invalid_argument("Route: need at least " + std::to_string(closed_ ? 3 : 2) +
                                " distinct waypoints");
  }
  if (!(options.corner_radius_m >= 0)) throw std::invalid_argument("Route: corner radius < 0");

  const size_t legs = closed_ ? n : n - 1;
  auto next = [&](size_t i) { return (i + 1) % n; };
  std::vector<double> leg_len(legs), leg_dx(legs), leg_dy(legs);
  for (size_t i = 0; i < legs; ++i) {
    const Waypoint &a = waypoints_[i], &b = waypoints_[next(i)];
    leg_len[i] = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    leg_dx[i] = (b.x_m - a.x_m) / leg_len[i];
    leg_dy[i] = (b.y_m - a.y_m) / leg_len[i];
  }
  // Per vertex: tangent distance, signed turn and arc radius.
  std::vector<double> tangent(n, 0.0), turn(n, 0.0), radius(n, 0.0);
  for (size_t v = 0; v < n; ++v) {
    if (!closed_ && (v == 0 || v == n - 1)) continue;
    const size_t in = (v + legs - 1) % legs, out = v % legs;
    const double cross = leg_dx[in] * leg_dy[out] - leg_dy[in] * leg_dx[out];
    const double dot = leg_dx[in] * leg_dx[out] + leg_dy[in] * leg_dy[out];
    const double a = std::atan2(cross, dot);
    if (std::fabs(a) < 1e-9 || options.corner_radius_m == 0) continue;
    const double half_tan = std::tan(std::fabs(a) / 2);
    double t = options.corner_radius_m * half_tan;
    t = std::min({t, 0.5 * leg_len[in], 0.5 * leg_len[out]});
    tangent[v] = t;
    turn[v] = a;
    radius[v] = t / half_tan;
  }
  auto z_along = [&](size_t leg, double u) {
    const Waypoint &a = waypoints_[leg], &b = waypoints_[next(leg)];
    return a.z_m + (b.z_m - a.z_m) * (u / leg_len[leg]);
  };
  for (size_t i = 0; i < legs; ++i) {
    const Waypoint& a = waypoints_[i];
    const double u0 = tangent[i], u1 = leg_len[i] - tangent[next(i)];
    const double x0 = a.x_m + leg_dx[i] * u0, y0 = a.y_m + leg_dy[i] * u0;
    const double x1 = a.x_m + leg_dx[i] * u1, y1 = a.y_m + leg_dy[i] * u1;
    AddLine(x0, y0, z_along(i, u0), x1, y1, z_along(i, u1));
    const size_t v = next(i);
    if (turn[v] != 0 && (closed_ || v != n - 1)) {
      const size_t out = v % legs;
      AddArc(x1, y1, z_along(i, u1), std::atan2(leg_dy[i], leg_dx[i]),
             (turn[v] > 0 ? 1 : -1) / radius[v], radius[v] * std::fabs(turn[v]),
             z_along(out, tangent[v]));
    }
  }
}

void Route::AddLine(double x0, double y0, double z0, double x1, double y1, double z1) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  if (len < 1e-12) return;
  segments_.push_back({length_m_, len, x0, y0, std::atan2(y1 - y0, x1 - x0), 0.0, z0, z1});
  length_m_ += len;
}

void Route::AddArc(double x0, double y0, double z0, double heading0, double curvature,
                   double length, double z1) {
  if (length < 1e-12) return;
  segments_.push_back({length_m_, length, x0, y0, heading0, curvature, z0, z1});
  length_m_ += length;
}

RouteSample Route::Eval(const Segment& seg, double u) const {
  RouteSample r;
  const double k = seg.curvature_per_m;
  if (k == 0) {
    r.x_m = seg.x0_m + u * std::cos(seg.heading0_rad);
    r.y_m = seg.y0_m + u * std::sin(seg.heading0_rad);
    r.heading_rad = seg.heading0_rad;
  } else {
    const double h = seg.heading0_rad + k * u;
    r.x_m = seg.x0_m + (std::sin(h) - std::sin(seg.heading0_rad)) / k;
    r.y_m = seg.y0_m - (std::cos(h) - std::cos(seg.heading0_rad)) / k;
    r.heading_rad = geometry::WrapAngle(h);
  }
  r.curvature_per_m = k;
  r.climb = (seg.z1_m - seg.z0_m) / seg.length_m;
  r.z_m = seg.z0_m + r.climb * u;
  r.s_m = seg.s0_m + u;
  return r;
}

RouteSample Route::At(double s) const {
  if (closed_) {
    s = std::fmod(s, length_m_);
    if (s < 0) s += length_m_;
  } else {
    s = std::clamp(s, 0.0, length_m_);
  }
  auto it = std::upper_bound(segments_.begin(), segments_.end(), s,
                             [](double v, const Segment& g) { return v < g.s0_m; });
  const Segment& seg = *(it == segments_.begin() ? it : it - 1);
  return Eval(seg, std::clamp(s - seg.s0_m, 0.0, seg.length_m));
}

double Route::ClosestOnSegment(const Segment& seg, double x, double y) const {
  const double k = seg.curvature_per_m;
  if (k == 0) {
    return (x - seg.x0_m) * std::cos(seg.heading0_rad) + (y - seg.y0_m) * std::sin(seg.heading0_rad);
  }
  // Angle of the point seen from the arc's centre, mapped to arc length; the unwrapping is
  // centred on the arc's middle so the nearer end wins when the point is outside the arc.
  const double cx = seg.x0_m - std::sin(seg.heading0_rad) / k;
  const double cy = seg.y0_m + std::cos(seg.heading0_rad) / k;
  const double sg = k > 0 ? 1.0 : -1.0;
  const double wx = x - cx, wy = y - cy;
  if (std::hypot(wx, wy) < 1e-12) return 0.5 * seg.length_m;
  const double phi = std::atan2(sg * wx, -sg * wy);
  const double mid = k * seg.length_m / 2;
  const double delta = mid + geometry::WrapAngle(phi - seg.heading0_rad - mid);
  return delta / k;
}

double Route::Project(double x, double y, double hint_s, double window) const {
  double best_d2 = std::numeric_limits<double>::infinity(), best_s = 0;
  for (const Segment& seg : segments_) {
    // Parts of the segment inside the window (up to three shifted copies on a closed route).
    for (int shift = -1; shift <= 1; ++shift) {
      double lo = 0, hi = seg.length_m;
      if (window > 0) {
        const double c = hint_s + shift * (closed_ ? length_m_ : 0.0) - seg.s0_m;
        lo = std::max(lo, c - window);
        hi = std::min(hi, c + window);
        if (lo > hi) continue;
      } else if (shift != 0) {
        continue;
      }
      const double u_free = ClosestOnSegment(seg, x, y);
      for (double u : {std::clamp(u_free, lo, hi), lo, hi}) {
        const RouteSample p = Eval(seg, u);
        const double d2 = (p.x_m - x) * (p.x_m - x) + (p.y_m - y) * (p.y_m - y);
        if (d2 < best_d2) {
          best_d2 = d2;
          best_s = seg.s0_m + u;
        }
      }
      if (!closed_) break;
    }
  }
  if (closed_ && best_s >= length_m_) best_s -= length_m_;
  return best_s;
}

std::vector<double> Route::CurvatureBreaks() const {
  std::vector<double> out{0.0};
  for (size_t i = 1; i < segments_.size(); ++i) {
    if (segments_[i].curvature_per_m != segments_[i - 1].curvature_per_m) {
      out.push_back(segments_[i].s0_m);
    }
  }
  return out;
}

RoutePlan::RoutePlan(Route route, RouteVariation variation, std::uint64_t seed)
    : route_(std::move(route)), variation_(variation), seed_(seed) {
  if (!(variation_.correlation_length_m > 0)) {
    throw std::invalid_argument("RoutePlan: correlation length must be > 0");
  }
  if (variation_.lateral_offset_max_m < 0 || variation_.altitude_offset_max_m < 0 ||
      variation_.speed_factor_spread < 0 || variation_.speed_factor_spread >= 1 ||
      variation_.heading_jitter_max_rad < 0) {
    throw std::invalid_argument("RoutePlan: variation bounds must be >= 0 (speed spread < 1)");
  }
  variation_.laps = std::max(1, variation_.laps);
  const double corr = variation_.correlation_length_m, len = route_.length_m();
  // Knots sit at the curvature breaks (where an offset changing would kink the varied path's
  // tangent), but a break closer than half the correlation length to the previous knot is
  // skipped: a densely sampled curve (many short arcs) must still vary, and the kink an offset
  // slope makes at a small curvature jump is negligible.
  std::vector<double> breaks;
  for (double b : route_.CurvatureBreaks()) {
    if (breaks.empty() || b - breaks.back() >= 0.5 * corr) breaks.push_back(b);
  }
  if (breaks.size() > 1 && len - breaks.back() < 0.5 * corr) breaks.pop_back();
  breaks.push_back(len);
  for (size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double span = breaks[i + 1] - breaks[i];
    const int pieces = std::max(1, static_cast<int>(std::lround(span / corr)));
    for (int k = 0; k < pieces; ++k) knot_s_m_.push_back(breaks[i] + span * k / pieces);
  }
  const size_t per_lap = knot_s_m_.size();
  const size_t count = static_cast<size_t>(variation_.laps) * per_lap;
  auto draw = [&](Knots& k, std::uint64_t stream, bool start_at_zero) {
    std::mt19937_64 rng(MixSeed(seed, stream));
    k.values.resize(count);
    for (size_t i = 0; i < count; ++i) {
      double v = UniformIn(rng, -1.0, 1.0);
      if (i == 0 && start_at_zero) v = 0;  // lap 0 begins on the base route
      k.values[i] = v;
    }
  };
  draw(lateral_, 1, true);
  draw(altitude_, 2, true);
  draw(speed_, 3, false);
  draw(heading_, 4, true);
}

void RoutePlan::KnotFunction(const Knots& k, double distance, double& v, double& dv,
                             double& ddv) const {
  const double len = route_.length_m();
  const double lap = std::floor(distance / len);
  const double s = distance - lap * len;
  const long per_lap = static_cast<long>(knot_s_m_.size());
  const long j = static_cast<long>(
      std::upper_bound(knot_s_m_.begin(), knot_s_m_.end(), s) - knot_s_m_.begin()) - 1;
  const double s0 = knot_s_m_[std::max(0L, j)];
  const double s1 = j + 1 < per_lap ? knot_s_m_[j + 1] : len;
  const long count = static_cast<long>(k.values.size());
  long i = (static_cast<long>(lap) * per_lap + std::max(0L, j)) % count;
  if (i < 0) i += count;
  const double a = k.values[i], b = k.values[(i + 1) % count];
  const double h = s1 - s0;
  const double t = std::clamp((s - s0) / h, 0.0, 1.0);
  double sm, ds, dds;
  Smoother(t, sm, ds, dds);
  v = a + (b - a) * sm;
  dv = (b - a) * ds / h;
  ddv = (b - a) * dds / (h * h);
}

PathTarget RoutePlan::At(double distance) const {
  const double len = route_.length_m();
  PathTarget out;
  if (route_.closed()) {
    out.lap = static_cast<long>(std::floor(distance / len));
  } else {
    distance = std::clamp(distance, 0.0, len);
  }
  out.distance_m = distance;
  const RouteSample base = route_.At(distance - out.lap * len);

  double d, dd, ddd, a, da, dda, sp, dsp, ddsp, hj, dhj, ddhj;
  KnotFunction(lateral_, distance, d, dd, ddd);
  KnotFunction(altitude_, distance, a, da, dda);
  KnotFunction(speed_, distance, sp, dsp, ddsp);
  KnotFunction(heading_, distance, hj, dhj, ddhj);
  const double lat = variation_.lateral_offset_max_m;
  d *= lat, dd *= lat, ddd *= lat;
  a *= variation_.altitude_offset_max_m, da *= variation_.altitude_offset_max_m;

  // Offset path p = c + d n: p' = t (1 - k d) + d' n, so its heading turns by atan2(d', 1 - k d)
  // and its curvature is (k + that angle's derivative) / |p'| (k constant within a segment).
  const double k = base.curvature_per_m;
  const double g = 1 - k * d;
  const double speed2 = g * g + dd * dd;
  const double rate = std::sqrt(speed2);
  const double alpha_dot = (g * ddd + k * dd * dd) / speed2;
  RouteSample& p = out.sample;
  p.x_m = base.x_m - d * std::sin(base.heading_rad);
  p.y_m = base.y_m + d * std::cos(base.heading_rad);
  p.z_m = base.z_m + a;
  p.heading_rad = geometry::WrapAngle(base.heading_rad + std::atan2(dd, g));
  p.curvature_per_m = (k + alpha_dot) / rate;
  p.climb = (base.climb + da) / rate;
  p.s_m = base.s_m;
  out.lateral_offset_m = d;
  out.altitude_offset_m = a;
  out.speed_factor = 1 + variation_.speed_factor_spread * sp;
  out.heading_jitter_rad = variation_.heading_jitter_max_rad * hj;
  return out;
}

double RoutePlan::Project(double x, double y, double hint, double window) const {
  const double len = route_.length_m();
  double dist;
  if (route_.closed()) {
    const double lap0 = std::floor(hint / len) * len;
    const double s_hint = hint - lap0;
    const double s = route_.Project(x, y, s_hint, window);
    double delta = std::fmod(s - s_hint, len);
    if (delta > len / 2) delta -= len;
    if (delta < -len / 2) delta += len;
    dist = hint + delta;
  } else {
    dist = route_.Project(x, y, hint, window);
  }
  // The base projection is exact for the base route; a few Newton steps move it onto the
  // varied path (offsets are small and smooth, so this converges in 2-3 steps).
  for (int i = 0; i < 3; ++i) {
    const PathTarget t = At(dist);
    const double e = (x - t.sample.x_m) * std::cos(t.sample.heading_rad) +
                     (y - t.sample.y_m) * std::sin(t.sample.heading_rad);
    dist += e;
    if (!route_.closed()) dist = std::clamp(dist, 0.0, len);
  }
  return dist;
}

}  // namespace ratsim::sim
