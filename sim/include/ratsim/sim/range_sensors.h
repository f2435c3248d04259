// Ideal ray-cast range sensors: a planar Laser and a cone-sampling Sonar ring. No noise here (noise
// models are a separate layer); a beam without a return reports max range and kNoReturn.
//
// Rays use mj_ray (MuJoCo 2.2.2 has no mj_multiRay), which tests every geom (no acceleration
// structure), skips geoms with alpha 0, and reads the geom poses of the last mj_forward/mj_step.
// The robot's own geoms are excluded by geom group: bodyexclude excludes one body only, not its
// children. Convention shared with the vehicles: a vehicle's own geoms are in kVehicleGeomGroup,
// which the default hit_groups leave out (and the default RenderOptions do not draw).
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ratsim/sim/vehicles.h"  // kVehicleGeomGroup
#include "ratsim/sim/world.h"

namespace ratsim::sim {

using GeomGroups = std::array<bool, mjNGROUP>;
// Every group except kVehicleGeomGroup.
GeomGroups DefaultHitGroups();

// The frame a sensor is fixed to: a site or a body of the model.
struct SensorMount {
  enum class Kind { kSite, kBody };
  Kind kind = Kind::kSite;
  int id = -1;
  static SensorMount Site(const World& world, const std::string& name);
  static SensorMount Body(const World& world, const std::string& name);
};

// Pose of a mount in the world's current state: position and row-major rotation (columns are the
// mount's axes in world coordinates).
struct MountPose {
  std::array<double, 3> pos_m;
  std::array<double, 9> xmat;
};
MountPose PoseOf(const World& world, const SensorMount& mount);

enum class RangeStatus : std::uint8_t {
  kHit = 0,       // range_m is the distance to the nearest surface
  kNoReturn = 1,  // nothing within max range: range_m = max_range_m
  kTooClose = 2,  // a surface nearer than min range: range_m = min_range_m
};

// One ray from a point along a unit direction; only geoms in `hit_groups` (static ones too) can be
// hit, none of `exclude_body`'s own. Returns the distance, or -1 if no hit.
// `geom_id` (optional) receives the geom hit or -1.
double CastRay(const World& world, const std::array<double, 3>& from_m,
               const std::array<double, 3>& unit_dir, const GeomGroups& hit_groups,
               int exclude_body = -1, int* geom_id = nullptr);

struct LaserConfig {
  double fov_deg = 180;   // SICK LMS200-like
  int beams = 181;        // 1 deg spacing over 180 deg
  double min_range_m = 0.02;
  double max_range_m = 8.0;  // the LMS200's 8 m mode; 30 m for its long-range mode
  GeomGroups hit_groups = DefaultHitGroups();
};

struct LaserScan {
  double time_s = 0;
  double angle_min_rad = 0;        // first beam, in the mount's x-y plane from +x toward +y
  double angle_increment_rad = 0;  // between consecutive beams
  std::vector<double> ranges_m;
  std::vector<RangeStatus> status;
};

// A planar scanner: beams in the mount frame's x-y plane, from -fov/2 to +fov/2 about +x
// (counter-clockwise seen from +z), as a ROS LaserScan.
class Laser {
 public:
  // Throws SimError for an invalid config or mount.
  Laser(const World& world, const SensorMount& mount, const LaserConfig& config = {});
  LaserScan Scan(const World& world) const;
  // Same, reusing `out`'s storage.
  void Scan(const World& world, LaserScan* out) const;
  const LaserConfig& config() const { return config_; }
  // Beam i's angle in the mount frame (radians).
  double BeamAngle_rad(int beam) const;

 private:
  SensorMount mount_;
  LaserConfig config_;
  int exclude_body_ = -1;
  std::vector<std::array<double, 2>> cos_sin_;  // per beam, in the mount's x-y plane
};

// One transducer of a sonar ring, in the mount frame: position and heading about +z.
struct SonarTransducer {
  double x_m = 0, y_m = 0, z_m = 0;
  double yaw_deg = 0;
};

// The 8 front sonars of a Pioneer 3-DX (ARIA's p3dx parameters), ordered right to left, relative
// to the robot centre.
std::vector<SonarTransducer> Pioneer3dxFrontSonars();

struct SonarConfig {
  std::vector<SonarTransducer> transducers = Pioneer3dxFrontSonars();
  double cone_half_angle_deg = 12.5;  // horizontal half-width of the beam
  // Vertical half-width. Default 0 (a horizontal fan): a 3-D cone on a robot sees the floor at
  // h / tan(angle) (0.9 m for a transducer 0.2 m up) where a real sonar hears nothing because the
  // floor reflects the sound away. Use > 0 with rays_vertical > 1 when obstacles above or below
  // the transducer matter and floors are out of hit_groups.
  double cone_vertical_half_angle_deg = 0;
  // Rays sample a grid over the cone (kept inside its ellipse); odd counts include the axis and
  // the edges. 9 horizontal rays: one every 3.125 deg.
  int rays_horizontal = 9;
  int rays_vertical = 1;
  double min_range_m = 0;
  double max_range_m = 5.0;
  GeomGroups hit_groups = DefaultHitGroups();
};

struct SonarReading {
  double time_s = 0;
  std::vector<double> ranges_m;  // per transducer: the nearest return within its cone
  std::vector<RangeStatus> status;
};

class Sonar {
 public:
  Sonar(const World& world, const SensorMount& mount, const SonarConfig& config = {});
  SonarReading Read(const World& world) const;
  void Read(const World& world, SonarReading* out) const;
  const SonarConfig& config() const { return config_; }
  int rays_per_transducer() const { return static_cast<int>(cone_dirs_.size()); }

 private:
  SensorMount mount_;
  SonarConfig config_;
  int exclude_body_ = -1;
  // Per transducer: origin and cone ray directions in the mount frame.
  std::vector<std::array<double, 3>> origins_;
  std::vector<std::array<double, 3>> cone_dirs_;  // one cone about +x, before the yaw
};

}  // namespace ratsim::sim
