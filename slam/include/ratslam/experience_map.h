// Experience map: a graph of experiences (pose cell pose + local view cell + map pose) joined by
// links that store the odometric displacement between them, relaxed every frame so that the map
// poses agree with the link measurements.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "ratslam/angles.h"
#include "ratslam/params.h"
#include "ratslam/pose_cells.h"
#include "ratslam/serialization.h"

namespace ratslam {

struct Experience {
  double x_m = 0, y_m = 0, th_rad = 0;  // map pose
  PoseCellPose pose_cells;              // pose cell state when the experience was made
  int template_id = -1;                 // local view cell
  std::vector<int> links;               // indices into ExperienceMap::links() touching it
};

// Link from -> to, measured in the frame of `from`.
struct Link {
  int from = -1, to = -1;
  double distance_m = 0;
  double heading_rad = 0;  // direction of `to` seen from `from`, relative to from's heading
  double facing_rad = 0;   // heading of `to` relative to from's heading
};

class ExperienceMap {
 public:
  explicit ExperienceMap(const ExperienceMapParams& params);

  // Dead reckoning since the current experience.
  void Integrate(double translation_m, double rotation_rad);
  // New experience at the dead-reckoned pose, linked from the current one; becomes current.
  int Create(const PoseCellPose& pose_cells, int template_id);
  // Links the current experience to an existing one (a loop closure or a revisit) unless
  // already linked, and makes it current.
  void MoveTo(int id);
  // Graph relaxation: `loops` passes over every link, each moving both ends toward agreement.
  // A pass that moves no pose by a single bit is a fixed point: every later pass would repeat it
  // exactly, so Relax stops there, and does nothing at all until an experience or link is added.
  // The poses are those of all `loops` passes, bit for bit. With params.settle_tolerance above 0,
  // a pass that moves no pose by more than it settles the map the same way (the poses then
  // differ from all passes' by up to a few hundred times the tolerance: 0.17 um at 1e-9 on
  // lab_short, docs/benchmarks.md). With params.max_link_updates above 0, a call corrects at
  // most that many links: a pass it cuts short goes on at the next call from the link it
  // stopped at (the settle test then runs at the end of the whole pass, and a pass the map grew
  // during settles nothing). Below the budget the poses are those of all `loops` passes.
  void Relax(int loops);
  // Passes Relax has completed, passes it skipped at a fixed point, and calls the budget cut
  // short (since construction or Load).
  int64_t relax_passes() const { return relax_passes_; }
  int64_t relax_passes_skipped() const { return relax_passes_skipped_; }
  int64_t relax_frames_limited() const { return relax_frames_limited_; }

  int current() const { return current_; }
  int size() const { return static_cast<int>(experiences_.size()); }
  const Experience& experience(int id) const { return experiences_.at(id); }
  const std::vector<Experience>& experiences() const { return experiences_; }
  const std::vector<Link>& links() const { return links_; }
  // Pose the vehicle is at now: current experience plus dead reckoning.
  void CurrentPose(double* x_m, double* y_m, double* th_rad) const;
  const ExperienceMapParams& params() const { return params_; }
  // Heap bytes the experiences and links hold (vector capacities).
  size_t MemoryBytes() const;

  void Save(BinaryWriter& w) const;
  void Load(BinaryReader& r);

 private:
  bool Linked(int a, int b) const;
  void AddLink(int from, int to);
  void BeginPass();
  void EndPass();

  ExperienceMapParams params_;
  std::vector<Experience> experiences_;
  std::vector<Link> links_;
  int current_ = -1;
  // The last pass moved nothing (or no pose by more than settle_tolerance) and nothing
  // was added since. Saved with the map, so a resumed run relaxes as the uninterrupted one.
  bool settled_ = false;
  std::vector<std::array<double, 3>> pass_start_;  // poses before a pass (settle_tolerance > 0)
  // The pass in progress: the next link it corrects (0 between passes), the OR of the bits it
  // changed, and whether the map stayed as it was when the pass began. Saved with the map.
  int64_t link_cursor_ = 0;
  uint64_t pass_moved_bits_ = 0;
  bool pass_clean_ = true;
  int64_t relax_passes_ = 0, relax_passes_skipped_ = 0, relax_frames_limited_ = 0;
  // Map-frame displacement and heading since the current experience.
  double dx_m_ = 0, dy_m_ = 0, heading_rad_ = 0;
};

}  // namespace ratslam
