#include "ratsim/sim/range_sensors.h"

#include <cmath>

namespace ratsim::sim {
namespace {

constexpr double kDegToRad = mjPI / 180.0;

// World vector of a mount-frame vector (xmat row-major, columns = mount axes).
std::array<double, 3> Rotate(const std::array<double, 9>& r, const std::array<double, 3>& v) {
  return {r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
          r[6] * v[0] + r[7] * v[1] + r[8] * v[2]};
}

void CheckRanges(double min_range_m, double max_range_m, const char* sensor) {
  if (!std::isfinite(min_range_m) || !std::isfinite(max_range_m) || min_range_m < 0 ||
      !(max_range_m > min_range_m)) {
    throw SimError(std::string(sensor) + ": need 0 <= min_range_m < max_range_m, got " +
                   std::to_string(min_range_m) + ", " + std::to_string(max_range_m));
  }
}

// The mount's own body is excluded too (a sensor sits inside its housing); never the world body,
// whose geoms are the walls.
int ExcludedBody(const World& world, const SensorMount& mount) {
  const mjModel* m = world.model();
  const int body = mount.kind == SensorMount::Kind::kSite ? m->site_bodyid[mount.id] : mount.id;
  return body > 0 ? body : -1;
}

void CheckMount(const World& world, const SensorMount& mount) {
  const mjModel* m = world.model();
  const int n = mount.kind == SensorMount::Kind::kSite ? m->nsite : m->nbody;
  if (mount.id < 0 || mount.id >= n) {
    throw SimError(world.source() + ": sensor mount id " + std::to_string(mount.id) +
                   " out of range");
  }
}

// Classifies one distance (-1 = no hit) against the sensor's range limits.
void Classify(double dist_m, double min_range_m, double max_range_m, double* range_m,
              RangeStatus* status) {
  if (dist_m < 0 || dist_m > max_range_m) {
    *range_m = max_range_m;
    *status = RangeStatus::kNoReturn;
  } else if (dist_m < min_range_m) {
    *range_m = min_range_m;
    *status = RangeStatus::kTooClose;
  } else {
    *range_m = dist_m;
    *status = RangeStatus::kHit;
  }
}

}  // namespace

GeomGroups DefaultHitGroups() {
  GeomGroups g;
  g.fill(true);
  g[kVehicleGeomGroup] = false;
  return g;
}

SensorMount SensorMount::Site(const World& world, const std::string& name) {
  return {Kind::kSite, world.SiteId(name)};
}

SensorMount SensorMount::Body(const World& world, const std::string& name) {
  return {Kind::kBody, world.BodyId(name)};
}

MountPose PoseOf(const World& world, const SensorMount& mount) {
  CheckMount(world, mount);
  const mjData* d = world.data();
  const bool site = mount.kind == SensorMount::Kind::kSite;
  const mjtNum* p = (site ? d->site_xpos : d->xpos) + 3 * mount.id;
  const mjtNum* r = (site ? d->site_xmat : d->xmat) + 9 * mount.id;
  MountPose pose;
  for (size_t i = 0; i < 3; ++i) pose.pos_m[i] = p[i];
  for (size_t i = 0; i < 9; ++i) pose.xmat[i] = r[i];
  return pose;
}

double CastRay(const World& world, const std::array<double, 3>& from_m,
               const std::array<double, 3>& unit_dir, const GeomGroups& hit_groups,
               int exclude_body, int* geom_id) {
  mjtByte groups[mjNGROUP];
  for (int g = 0; g < mjNGROUP; ++g) groups[g] = hit_groups[static_cast<size_t>(g)] ? 1 : 0;
  int hit = -1;
  const double dist = mj_ray(world.model(), world.data(), from_m.data(), unit_dir.data(), groups,
                             /*flg_static=*/1, exclude_body, &hit);
  if (geom_id) *geom_id = hit;
  return dist;
}

// ---------------------------------------------------------------------------------------------
// Laser

Laser::Laser(const World& world, const SensorMount& mount, const LaserConfig& config)
    : mount_(mount), config_(config) {
  CheckMount(world, mount);
  if (!(config.fov_deg > 0 && config.fov_deg <= 360)) {
    throw SimError("laser: fov_deg must be in (0, 360], got " + std::to_string(config.fov_deg));
  }
  if (config.beams < 1) throw SimError("laser: beams must be >= 1");
  CheckRanges(config.min_range_m, config.max_range_m, "laser");
  exclude_body_ = ExcludedBody(world, mount);
  cos_sin_.resize(static_cast<size_t>(config.beams));
  for (int i = 0; i < config.beams; ++i) {
    const double a = BeamAngle_rad(i);
    cos_sin_[static_cast<size_t>(i)] = {std::cos(a), std::sin(a)};
  }
}

double Laser::BeamAngle_rad(int beam) const {
  if (config_.beams == 1) return 0;
  const double fov = config_.fov_deg * kDegToRad;
  // A full circle must not repeat its first beam at the end.
  const double step = config_.fov_deg >= 360 ? fov / config_.beams : fov / (config_.beams - 1);
  return -0.5 * fov + beam * step;
}

LaserScan Laser::Scan(const World& world) const {
  LaserScan out;
  Scan(world, &out);
  return out;
}

void Laser::Scan(const World& world, LaserScan* out) const {
  const MountPose pose = PoseOf(world, mount_);
  out->time_s = world.time_s();
  out->angle_min_rad = BeamAngle_rad(0);
  out->angle_increment_rad = config_.beams > 1 ? BeamAngle_rad(1) - BeamAngle_rad(0) : 0;
  out->ranges_m.resize(cos_sin_.size());
  out->status.resize(cos_sin_.size());
  for (size_t i = 0; i < cos_sin_.size(); ++i) {
    const auto dir = Rotate(pose.xmat, {cos_sin_[i][0], cos_sin_[i][1], 0});
    const double dist = CastRay(world, pose.pos_m, dir, config_.hit_groups, exclude_body_);
    Classify(dist, config_.min_range_m, config_.max_range_m, &out->ranges_m[i], &out->status[i]);
  }
}

// ---------------------------------------------------------------------------------------------
// Sonar

std::vector<SonarTransducer> Pioneer3dxFrontSonars() {
  // ARIA p3dx.p SonarUnit lines (mm, deg), here from right (-90) to left (+90).
  return {{0.069, -0.136, 0, -90}, {0.114, -0.119, 0, -50}, {0.148, -0.078, 0, -30},
          {0.166, -0.027, 0, -10}, {0.166, 0.027, 0, 10},   {0.148, 0.078, 0, 30},
          {0.114, 0.119, 0, 50},   {0.069, 0.136, 0, 90}};
}

Sonar::Sonar(const World& world, const SensorMount& mount, const SonarConfig& config)
    : mount_(mount), config_(config) {
  CheckMount(world, mount);
  if (config.transducers.empty()) throw SimError("sonar: no transducers");
  if (!(config.cone_half_angle_deg >= 0 && config.cone_half_angle_deg < 90) ||
      !(config.cone_vertical_half_angle_deg >= 0 && config.cone_vertical_half_angle_deg < 90)) {
    throw SimError("sonar: cone half-angles must be in [0, 90) deg");
  }
  if (config.rays_horizontal < 1 || config.rays_vertical < 1) {
    throw SimError("sonar: rays_horizontal and rays_vertical must be >= 1");
  }
  CheckRanges(config.min_range_m, config.max_range_m, "sonar");
  exclude_body_ = ExcludedBody(world, mount);
  for (const SonarTransducer& t : config.transducers) {
    if (!std::isfinite(t.x_m) || !std::isfinite(t.y_m) || !std::isfinite(t.z_m) ||
        !std::isfinite(t.yaw_deg)) {
      throw SimError("sonar: non-finite transducer pose");
    }
    origins_.push_back({t.x_m, t.y_m, t.z_m});
  }
  // Grid over [-h, h] x [-v, v] in (yaw, pitch), kept inside the cone's ellipse.
  const int nh = config.rays_horizontal, nv = config.rays_vertical;
  for (int j = 0; j < nv; ++j) {
    const double fv = nv == 1 ? 0 : -1 + 2.0 * j / (nv - 1);
    for (int i = 0; i < nh; ++i) {
      const double fh = nh == 1 ? 0 : -1 + 2.0 * i / (nh - 1);
      if (fh * fh + fv * fv > 1 + 1e-12) continue;
      const double yaw = fh * config.cone_half_angle_deg * kDegToRad;
      const double pitch = fv * config.cone_vertical_half_angle_deg * kDegToRad;
      cone_dirs_.push_back({std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                            std::sin(pitch)});
    }
  }
}

SonarReading Sonar::Read(const World& world) const {
  SonarReading out;
  Read(world, &out);
  return out;
}

void Sonar::Read(const World& world, SonarReading* out) const {
  const MountPose pose = PoseOf(world, mount_);
  const size_t n = config_.transducers.size();
  out->time_s = world.time_s();
  out->ranges_m.resize(n);
  out->status.resize(n);
  for (size_t t = 0; t < n; ++t) {
    const auto o = Rotate(pose.xmat, origins_[t]);
    const std::array<double, 3> from = {pose.pos_m[0] + o[0], pose.pos_m[1] + o[1],
                                        pose.pos_m[2] + o[2]};
    const double yaw = config_.transducers[t].yaw_deg * kDegToRad;
    const double c = std::cos(yaw), s = std::sin(yaw);
    double nearest = -1;
    for (const auto& d : cone_dirs_) {
      // Cone about +x turned by the transducer's yaw, then into the world.
      const auto dir = Rotate(pose.xmat, {c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]});
      const double dist = CastRay(world, from, dir, config_.hit_groups, exclude_body_);
      if (dist >= 0 && (nearest < 0 || dist < nearest)) nearest = dist;
    }
    Classify(nearest, config_.min_range_m, config_.max_range_m, &out->ranges_m[t],
             &out->status[t]);
  }
}

}  // namespace ratsim::sim
