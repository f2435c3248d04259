#include "imu_model.h"

#include <cmath>
#include <string>

#include "ratsim/sim/seeded_random.h"

namespace ratsim::sim {

ImuNoise::ImuNoise(const ImuNoiseConfig& config, double rate_hz, std::uint64_t seed)
    : config_(config), root_rate_(std::sqrt(rate_hz)), rng_(seed) {}

void ImuNoise::Measure(ImuSample* s) {
  const ImuNoiseConfig& n = config_;
  const double root_rate = root_rate_;
  auto measure = [&](const std::array<double, 3>& truth, double density, double walk,
                     std::array<double, 3>* bias, std::array<double, 3>* out) {
    for (int k = 0; k < 3; ++k) (*bias)[k] += walk / root_rate * Gaussian(rng_);
    for (int k = 0; k < 3; ++k) {
      (*out)[k] = truth[k] + (*bias)[k] + density * root_rate * Gaussian(rng_);
    }
  };
  measure(s->true_gyro_rad_per_s, n.gyro_noise_density, n.gyro_random_walk, &gyro_bias_,
          &s->gyro_rad_per_s);
  measure(s->true_accel_m_per_s2, n.accel_noise_density, n.accel_random_walk, &accel_bias_,
          &s->accel_m_per_s2);
}

ImuModel::ImuModel(const World& world, double rate_hz, const ImuNoiseConfig& noise,
                   std::uint64_t seed)
    : rate_hz_(rate_hz), noise_(noise, rate_hz, seed) {
  const double physics_hz = 1.0 / world.timestep_s();
  if (rate_hz > physics_hz * (1 + 1e-9)) {
    throw SimError("imu_rate_hz " + std::to_string(rate_hz) + " is above the physics rate (" +
                   std::to_string(physics_hz) + " Hz)");
  }
  site_ = world.SiteId("imu");
  data_.reset(mj_makeData(world.model()));
  if (!data_) throw SimError(world.source() + ": could not allocate the IMU's data");
  next_s_ = 1.0 / rate_hz;
}

void ImuModel::AfterStep(const World& world) {
  // The sample nearest to its nominal time: the first step ending at most half a step before it
  // (a tie goes to the earlier step, whatever the rounding of the accumulated time).
  if (world.time_s() >= next_s_ - (0.5 + 1e-6) * world.timestep_s()) {
    pending_.push_back(Sample(world));
    ++taken_;
    next_s_ = static_cast<double>(taken_ + 1) / rate_hz_;
  }
}

std::vector<ImuSample> ImuModel::TakeSamples() {
  std::vector<ImuSample> samples = std::move(pending_);
  pending_.clear();
  return samples;
}

ImuSample ImuModel::Sample(const World& world) {
  const mjModel* m = world.model();
  const mjData* d = world.data();
  const double dt = world.timestep_s();
  // mj_step computed the derived quantities before integrating, so the world's still describe
  // the step's start: the site's world velocity then. The copy gets the step's end.
  mjtNum before[6], after[6], local[6];
  mj_objectVelocity(m, d, mjOBJ_SITE, site_, before, 0);
  mjData* e = data_.get();
  e->time = d->time;
  mju_copy(e->qpos, d->qpos, m->nq);
  mju_copy(e->qvel, d->qvel, m->nv);
  mju_copy(e->mocap_pos, d->mocap_pos, 3 * m->nmocap);
  mju_copy(e->mocap_quat, d->mocap_quat, 4 * m->nmocap);
  mj_kinematics(m, e);
  mj_comPos(m, e);
  mj_comVel(m, e);
  mj_objectVelocity(m, e, mjOBJ_SITE, site_, after, 0);
  mj_objectVelocity(m, e, mjOBJ_SITE, site_, local, 1);
  const mjtNum* r = e->site_xmat + 9 * site_;  // world from site, row-major
  // Specific force: the site's acceleration over the step (difference of its world velocity)
  // minus gravity, in the site's axes at the step's end.
  mjtNum force_world[3];
  for (int k = 0; k < 3; ++k) force_world[k] = (after[3 + k] - before[3 + k]) / dt - m->opt.gravity[k];
  ImuSample s;
  s.time_s = world.time_s();
  for (int k = 0; k < 3; ++k) {
    s.true_gyro_rad_per_s[k] = local[k];
    s.true_accel_m_per_s2[k] =
        r[k] * force_world[0] + r[3 + k] * force_world[1] + r[6 + k] * force_world[2];
  }
  noise_.Measure(&s);
  return s;
}

}  // namespace ratsim::sim
