#include "sensor_suite.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include "link_faults.h"
#include "ratsim/sim/events.h"
#include "ratsim/sim/seeded_random.h"
#include "ratsim/geometry/angles.h"
#include "render_worker.h"

#include <opencv2/imgproc.hpp>

namespace ratsim::sim {

SensorSuite::SensorSuite(World& world, const SimulationConfig& config,
                         std::optional<WheelOdometry> wheels, std::uint64_t noise_seed)
    : cameras_(config.cameras),
      odometry_(config.odometry),
      odometry_noise_(config.odometry_noise),
      laser_noise_(config.laser_noise),
      sonar_noise_(config.sonar_noise),
      wheels_(std::move(wheels)),
      noise_rng_(noise_seed) {
  if (!cameras_.empty()) {
    if (config.render_threads < 1) {
      throw SimError("render_threads must be at least 1, got " +
                     std::to_string(config.render_threads));
    }
    const RenderBackend backend =
        config.render_backend ? *config.render_backend : DefaultRenderBackend();
    renderer_ = MakeRenderer(backend);
    for (int i = 0; i < world.model()->nhfield; ++i) renderer_->UploadHeightField(world, i);
    const int workers = std::min(config.render_threads, static_cast<int>(cameras_.size())) - 1;
    for (int k = 0; k < workers; ++k) {
      workers_.push_back(
          std::make_unique<detail::RenderWorker>([backend] { return MakeRenderer(backend); }));
      workers_.back()->Start([&world](Renderer& r) {
        for (int i = 0; i < world.model()->nhfield; ++i) r.UploadHeightField(world, i);
      });
      workers_.back()->Wait();
    }
  }
  for (const CameraSpec& c : cameras_) {
    const int id = world.CameraId(c.name);
    if (c.width_px < 8 || c.height_px < 8) throw SimError("camera " + c.name + ": size below 8 px");
    if (c.fovy_deg > 0) world.model()->cam_fovy[id] = c.fovy_deg;
    camera_ids_.push_back(id);
    rigs_.push_back(c.fisheye ? std::make_unique<FisheyeRig>(
                                    FisheyeModel{c.width_px, c.height_px, c.fisheye_fov_deg, c.fisheye_face_px})
                              : nullptr);
    // Effects: the lens gain over this camera's pixel grid, the exposure controller, the engine.
    const CameraEffectsConfig& fx = c.effects;
    if (fx.motion_blur.exposure_ms > 0 && fx.motion_blur.sub_frames < 1) {
      throw SimError("camera " + c.name + ": motion blur needs at least 1 sub-frame");
    }
    if (fx.auto_exposure.enabled && !(fx.auto_exposure.time_constant_s > 0 &&
                                      fx.auto_exposure.gain_min <= fx.auto_exposure.gain_max)) {
      throw SimError("camera " + c.name + ": auto-exposure needs time_constant_s > 0 and gain_min <= gain_max");
    }
    const double focal_px =
        rigs_.back() ? rigs_.back()->model().focal_px()
                     : 0.5 * c.height_px / std::tan(0.5 * world.model()->cam_fovy[id] * geometry::kPi / 180);
    lens_gains_.push_back(fx.vignetting.strength > 0
                              ? VignetteGain(c.width_px, c.height_px, focal_px, c.fisheye, fx.vignetting.strength)
                              : cv::Mat());
    exposures_.push_back(fx.auto_exposure.enabled ? std::make_unique<AutoExposure>(fx.auto_exposure) : nullptr);
    effect_rngs_.emplace_back(MixSeed(noise_seed, 7, camera_ids_.size() - 1));
  }
  if (config.laser) {
    laser_ = std::make_unique<Laser>(world, SensorMount::Site(world, "laser"), *config.laser);
    laser_angles_ = LaserAngles(*laser_);
  }
  if (config.sonar) {
    sonar_ = std::make_unique<Sonar>(world, SensorMount::Site(world, "sonar_ring"), *config.sonar);
    for (const SonarTransducer& t : sonar_->config().transducers) {
      sonar_angles_.push_back(t.yaw_deg * geometry::kPi / 180);
    }
  }
}

SensorSuite::~SensorSuite() = default;

void SensorSuite::MeasureOdometry(const std::optional<std::array<double, 2>>& wheel_angles_rad,
                                  SensorFrame* f) {
  // Wheel encoders on the robot, else the true planar motion; then noise.
  if (odometry_) {
    OdometrySample truth;
    if (wheels_ && wheel_angles_rad) {
      const auto& angles = *wheel_angles_rad;
      const OdometryStep step = wheels_->Update(angles[0], angles[1]);
      truth = {step.translation_m, step.rotation_rad};
    } else if (have_last_truth_) {
      const double dx = f->vehicle.x_m - last_truth_.x_m, dy = f->vehicle.y_m - last_truth_.y_m;
      const double along = dx * std::cos(f->vehicle.yaw_rad()) + dy * std::sin(f->vehicle.yaw_rad());
      truth = {std::copysign(std::hypot(dx, dy), along), geometry::WrapAngle(f->vehicle.yaw_rad() - last_truth_.yaw_rad())};
    }
    f->true_odometry = truth;
    OdometrySample noisy = truth;
    ApplyOdometryNoise(odometry_noise_, &noisy.translation_m, &noisy.rotation_rad, noise_rng_);
    f->odometry = noisy;
  }
  last_truth_ = f->vehicle;
  have_last_truth_ = true;
}

void SensorSuite::SampleCameras(const World& world, const RenderOptions& options,
                                const std::vector<FrameFault>& faults, LinkFaults& link_faults,
                                SensorFrame* f) {
  const size_t ncam = cameras_.size();
  std::vector<Frame> images(ncam);
  std::vector<cv::Mat> linear(ncam);  // the mean of a blurred camera's sub-frames (CV_32FC3)
  const size_t lanes = workers_.size() + 1;
  auto render_lane = [&](size_t lane, Renderer& r) {
    for (size_t i = lane; i < ncam; i += lanes) {
      if (faults[i] == FrameFault::kDropped) continue;
      RenderOptions o = options;
      o.depth = cameras_[i].depth;
      const CameraSpec& spec = cameras_[i];
      if (spec.effects.motion_blur.exposure_ms > 0) {
        images[i] = RenderExposure(r, world, i, o, &linear[i]);
        continue;
      }
      images[i] = rigs_[i] ? rigs_[i]->Render(r, world, FixedCameraView(world, camera_ids_[i]), o)
                           : r.Render(world, camera_ids_[i], spec.width_px, spec.height_px, o);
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
    const CameraSpec& spec = cameras_[i];
    CameraSample c;
    c.name = spec.name;
    const int site = mj_name2id(world.model(), mjOBJ_SITE, spec.name.c_str());
    if (site >= 0) c.pose = Truth(world, site, true);
    const FrameFault fault = faults[i];
    c.fault = fault;
    if (fault != FrameFault::kDropped) {
      Frame& img = images[i];
      const CameraEffectsConfig& fx = spec.effects;
      // 1-2. Lens and exposure on the linear image, rounded once.
      if (!lens_gains_[i].empty() || exposures_[i] || !linear[i].empty()) {
        if (linear[i].empty()) img.bgr.convertTo(linear[i], CV_32FC3);
        if (!lens_gains_[i].empty()) ApplyLensGain(lens_gains_[i], &linear[i]);
        const double gain = exposures_[i] ? exposures_[i]->GainFor(f->time_s, MeanLuma(linear[i])) : 1.0;
        img.bgr = ExposeFrame(linear[i], gain);
      }
      // 3. Sensor noise.
      ApplyCameraNoise(spec.noise, &img.bgr, noise_rng_, spec.noise.streams);
      if (spec.depth) {
        ApplyDepthNoise(spec.depth_noise, &img.depth_m, noise_rng_, spec.noise.streams);
        c.depth_m = img.depth_m;
      }
      // 4. Compression on the way out, then the analog link.
      if (fx.jpeg.quality > 0) ApplyJpeg(fx.jpeg.quality, &img.bgr);
      if (fx.analog_video.enabled) ApplyAnalogVideo(fx.analog_video, &img.bgr, effect_rngs_[i]);
      // 5. The radio link's faults.
      link_faults.Apply(i, fault, &img.bgr);
      c.bgr = img.bgr;
    }
    f->cameras.push_back(std::move(c));
  }
}

Frame SensorSuite::RenderExposure(Renderer& r, const World& world, size_t i, const RenderOptions& options,
                                  cv::Mat* linear) const {
  const CameraSpec& spec = cameras_[i];
  // The camera's twist at the frame (world axes, about the camera): angular then linear.
  mjtNum twist[6];
  mj_objectVelocity(world.model(), world.data(), mjOBJ_CAMERA, camera_ids_[i], twist, 0);
  const std::array<double, 3> w = {twist[0], twist[1], twist[2]}, v = {twist[3], twist[4], twist[5]};
  const CameraView view = FixedCameraView(world, camera_ids_[i]);
  const std::vector<double> offsets = SubFrameOffsets_s(spec.effects.motion_blur);
  Frame out;
  *linear = cv::Mat::zeros(spec.height_px, spec.width_px, CV_32FC3);
  for (size_t k = 0; k < offsets.size(); ++k) {
    RenderOptions o = options;
    o.depth = options.depth && k == offsets.size() / 2;  // depth of the middle sub-frame
    const CameraView moved = MovedView(view, v, w, offsets[k]);
    Frame sub = rigs_[i] ? rigs_[i]->Render(r, world, moved, o)
                         : r.Render(world, moved, spec.width_px, spec.height_px, o);
    cv::accumulate(sub.bgr, *linear);
    out.stats.geoms_in_scene += sub.stats.geoms_in_scene;
    out.stats.geoms_culled += sub.stats.geoms_culled;
    if (o.depth) out.depth_m = sub.depth_m;
  }
  *linear *= 1.0 / offsets.size();
  return out;
}

void SensorSuite::SampleRanges(const World& world, const std::vector<std::string>& silenced,
                               SensorFrame* f) {
  auto sample = [&](const char* name, const char* site, double max_range_m,
                    const std::vector<double>& angles, auto read) {
    RangeSample r;
    r.name = name;
    r.max_range_m = max_range_m;
    r.pose = Truth(world, world.SiteId(site), true);
    r.angles_rad = angles;
    r.silent = IsSilenced(silenced, name);
    if (!r.silent) {
      std::vector<RangeStatus> status;
      read(&r.ranges_m, &status);
      for (RangeStatus st : status) r.no_return.push_back(st == RangeStatus::kNoReturn);
    }
    f->ranges.push_back(std::move(r));
  };
  if (laser_) {
    sample("laser", "laser", laser_->config().max_range_m, laser_angles_,
           [&](std::vector<double>* ranges, std::vector<RangeStatus>* status) {
             LaserScan scan = laser_->Scan(world);
             ApplyLaserNoise(laser_noise_, laser_->config().max_range_m, &scan, noise_rng_);
             *ranges = std::move(scan.ranges_m);
             *status = std::move(scan.status);
           });
  }
  if (sonar_) {
    sample("sonar", "sonar_ring", sonar_->config().max_range_m, sonar_angles_,
           [&](std::vector<double>* ranges, std::vector<RangeStatus>* status) {
             SonarReading reading = sonar_->Read(world);
             ApplySonarNoise(sonar_noise_, sonar_->config().max_range_m, &reading, noise_rng_);
             *ranges = std::move(reading.ranges_m);
             *status = std::move(reading.status);
           });
  }
}

void SensorSuite::Describe(const World& world, StreamInfo* s) const {
  for (size_t i = 0; i < cameras_.size(); ++i) {
    const CameraSpec& spec = cameras_[i];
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
      c.fov_deg = world.model()->cam_fovy[camera_ids_[i]];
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
    s->cameras.push_back(c);
  }
  if (laser_) s->ranges.push_back({"laser", laser_angles_, laser_->config().max_range_m});
  if (sonar_) s->ranges.push_back({"sonar", sonar_angles_, sonar_->config().max_range_m});
}

}  // namespace ratsim::sim
