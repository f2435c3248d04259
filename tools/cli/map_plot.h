// Pictures of a run: the experience map (nodes and links) over the ground-truth path.
#pragma once

#include <array>
#include <filesystem>
#include <vector>

#include "ratslam/experience_map.h"

namespace ratsim {

// 2-D similarity (scale, rotation, translation) mapping points a onto b in the least-squares
// sense: b ~ s R a + t. With fewer than two distinct points it is the identity.
struct Similarity2 {
  double scale = 1, angle_rad = 0, tx = 0, ty = 0;
  std::array<double, 2> Apply(double x, double y) const;
};
Similarity2 FitSimilarity(const std::vector<std::array<double, 2>>& a,
                          const std::vector<std::array<double, 2>>& b);

// Draws experiences (dots) and links (lines), transformed by `align`, over `truth` (grey line;
// may be empty) into a PNG of side size_px. Throws std::runtime_error if it cannot be written.
void DrawExperienceMap(const ratslam::ExperienceMap& map, const Similarity2& align,
                       const std::vector<std::array<double, 2>>& truth,
                       const std::filesystem::path& png, int size_px = 800);

}  // namespace ratsim
