// Each world with the vehicle and sensors of the paper it stands for: the quadrotor with two
// ~170-degree cameras over the park (Milford et al. 2011), the car's windshield camera in the
// suburb (Milford & Wyeth 2010), the Pioneer-like robot with RGB-D, laser and sonar in the lab
// and on the campus (the fusion paper). Scenario
// files start from these and override what they name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "ratsim/sim/simulation.h"
#include "ratsim/worlds/world_catalog.h"

namespace ratsim::scenarios {

// A scenario or world request is wrong (unknown name, bad field, value out of range). The
// message is one line naming the file, line and field where there is one.
struct ScenarioError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct WorldSetup {
  sim::SimulationConfig simulation;  // everything but world_mjcf / on_load (AttachWorld)
  worlds::WorldRoute route;
  double settle_s = 1;  // time before the vehicle is under way (the quadrotor takes off)
};

// The paper's vehicle, sensors, rates and route for `world` (route "": the world's default).
// Throws ScenarioError for an unknown world or route.
WorldSetup DefaultWorldSetup(const std::string& world, const std::string& route = "");

// Generates the world's MJCF (textures into asset_dir) and its post-load hook into `config`.
// Throws ScenarioError for an unknown world or variant.
void AttachWorld(const std::string& world, std::uint64_t world_seed, const std::string& variant,
                 const std::filesystem::path& asset_dir, sim::SimulationConfig* config);

// Both, with one seed for world, route variation and noise (render, benchmarks).
WorldSetup DefaultWorldSetup(const std::string& world, std::uint64_t seed,
                             const std::filesystem::path& asset_dir, const std::string& variant = "");

}  // namespace ratsim::scenarios
