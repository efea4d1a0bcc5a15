#include "earol/mapping/dual_layer_map.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"

namespace earol::mapping {

void DualLayerMapConfig::validate() const {
  fine.validate();
  EAROL_CHECK(std::isfinite(coarse_voxel_size_m) && coarse_voxel_size_m >= fine.voxel_size_m,
              "DualLayerMapConfig.coarse_voxel_size_m must be finite and >= fine.voxel_size_m ("
                  << fine.voxel_size_m << "), got " << coarse_voxel_size_m);
  EAROL_CHECK(min_coarse_points >= 3,
              "DualLayerMapConfig.min_coarse_points must be >= 3, got " << min_coarse_points);
  EAROL_CHECK(
      std::isfinite(max_coarse_thickness_m) && max_coarse_thickness_m > 0.0,
      "DualLayerMapConfig.max_coarse_thickness_m must be positive, got " << max_coarse_thickness_m);
  EAROL_CHECK(std::isfinite(max_coarse_flatness_ratio) && max_coarse_flatness_ratio > 0.0 &&
                  max_coarse_flatness_ratio <= 1.0,
              "DualLayerMapConfig.max_coarse_flatness_ratio must be in (0, 1], got "
                  << max_coarse_flatness_ratio);
  EAROL_CHECK(std::isfinite(active_radius_m) && active_radius_m > 0.0,
              "DualLayerMapConfig.active_radius_m must be positive, got " << active_radius_m);
  EAROL_CHECK(std::isfinite(eviction_margin_m) && eviction_margin_m >= 0.0,
              "DualLayerMapConfig.eviction_margin_m must be >= 0, got " << eviction_margin_m);
  EAROL_CHECK(std::isfinite(eviction_interval_m) && eviction_interval_m >= 0.0,
              "DualLayerMapConfig.eviction_interval_m must be >= 0, got " << eviction_interval_m);
}

DualLayerMap::DualLayerMap(const Config& config)
    : config_(config), fine_((config.validate(), config.fine)) {
  inv_coarse_size_ = 1.0 / config_.coarse_voxel_size_m;
}

DualLayerUpdateStats DualLayerMap::update(const std::vector<Eigen::Vector3d>& points_world,
                                          const Eigen::Vector3d& p_world_vehicle) {
  return update_impl(points_world, nullptr, p_world_vehicle);
}

DualLayerUpdateStats DualLayerMap::update(const std::vector<Eigen::Vector3d>& points_world,
                                          const std::vector<Eigen::Vector3d>& views_world,
                                          const Eigen::Vector3d& p_world_vehicle) {
  EAROL_CHECK(views_world.size() == points_world.size(),
              "DualLayerMap::update: " << views_world.size() << " views for "
                                       << points_world.size() << " points");
  return update_impl(points_world, &views_world, p_world_vehicle);
}

DualLayerUpdateStats DualLayerMap::update_impl(const std::vector<Eigen::Vector3d>& points_world,
                                               const std::vector<Eigen::Vector3d>* views_world,
                                               const Eigen::Vector3d& p_world_vehicle) {
  EAROL_CHECK(p_world_vehicle.allFinite(),
              "DualLayerMap::update: the vehicle position is not finite");
  DualLayerUpdateStats stats;
  stats.points_in = points_world.size();

  // Dynamic activation: only the neighbourhood of the vehicle is updated.
  const double r2 = config_.active_radius_m * config_.active_radius_m;
  const double max_abs_m = kMaxVoxelCoordinate * config_.fine.voxel_size_m;  // fine is finer
  active_points_.clear();
  active_views_.clear();
  for (std::size_t i = 0; i < points_world.size(); ++i) {
    const Eigen::Vector3d& p = points_world[i];
    if (!voxel_key_in_range(p, max_abs_m) || (p - p_world_vehicle).squaredNorm() > r2) continue;
    active_points_.push_back(p);
    if (views_world) active_views_.push_back((*views_world)[i]);
  }
  stats.points_active = active_points_.size();

  // Fine layer: capped points for k-NN.
  stats.fine_points_stored =
      views_world ? fine_.insert(active_points_, active_views_) : fine_.insert(active_points_);

  // Coarse layer: running moments relative to each voxel's centre.
  const double s = config_.coarse_voxel_size_m;
  if (config_.coarse_layer) for (const Eigen::Vector3d& p : active_points_) {
    const VoxelKey key = voxel_key(p, inv_coarse_size_);
    const auto [index, created] =
        coarse_index_.try_emplace(key, static_cast<std::uint32_t>(coarse_.size()));
    if (created) {
      coarse_.emplace_back();
      coarse_.back().key = key;
    }
    CoarseVoxel& voxel = coarse_[*index];
    const Eigen::Vector3d d = p - voxel_center(key, s);
    ++voxel.count;
    voxel.sum_local += d;
    voxel.sum_outer_local.noalias() += d * d.transpose();
  }

  if (!evicted_once_ ||
      (p_world_vehicle - last_eviction_position_).norm() >= config_.eviction_interval_m)
    evict_far_from(p_world_vehicle, &stats);
  return stats;
}

void DualLayerMap::evict_far_from(const Eigen::Vector3d& p_world_vehicle,
                                  DualLayerUpdateStats* stats) {
  const double keep_radius = config_.active_radius_m + config_.eviction_margin_m;
  const std::size_t fine_removed = fine_.remove_far_from(p_world_vehicle, keep_radius);
  const double s = config_.coarse_voxel_size_m;
  const double r2 = keep_radius * keep_radius;
  std::size_t coarse_removed = 0;
  for (std::size_t i = 0; i < coarse_.size();) {
    if ((voxel_center(coarse_[i].key, s) - p_world_vehicle).squaredNorm() <= r2) {
      ++i;
      continue;
    }
    coarse_index_.erase(coarse_[i].key);
    if (i + 1 != coarse_.size()) {
      coarse_[i] = coarse_.back();
      *coarse_index_.find(coarse_[i].key) = static_cast<std::uint32_t>(i);
    }
    coarse_.pop_back();
    ++coarse_removed;
  }
  last_eviction_position_ = p_world_vehicle;
  evicted_once_ = true;
  if (stats) {
    stats->fine_voxels_evicted += fine_removed;
    stats->coarse_voxels_evicted += coarse_removed;
  }
}

const CoarseVoxel* DualLayerMap::coarse_voxel_at(const Eigen::Vector3d& p_world) const {
  if (!voxel_key_in_range(p_world, kMaxVoxelCoordinate * config_.coarse_voxel_size_m))
    return nullptr;
  const std::uint32_t* index = coarse_index_.find(voxel_key(p_world, inv_coarse_size_));
  return index ? &coarse_[*index] : nullptr;
}

PlaneFit DualLayerMap::coarse_plane(const Eigen::Vector3d& p_world, double point_sigma_m) const {
  const CoarseVoxel* voxel = coarse_voxel_at(p_world);
  if (voxel == nullptr || voxel->count < static_cast<std::uint64_t>(config_.min_coarse_points))
    return PlaneFit{};
  PlaneFitConfig fit_config;
  fit_config.min_points = config_.min_coarse_points;
  fit_config.max_point_distance_m = config_.max_coarse_thickness_m;  // on √λ_min (moments only)
  fit_config.max_flatness_ratio = config_.max_coarse_flatness_ratio;
  return plane_from_moments(static_cast<int>(std::min<std::uint64_t>(voxel->count, 1u << 30)),
                            voxel->centroid(voxel_center(voxel->key, config_.coarse_voxel_size_m)),
                            voxel->covariance(), fit_config, point_sigma_m);
}

PlaneMatch DualLayerMap::find_plane(const Eigen::Vector3d& p_world, int k, double max_dist_m,
                                    NeighborBuffer& scratch, const PlaneFitConfig& fit_config,
                                    double point_sigma_m) const {
  PlaneMatch match;
  if (fine_.knn(p_world, k, max_dist_m, scratch) >=
      static_cast<std::size_t>(fit_config.min_points)) {
    match.plane = fit_plane(scratch, fit_config, point_sigma_m);
    if (match.plane.valid) {
      match.source = PlaneSource::kFine;
      return match;
    }
  }
  match.plane = coarse_plane(p_world, point_sigma_m);
  match.source = match.plane.valid ? PlaneSource::kCoarse : PlaneSource::kNone;
  return match;
}

void DualLayerMap::clear() {
  fine_.clear();
  coarse_.clear();
  coarse_index_.clear();
  evicted_once_ = false;
}

std::size_t DualLayerMap::memory_bytes() const {
  return fine_.memory_bytes() + coarse_.capacity() * sizeof(CoarseVoxel) +
         coarse_index_.capacity() * (sizeof(VoxelKey) + 2 * sizeof(std::uint32_t)) +
         active_points_.capacity() * sizeof(Eigen::Vector3d);
}

}  // namespace earol::mapping
