// Each world with the vehicle and sensors of the seed it stands for: the quadrotor with two
// ~170-degree cameras over the park (000), the car's windshield camera in the suburb (001), the
// Pioneer-like robot with RGB-D, laser and sonar in the lab and on the campus (002).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "ratsim/sim/simulation.h"
#include "ratsim/worlds/world_catalog.h"

namespace ratsim {

struct WorldSetup {
  sim::SimulationConfig simulation;
  worlds::WorldRoute route;
  double settle_s = 1;  // time before the vehicle is under way (the quadrotor takes off)
};

// Throws InputError for an unknown world or variant.
WorldSetup DefaultWorldSetup(const std::string& world, std::uint64_t seed,
                             const std::filesystem::path& asset_dir, const std::string& variant = "");

}  // namespace ratsim
