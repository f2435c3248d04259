// The frame stream: a world with one vehicle driving its route, sensors sampled at a frame rate,
// scripted events (lights, time of day, faults) and exact ground truth, as SensorFrames.
//
//   SimulationConfig c;  c.world_mjcf = ...;  c.vehicle = VehicleKind::kDiffDrive;  ...
//   Simulation sim(c);
//   while (sim.time_s() < 60) { SensorFrame f = sim.Next(); ... }
//
// Everything random (route variation, frame timing, link losses, noise) draws from engines
// seeded from SimulationConfig::seed, so a config gives the same frames, bit for bit.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "ratsim/sim/camera_effects.h"
#include "ratsim/sim/controllers.h"
#include "ratsim/sim/events.h"
#include "ratsim/sim/faults.h"
#include "ratsim/sim/fisheye.h"
#include "ratsim/sim/frame_source.h"
#include "ratsim/sim/lights.h"
#include "ratsim/sim/range_sensors.h"
#include "ratsim/sim/renderer.h"
#include "ratsim/sim/route.h"
#include "ratsim/sim/sensor_frame.h"
#include "ratsim/sim/vehicles.h"

namespace ratsim::sim {

enum class VehicleKind { kQuadrotor, kDiffDrive, kCar };

// The cameras each vehicle model mounts (sim/src/vehicles.cpp): CameraSpec::name names one of them.
std::vector<std::string> VehicleCameraNames(VehicleKind kind);

struct CameraSpec {
  std::string name;    // a camera of the vehicle model ("camera_front", "kinect", ...)
  int width_px = 240;
  int height_px = 200;
  double fovy_deg = 0;  // pinhole vertical field of view; 0: the model camera's
  bool fisheye = false;  // equidistant wide-angle instead of a pinhole
  double fisheye_fov_deg = 170;
  // Side of the fisheye's cube faces; 0: 2 f (FisheyeModel::face_px), the centre at full
  // resolution. Smaller faces render fewer pixels and resample the image (other bytes).
  int fisheye_face_px = 0;
  bool depth = false;
  CameraNoiseConfig noise;
  DepthNoiseConfig depth_noise;
  bool radio_link = false;  // frames travel over the RadioLink (drops and degradations)
  CameraEffectsConfig effects;  // lens, exposure and compression (camera_effects.h); all off
};

struct SimulationConfig {
  std::string world_mjcf;   // the world, without vehicle
  std::string world_name = "world.xml";
  // Work done on the loaded world before anything else (e.g. filling heightfields, which MJCF
  // cannot do in MuJoCo 2.2.2). Heightfields are then uploaded to the renderer.
  std::function<void(World&)> on_load;
  VehicleKind vehicle = VehicleKind::kDiffDrive;
  std::vector<Waypoint> route;
  RouteOptions route_options;
  RouteVariation variation;
  double speed_m_per_s = 0;  // 0: the driver's default for the vehicle
  std::uint64_t seed = 1;

  double frame_rate_hz = 10;
  double frame_interval_jitter = 0;  // relative std of the frame interval (aerial video: ~0.2)
  std::vector<CameraSpec> cameras;
  std::optional<LaserConfig> laser;   // on the vehicle's "laser" site
  LaserNoiseConfig laser_noise;
  std::optional<SonarConfig> sonar;   // on the vehicle's "sonar_ring" site
  SonarNoiseConfig sonar_noise;
  bool odometry = true;
  OdometryNoiseConfig odometry_noise;
  // IMU samples per second at the vehicle's "imu" site (at most the physics rate); 0: none.
  // Each sample is the state after the physics step nearest its nominal time n / imu_rate_hz.
  double imu_rate_hz = 0;
  ImuNoiseConfig imu_noise;
  std::optional<RadioLinkConfig> radio;  // base station from the world's site "base_station" if any
  FrameFaultRates degradations;          // mix of degradations a bad link causes
  std::vector<Event> events;  // see events.h
  RenderOptions render;
  // The cameras' renderer backend; empty: DefaultRenderBackend() (RATSIM_RENDER_BACKEND).
  std::optional<RenderBackend> render_backend;
  // Threads the cameras of a frame render on, each with a GL context of its own (at most one
  // per camera; 1: all on the calling thread). The frames are the same bytes for any count.
  int render_threads = 2;
};

namespace detail {
class RenderWorker;
}
class EventSchedule;
class ImuModel;
class LinkFaults;
class SceneLighting;
class SensorSuite;

// A world and its driver, plus parts that each own their models and random engines: the event
// schedule, the sensor suite (odometry, cameras, range sensors), the IMU, the lighting and the
// link and fault models. Next() calls them in a fixed order.
class Simulation {
 public:
  // Throws SimError for a bad world, route, sensor or event (naming it).
  explicit Simulation(const SimulationConfig& config);
  ~Simulation();

  // Steps the physics to the next frame time and samples every sensor.
  SensorFrame Next();
  // Steps the physics (and the driver) to t_s without sampling; the next frame is at or after
  // t_s. Odometry of that frame covers the whole gap.
  void AdvanceTo(double t_s);
  double time_s() const;
  // When the next frame will be taken.
  double next_frame_time_s() const { return next_frame_s_; }
  const World& world() const { return *world_; }
  World& world() { return *world_; }
  const RoutePlan& plan() const;
  const SimulationConfig& config() const { return config_; }
  // The renderer of the calling thread (null without cameras; with render_threads > 1 some
  // cameras render on renderers of their own), e.g. for extra views of the world.
  Renderer* renderer();
  // What is fixed over the stream: camera intrinsics (as the renderer and fisheye rig draw),
  // range sensor beams, rates, seed, vehicle. StreamInfo::provenance is left to the caller.
  StreamInfo stream_info() const;

 private:
  // One driver update and physics step, then an IMU sample if one is due.
  void StepPhysics();
  // The frame's time, route progress, vehicle truth and the IMU samples since the last frame.
  SensorFrame BeginFrame();
  // The next frame time: the frame interval, varied by the jitter (variable rate video links).
  void ScheduleNextFrame();

  SimulationConfig config_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Driver> driver_;
  DiffDriveDriver* wheeled_ = nullptr;  // driver_ if the vehicle has wheel encoders
  int vehicle_body_ = -1;
  std::unique_ptr<EventSchedule> events_;
  std::unique_ptr<SensorSuite> sensors_;
  std::unique_ptr<LinkFaults> faults_;
  std::unique_ptr<ImuModel> imu_;  // null without an IMU
  std::unique_ptr<SceneLighting> lighting_;
  std::mt19937_64 timing_rng_;  // frame interval jitter
  std::int64_t index_ = 0;
  double next_frame_s_ = 0;
};

// Laser beam / sonar transducer directions of a scan, for RangeSample::angles_rad.
std::vector<double> LaserAngles(const Laser& laser);

}  // namespace ratsim::sim
