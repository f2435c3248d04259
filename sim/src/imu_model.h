// The IMU part of the Simulation: exact specific force and angular velocity at a site, sampled
// after the physics step nearest each nominal time n / rate, plus white noise and bias random
// walks from an engine of its own (so the IMU changes no other draw).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <mujoco/mujoco.h>

#include "ratsim/sim/faults.h"
#include "ratsim/sim/sensor_frame.h"
#include "ratsim/sim/world.h"

namespace ratsim::sim {

// Discrete noise from the continuous densities: white sigma = density * sqrt(rate), bias steps
// sigma = random walk / sqrt(rate). Twelve draws per sample in a fixed order (gyro bias, gyro
// white, accel bias, accel white; x, y, z each), whatever the settings.
class ImuNoise {
 public:
  ImuNoise(const ImuNoiseConfig& config, double rate_hz, std::uint64_t seed);
  // Sets gyro_rad_per_s and accel_m_per_s2 from the sample's true values.
  void Measure(ImuSample* sample);
  const std::array<double, 3>& gyro_bias() const { return gyro_bias_; }
  const std::array<double, 3>& accel_bias() const { return accel_bias_; }

 private:
  ImuNoiseConfig config_;
  double root_rate_;
  std::mt19937_64 rng_;
  std::array<double, 3> gyro_bias_{}, accel_bias_{};
};

class ImuModel {
 public:
  // Throws SimError for a rate above the physics rate (several samples in one step would all be
  // the same state) or a world without the site "imu".
  ImuModel(const World& world, double rate_hz, const ImuNoiseConfig& noise, std::uint64_t seed);
  // After a physics step: takes a sample if this step is the one nearest the next nominal time.
  void AfterStep(const World& world);
  // The samples taken since the last call.
  std::vector<ImuSample> TakeSamples();

 private:
  ImuSample Sample(const World& world);

  // The state after a step is evaluated in a data copy of its own: the drivers read the world's
  // (one step old) derived quantities, which must not change.
  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };
  std::unique_ptr<mjData, DataDeleter> data_;
  int site_ = -1;
  double rate_hz_;
  ImuNoise noise_;
  std::int64_t taken_ = 0;
  double next_s_ = 0;
  std::vector<ImuSample> pending_;
};

}  // namespace ratsim::sim
