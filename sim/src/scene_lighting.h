// The lighting part of the Simulation: the world's lights as loaded, changed for the frame by the
// lighting events in force (lights_off, light_gain, sun) and put back after the frame's renders.
#pragma once

#include <array>
#include <vector>

#include <mujoco/mujoco.h>

#include "ratsim/sim/events.h"
#include "ratsim/sim/lights.h"
#include "ratsim/sim/world.h"

namespace ratsim::sim {

// What a frame's lighting events did, for SensorFrame and the render options.
struct LightingEffect {
  bool lights_on = true;
  double light_gain = 1;  // product of light_gain values; 0 while lights_off
  bool skybox = true;     // false in darkness: the skybox is unlit
};

class SceneLighting {
 public:
  // Keeps the world's light colours as they are now (loaded), the state every frame starts from.
  explicit SceneLighting(const World& world);
  // Starts from the loaded colours, saves the light directions and applies the lighting events
  // among `active` in their order (other kinds are ignored).
  LightingEffect Apply(World& world, const std::vector<const Event*>& active);
  // Back to the loaded colours and the directions saved by Apply.
  void Restore(World& world) const;

 private:
  Lighting loaded_;
  std::vector<std::array<mjtNum, 3>> saved_dirs_;
};

}  // namespace ratsim::sim
