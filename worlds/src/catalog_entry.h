// One world of the catalog: how world_catalog.cpp builds, finishes and routes it. Each world's
// source file defines a function returning its entry; world_catalog.cpp lists them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ratsim/worlds/world_catalog.h"

namespace ratsim::worlds {

struct CatalogEntry {
  std::string name;
  std::function<std::string(std::uint64_t seed, const std::filesystem::path& asset_dir,
                            const WorldOptions& options)>
      mjcf;
  // Post-load work (heightfield data); may be empty.
  std::function<void(sim::World& world, std::uint64_t seed)> finish;
  // Route names, the default first, and the routes by name.
  std::vector<std::string> routes;
  std::function<WorldRoute(const std::string& route)> route;
  std::vector<std::string> variants;  // accepted WorldOptions::variant values ("" always is)
};

// Outdoor worlds (park.cpp, suburb.cpp).
CatalogEntry ParkEntry();
CatalogEntry SuburbEntry();

// Indoor worlds (lab.cpp, campus.cpp).
CatalogEntry LabEntry();
CatalogEntry CampusEntry();

}  // namespace ratsim::worlds
