#include "ratsim/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include "ratsim/geometry/angles.h"
#include "ratsim/sim/seeded_random.h"
#include "render_worker.h"

namespace ratsim::sim {
namespace {

TruthState ToTruth(const FrameState& s) {
  TruthState t;
  t.x_m = s.pose.x_m;
  t.y_m = s.pose.y_m;
  t.z_m = s.pose.z_m;
  t.roll_rad = s.pose.roll_rad;
  t.pitch_rad = s.pose.pitch_rad;
  t.yaw_rad = s.pose.yaw_rad;
  mjtNum q[4];
  mju_mat2Quat(q, s.world_from_frame.data());
  t.qw = q[0];
  t.qx = q[1];
  t.qy = q[2];
  t.qz = q[3];
  t.vx_m_per_s = s.linear_velocity_world_m_per_s[0];
  t.vy_m_per_s = s.linear_velocity_world_m_per_s[1];
  t.vz_m_per_s = s.linear_velocity_world_m_per_s[2];
  t.wx_rad_per_s = s.angular_velocity_local_rad_per_s[0];
  t.wy_rad_per_s = s.angular_velocity_local_rad_per_s[1];
  t.wz_rad_per_s = s.angular_velocity_local_rad_per_s[2];
  return t;
}

FrameFault FaultByName(const std::string& name) {
  for (FrameFault f : {FrameFault::kDropped, FrameFault::kNoiseBands, FrameFault::kTearing,
                       FrameFault::kFrozen, FrameFault::kColourShift, FrameFault::kSnow}) {
    if (name == FrameFaultName(f)) return f;
  }
  throw SimError("event frame_fault: unknown fault '" + name +
                 "' (dropped, noise_bands, tearing, frozen, colour_shift, snow)");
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

const char* kEventKinds[] = {"lights_off", "light_gain", "sun", "interference", "frame_fault",
                             "silent"};

}  // namespace

Simulation::Simulation(const SimulationConfig& config) : config_(config) {
  for (const Event& e : config_.events) {
    if (std::find(std::begin(kEventKinds), std::end(kEventKinds), e.kind) == std::end(kEventKinds)) {
      throw SimError("event: unknown kind '" + e.kind +
                     "' (lights_off, light_gain, sun, interference, frame_fault, silent)");
    }
    if (!(e.end > e.start)) throw SimError("event " + e.kind + ": end must be after start");
    if (e.kind == "frame_fault") FaultByName(e.target);
  }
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
      driver_ = std::make_unique<DiffDriveDriver>(*world_, plan, DiffDriveSpec{}, p);
      const DiffDriveSpec spec;
      wheels_ = std::make_unique<WheelOdometry>(spec.wheel_radius_m, spec.axle_track_m);
      break;
    }
    case VehicleKind::kCar: {
      CarDriverParams p;
      if (config_.speed_m_per_s > 0) p.speed_m_per_s = config_.speed_m_per_s;
      driver_ = std::make_unique<CarDriver>(*world_, plan, CarSpec{}, p);
      break;
    }
  }

  if (!config_.cameras.empty()) {
    if (config_.render_threads < 1) {
      throw SimError("render_threads must be at least 1, got " +
                     std::to_string(config_.render_threads));
    }
    const RenderBackend backend =
        config_.render_backend ? *config_.render_backend : DefaultRenderBackend();
    renderer_ = MakeRenderer(backend);
    for (int i = 0; i < world_->model()->nhfield; ++i) renderer_->UploadHeightField(*world_, i);
    const int workers =
        std::min(config_.render_threads, static_cast<int>(config_.cameras.size())) - 1;
    for (int k = 0; k < workers; ++k) {
      workers_.push_back(
          std::make_unique<detail::RenderWorker>([backend] { return MakeRenderer(backend); }));
      workers_.back()->Start([this](Renderer& r) {
        for (int i = 0; i < world_->model()->nhfield; ++i) r.UploadHeightField(*world_, i);
      });
      workers_.back()->Wait();
    }
  }
  for (const CameraSpec& c : config_.cameras) {
    const int id = world_->CameraId(c.name);
    if (c.width_px < 8 || c.height_px < 8) throw SimError("camera " + c.name + ": size below 8 px");
    if (c.fovy_deg > 0) world_->model()->cam_fovy[id] = c.fovy_deg;
    camera_ids_.push_back(id);
    rigs_.push_back(c.fisheye ? std::make_unique<FisheyeRig>(
                                    FisheyeModel{c.width_px, c.height_px, c.fisheye_fov_deg, 0})
                              : nullptr);
    last_delivered_.emplace_back();
  }
  if (config_.laser) {
    laser_ = std::make_unique<Laser>(*world_, SensorMount::Site(*world_, "laser"), *config_.laser);
    laser_angles_ = LaserAngles(*laser_);
  }
  if (config_.sonar) {
    sonar_ = std::make_unique<Sonar>(*world_, SensorMount::Site(*world_, "sonar_ring"), *config_.sonar);
    for (const SonarTransducer& t : sonar_->config().transducers) {
      sonar_angles_.push_back(t.yaw_deg * geometry::kPi / 180);
    }
  }
  if (config_.radio) {
    RadioLinkConfig rc = *config_.radio;
    const int site = mj_name2id(world_->model(), mjOBJ_SITE, "base_station");
    if (site >= 0) {
      for (int k = 0; k < 3; ++k) rc.base_station_m[k] = world_->data()->site_xpos[3 * site + k];
    }
    link_ = std::make_unique<RadioLink>(rc, MixSeed(config_.seed, 2));
  }
  if (config_.imu_rate_hz > 0) {
    // Several samples in one step would all be the same state.
    const double physics_hz = 1.0 / world_->timestep_s();
    if (config_.imu_rate_hz > physics_hz * (1 + 1e-9)) {
      throw SimError("imu_rate_hz " + std::to_string(config_.imu_rate_hz) +
                     " is above the physics rate (" + std::to_string(physics_hz) + " Hz)");
    }
    imu_site_ = world_->SiteId("imu");
    imu_data_.reset(mj_makeData(world_->model()));
    if (!imu_data_) throw SimError(config_.world_name + ": could not allocate the IMU's data");
    next_imu_s_ = 1.0 / config_.imu_rate_hz;
  }
  lighting_ = GetLighting(*world_);
  timing_rng_.seed(MixSeed(config_.seed, 3));
  noise_rng_.seed(MixSeed(config_.seed, 4));
  fault_rng_.seed(MixSeed(config_.seed, 5));
  imu_rng_.seed(MixSeed(config_.seed, 6));
}

Simulation::~Simulation() = default;

double Simulation::time_s() const { return world_->time_s(); }
const RoutePlan& Simulation::plan() const { return driver_->plan(); }

TruthState Simulation::Truth(int id, bool site) const {
  return ToTruth(site ? SiteState(*world_, id) : BodyState(*world_, id));
}

void Simulation::StepPhysics() {
  driver_->Update(*world_);
  world_->Step();
  // The sample nearest to its nominal time: the first step ending at most half a step before it
  // (a tie goes to the earlier step, whatever the rounding of the accumulated time).
  if (imu_site_ >= 0 && world_->time_s() >= next_imu_s_ - (0.5 + 1e-6) * world_->timestep_s()) {
    SampleImu();
    ++imu_taken_;
    next_imu_s_ = static_cast<double>(imu_taken_ + 1) / config_.imu_rate_hz;
  }
}

void Simulation::SampleImu() {
  const mjModel* m = world_->model();
  const mjData* d = world_->data();
  const double dt = world_->timestep_s();
  // mj_step computed the derived quantities before integrating, so the world's still describe
  // the step's start: the site's world velocity then. The copy gets the step's end.
  mjtNum before[6], after[6], local[6];
  mj_objectVelocity(m, d, mjOBJ_SITE, imu_site_, before, 0);
  mjData* e = imu_data_.get();
  e->time = d->time;
  mju_copy(e->qpos, d->qpos, m->nq);
  mju_copy(e->qvel, d->qvel, m->nv);
  mju_copy(e->mocap_pos, d->mocap_pos, 3 * m->nmocap);
  mju_copy(e->mocap_quat, d->mocap_quat, 4 * m->nmocap);
  mj_kinematics(m, e);
  mj_comPos(m, e);
  mj_comVel(m, e);
  mj_objectVelocity(m, e, mjOBJ_SITE, imu_site_, after, 0);
  mj_objectVelocity(m, e, mjOBJ_SITE, imu_site_, local, 1);
  const mjtNum* r = e->site_xmat + 9 * imu_site_;  // world from site, row-major
  // Specific force: the site's acceleration over the step (difference of its world velocity)
  // minus gravity, in the site's axes at the step's end.
  mjtNum force_world[3];
  for (int k = 0; k < 3; ++k) force_world[k] = (after[3 + k] - before[3 + k]) / dt - m->opt.gravity[k];
  ImuSample s;
  s.time_s = world_->time_s();
  for (int k = 0; k < 3; ++k) {
    s.true_gyro_rad_per_s[k] = local[k];
    s.true_accel_m_per_s2[k] =
        r[k] * force_world[0] + r[3 + k] * force_world[1] + r[6 + k] * force_world[2];
  }
  // Discrete noise from the continuous densities: white sigma = density * sqrt(rate), bias
  // steps sigma = random walk / sqrt(rate). Twelve draws per sample in a fixed order (gyro bias,
  // gyro white, accel bias, accel white; x, y, z each), whatever the settings.
  const ImuNoiseConfig& n = config_.imu_noise;
  const double root_rate = std::sqrt(config_.imu_rate_hz);
  auto measure = [&](const std::array<double, 3>& truth, double density, double walk,
                     std::array<double, 3>* bias, std::array<double, 3>* out) {
    for (int k = 0; k < 3; ++k) (*bias)[k] += walk / root_rate * Gaussian(imu_rng_);
    for (int k = 0; k < 3; ++k) {
      (*out)[k] = truth[k] + (*bias)[k] + density * root_rate * Gaussian(imu_rng_);
    }
  };
  measure(s.true_gyro_rad_per_s, n.gyro_noise_density, n.gyro_random_walk, &gyro_bias_,
          &s.gyro_rad_per_s);
  measure(s.true_accel_m_per_s2, n.accel_noise_density, n.accel_random_walk, &accel_bias_,
          &s.accel_m_per_s2);
  pending_imu_.push_back(s);
}

void Simulation::AdvanceTo(double t_s) {
  while (world_->time_s() + 0.5 * world_->timestep_s() < t_s) StepPhysics();
  next_frame_s_ = std::max(next_frame_s_, t_s);
}

SensorFrame Simulation::Next() {
  // 1. Physics up to the frame time; the driver acts through the actuators only.
  while (world_->time_s() + 0.5 * world_->timestep_s() < next_frame_s_) StepPhysics();
  RefreshKinematics(*world_);

  SensorFrame f;
  f.index = index_++;
  f.time_s = world_->time_s();
  f.lap = driver_->status().lap;
  f.route_distance_m = driver_->status().distance_m;
  f.vehicle = Truth(vehicle_body_, false);
  f.imu = std::move(pending_imu_);
  pending_imu_.clear();

  // 2. Odometry since the previous frame: wheel encoders on the robot, else the true planar
  // motion; then noise.
  if (config_.odometry) {
    OdometrySample truth;
    if (wheels_) {
      const auto angles = static_cast<DiffDriveDriver&>(*driver_).WheelAngles(*world_);
      const OdometryStep step = wheels_->Update(angles[0], angles[1]);
      truth = {step.translation_m, step.rotation_rad};
    } else if (have_last_truth_) {
      const double dx = f.vehicle.x_m - last_truth_.x_m, dy = f.vehicle.y_m - last_truth_.y_m;
      const double along = dx * std::cos(f.vehicle.yaw_rad) + dy * std::sin(f.vehicle.yaw_rad);
      truth = {std::copysign(std::hypot(dx, dy), along), geometry::WrapAngle(f.vehicle.yaw_rad - last_truth_.yaw_rad)};
    }
    f.true_odometry = truth;
    OdometrySample noisy = truth;
    ApplyOdometryNoise(config_.odometry_noise, &noisy.translation_m, &noisy.rotation_rad, noise_rng_);
    f.odometry = noisy;
  }
  last_truth_ = f.vehicle;
  have_last_truth_ = true;

  // 3. Events in force.
  std::vector<const Event*> active;
  for (const Event& e : config_.events) {
    const double at = e.by_lap ? static_cast<double>(f.lap) : f.time_s;
    if (at >= e.start && at < e.end) {
      active.push_back(&e);
      f.active_events.push_back(e.kind + (e.target.empty() ? "" : ":" + e.target));
    }
  }
  RenderOptions options = config_.render;
  SetLighting(*world_, lighting_);
  std::vector<std::array<mjtNum, 3>> saved_dirs(static_cast<size_t>(world_->model()->nlight));
  for (int i = 0; i < world_->model()->nlight; ++i) {
    for (int k = 0; k < 3; ++k) saved_dirs[i][k] = world_->model()->light_dir[3 * i + k];
  }
  double interference = config_.radio ? config_.radio->interference : 1.0;
  std::optional<FrameFault> forced;
  silent_.clear();
  for (const Event* e : active) {
    if (e->kind == "lights_off") {
      SwitchOffAllLights(*world_);
      options.skybox = false;
      f.lights_on = false;
      f.light_gain = 0;
    } else if (e->kind == "light_gain") {
      Lighting l = GetLighting(*world_);
      for (auto& s : l.lights) s = Scaled(s, e->value);
      l.headlight = Scaled(l.headlight, e->value);
      SetLighting(*world_, l);
      f.light_gain *= e->value;
    } else if (e->kind == "sun") {
      const int id = world_->LightId(e->target);
      const double n = std::sqrt(e->vector[0] * e->vector[0] + e->vector[1] * e->vector[1] +
                                 e->vector[2] * e->vector[2]);
      for (int k = 0; k < 3; ++k) world_->model()->light_dir[3 * id + k] = e->vector[k] / n;
      if (e->value > 0) SetLight(*world_, id, Scaled(GetLight(*world_, id), e->value));
    } else if (e->kind == "interference") {
      interference = e->value;
    } else if (e->kind == "frame_fault") {
      if (Uniform01(fault_rng_) < e->value) forced = FaultByName(e->target);
    } else if (e->kind == "silent") {
      silent_.push_back(e->target);
    }
  }
  auto is_silent = [&](const std::string& name) {
    return std::find(silent_.begin(), silent_.end(), name) != silent_.end();
  };

  // 4. The radio link decides this frame's fate once for all cameras on it.
  FrameFault link_fault = FrameFault::kNone;
  if (link_) {
    const bool blocked = link_->LineOfSightBlocked(*world_, {f.vehicle.x_m, f.vehicle.y_m, f.vehicle.z_m});
    link_->set_interference(interference);
    link_fault = link_->Next(blocked, config_.degradations);
  }

  // 5. Cameras: each one's fate, then the renders (the cameras of one frame in parallel on the
  // render workers), then noise and faults in camera order, so the random draws keep their order.
  const size_t ncam = config_.cameras.size();
  std::vector<FrameFault> faults(ncam, FrameFault::kNone);
  std::vector<Frame> images(ncam);
  for (size_t i = 0; i < ncam; ++i) {
    const CameraSpec& spec = config_.cameras[i];
    FrameFault fault = spec.radio_link ? link_fault : FrameFault::kNone;
    if (forced) fault = *forced;
    if (is_silent(spec.name)) fault = FrameFault::kDropped;
    faults[i] = fault;
  }
  const size_t lanes = workers_.size() + 1;
  auto render_lane = [&](size_t lane, Renderer& r) {
    for (size_t i = lane; i < ncam; i += lanes) {
      if (faults[i] == FrameFault::kDropped) continue;
      RenderOptions o = options;
      o.depth = config_.cameras[i].depth;
      const CameraSpec& spec = config_.cameras[i];
      images[i] = rigs_[i] ? rigs_[i]->Render(r, *world_, FixedCameraView(*world_, camera_ids_[i]), o)
                           : r.Render(*world_, camera_ids_[i], spec.width_px, spec.height_px, o);
    }
  };
  for (size_t k = 0; k < workers_.size(); ++k) {
    workers_[k]->Start([&render_lane, k](Renderer& r) { render_lane(k + 1, r); });
  }
  std::exception_ptr render_error;
  try {
    if (renderer_) render_lane(0, *renderer_);
  } catch (...) {
    render_error = std::current_exception();
  }
  for (auto& w : workers_) {  // every worker, even after a failure: they use this frame's data
    try {
      w->Wait();
    } catch (...) {
      if (!render_error) render_error = std::current_exception();
    }
  }
  if (render_error) std::rethrow_exception(render_error);
  for (size_t i = 0; i < ncam; ++i) {
    const CameraSpec& spec = config_.cameras[i];
    CameraSample c;
    c.name = spec.name;
    const int site = mj_name2id(world_->model(), mjOBJ_SITE, spec.name.c_str());
    if (site >= 0) c.pose = Truth(site, true);
    const FrameFault fault = faults[i];
    c.fault = fault;
    if (fault != FrameFault::kDropped) {
      Frame& img = images[i];
      ApplyCameraNoise(spec.noise, &img.bgr, noise_rng_);
      if (spec.depth) {
        ApplyDepthNoise(spec.depth_noise, &img.depth_m, noise_rng_);
        c.depth_m = img.depth_m;
      }
      ApplyFrameFault(fault, last_delivered_[i], &img.bgr, fault_rng_);
      c.bgr = img.bgr;
      last_delivered_[i] = c.bgr;
    }
    f.cameras.push_back(std::move(c));
  }

  // 6. Range sensors: the ideal scan, then noise; nothing at all while scripted silent.
  auto sample = [&](const char* name, const char* site, double max_range_m,
                    const std::vector<double>& angles, auto read) {
    RangeSample r;
    r.name = name;
    r.max_range_m = max_range_m;
    r.pose = Truth(world_->SiteId(site), true);
    r.angles_rad = angles;
    r.silent = is_silent(name);
    if (!r.silent) {
      std::vector<RangeStatus> status;
      read(&r.ranges_m, &status);
      for (RangeStatus st : status) r.no_return.push_back(st == RangeStatus::kNoReturn);
    }
    f.ranges.push_back(std::move(r));
  };
  if (laser_) {
    sample("laser", "laser", laser_->config().max_range_m, laser_angles_,
           [&](std::vector<double>* ranges, std::vector<RangeStatus>* status) {
             LaserScan scan = laser_->Scan(*world_);
             ApplyLaserNoise(config_.laser_noise, laser_->config().max_range_m, &scan, noise_rng_);
             *ranges = std::move(scan.ranges_m);
             *status = std::move(scan.status);
           });
  }
  if (sonar_) {
    sample("sonar", "sonar_ring", sonar_->config().max_range_m, sonar_angles_,
           [&](std::vector<double>* ranges, std::vector<RangeStatus>* status) {
             SonarReading reading = sonar_->Read(*world_);
             ApplySonarNoise(config_.sonar_noise, sonar_->config().max_range_m, &reading, noise_rng_);
             *ranges = std::move(reading.ranges_m);
             *status = std::move(reading.status);
           });
  }

  // 7. Restore the world's light and the next frame time (variable rate for video links).
  SetLighting(*world_, lighting_);
  for (int i = 0; i < world_->model()->nlight; ++i) {
    for (int k = 0; k < 3; ++k) world_->model()->light_dir[3 * i + k] = saved_dirs[i][k];
  }
  const double interval = 1.0 / config_.frame_rate_hz;
  const double jitter = config_.frame_interval_jitter > 0
                            ? config_.frame_interval_jitter * Gaussian(timing_rng_) : 0.0;
  next_frame_s_ += interval * std::max(0.3, 1.0 + jitter);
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
  for (size_t i = 0; i < config_.cameras.size(); ++i) {
    const CameraSpec& spec = config_.cameras[i];
    CameraInfo c;
    c.name = spec.name;
    c.width_px = spec.width_px;
    c.height_px = spec.height_px;
    if (rigs_[i]) {
      // FisheyeRig::PixelRay: r = f theta about the image centre.
      c.model = "equidistant";
      c.fov_deg = rigs_[i]->model().fov_deg;
      c.fx_px = c.fy_px = rigs_[i]->model().focal_px();
    } else {
      // MuJoCo's pinhole: vertical field of view over the height, square pixels.
      c.fov_deg = world_->model()->cam_fovy[camera_ids_[i]];
      c.fx_px = c.fy_px = 0.5 * spec.height_px / std::tan(0.5 * c.fov_deg * geometry::kPi / 180);
    }
    // Both renderers put the optical axis through the middle of the image; pixel centres at
    // integers (OpenCV) put it at (w - 1) / 2.
    c.cx_px = 0.5 * (spec.width_px - 1);
    c.cy_px = 0.5 * (spec.height_px - 1);
    c.depth = spec.depth;
    if (spec.depth) {
      c.depth_min_m = spec.depth_noise.min_range_m;
      c.depth_max_m = spec.depth_noise.max_range_m;
    }
    c.radio_link = spec.radio_link;
    s.cameras.push_back(c);
  }
  if (laser_) s.ranges.push_back({"laser", laser_angles_, laser_->config().max_range_m});
  if (sonar_) s.ranges.push_back({"sonar", sonar_angles_, sonar_->config().max_range_m});
  return s;
}

std::vector<double> LaserAngles(const Laser& laser) {
  std::vector<double> a;
  for (int i = 0; i < laser.config().beams; ++i) a.push_back(laser.BeamAngle_rad(i));
  return a;
}

}  // namespace ratsim::sim
