// The catalog of generated worlds: MJCF text by name and seed, and the route each world was
// built around. Worlds write their generated textures (PNG) into asset_dir at generation time and
// reference them by absolute path, so the returned MJCF loads with World::FromString. The same
// name, seed and asset_dir give identical MJCF text and identical images.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ratsim/sim/renderer.h"
#include "ratsim/sim/route.h"
#include "ratsim/sim/world.h"

namespace ratsim::worlds {

// Names of all worlds, in a fixed order.
std::vector<std::string> WorldNames();

// MJCF of world `name` for `seed`; creates asset_dir if needed. Throws std::invalid_argument for
// an unknown name.
std::string WorldMjcf(const std::string& name, std::uint64_t seed,
                      const std::filesystem::path& asset_dir);

// The route a world was laid out for, ready for sim::Route / sim::RoutePlan. The route does not
// depend on the seed: generated contents keep clear of it for every seed.
struct WorldRoute {
  std::vector<sim::Waypoint> waypoints;
  sim::RouteOptions options;
  sim::RouteVariation variation;   // suggested lap-to-lap variation
  double camera_height_m = 0.5;    // onboard camera above the floor / ground
  double camera_fovy_deg = 45;
  double place_tolerance_m = 1.0;  // a recalled place within this distance counts as correct
  double frame_spacing_m = 0.07;   // suggested travel between camera frames
  double speed_m_per_s = 0.4;      // typical vehicle speed on the route
};
// Throws std::invalid_argument for an unknown name.
WorldRoute WorldRouteOf(const std::string& name);

// --- Variants, post-load hook, several routes per world -------------------------------------
// A world's variant, "" = its default. suburb: "day1" (default) or "weeks_later" (the same
// streets, houses and trees; the parked cars are elsewhere). park: "aliased" (the same terrain,
// loop, lamps and mast, but one grass tile repeated, identical trees on a 5 x 6 m grid and
// identical buildings: as poor in landmarks as Milford et al. 2011's park). Unknown variants throw
// std::invalid_argument.
struct WorldOptions {
  std::string variant;
};
std::string WorldMjcf(const std::string& name, std::uint64_t seed,
                      const std::filesystem::path& asset_dir, const WorldOptions& options);
std::vector<std::string> WorldVariants(const std::string& name);

// Work that MJCF cannot express in MuJoCo 2.2.2, done after loading: fills heightfield data
// (park terrain). Call once on every World loaded from WorldMjcf(name, seed, ...), before
// stepping or rendering; then push the heightfields to each renderer (UploadHeightFields).
// A no-op for worlds without such work.
void FinishWorld(sim::World& world, const std::string& name, std::uint64_t seed);
void UploadHeightFields(const sim::World& world, sim::Renderer& renderer);
// WorldMjcf + World::FromString + FinishWorld.
sim::World LoadWorld(const std::string& name, std::uint64_t seed,
                     const std::filesystem::path& asset_dir, const WorldOptions& options = {});

// Route names of a world, the default (WorldRouteOf(name)) first. suburb: "tour" (a few km with
// loops and intersections) and "loop" (a closed section of it, for place recognition).
std::vector<std::string> WorldRouteNames(const std::string& name);
WorldRoute WorldRouteOf(const std::string& name, const std::string& route);

}  // namespace ratsim::worlds
