// The campus world (the fusion paper's second experiment): a mixed indoor-outdoor loop of about 215
// m. A building with two parallel 40 m corridors (office doors of seeded paints, wall sections of
// distinct tones, notice boards, posters, windows, a few one-off landmarks), a cross corridor and
// a lobby opens through two doorways onto a courtyard with paved paths, lawns, trees, hedges,
// benches, lamp posts, landmarks along the path (sculptures, bike rack, kiosk, fountain) and
// surrounding buildings of different facade tones. Day: a directional sun, sky and the corridor
// lights; night: sun off, street lamps on, corridor lights on (render with RenderOptions::skybox =
// false). Static scenery is merged into a few mesh geoms; invisible boxes (geom group 4) carry the
// collisions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "ratsim/sim/world.h"
#include "ratsim/worlds/world_catalog.h"

namespace ratsim::worlds {

std::string CampusMjcf(std::uint64_t seed, const std::filesystem::path& asset_dir);
WorldRoute CampusRoute();

// Night: sun off, street lamps on, dim ambient; corridor lights stay on.
void CampusNight(sim::World& world);
// Day: the lights of the loaded model.
void CampusDay(sim::World& world);

}  // namespace ratsim::worlds
