#pragma once
/// \file
/// Scan-to-map data association and linearisation: for every deskewed scan point, the k
/// nearest map points, a plane fit, the point-to-plane residual of EAROL Eq. (9) and its
/// Jacobian row, summed into the 6 × 6 information HᵀWH and the vector HᵀWz that the
/// iterated update consumes. A free function so that it is tested on its own.

#include <cstdint>
#include <vector>

#include "earol/lio/config.hpp"
#include "earol/lio/ieskf.hpp"
#include "earol/lio/point_to_plane.hpp"
#include "earol/mapping/dual_layer_map.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::lio {

struct MatchOptions {
  int num_neighbors = 5;
  double max_neighbor_dist_m = 2.2;
  double plane_thickness_m = 0.1;
  double max_residual_m = 0.5;
  bool mahalanobis = false;        ///< EAROL weighted residual, else 1/laser_point_cov
  double laser_point_cov = 0.001;  ///< [m²]
  double range_var_m2 = 4e-4;      ///< σ_r² of the LiDAR range [m²]
  Vec3 lidar_origin_imu = Vec3::Zero();  ///< beam origin, for the range-noise direction
  double robust_scale_m = 0.0;     ///< Cauchy kernel scale c (0: plain least squares) [m]
  /// Reject planes whose points were seen from the other side than the query
  /// (seen_from_other_side); needs a map with VoxelMapConfig::view_directions, else ignored.
  bool view_consistent = false;

  static MatchOptions from(const Config& c) {
    MatchOptions o;
    o.num_neighbors = c.num_neighbors;
    o.max_neighbor_dist_m = c.max_neighbor_dist_m;
    o.plane_thickness_m = c.plane_thickness_m;
    o.max_residual_m = c.max_residual_m;
    o.mahalanobis = c.mahalanobis_residuals;
    o.laser_point_cov = c.laser_point_cov;
    o.range_var_m2 = c.range_noise_std_m * c.range_noise_std_m;
    o.lidar_origin_imu = c.T_imu_lidar.translation();
    o.robust_scale_m = c.robust_kernel ? c.robust_scale_m : 0.0;
    o.view_consistent = c.view_consistent_map;
    return o;
  }
};

/// Planes found for the points at the last search, reused between iterations.
/// The LIO's acceptance of a plane through the k nearest map points: every neighbour within
/// `plane_thickness_m` of it (FAST-LIO2's check) and λ_min ≤ 0.25 λ_mid (a dominant plane).
inline mapping::PlaneFitConfig fine_plane_fit_config(double plane_thickness_m) {
  mapping::PlaneFitConfig c;
  c.min_points = 3;
  c.max_point_distance_m = plane_thickness_m;
  c.min_spread_ratio = 0.0;
  c.max_flatness_ratio = 0.25;
  return c;
}

struct MatchCache {
  std::vector<PlaneFit> planes;
  std::vector<std::uint8_t> ok;
  std::vector<std::uint8_t> from_coarse;
  mapping::NeighborBuffer neighbors;
};

struct MatchStats {
  int matches = 0;
  int coarse_matches = 0;
  double mean_abs_residual_m = 0.0;
};

/// True when some of the first `k` neighbours (their views, from a map with
/// view_directions) were seen from the other side of the plane with `normal` than the query,
/// seen along `view_query` (from the point towards the sensor): the plane is then the back
/// face of a thin surface, not the one the query lies on. Grazing views (|cos| < 0.05) count
/// for neither side.
bool seen_from_other_side(const Vec3& normal, const Vec3& view_query,
                          const mapping::NeighborBuffer& neighbors, int k);

/// Linearises the point-to-plane residuals of `p_imu` (IMU frame, deskewed) at state x.
/// With `research` the planes are searched again in `map` (and in the coarse layer of
/// `coarse`, if given, for points without fine neighbours); otherwise the cached planes are
/// reused. A k-NN plane is accepted as `fine_plane_fit_config` says.
MatchStats linearize_point_to_plane(const NavState& x, const std::vector<Vec3>& p_imu,
                                    const mapping::VoxelHashMap& map,
                                    const mapping::DualLayerMap* coarse,
                                    const MatchOptions& options, bool research,
                                    MatchCache& cache, LinearizedMeasurement& lin);

}  // namespace earol::lio
