#pragma once
/// \file
/// EAROL's dual-layer voxel hash map (issue 5 part 6; docs/paper-notes.md "Dual-layer map"):
///  - the fine layer (a VoxelHashMap) holds points for k-NN and plane fits;
///  - the coarse layer holds, per coarse voxel, the count, centroid and covariance of every
///    point that fell into it: a plane summary the LIO uses as a residual when the fine layer
///    has no (or too few) neighbours, e.g. in sparse, far or freshly seen regions;
///  - dynamic activation: only points within active_radius_m of the vehicle are inserted
///    (updated), and voxels that fall farther than active_radius_m + eviction_margin_m behind
///    are evicted from both layers, so what is searched is the vehicle's neighbourhood and
///    memory stays bounded over a run of any length. (The exported global map is a separate
///    downsampled map, docs/design.md.)

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "earol/mapping/plane_fit.hpp"
#include "earol/mapping/voxel_key.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::mapping {

/// Parameters of a DualLayerMap.
struct DualLayerMapConfig {
  VoxelMapConfig fine{};                 ///< fine layer (points for k-NN and plane fits)
  double coarse_voxel_size_m = 2.0;      ///< coarse layer edge [m]
  int min_coarse_points = 10;            ///< fewer points in a coarse voxel make no summary plane
  double max_coarse_thickness_m = 0.15;  ///< √λ_min above this: the coarse voxel is no plane [m]
  double max_coarse_flatness_ratio = 1.0;  ///< λ_min / λ_mid above this: no plane (PlaneFitConfig)
  bool coarse_layer = true;              ///< false: the fine layer only (an ablation)
  double active_radius_m = 60.0;         ///< points farther from the vehicle are not inserted [m]
  double eviction_margin_m = 10.0;       ///< voxels beyond active_radius_m + this are evicted [m]
  double eviction_interval_m = 2.0;      ///< evict once the vehicle moved this far [m] (0: always)

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// Summary of the points of one coarse voxel. Moments are kept relative to the voxel centre
/// (bounded coordinates: no cancellation however far the voxel is from the origin).
struct CoarseVoxel {
  VoxelKey key;
  std::uint64_t count = 0;
  Eigen::Vector3d sum_local = Eigen::Vector3d::Zero();  ///< Σ (p − centre) [m]
  Eigen::Matrix3d sum_outer_local = Eigen::Matrix3d::Zero();  ///< Σ (p − centre)(p − centre)ᵀ [m²]

  /// Mean of the points, world frame [m] (`center` = voxel_center(key, coarse size)).
  Eigen::Vector3d centroid(const Eigen::Vector3d& center) const {
    return center + sum_local / static_cast<double>(count);
  }
  /// (1/N) Σ (p − c)(p − c)ᵀ [m²].
  Eigen::Matrix3d covariance() const {
    const double n = static_cast<double>(count);
    const Eigen::Vector3d mean = sum_local / n;
    return sum_outer_local / n - mean * mean.transpose();
  }
};

/// Where a plane for a residual came from.
enum class PlaneSource {
  kNone,    ///< neither layer has a plane near the point
  kFine,    ///< fitted to the k nearest fine-layer points
  kCoarse,  ///< the coarse voxel summary containing the point
};

/// Result of DualLayerMap::find_plane.
struct PlaneMatch {
  PlaneSource source = PlaneSource::kNone;
  PlaneFit plane;
};

/// What one update did.
struct DualLayerUpdateStats {
  std::size_t points_in = 0;           ///< points offered
  std::size_t points_active = 0;       ///< of which within the active radius (and finite)
  std::size_t fine_points_stored = 0;  ///< accepted by the fine layer (cap, spacing)
  std::size_t fine_voxels_evicted = 0;
  std::size_t coarse_voxels_evicted = 0;
};

/// The LIO's dual-layer map.
class DualLayerMap {
 public:
  using Config = DualLayerMapConfig;

  explicit DualLayerMap(const Config& config = Config{});

  /// Map update of one scan (world frame) seen from `p_world_vehicle`: points within the
  /// active radius go into both layers; then, if the vehicle moved eviction_interval_m since
  /// the last eviction, voxels beyond active_radius_m + eviction_margin_m are evicted.
  DualLayerUpdateStats update(const std::vector<Eigen::Vector3d>& points_world,
                              const Eigen::Vector3d& p_world_vehicle);
  /// The same with each point's view direction (towards the sensor) for a fine layer with
  /// VoxelMapConfig::view_directions; `views_world` must be as long as `points_world`.
  DualLayerUpdateStats update(const std::vector<Eigen::Vector3d>& points_world,
                              const std::vector<Eigen::Vector3d>& views_world,
                              const Eigen::Vector3d& p_world_vehicle);

  /// Whether the fine layer holds no point.
  bool empty() const { return fine_.empty(); }

  /// k-NN in the fine layer (see VoxelHashMap::knn).
  std::size_t knn(const Eigen::Vector3d& query, int k, double max_dist_m,
                  NeighborBuffer& out) const {
    return fine_.knn(query, k, max_dist_m, out);
  }

  /// The plane for a residual at `p_world`: a plane fit to the k nearest fine points within
  /// max_dist_m if that fit is valid; otherwise the summary plane of the coarse voxel holding
  /// p_world (if it has min_coarse_points and is thin enough); otherwise kNone. `scratch`
  /// is the caller's reusable neighbour buffer; point_sigma_m > 0 adds the plane-parameter
  /// covariance (plane_fit.hpp).
  PlaneMatch find_plane(const Eigen::Vector3d& p_world, int k, double max_dist_m,
                        NeighborBuffer& scratch, const PlaneFitConfig& fit_config = {},
                        double point_sigma_m = 0.0) const;

  /// Summary plane of the coarse voxel containing p_world (invalid if absent, too few
  /// points or too thick).
  PlaneFit coarse_plane(const Eigen::Vector3d& p_world, double point_sigma_m = 0.0) const;

  /// The coarse voxel containing p_world, or nullptr.
  const CoarseVoxel* coarse_voxel_at(const Eigen::Vector3d& p_world) const;

  /// Evicts now, whatever the interval, around `p_world_vehicle`.
  void evict_far_from(const Eigen::Vector3d& p_world_vehicle,
                      DualLayerUpdateStats* stats = nullptr);

  void clear();

  const VoxelHashMap& fine() const { return fine_; }
  const std::vector<CoarseVoxel>& coarse_voxels() const { return coarse_; }
  std::size_t num_coarse_voxels() const { return coarse_.size(); }
  /// Bytes held by both layers (capacity).
  std::size_t memory_bytes() const;
  const Config& config() const { return config_; }

 private:
  Config config_;
  double inv_coarse_size_ = 0.0;
  VoxelHashMap fine_;
  std::vector<CoarseVoxel> coarse_;
  VoxelTable<std::uint32_t> coarse_index_;
  DualLayerUpdateStats update_impl(const std::vector<Eigen::Vector3d>& points_world,
                                   const std::vector<Eigen::Vector3d>* views_world,
                                   const Eigen::Vector3d& p_world_vehicle);

  std::vector<Eigen::Vector3d> active_points_;  ///< per-update buffer, reused
  std::vector<Eigen::Vector3d> active_views_;   ///< their views (update with views), reused
  Eigen::Vector3d last_eviction_position_ = Eigen::Vector3d::Zero();
  bool evicted_once_ = false;
};

}  // namespace earol::mapping
