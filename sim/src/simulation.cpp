#include "ratsim/sim/simulation.h"

#include <algorithm>
#include <cmath>

#include "imu_model.h"
#include "link_faults.h"
#include "ratsim/sim/seeded_random.h"
#include "scene_lighting.h"
#include "sensor_suite.h"

namespace ratsim::sim {
namespace {

TruthState ToTruth(const FrameState& s) {
  TruthState t;
  t.x_m = s.pose.x_m;
  t.y_m = s.pose.y_m;
  t.z_m = s.pose.z_m;
  // Negating a quaternion is exact, so w >= 0 keeps the matrix (and the angles) bit for bit.
  const auto& q = s.world_from_frame_quat;
  const double sign = q[0] < 0 ? -1 : 1;
  t.qw = sign * q[0];
  t.qx = sign * q[1];
  t.qy = sign * q[2];
  t.qz = sign * q[3];
  t.vx_m_per_s = s.linear_velocity_world_m_per_s[0];
  t.vy_m_per_s = s.linear_velocity_world_m_per_s[1];
  t.vz_m_per_s = s.linear_velocity_world_m_per_s[2];
  t.wx_rad_per_s = s.angular_velocity_local_rad_per_s[0];
  t.wy_rad_per_s = s.angular_velocity_local_rad_per_s[1];
  t.wz_rad_per_s = s.angular_velocity_local_rad_per_s[2];
  return t;
}

// Height of the ground under (x, y): the world alone is loaded (and finished, for heightfields)
// and a ray cast straight down onto its static geoms.
double GroundHeight(const SimulationConfig& c, double x, double y) {
  World bare = World::FromString(c.world_mjcf, c.world_name);
  if (c.on_load) c.on_load(bare);
  mj_forward(bare.model(), bare.data());
  const mjtNum from[3] = {x, y, 1e4}, down[3] = {0, 0, -1};
  int geom = -1;
  const double d = mj_ray(bare.model(), bare.data(), from, down, nullptr, 1, -1, &geom);
  return d >= 0 ? 1e4 - d : 0.0;
}

}  // namespace

TruthState Truth(const World& world, int id, bool site) {
  return ToTruth(site ? SiteState(world, id) : BodyState(world, id));
}

Simulation::Simulation(const SimulationConfig& config) : config_(config) {
  events_ = std::make_unique<EventSchedule>(config_.events);
  if (!(config_.frame_rate_hz > 0)) throw SimError("frame_rate_hz must be > 0");
  if (!(config_.imu_rate_hz >= 0)) throw SimError("imu_rate_hz must be >= 0");
  if (config_.route.size() < 2) throw SimError("route: needs at least 2 waypoints");

  // Vehicle at the start of the route, facing along it.
  Route route(config_.route, config_.route_options);
  const RouteSample start = route.At(0);
  Pose spawn;
  spawn.x_m = start.x_m;
  spawn.y_m = start.y_m;
  spawn.yaw_rad = start.heading_rad;
  spawn.z_m = GroundHeight(config_, start.x_m, start.y_m);
  VehicleMjcf vehicle;
  switch (config_.vehicle) {
    case VehicleKind::kQuadrotor: vehicle = QuadrotorMjcf({}, spawn); break;
    case VehicleKind::kDiffDrive: vehicle = DiffDriveMjcf({}, spawn); break;
    case VehicleKind::kCar: vehicle = CarMjcf({}, spawn); break;
  }
  world_ = std::make_unique<World>(
      World::FromString(EmbedVehicle(config_.world_mjcf, vehicle), config_.world_name));
  if (config_.on_load) config_.on_load(*world_);
  vehicle_body_ = world_->BodyId(vehicle.root_body);

  RoutePlan plan(route, config_.variation, MixSeed(config_.seed, 1));
  switch (config_.vehicle) {
    case VehicleKind::kQuadrotor: {
      QuadrotorDriverParams p;
      if (config_.speed_m_per_s > 0) p.speed_m_per_s = config_.speed_m_per_s;
      driver_ = std::make_unique<QuadrotorDriver>(*world_, plan, QuadrotorSpec{}, p);
      break;
    }
    case VehicleKind::kDiffDrive: {
      DiffDriveDriverParams p;
      if (config_.speed_m_per_s > 0) p.speed_m_per_s = config_.speed_m_per_s;
      auto driver = std::make_unique<DiffDriveDriver>(*world_, plan, DiffDriveSpec{}, p);
      wheeled_ = driver.get();
      driver_ = std::move(driver);
      break;
    }
    case VehicleKind::kCar: {
      CarDriverParams p;
      if (config_.speed_m_per_s > 0) p.speed_m_per_s = config_.speed_m_per_s;
      driver_ = std::make_unique<CarDriver>(*world_, plan, CarSpec{}, p);
      break;
    }
  }

  std::optional<WheelOdometry> wheels;
  if (wheeled_) {
    const DiffDriveSpec spec;
    wheels.emplace(spec.wheel_radius_m, spec.axle_track_m);
  }
  sensors_ =
      std::make_unique<SensorSuite>(*world_, config_, std::move(wheels), MixSeed(config_.seed, 4));
  std::optional<RadioLinkConfig> radio = config_.radio;
  if (radio) {
    const int site = mj_name2id(world_->model(), mjOBJ_SITE, "base_station");
    if (site >= 0) {
      for (int k = 0; k < 3; ++k) {
        radio->base_station_m[k] = world_->data()->site_xpos[3 * site + k];
      }
    }
  }
  std::vector<LinkedCamera> linked;
  for (const CameraSpec& c : config_.cameras) linked.push_back({c.name, c.radio_link});
  faults_ = std::make_unique<LinkFaults>(radio, MixSeed(config_.seed, 2), config_.degradations,
                                         MixSeed(config_.seed, 5), std::move(linked));
  if (config_.imu_rate_hz > 0) {
    imu_ = std::make_unique<ImuModel>(*world_, config_.imu_rate_hz, config_.imu_noise,
                                      MixSeed(config_.seed, 6));
  }
  lighting_ = std::make_unique<SceneLighting>(*world_);
  timing_rng_.seed(MixSeed(config_.seed, 3));
}

Simulation::~Simulation() = default;

double Simulation::time_s() const { return world_->time_s(); }
const RoutePlan& Simulation::plan() const { return driver_->plan(); }

Renderer* Simulation::renderer() { return sensors_->renderer(); }

void Simulation::StepPhysics() {
  driver_->Update(*world_);
  world_->Step();
  if (imu_) imu_->AfterStep(*world_);
}

void Simulation::AdvanceTo(double t_s) {
  while (world_->time_s() + 0.5 * world_->timestep_s() < t_s) StepPhysics();
  next_frame_s_ = std::max(next_frame_s_, t_s);
}

SensorFrame Simulation::BeginFrame() {
  SensorFrame f;
  f.index = index_++;
  f.time_s = world_->time_s();
  f.lap = driver_->status().lap;
  f.route_distance_m = driver_->status().distance_m;
  f.vehicle = Truth(*world_, vehicle_body_, false);
  if (imu_) f.imu = imu_->TakeSamples();
  return f;
}

void Simulation::ScheduleNextFrame() {
  const double interval = 1.0 / config_.frame_rate_hz;
  const double jitter = config_.frame_interval_jitter > 0
                            ? config_.frame_interval_jitter * Gaussian(timing_rng_) : 0.0;
  next_frame_s_ += interval * std::max(0.3, 1.0 + jitter);
}

SensorFrame Simulation::Next() {
  // 1. Physics up to the frame time; the driver acts through the actuators only.
  while (world_->time_s() + 0.5 * world_->timestep_s() < next_frame_s_) StepPhysics();
  RefreshKinematics(*world_);
  SensorFrame f = BeginFrame();

  // 2. Odometry since the previous frame (wheel encoders on the robot).
  std::optional<std::array<double, 2>> wheel_angles;
  if (wheeled_ && config_.odometry) wheel_angles = wheeled_->WheelAngles(*world_);
  sensors_->MeasureOdometry(wheel_angles, &f);

  // 3. Events in force: the frame's lighting and silenced sensors.
  const std::vector<const Event*> active = events_->Active(f.time_s, f.lap);
  for (const Event* e : active) f.active_events.push_back(Label(*e));
  const LightingEffect light = lighting_->Apply(*world_, active);
  f.lights_on = light.lights_on;
  f.light_gain = light.light_gain;
  RenderOptions options = config_.render;
  if (!light.skybox) options.skybox = false;
  const std::vector<std::string> silenced = SilencedSensors(active);

  // 4. Each camera's fate: the radio link (once for all cameras on it), scripted faults, silence.
  const bool blocked =
      faults_->LineOfSightBlocked(*world_, {f.vehicle.x_m, f.vehicle.y_m, f.vehicle.z_m});
  const std::vector<FrameFault> fates = faults_->Decide(blocked, active, silenced);

  // 5. Cameras, then range sensors.
  sensors_->SampleCameras(*world_, options, fates, *faults_, &f);
  sensors_->SampleRanges(*world_, silenced, &f);

  // 6. The world's light as loaded, and the next frame time.
  lighting_->Restore(*world_);
  ScheduleNextFrame();
  return f;
}

StreamInfo Simulation::stream_info() const {
  StreamInfo s;
  s.world = config_.world_name;
  switch (config_.vehicle) {
    case VehicleKind::kQuadrotor: s.vehicle = "quadrotor"; break;
    case VehicleKind::kDiffDrive: s.vehicle = "diff_drive"; break;
    case VehicleKind::kCar: s.vehicle = "car"; break;
  }
  s.seed = config_.seed;
  s.frame_rate_hz = config_.frame_rate_hz;
  s.imu_rate_hz = config_.imu_rate_hz;
  sensors_->Describe(*world_, &s);
  return s;
}

std::vector<double> LaserAngles(const Laser& laser) {
  std::vector<double> a;
  for (int i = 0; i < laser.config().beams; ++i) a.push_back(laser.BeamAngle_rad(i));
  return a;
}

}  // namespace ratsim::sim
