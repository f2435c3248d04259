// Faults and sensor noise, applied to ideal renders and ray casts. Every draw comes from an engine
// the caller seeds, so a scenario and seed give the same faults and noise every time.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ratsim/sim/range_sensors.h"
#include "ratsim/sim/sensor_frame.h"
#include "ratsim/sim/world.h"

namespace ratsim::sim {


// Per-frame probabilities of each degradation given a frame gets through; drops come from the
// link model. All in [0, 1].
struct FrameFaultRates {
  double noise_bands = 0;
  double tearing = 0;
  double frozen = 0;
  double colour_shift = 0;
  double snow = 0;
};

// Applies a chosen fault to a frame (bgr in place). `previous` is the last delivered frame (for
// tearing and freezing; if empty those leave the frame as it is).
void ApplyFrameFault(FrameFault fault, const cv::Mat& previous, cv::Mat* bgr, std::mt19937_64& rng);

// A two-state (good / bad) Gilbert-Elliott radio link: frames are lost in bursts, as on the
// papers' 5.8 GHz video links. The chance of entering the bad state rises when the line of sight
// from the vehicle to the base station is blocked (trees, buildings).
struct RadioLinkConfig {
  std::array<double, 3> base_station_m = {0, 0, 2};
  double drop_good = 0.01;        // loss probability in the good state
  double drop_bad = 0.7;          // in the bad state
  double enter_bad_clear = 0.01;  // per frame, line of sight clear
  double enter_bad_blocked = 0.25;  // per frame, line of sight blocked
  double leave_bad = 0.3;         // per frame
  double degrade_good = 0.01;     // a frame that arrives is degraded (FrameFaultRates mix)
  double degrade_bad = 0.5;
  // Scales every entry/drop/degrade probability (clamped to 1): 1 = the settings above; larger
  // values reach Milford et al. 2011's "dataset 2" (~30 % unusable frames).
  double interference = 1.0;
  GeomGroups blocking_groups = DefaultHitGroups();
  // Hits this close to the base station are its own mast and antennas (a ray to an antenna on a
  // mast top grazes the mast), not scenery between it and the vehicle.
  double station_clearance_m = 1.5;
};

// RadioLinkConfig::interference at which a flight with its line of sight blocked a third of the
// time loses or degrades about 30 % of its frames (Milford et al. 2011's dataset 2; measured in
// faults_test).
constexpr double kDatasetTwoInterference = 2.2;

class RadioLink {
 public:
  explicit RadioLink(const RadioLinkConfig& config, std::uint64_t seed);
  // Whether the straight line from `vehicle_m` to the base station hits static scenery (short of
  // station_clearance_m before the station).
  bool LineOfSightBlocked(const World& world, const std::array<double, 3>& vehicle_m) const;
  // Advances the link by one frame: dropped, degraded (with which fault) or clean.
  FrameFault Next(bool blocked, const FrameFaultRates& degradations);
  bool bad_state() const { return bad_; }
  // Changes the interference knob from now on (a scripted event).
  void set_interference(double interference) { config_.interference = interference; }
  const RadioLinkConfig& config() const { return config_; }

 private:
  double Scaled(double p) const;
  RadioLinkConfig config_;
  std::mt19937_64 rng_;
  bool bad_ = false;
};

// How an image's per-pixel noise is drawn. Either way one value is drawn from the caller's engine
// per image, so the engine's later draws (depth, laser, sonar, the next frame) are the same.
//   kImage: one stream through the whole image, row after row (the bytes of every recording
//           made so far); sequential.
//   kRow:   one stream per row, seeded from that value and the row number: rows are drawn on
//           OpenCV's threads and the bytes do not depend on how many there are.
enum class NoiseStreams { kImage, kRow };
const char* NoiseStreamsName(NoiseStreams s);  // "image", "row"

// Camera: exposure gain, then per-pixel Gaussian read noise (8-bit units), saturating.
struct CameraNoiseConfig {
  double exposure_gain = 1.0;
  double read_noise_sigma = 2.0;
  // The camera's image and depth noise; kRow is several times faster on a 640x480 frame but
  // gives other noise than the recordings made with kImage.
  NoiseStreams streams = NoiseStreams::kImage;
};
void ApplyCameraNoise(const CameraNoiseConfig& config, cv::Mat* bgr, std::mt19937_64& rng,
                      NoiseStreams streams = NoiseStreams::kImage);

// Kinect-like depth: returns outside [min, max] become 0 (no return, as TUM depth PNGs),
// sigma(z) = a + b (z - min)^2, and a share of missing returns.
struct DepthNoiseConfig {
  double min_range_m = 0.5;
  double max_range_m = 4.5;
  double sigma_a_m = 0.0012;
  double sigma_b_per_m = 0.0019;
  double missing_prob = 0.01;
};
void ApplyDepthNoise(const DepthNoiseConfig& config, cv::Mat* depth_m, std::mt19937_64& rng,
                     NoiseStreams streams = NoiseStreams::kImage);

// Laser: Gaussian range noise and spurious max-range returns (dark or glossy surfaces).
struct LaserNoiseConfig {
  double sigma_m = 0.01;
  double max_range_return_prob = 0.002;
};
void ApplyLaserNoise(const LaserNoiseConfig& config, double max_range_m, LaserScan* scan,
                     std::mt19937_64& rng);

// Sonar: Gaussian range noise and specular misses (the echo bounces away: max range).
struct SonarNoiseConfig {
  double sigma_m = 0.02;
  double specular_miss_prob = 0.03;
};
void ApplySonarNoise(const SonarNoiseConfig& config, double max_range_m, SonarReading* reading,
                     std::mt19937_64& rng);

// Wheel odometry: relative scale noise on translation and rotation and rotation drift per metre.
struct OdometryNoiseConfig {
  double translation_rel_sigma = 0.02;
  double rotation_rel_sigma = 0.02;
  double rotation_per_m_sigma_rad = 0.001;
};
void ApplyOdometryNoise(const OdometryNoiseConfig& config, double* translation_m,
                        double* rotation_rad, std::mt19937_64& rng);

// A MEMS-grade IMU (continuous-time densities as in Kalibr / EuRoC's sensor.yaml): white noise
// per sample sigma = density * sqrt(rate); biases random walks, sigma = random_walk / sqrt(rate).
struct ImuNoiseConfig {
  double gyro_noise_density = 1.7e-4;      // rad/s/sqrt(Hz)  (EuRoC ADIS16448 figures)
  double gyro_random_walk = 1.9e-5;        // rad/s^2/sqrt(Hz)
  double accel_noise_density = 2.0e-3;     // m/s^2/sqrt(Hz)
  double accel_random_walk = 3.0e-3;       // m/s^3/sqrt(Hz)
};

}  // namespace ratsim::sim
