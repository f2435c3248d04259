#include "ratsim/sim/lights.h"

#include <cmath>
#include <string>

namespace ratsim::sim {
namespace {

void CheckLightId(const World& world, int light_id) {
  if (light_id < 0 || light_id >= world.model()->nlight) {
    throw SimError(world.source() + ": no light with id " + std::to_string(light_id) +
                   " (the model has " + std::to_string(world.model()->nlight) + ")");
  }
}

void CheckColour(const std::array<float, 3>& c, const char* what) {
  for (float v : c) {
    if (!std::isfinite(v) || v < 0) {
      throw SimError(std::string("light: ") + what + " colour must be finite and >= 0");
    }
  }
}

void CheckState(const LightState& s) {
  CheckColour(s.ambient, "ambient");
  CheckColour(s.diffuse, "diffuse");
  CheckColour(s.specular, "specular");
}

void Read(const float* src, std::array<float, 3>* dst) {
  for (size_t i = 0; i < 3; ++i) (*dst)[i] = src[i];
}

void Write(const std::array<float, 3>& src, float* dst) {
  for (size_t i = 0; i < 3; ++i) dst[i] = src[i];
}

}  // namespace

LightState GetLight(const World& world, int light_id) {
  CheckLightId(world, light_id);
  const mjModel* m = world.model();
  LightState s;
  s.on = m->light_active[light_id] != 0;
  Read(m->light_ambient + 3 * light_id, &s.ambient);
  Read(m->light_diffuse + 3 * light_id, &s.diffuse);
  Read(m->light_specular + 3 * light_id, &s.specular);
  return s;
}

void SetLight(World& world, int light_id, const LightState& state) {
  CheckLightId(world, light_id);
  CheckState(state);
  mjModel* m = world.model();
  m->light_active[light_id] = state.on ? 1 : 0;
  Write(state.ambient, m->light_ambient + 3 * light_id);
  Write(state.diffuse, m->light_diffuse + 3 * light_id);
  Write(state.specular, m->light_specular + 3 * light_id);
}

void SetLightOn(World& world, int light_id, bool on) {
  CheckLightId(world, light_id);
  world.model()->light_active[light_id] = on ? 1 : 0;
}

LightState GetHeadlight(const World& world) {
  const auto& h = world.model()->vis.headlight;
  LightState s;
  s.on = h.active != 0;
  Read(h.ambient, &s.ambient);
  Read(h.diffuse, &s.diffuse);
  Read(h.specular, &s.specular);
  return s;
}

void SetHeadlight(World& world, const LightState& state) {
  CheckState(state);
  auto& h = world.model()->vis.headlight;
  h.active = state.on ? 1 : 0;
  Write(state.ambient, h.ambient);
  Write(state.diffuse, h.diffuse);
  Write(state.specular, h.specular);
}

LightState Scaled(const LightState& state, double gain) {
  if (!std::isfinite(gain) || gain < 0) throw SimError("light: gain must be finite and >= 0");
  LightState s = state;
  const float g = static_cast<float>(gain);
  for (size_t i = 0; i < 3; ++i) {
    s.ambient[i] *= g;
    s.diffuse[i] *= g;
    s.specular[i] *= g;
  }
  return s;
}

Lighting GetLighting(const World& world) {
  Lighting l;
  for (int i = 0; i < world.model()->nlight; ++i) l.lights.push_back(GetLight(world, i));
  l.headlight = GetHeadlight(world);
  return l;
}

void SetLighting(World& world, const Lighting& lighting) {
  if (static_cast<int>(lighting.lights.size()) != world.model()->nlight) {
    throw SimError(world.source() + ": lighting has " + std::to_string(lighting.lights.size()) +
                   " lights, the model " + std::to_string(world.model()->nlight));
  }
  for (const LightState& s : lighting.lights) CheckState(s);
  CheckState(lighting.headlight);
  for (int i = 0; i < world.model()->nlight; ++i) {
    SetLight(world, i, lighting.lights[static_cast<size_t>(i)]);
  }
  SetHeadlight(world, lighting.headlight);
}

void SwitchOffAllLights(World& world) {
  for (int i = 0; i < world.model()->nlight; ++i) SetLightOn(world, i, false);
  // One active black light suppresses the renderer's fallback ambient.
  SetHeadlight(world, LightState{true, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}});
}

}  // namespace ratsim::sim
