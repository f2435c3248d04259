// The outdoor worlds' sun: the direction a sun at a given elevation and azimuth shines along, so
// programs that move the sun after loading (tools/measure) light the world as the generator does.
#pragma once

namespace ratsim::worlds::outdoor {

// Direction the sun shines along (towards the ground), a unit vector; `azimuth_deg` 0 = from +x,
// counter-clockwise.
void SunDirection(double elevation_deg, double azimuth_deg, double dir[3]);

}  // namespace ratsim::worlds::outdoor
