// Pose cell network: a 3-D continuous attractor over (x', y', theta') that wraps on every axis.
//
// One Step() = local excitation (Gaussian), local inhibition (wider Gaussian, subtracted), global
// inhibition (subtract a constant, clamp at 0) and normalisation to unit total activity. Path
// integration shifts each theta layer by the translation in the direction that layer encodes and
// rotates activity across layers; both split a shift into whole cells (exact circular shift) and a
// fraction (linear interpolation), so steps of any size are handled.
#pragma once

#include <vector>

#include "ratslam/params.h"
#include "ratslam/serialization.h"

namespace ratslam {

// Continuous pose cell coordinates, in cells: x, y in [0, dim_xy), th in [0, dim_th).
struct PoseCellPose {
  double x = 0, y = 0, th = 0;
};

class PoseCellNetwork {
 public:
  explicit PoseCellNetwork(const PoseCellParams& params);

  // All activity in the one cell nearest (x, y, th).
  void Reset(const PoseCellPose& pose);
  // Attractor dynamics: excite, inhibit, global inhibition, normalise.
  void Step();
  // Shifts activity by translation_m along each layer's heading and by rotation_rad across layers.
  void PathIntegrate(double translation_m, double rotation_rad);
  // Adds energy at the cell nearest pose.
  void Inject(const PoseCellPose& pose, double energy);
  // Peak cell refined by circular means over a window around it.
  PoseCellPose BestPose() const;

  // Shortest distance between two poses in cells, wrapping on every axis.
  double Distance(const PoseCellPose& a, const PoseCellPose& b) const;
  // Heading a theta' coordinate encodes, radians in [0, 2 pi).
  double HeadingRad(double th) const;

  double activity(int x, int y, int th) const { return cells_[Index(x, y, th)]; }
  const std::vector<double>& activity() const { return cells_; }
  double Sum() const;
  const PoseCellParams& params() const { return params_; }

  void Save(BinaryWriter& w) const;
  void Load(BinaryReader& r);

 private:
  size_t Index(int x, int y, int th) const {
    return (static_cast<size_t>(th) * params_.dim_xy + y) * params_.dim_xy + x;
  }
  // Separable circular convolution of src along all three axes with a 1-D kernel.
  void Convolve(const std::vector<double>& src, const std::vector<double>& kernel,
                std::vector<double>* dst);
  void Normalise();

  PoseCellParams params_;
  std::vector<double> cells_;
  std::vector<double> excite_kernel_, inhibit_kernel_;  // 1-D, each sums to 1
  std::vector<double> buffer_a_, buffer_b_, buffer_c_;
  // Scratch of Convolve(): wrapped index tables, one padded row, rows/planes that may be nonzero.
  std::vector<int> wrap_xy_, wrap_th_;
  std::vector<double> row_buffer_;
  std::vector<char> live_rows_a_, live_rows_b_, live_planes_;
  // Convolve: per x-pass row the first and last x that may be nonzero; per y-pass plane the
  // first and last row that may be nonzero.
  std::vector<int> row_lo_, row_hi_, plane_lo_, plane_hi_;
};

}  // namespace ratslam
