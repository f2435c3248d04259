// Switching and colouring a world's lights. Changes take effect at the next render (MuJoCo reads
// m->light_* and m->vis.headlight at mjv_updateScene).
//
// Darkness trap (MuJoCo 2.2.2): with NO active light the renderer adds a 0.3 global ambient, so
// switching every light off makes the frame brighter. SwitchOffAllLights keeps the headlight
// active with zero colours instead; render with RenderOptions::skybox = false as well, since the
// skybox is unlit. Emissive materials still glow, as they should.
#pragma once

#include <array>
#include <vector>

#include "ratsim/sim/world.h"

namespace ratsim::sim {

struct LightState {
  bool on = true;
  std::array<float, 3> ambient = {0, 0, 0};
  std::array<float, 3> diffuse = {0, 0, 0};
  std::array<float, 3> specular = {0, 0, 0};
};

// Model light `light_id` (throws SimError if out of range).
LightState GetLight(const World& world, int light_id);
// Throws SimError for a bad id or a negative or non-finite colour; values above 1 are allowed.
void SetLight(World& world, int light_id, const LightState& state);
void SetLightOn(World& world, int light_id, bool on);

// The camera-mounted headlight (m->vis.headlight).
LightState GetHeadlight(const World& world);
void SetHeadlight(World& world, const LightState& state);

// Colours times gain (an intensity change relative to a saved state; on/off unchanged).
LightState Scaled(const LightState& state, double gain);

// All lights of a world, to save and restore around a lighting event.
struct Lighting {
  std::vector<LightState> lights;  // by light id
  LightState headlight;
};
Lighting GetLighting(const World& world);
// Throws SimError if the light count differs from the model's.
void SetLighting(World& world, const Lighting& lighting);

// Real darkness: every model light off, the headlight on with zero colours (see the trap above).
void SwitchOffAllLights(World& world);

}  // namespace ratsim::sim
