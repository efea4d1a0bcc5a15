#pragma once
/// \file
/// Voxel downsampling of a scan (issue 4 part 4) and the paper's adaptive voxel filter
/// (issue 5 part 5, EAROL Sec. IV: d_new = d_old·exp(−η (N_current − N_target)/N_target)).
///
/// Representative of a voxel: by default the input point nearest to the voxel's centre —
/// a real measured point (no blurring of edges and corners, and its index maps back to
/// the raw point: range, time, intensity for the residual's noise model). The centroid
/// (what pcl::VoxelGrid outputs) is available as an option. Either way the set of occupied
/// voxels is the same as pcl::VoxelGrid's for the same edge (grid anchored at the origin;
/// PCL computes keys in float, so inputs must be float-representable for bit-equal keys).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "earol/mapping/voxel_key.hpp"

namespace earol::mapping {

/// Which point stands for a voxel.
enum class VoxelRepresentative {
  kNearestToCenter,  ///< the input point nearest to the voxel centre (default)
  kCentroid,         ///< the mean of the voxel's input points
  kFirst,            ///< the first input point of the voxel (keeps its own time stamp: the LIO
                     ///< deskews only the kept points)
};

/// Downsampler with buffers reused across calls (no allocation once warmed up).
class VoxelDownsampler {
 public:
  /// One representative per occupied voxel of edge `voxel_size_m` in `out` (cleared first),
  /// in the order the voxels are first met. If `indices` is given it receives, per output
  /// point, the index of the representative input point (kNearestToCenter, kFirst) or of the
  /// first input point of the voxel (kCentroid). Non-finite points are skipped. Throws
  /// earol::Error if voxel_size_m is not positive and finite.
  void apply(const std::vector<Eigen::Vector3d>& points, double voxel_size_m,
             std::vector<Eigen::Vector3d>& out, std::vector<std::uint32_t>* indices = nullptr,
             VoxelRepresentative representative = VoxelRepresentative::kNearestToCenter);

  /// Number of finite input points of the last apply() (the density numerator).
  std::size_t last_num_finite() const { return last_num_finite_; }

 private:
  struct Cell {
    std::uint32_t index = 0;  ///< representative / first input point
    std::uint32_t count = 0;
    double best_d2 = 0.0;  ///< squared distance of the representative to the centre
  };
  VoxelTable<std::uint32_t> table_;  ///< voxel → cell index
  std::vector<Cell> cells_;
  std::vector<Eigen::Vector3d> sums_;
  std::size_t last_num_finite_ = 0;
};

/// One-shot convenience (allocates its buffers; prefer a VoxelDownsampler in a loop).
std::vector<Eigen::Vector3d> voxel_downsample(
    const std::vector<Eigen::Vector3d>& points, double voxel_size_m,
    VoxelRepresentative representative = VoxelRepresentative::kNearestToCenter);

/// Parameters of the adaptive voxel filter.
struct AdaptiveVoxelFilterConfig {
  double initial_size_m = 0.5;  ///< d at the first scan [m]
  double min_size_m = 0.1;      ///< lower clamp of d [m]
  double max_size_m = 2.0;      ///< upper clamp of d [m]
  double target_density = 4.0;  ///< N_target: input points per occupied voxel [1]
  double gain = 0.3;            ///< η [1]; the loop is stable for η·α < 2 where N ∝ d^α
                                ///< (α ≈ 2 on surfaces), monotone for η·α < 1

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// EAROL's adaptive voxel filter. docs/paper-notes.md "Adaptive voxel": N is a density — the input
/// points per occupied voxel at the current edge — so a dense scan shrinks the voxels and a
/// sparse (often degenerate) one grows them, "lowering the resolution in degenerate areas".
/// Each scan is filtered at the current edge d_old; the measured density then sets the edge
/// for the next scan (one downsampling pass per scan).
class AdaptiveVoxelFilter {
 public:
  using Config = AdaptiveVoxelFilterConfig;

  explicit AdaptiveVoxelFilter(const Config& config = Config{});

  /// Downsamples `points` at voxel_size_m() into `out` (see VoxelDownsampler::apply), then
  /// updates the edge: d ← clamp(d·exp(−η (N − N_target)/N_target), d_min, d_max). An input
  /// without finite points leaves the edge unchanged.
  void filter(const std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& out,
              std::vector<std::uint32_t>* indices = nullptr);

  /// The edge the next scan will be filtered with [m].
  double voxel_size_m() const { return size_m_; }
  /// The edge the last scan was filtered with [m].
  double last_size_m() const { return last_size_m_; }
  /// N_current of the last scan (input points per occupied voxel), 0 before any.
  double last_density() const { return last_density_; }
  /// Back to initial_size_m.
  void reset();
  const Config& config() const { return config_; }

 private:
  Config config_;
  VoxelDownsampler downsampler_;
  double size_m_ = 0.0;
  double last_size_m_ = 0.0;
  double last_density_ = 0.0;
};

/// One step of the paper's update law (EAROL Sec. IV, adaptive voxel), clamped.
double adaptive_voxel_size(double d_old_m, double density, const AdaptiveVoxelFilterConfig& config);

}  // namespace earol::mapping
