// Routes for the simulated vehicles: a polyline of waypoints with rounded corners (straight legs
// joined by circular arcs, so heading and curvature are exact and arc length is the parameter),
// and a RoutePlan that repeats a closed route lap after lap with seeded, smooth, bounded per-lap
// variation (lateral offset, altitude offset, speed factor, heading jitter) so that no two
// passes over the same place are identical.
#pragma once

#include <cstdint>
#include <vector>

namespace ratsim::sim {

struct Waypoint {
  double x_m = 0;
  double y_m = 0;
  double z_m = 0;  // altitude for aerial routes; ground vehicles ignore it
};

// A point on a path with its local geometry.
struct RouteSample {
  double x_m = 0, y_m = 0, z_m = 0;
  double heading_rad = 0;      // direction of travel in the x-y plane, atan2(dy, dx)
  double curvature_per_m = 0;  // signed, positive = turning left
  double climb = 0;            // dz per metre of horizontal travel
  double s_m = 0;              // arc length along the route
};

struct RouteOptions {
  bool closed = true;
  // Corners are rounded with arcs of this radius, shrunk where a leg is too short to hold
  // both tangent points (so tight polygons still give a valid path).
  double corner_radius_m = 1.0;
};

class Route {
 public:
  // Throws std::invalid_argument for fewer than 2 distinct waypoints (3 if closed).
  Route(std::vector<Waypoint> waypoints, RouteOptions options = {});

  double length_m() const { return length_m_; }
  bool closed() const { return closed_; }
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }

  // Closed routes wrap s into [0, length); open routes clamp it to [0, length].
  RouteSample At(double s_m) const;
  // Arc length of the point on the route nearest to (x, y). With window_m > 0 only the part
  // within window_m of hint_s_m (along the route) is searched, which keeps tracking on the
  // right leg where a route passes close to itself.
  double Project(double x_m, double y_m, double hint_s_m = 0, double window_m = -1) const;
  // Arc lengths where the curvature jumps (leg / arc joins), ascending, starting with 0.
  std::vector<double> CurvatureBreaks() const;

 private:
  struct Segment {
    double s0_m, length_m;
    double x0_m, y0_m, heading0_rad, curvature_per_m;  // curvature 0: straight leg
    double z0_m, z1_m;                                  // altitude linear along the segment
  };
  void AddLine(double x0, double y0, double z0, double x1, double y1, double z1);
  void AddArc(double x0, double y0, double z0, double heading0, double curvature, double length,
              double z1);
  RouteSample Eval(const Segment& seg, double u_m) const;
  double ClosestOnSegment(const Segment& seg, double x, double y) const;  // returns u_m

  std::vector<Waypoint> waypoints_;
  bool closed_;
  std::vector<Segment> segments_;
  double length_m_ = 0;
};

struct RouteVariation {
  // |lateral offset| <= this; offsets change smoothly (C2) between random knots.
  double lateral_offset_max_m = 0;
  // |altitude offset| <= this (aerial routes).
  double altitude_offset_max_m = 0;
  // Speed factor in [1 - spread, 1 + spread].
  double speed_factor_spread = 0;
  // |yaw offset from the path direction| <= this (e.g. a quadrotor's cameras).
  double heading_jitter_max_rad = 0;
  // Spacing of the random knots along the route: the scale over which offsets change. Knots
  // also sit at the curvature jumps of the route, where the offsets' slope is zero: an offset
  // changing there would put a kink into the varied path's tangent. Jumps closer than half this
  // to the previous knot get no knot of their own (a densely sampled curve still varies).
  double correlation_length_m = 20;
  // Laps drawn up front; the pattern repeats after this many (continuously).
  int laps = 64;
};

// A point on the varied path for a given travelled distance.
struct PathTarget {
  RouteSample sample;  // position, heading, curvature of the varied path (s_m is the base s)
  double distance_m = 0;  // lap * length + s on the base route: the plan's parameter
  long lap = 0;
  double lateral_offset_m = 0;
  double altitude_offset_m = 0;
  double speed_factor = 1;
  double heading_jitter_rad = 0;
};

class RoutePlan {
 public:
  // All randomness comes from std::mt19937_64 engines seeded from `seed`.
  RoutePlan(Route route, RouteVariation variation, std::uint64_t seed);

  const Route& route() const { return route_; }
  const RouteVariation& variation() const { return variation_; }
  std::uint64_t seed() const { return seed_; }

  // Closed routes: distance_m runs on over laps (negative: before lap 0). Open routes clamp it
  // to one pass. Lap 0 starts on the base route with zero lateral and altitude offset.
  PathTarget At(double distance_m) const;
  // Plan parameter of the varied-path point nearest (x, y), searched near hint_distance_m.
  double Project(double x_m, double y_m, double hint_distance_m, double window_m) const;

 private:
  struct Knots {
    std::vector<double> values;  // laps * knot_s_m_.size(), in units of the bound
  };
  // Value, first and second derivative (per metre of base arc length) of a knot function.
  void KnotFunction(const Knots& k, double distance_m, double& v, double& dv, double& ddv) const;

  Route route_;
  RouteVariation variation_;
  std::uint64_t seed_;
  std::vector<double> knot_s_m_;  // knot positions within a lap, from 0
  Knots lateral_, altitude_, speed_, heading_;
};

}  // namespace ratsim::sim
