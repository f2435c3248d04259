#include "ratsim/scenarios/scenario_source.h"

#include <cmath>

#include "ratsim/sim/prefetch_source.h"

namespace ratsim::scenarios {
SimulatedSource::SimulatedSource(const Scenario& scenario, const std::filesystem::path& asset_dir)
    : scenario_(scenario) {
  simulation_ = std::make_unique<sim::Simulation>(SimulationOf(scenario, asset_dir));
  simulation_->AdvanceTo(scenario.settle_s);
  const double inf = std::numeric_limits<double>::infinity();
  end_s_ = scenario.duration_s > 0 ? scenario.settle_s + scenario.duration_s : inf;
  const double lap_m = simulation_->plan().route().length_m();
  end_distance_m_ = scenario.laps > 0 ? scenario.laps * lap_m : inf;
  const double rate = scenario.simulation.frame_rate_hz;
  double seconds = scenario.duration_s > 0 ? scenario.duration_s : inf;
  const double speed = scenario.simulation.speed_m_per_s;
  if (scenario.laps > 0 && speed > 0) seconds = std::min(seconds, end_distance_m_ / speed);
  expected_ = std::isfinite(seconds) ? static_cast<std::int64_t>(seconds * rate) : 0;

  info_ = simulation_->stream_info();
  info_.world = scenario.world;
  info_.provenance = "scenario " + scenario.name + (scenario.source.empty() ? "" : " (" + scenario.source.string() + ")");
}

double SimulatedSource::under_way_s() const { return simulation_->time_s() - scenario_.settle_s; }

std::optional<sim::SensorFrame> SimulatedSource::Next() {
  // Half a physics step of slack absorbs rounding in the physics clock.
  const double slack_s = 0.5 * simulation_->world().timestep_s();
  if (done_ || simulation_->next_frame_time_s() >= end_s_ - slack_s) {
    done_ = true;
    return std::nullopt;
  }
  sim::SensorFrame f = simulation_->Next();
  if (f.route_distance_m >= end_distance_m_) {
    done_ = true;
    return std::nullopt;
  }
  return f;
}

std::unique_ptr<sim::FrameSource> MakeSimulatedSource(const Scenario& scenario,
                                                      const std::filesystem::path& asset_dir,
                                                      int prefetch_frames, std::int64_t* expected_frames) {
  Scenario live_scenario = scenario;  // the bytes are the same with any number of render threads
  if (prefetch_frames > 0) live_scenario.simulation.render_threads = 1;
  auto make = [live_scenario, asset_dir, expected_frames]() -> std::unique_ptr<sim::FrameSource> {
    auto live = std::make_unique<SimulatedSource>(live_scenario, asset_dir);
    if (expected_frames) *expected_frames = live->expected_frames();
    return live;
  };
  if (prefetch_frames <= 0) return make();
  // PrefetchSource returns once make() has run on its thread: expected_frames is set by then.
  return std::make_unique<sim::PrefetchSource>(make, prefetch_frames);
}

}  // namespace ratsim::scenarios
