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

#include "ratsim/sim/controllers.h"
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
  bool depth = false;
  CameraNoiseConfig noise;
  DepthNoiseConfig depth_noise;
  bool radio_link = false;  // frames travel over the RadioLink (drops and degradations)
};

// A scheduled change, in force for start <= t < end (seconds) or for laps [start, end) when
// by_lap. Kinds:
//   lights_off      every light off, real darkness (the sky too)
//   light_gain      every light times `value` (dimming; 0 is not darkness: see lights.h)
//   sun             light `target` points along (x, y, z) = vector, colour times value
//   interference    radio-link interference knob = value (see RadioLinkConfig)
//   frame_fault     every camera frame gets fault `target` (a FrameFaultName) with probability value
//   silent          sensor `target` delivers nothing
struct Event {
  std::string kind;
  double start = 0, end = 1e300;
  bool by_lap = false;
  double value = 0;
  std::string target;
  std::array<double, 3> vector = {0, 0, -1};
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
  std::vector<Event> events;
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

class Simulation {
 public:
  // Throws SimError for a bad world, route or sensor (naming it).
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
  Renderer* renderer() { return renderer_.get(); }
  // What is fixed over the stream: camera intrinsics (as the renderer and fisheye rig draw),
  // range sensor beams, rates, seed, vehicle. StreamInfo::provenance is left to the caller.
  StreamInfo stream_info() const;

 private:
  // One driver update and physics step, then an IMU sample if one is due.
  void StepPhysics();
  void SampleImu();
  TruthState Truth(int site_or_body, bool site) const;

  SimulationConfig config_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Driver> driver_;
  std::unique_ptr<Renderer> renderer_;
  // Renderers on threads of their own: camera i renders on renderer_ if i % (workers + 1) == 0,
  // else on workers_[i % (workers + 1) - 1].
  std::vector<std::unique_ptr<detail::RenderWorker>> workers_;
  std::vector<std::unique_ptr<FisheyeRig>> rigs_;  // per camera (null for pinholes)
  std::vector<int> camera_ids_;
  std::vector<cv::Mat> last_delivered_;
  std::unique_ptr<Laser> laser_;
  std::unique_ptr<Sonar> sonar_;
  std::vector<double> laser_angles_, sonar_angles_;  // for RangeSample::angles_rad
  std::unique_ptr<RadioLink> link_;
  std::unique_ptr<WheelOdometry> wheels_;
  Lighting lighting_;  // as loaded, restored around events
  std::mt19937_64 timing_rng_, noise_rng_, fault_rng_;
  std::int64_t index_ = 0;
  double next_frame_s_ = 0;
  TruthState last_truth_;
  bool have_last_truth_ = false;
  int vehicle_body_ = -1;
  std::vector<std::string> silent_;  // sensors silenced this frame
  // IMU: site (-1 when off), own engine (so it changes no other draw), schedule, biases and the
  // samples waiting for the next frame. The state after a step is evaluated in a data copy of
  // its own: the drivers read the world's (one step old) derived quantities, which must not change.
  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };
  std::unique_ptr<mjData, DataDeleter> imu_data_;
  int imu_site_ = -1;
  std::mt19937_64 imu_rng_;
  std::int64_t imu_taken_ = 0;
  double next_imu_s_ = 0;
  std::array<double, 3> gyro_bias_{}, accel_bias_{};
  std::vector<ImuSample> pending_imu_;
};

// Laser beam / sonar transducer directions of a scan, for RangeSample::angles_rad.
std::vector<double> LaserAngles(const Laser& laser);

}  // namespace ratsim::sim
