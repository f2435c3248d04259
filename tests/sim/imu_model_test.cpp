// The Simulation's IMU part: the noise model against the discrete formulas with a fixed seed, the
// bias random walk's growth, and the sample schedule on a hand-made world.
#include "imu_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ratsim/sim/seeded_random.h"

namespace ratsim::sim {
namespace {

ImuSample TrueSample(std::array<double, 3> gyro, std::array<double, 3> accel) {
  ImuSample s;
  s.true_gyro_rad_per_s = gyro;
  s.true_accel_m_per_s2 = accel;
  return s;
}

TEST(ImuNoise, WhiteNoiseAndBiasStepsFollowTheDiscreteFormulas) {
  ImuNoiseConfig c;
  c.gyro_noise_density = 0.01;  // white sigma 0.01 * sqrt(100) = 0.1 rad/s
  c.gyro_random_walk = 0.002;   // bias step sigma 0.002 / sqrt(100) = 2e-4 rad/s
  c.accel_noise_density = 0.05; // 0.5 m/s^2
  c.accel_random_walk = 0.03;   // 3e-3 m/s^2
  const std::uint64_t seed = 42;
  ImuNoise noise(c, 100, seed);
  // The same twelve standard normals per sample: gyro bias, gyro white, accel bias, accel white.
  std::mt19937_64 replica(seed);
  std::array<double, 3> gyro_bias{}, accel_bias{};
  for (int n = 0; n < 3; ++n) {
    ImuSample s = TrueSample({0.1, -0.2, 0.3}, {0.5, 0.0, 9.81});
    noise.Measure(&s);
    double g[12];
    for (double& x : g) x = Gaussian(replica);
    for (int k = 0; k < 3; ++k) {
      gyro_bias[k] += 2e-4 * g[k];
      accel_bias[k] += 3e-3 * g[6 + k];
      EXPECT_NEAR(noise.gyro_bias()[k], gyro_bias[k], 1e-15);
      EXPECT_NEAR(noise.accel_bias()[k], accel_bias[k], 1e-15);
      EXPECT_NEAR(s.gyro_rad_per_s[k], s.true_gyro_rad_per_s[k] + gyro_bias[k] + 0.1 * g[3 + k],
                  1e-12);
      EXPECT_NEAR(s.accel_m_per_s2[k],
                  s.true_accel_m_per_s2[k] + accel_bias[k] + 0.5 * g[9 + k], 1e-12);
    }
    // The truth is left as it was.
    EXPECT_EQ(s.true_accel_m_per_s2[2], 9.81);
  }
}

TEST(ImuNoise, NoiseFreeSettingsMeasureTheTruth) {
  ImuNoise noise(ImuNoiseConfig{0, 0, 0, 0}, 200, 7);
  ImuSample s = TrueSample({0.25, 0, -1}, {0, 0.125, 9.81});
  noise.Measure(&s);
  EXPECT_EQ(s.gyro_rad_per_s, s.true_gyro_rad_per_s);
  EXPECT_EQ(s.accel_m_per_s2, s.true_accel_m_per_s2);
}

TEST(ImuNoise, BiasSpreadGrowsAsRandomWalkTimesRootTime) {
  // After T seconds at any rate the bias has std random_walk * sqrt(T): here 0.03 * sqrt(1 s).
  ImuNoiseConfig c{0, 0, 0, 0.03};
  const int runs = 800, rate_hz = 100;
  double sum2 = 0;
  for (int r = 0; r < runs; ++r) {
    ImuNoise noise(c, rate_hz, MixSeed(1, 6, r));
    for (int n = 0; n < rate_hz; ++n) {
      ImuSample s;
      noise.Measure(&s);
    }
    sum2 += noise.accel_bias()[0] * noise.accel_bias()[0];
  }
  // The variance estimate from 800 runs is good to sqrt(2 / 800) = 5 %; allow 4 of those.
  EXPECT_NEAR(std::sqrt(sum2 / runs), 0.03, 0.03 * 0.10);
}

// A body welded to the world: at rest, the site measures gravity's reaction and no rotation.
constexpr char kStill[] = R"(
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <body name="box" pos="0 0 1"><geom type="box" size="0.1 0.1 0.1"/><site name="imu"/></body>
  </worldbody>
</mujoco>)";

TEST(ImuModel, SamplesTheStepNearestEachNominalTime) {
  World w = World::FromString(kStill, "still.xml");
  ImuModel imu(w, 300, ImuNoiseConfig{0, 0, 0, 0}, 1);  // 300 Hz on 500 Hz physics
  for (int i = 0; i < 500; ++i) {
    w.Step();
    imu.AfterStep(w);
  }
  const std::vector<ImuSample> samples = imu.TakeSamples();
  ASSERT_EQ(samples.size(), 300u);
  for (size_t n = 0; n < samples.size(); ++n) {
    const double nominal = (n + 1) / 300.0;
    // Within half a step of its nominal time (a tie goes to the earlier step).
    EXPECT_LE(std::fabs(samples[n].time_s - nominal), 0.001 + 1e-9) << n;
    EXPECT_NEAR(samples[n].true_accel_m_per_s2[2], 9.81, 1e-9);
    EXPECT_NEAR(samples[n].true_gyro_rad_per_s[0], 0, 1e-12);
  }
  EXPECT_TRUE(imu.TakeSamples().empty());  // taken once
}

TEST(ImuModel, RateAbovePhysicsIsAnError) {
  World w = World::FromString(kStill, "still.xml");
  try {
    ImuModel imu(w, 600, {}, 1);
    FAIL();
  } catch (const SimError& e) {
    EXPECT_NE(std::string(e.what()).find("above the physics rate"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(ImuModel(w, 500, {}, 1));
}

}  // namespace
}  // namespace ratsim::sim
