// A scenario simulated live as a FrameSource: the world attached, the vehicle under way after
// settle_s, frames until the scenario's duration or lap count is reached.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>

#include "ratsim/scenarios/scenario.h"
#include "ratsim/sim/frame_source.h"
#include "ratsim/sim/simulation.h"

namespace ratsim::scenarios {

class SimulatedSource : public sim::FrameSource {
 public:
  // Generates the world into asset_dir. Throws ScenarioError / sim::SimError.
  SimulatedSource(const Scenario& scenario, const std::filesystem::path& asset_dir);
  const sim::StreamInfo& info() const override { return info_; }
  std::optional<sim::SensorFrame> Next() override;

  // Frames the scenario should give (for progress), from its duration or laps and speed.
  std::int64_t expected_frames() const { return expected_; }
  // Simulated seconds since the vehicle got under way.
  double under_way_s() const;
  sim::Simulation& simulation() { return *simulation_; }

 private:
  Scenario scenario_;
  std::unique_ptr<sim::Simulation> simulation_;
  sim::StreamInfo info_;
  double end_s_ = 0;        // no frame at or after this time
  double end_distance_m_ = 0;  // no frame at or beyond this route distance (laps)
  std::int64_t expected_ = 0;
  bool done_ = false;
};

// The scenario's simulation as a stream (SimulatedSource), read ahead `prefetch_frames` frames on
// a thread of its own (sim::PrefetchSource) when above 0: the same frames, to the byte. Read
// ahead, the simulation draws its cameras one after another on that thread (render.threads 1),
// so GL is only ever used by one thread: two contexts drawing on two threads while the system
// worked on a third crashed inside llvmpipe (docs/STATUS.md, session 12). Wrap a SimulatedSource
// in a PrefetchSource through this, not by hand. expected_frames, if given, gets
// SimulatedSource::expected_frames(). Throws as SimulatedSource does.
std::unique_ptr<sim::FrameSource> MakeSimulatedSource(const Scenario& scenario,
                                                      const std::filesystem::path& asset_dir,
                                                      int prefetch_frames = 0,
                                                      std::int64_t* expected_frames = nullptr);

}  // namespace ratsim::scenarios
