// The laboratory world (the fusion paper, experiment 1): a 16 x 11 m lab with rows of identical
// desks and chairs, bookshelves, lockers, cabinets, a lab bench, posters of distinct grey levels,
// a whiteboard, blinds, a doorway into a short corridor, six switchable ceiling lights with
// emissive panels, a green exit sign and a dim emergency light. Static scenery is merged into
// three mesh geoms over one generated texture atlas; invisible boxes (geom group 4) carry the
// collisions. The route is a rounded rectangle (about 36 m) around the desk block.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "ratsim/sim/world.h"
#include "ratsim/worlds/world_catalog.h"

namespace ratsim::worlds {

constexpr int kCollisionGeomGroup = 4;  // invisible collision boxes of the indoor worlds

std::string LabMjcf(std::uint64_t seed, const std::filesystem::path& asset_dir);
WorldRoute LabRoute();

// Lights out: every light off (sim::SwitchOffAllLights), the ceiling panels stop glowing, the
// emergency light over the door comes on dimly; the exit sign keeps glowing. Render with
// RenderOptions::skybox = false for real darkness.
void LabLightsOut(sim::World& world);
// Back to the lights of the loaded model.
void LabLightsOn(sim::World& world);

}  // namespace ratsim::worlds
