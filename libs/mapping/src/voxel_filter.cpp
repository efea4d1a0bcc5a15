#include "earol/mapping/voxel_filter.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"

namespace earol::mapping {

void VoxelDownsampler::apply(const std::vector<Eigen::Vector3d>& points, double voxel_size_m,
                             std::vector<Eigen::Vector3d>& out, std::vector<std::uint32_t>* indices,
                             VoxelRepresentative representative) {
  EAROL_CHECK(std::isfinite(voxel_size_m) && voxel_size_m > 0.0,
              "voxel downsampling needs a positive, finite voxel size, got " << voxel_size_m);
  const double inv = 1.0 / voxel_size_m;
  const double max_abs_m = kMaxVoxelCoordinate * voxel_size_m;
  const bool centroid = representative == VoxelRepresentative::kCentroid;
  table_.clear();
  cells_.clear();
  sums_.clear();
  std::size_t finite = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    if (!voxel_key_in_range(p, max_abs_m)) continue;
    ++finite;
    const VoxelKey key = voxel_key(p, inv);
    const auto [slot, created] = table_.try_emplace(key, static_cast<std::uint32_t>(cells_.size()));
    if (centroid) {
      if (created) {
        cells_.push_back(Cell{static_cast<std::uint32_t>(i), 1, 0.0});
        sums_.push_back(p);
      } else {
        ++cells_[*slot].count;
        sums_[*slot] += p;
      }
    } else if (representative == VoxelRepresentative::kFirst) {
      if (created) cells_.push_back(Cell{static_cast<std::uint32_t>(i), 1, 0.0});
      else ++cells_[*slot].count;
    } else {
      const double d2 = (p - voxel_center(key, voxel_size_m)).squaredNorm();
      if (created) {
        cells_.push_back(Cell{static_cast<std::uint32_t>(i), 1, d2});
      } else {
        Cell& cell = cells_[*slot];
        ++cell.count;
        if (d2 < cell.best_d2) {
          cell.best_d2 = d2;
          cell.index = static_cast<std::uint32_t>(i);
        }
      }
    }
  }
  last_num_finite_ = finite;
  out.resize(cells_.size());
  if (indices) indices->resize(cells_.size());
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    out[c] = centroid ? Eigen::Vector3d(sums_[c] / cells_[c].count) : points[cells_[c].index];
    if (indices) (*indices)[c] = cells_[c].index;
  }
}

std::vector<Eigen::Vector3d> voxel_downsample(const std::vector<Eigen::Vector3d>& points,
                                              double voxel_size_m,
                                              VoxelRepresentative representative) {
  VoxelDownsampler downsampler;
  std::vector<Eigen::Vector3d> out;
  downsampler.apply(points, voxel_size_m, out, nullptr, representative);
  return out;
}

void AdaptiveVoxelFilterConfig::validate() const {
  EAROL_CHECK(std::isfinite(min_size_m) && min_size_m > 0.0,
              "AdaptiveVoxelFilterConfig.min_size_m must be positive, got " << min_size_m);
  EAROL_CHECK(std::isfinite(max_size_m) && max_size_m >= min_size_m,
              "AdaptiveVoxelFilterConfig.max_size_m must be >= min_size_m ("
                  << min_size_m << "), got " << max_size_m);
  EAROL_CHECK(
      std::isfinite(initial_size_m) && initial_size_m >= min_size_m && initial_size_m <= max_size_m,
      "AdaptiveVoxelFilterConfig.initial_size_m must be in [min_size_m, max_size_m] = ["
          << min_size_m << ", " << max_size_m << "], got " << initial_size_m);
  EAROL_CHECK(std::isfinite(target_density) && target_density >= 1.0,
              "AdaptiveVoxelFilterConfig.target_density (points per occupied voxel) must be >= 1, "
              "got "
                  << target_density);
  EAROL_CHECK(std::isfinite(gain) && gain > 0.0 && gain <= 2.0,
              "AdaptiveVoxelFilterConfig.gain (eta) must be in (0, 2], got " << gain);
}

double adaptive_voxel_size(double d_old_m, double density,
                           const AdaptiveVoxelFilterConfig& config) {
  // EAROL Sec. IV: d_new = d_old · exp(−η (N_current − N_target) / N_target), N a density.
  const double d_new =
      d_old_m * std::exp(-config.gain * (density - config.target_density) / config.target_density);
  return std::clamp(d_new, config.min_size_m, config.max_size_m);
}

AdaptiveVoxelFilter::AdaptiveVoxelFilter(const Config& config) : config_(config) {
  config_.validate();
  reset();
}

void AdaptiveVoxelFilter::reset() {
  size_m_ = config_.initial_size_m;
  last_size_m_ = config_.initial_size_m;
  last_density_ = 0.0;
}

void AdaptiveVoxelFilter::filter(const std::vector<Eigen::Vector3d>& points,
                                 std::vector<Eigen::Vector3d>& out,
                                 std::vector<std::uint32_t>* indices) {
  last_size_m_ = size_m_;
  downsampler_.apply(points, size_m_, out, indices);
  if (out.empty()) return;
  last_density_ =
      static_cast<double>(downsampler_.last_num_finite()) / static_cast<double>(out.size());
  size_m_ = adaptive_voxel_size(size_m_, last_density_, config_);
}

}  // namespace earol::mapping
