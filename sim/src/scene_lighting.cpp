#include "scene_lighting.h"

#include <cmath>

namespace ratsim::sim {

SceneLighting::SceneLighting(const World& world) : loaded_(GetLighting(world)) {}

LightingEffect SceneLighting::Apply(World& world, const std::vector<const Event*>& active) {
  LightingEffect effect;
  SetLighting(world, loaded_);
  saved_dirs_.assign(static_cast<size_t>(world.model()->nlight), {});
  for (int i = 0; i < world.model()->nlight; ++i) {
    for (int k = 0; k < 3; ++k) saved_dirs_[i][k] = world.model()->light_dir[3 * i + k];
  }
  for (const Event* e : active) {
    switch (e->kind) {
      case EventKind::kLightsOff:
        SwitchOffAllLights(world);
        effect.skybox = false;
        effect.lights_on = false;
        effect.light_gain = 0;
        break;
      case EventKind::kLightGain: {
        Lighting l = GetLighting(world);
        for (auto& s : l.lights) s = Scaled(s, e->value);
        l.headlight = Scaled(l.headlight, e->value);
        SetLighting(world, l);
        effect.light_gain *= e->value;
        break;
      }
      case EventKind::kSun: {
        const int id = world.LightId(e->target);
        const double n = std::sqrt(e->vector[0] * e->vector[0] + e->vector[1] * e->vector[1] +
                                   e->vector[2] * e->vector[2]);
        for (int k = 0; k < 3; ++k) world.model()->light_dir[3 * id + k] = e->vector[k] / n;
        if (e->value > 0) SetLight(world, id, Scaled(GetLight(world, id), e->value));
        break;
      }
      case EventKind::kInterference:
      case EventKind::kFrameFault:
      case EventKind::kSilent:
        break;
    }
  }
  return effect;
}

void SceneLighting::Restore(World& world) const {
  SetLighting(world, loaded_);
  for (int i = 0; i < world.model()->nlight && i < static_cast<int>(saved_dirs_.size()); ++i) {
    for (int k = 0; k < 3; ++k) world.model()->light_dir[3 * i + k] = saved_dirs_[i][k];
  }
}

}  // namespace ratsim::sim
