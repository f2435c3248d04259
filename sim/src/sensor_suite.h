// The sensor part of the Simulation: odometry, cameras (renderers, render workers, fisheye rigs)
// and range sensors, with the one noise engine they draw from in a fixed order per frame:
// odometry, then each delivered camera (image, depth), then the laser, then the sonar.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "ratsim/sim/simulation.h"

namespace ratsim::sim {

class LinkFaults;

// Ground truth of a body or site in the world's current state (simulation.cpp).
TruthState Truth(const World& world, int site_or_body, bool site);

class SensorSuite {
 public:
  // Builds the config's cameras (renderers and workers; sets a camera's fovy in the world),
  // laser and sonar on `world`. `wheels`: the robot's wheel encoders, if it has them.
  // Throws SimError for a bad camera, render thread count or mount.
  SensorSuite(World& world, const SimulationConfig& config, std::optional<WheelOdometry> wheels,
              std::uint64_t noise_seed);
  ~SensorSuite();

  // Odometry since the previous call into f (true_odometry, odometry) when the config has it:
  // the wheel encoders' step at `wheel_angles_rad` if given, else the true planar motion of
  // `f->vehicle`; then noise. Every call remembers f->vehicle for the next one.
  void MeasureOdometry(const std::optional<std::array<double, 2>>& wheel_angles_rad,
                       SensorFrame* f);
  // Renders every camera not dropped by `faults` (the cameras of one frame in parallel on the
  // render workers), then noise and `faults` in camera order, into f->cameras.
  void SampleCameras(const World& world, const RenderOptions& options,
                     const std::vector<FrameFault>& faults, LinkFaults& link_faults,
                     SensorFrame* f);
  // The ideal scans, then noise, into f->ranges; nothing at all for a silenced sensor.
  void SampleRanges(const World& world, const std::vector<std::string>& silenced, SensorFrame* f);

  // The renderer of the calling thread (null without cameras).
  Renderer* renderer() { return renderer_.get(); }
  // Camera intrinsics and range beams, as the renderers and rigs draw them.
  void Describe(const World& world, StreamInfo* s) const;

 private:
  // Camera i's motion-blurred exposure: its sub-frame renders (MovedView along the camera's
  // velocity) averaged into *linear (CV_32FC3); the returned frame has the middle sub-frame's
  // depth and no colour.
  Frame RenderExposure(Renderer& r, const World& world, size_t i, const RenderOptions& options,
                       cv::Mat* linear) const;

  std::vector<CameraSpec> cameras_;
  bool odometry_;
  OdometryNoiseConfig odometry_noise_;
  LaserNoiseConfig laser_noise_;
  SonarNoiseConfig sonar_noise_;
  std::unique_ptr<Renderer> renderer_;
  // Renderers on threads of their own: camera i renders on renderer_ if i % (workers + 1) == 0,
  // else on workers_[i % (workers + 1) - 1].
  std::vector<std::unique_ptr<detail::RenderWorker>> workers_;
  std::vector<std::unique_ptr<FisheyeRig>> rigs_;  // per camera (null for pinholes)
  std::vector<int> camera_ids_;
  // Per camera: the lens gain (empty without vignetting), the auto-exposure controller (null
  // without) and the engine of the effects' own draws (analog video), seeded per camera so the
  // shared noise engine's draws are the same with effects on or off.
  std::vector<cv::Mat> lens_gains_;
  std::vector<std::unique_ptr<AutoExposure>> exposures_;
  std::vector<std::mt19937_64> effect_rngs_;
  std::unique_ptr<Laser> laser_;
  std::unique_ptr<Sonar> sonar_;
  std::vector<double> laser_angles_, sonar_angles_;  // for RangeSample::angles_rad
  std::optional<WheelOdometry> wheels_;
  TruthState last_truth_;
  bool have_last_truth_ = false;
  std::mt19937_64 noise_rng_;
};

}  // namespace ratsim::sim
