// Pictures of a run: the experience map (nodes and links) over the ground-truth path.
#pragma once

#include <array>
#include <filesystem>
#include <vector>

#include "ratslam/experience_map.h"
#include "ratsim/geometry/planar_fit.h"

namespace ratsim {

// The similarity fit lives with the evaluation (map accuracy uses it too).
using geometry::FitSimilarity;
using geometry::Similarity2;

// Draws experiences (dots) and links (lines), transformed by `align`, over `truth` (grey line;
// may be empty) into a PNG of side size_px. Throws std::runtime_error if it cannot be written.
void DrawExperienceMap(const ratslam::ExperienceMap& map, const Similarity2& align,
                       const std::vector<std::array<double, 2>>& truth,
                       const std::filesystem::path& png, int size_px = 800);

}  // namespace ratsim
