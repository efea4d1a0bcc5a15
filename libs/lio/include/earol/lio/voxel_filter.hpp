#pragma once
/// \file
/// Scan downsampling with the first return per voxel (which keeps its real time stamp, so
/// that only the kept points need deskewing; `Config::voxel_centroids = false`; the default
/// centroids come from mapping::VoxelDownsampler), and the adaptive voxel size of EAROL
/// Eq. (12).
///
/// Eq. (12), d_new = d_old·exp(−η (N_current − N_target)/N_target), with N a *density*
/// (raw points per occupied voxel at the current size, docs/paper-notes.md): a dense scan gets
/// finer voxels, a sparse (degenerate, open) one coarser. For points on surfaces N ∝ d², so the
/// controller contracts to the size where N = N_target.

#include <cstdint>
#include <vector>

#include "earol/lio/nav_state.hpp"
#include "earol/mapping/voxel_key.hpp"

namespace earol::lio {

/// Reusable voxel filter (its table keeps its memory between scans).
class VoxelFilter {
 public:
  /// Indices into `points` of the kept points (first per voxel), in input order. Also
  /// reports the number of occupied voxels. Non-finite points are skipped.
  const std::vector<std::uint32_t>& filter(const std::vector<Vec3>& points, double voxel_m);

  std::size_t occupied_voxels() const { return kept_.size(); }

 private:
  mapping::VoxelTable<std::uint8_t> table_;
  std::vector<std::uint32_t> kept_;
};

/// EAROL Eq. (12), clamped to [d_min, d_max].
double adapt_voxel_size(double d_old, double density, double target_density, double eta,
                        double d_min, double d_max);

}  // namespace earol::lio
