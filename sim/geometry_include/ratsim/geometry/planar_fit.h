// Planar fits used by the evaluation and the reports: the similarity aligning a map onto truth
// and the minimum bounding circle. Points are (x, y) pairs.
#pragma once

#include <array>
#include <vector>

namespace ratsim::geometry {

// 2-D similarity (scale, rotation, translation) mapping points a onto b in the least-squares
// sense: b ~ s R a + t. With fewer than two distinct points it is the identity.
struct Similarity2 {
  double scale = 1, angle_rad = 0, tx = 0, ty = 0;
  std::array<double, 2> Apply(double x, double y) const;
};
// Uses the first min(a.size(), b.size()) pairs.
Similarity2 FitSimilarity(const std::vector<std::array<double, 2>>& a,
                          const std::vector<std::array<double, 2>>& b);

struct Circle {
  double cx = 0, cy = 0, r = 0;
};
// Smallest circle containing every point (Welzl's algorithm, iterative move-to-front form, on a
// deterministically shuffled copy: expected O(n), exact up to rounding). Empty input gives r = 0
// at the origin; one point gives r = 0 at that point.
Circle MinBoundingCircle(std::vector<std::array<double, 2>> points);

}  // namespace ratsim::geometry
