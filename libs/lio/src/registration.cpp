#include "earol/lio/registration.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/math.hpp"

namespace earol::lio {

bool seen_from_other_side(const Vec3& normal, const Vec3& view_query,
                          const mapping::NeighborBuffer& neighbors, int k) {
  // Which side of the plane the query was seen from; a grazing view (|cos| < 0.05) says
  // nothing, and neither does a neighbour without a view (zero vector).
  constexpr double kMinCos = 0.05;
  const double q = normal.dot(view_query) / std::max(view_query.norm(), 1e-12);
  if (std::abs(q) < kMinCos) return false;
  for (int j = 0; j < k; ++j) {
    const double s = normal.dot(neighbors.views[j].cast<double>());
    if (s * (q > 0.0 ? 1.0 : -1.0) < -kMinCos) return true;
  }
  return false;
}

MatchStats linearize_point_to_plane(const NavState& x, const std::vector<Vec3>& p_imu,
                                    const mapping::VoxelHashMap& map,
                                    const mapping::DualLayerMap* coarse, const MatchOptions& o, bool research, MatchCache& cache,
                                    LinearizedMeasurement& lin) {
  const std::size_t n = p_imu.size();
  if (cache.planes.size() != n) {
    cache.planes.resize(n);
    research = true;
  }
  if (research) {
    cache.ok.assign(n, 0);
    cache.from_coarse.assign(n, 0);
  }
  const double w_fixed = 1.0 / o.laser_point_cov;
  const mapping::PlaneFitConfig fit_config = fine_plane_fit_config(o.plane_thickness_m);
  MatchStats st;
  double sum_abs = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = p_imu[i];
    const Vec3 p_world = x.R_world_imu * p + x.p_world_imu;
    if (research) {
      const std::size_t found =
          map.knn(p_world, o.num_neighbors, o.max_neighbor_dist_m, cache.neighbors);
      if (static_cast<int>(found) == o.num_neighbors) {
        cache.planes[i] = mapping::fit_plane(cache.neighbors, fit_config);
        cache.ok[i] = cache.planes[i].valid;
        if (cache.ok[i] && o.view_consistent && map.config().view_directions) {
          // A plane whose points were seen from the other side of it is the back face of a
          // thin surface: the scan point lies on a different face (0.2 m away for a wall).
          const Vec3 view = x.R_world_imu * (o.lidar_origin_imu - p);
          cache.ok[i] = !seen_from_other_side(cache.planes[i].normal, view, cache.neighbors,
                                              o.num_neighbors);
        }
      } else if (coarse) {
        // Dual-layer map: the coarse summary when the fine layer has no neighbours.
        cache.planes[i] = coarse->coarse_plane(p_world);
        cache.ok[i] = cache.planes[i].valid;
        cache.from_coarse[i] = cache.ok[i];
      }
    }
    if (!cache.ok[i]) continue;
    const PlaneFit& pl = cache.planes[i];
    const double res = pl.normal.dot(p_world - pl.centroid);
    // FAST-LIO2's gate: the residual must be small relative to the square root of the range.
    if (std::abs(res) > o.max_residual_m ||
        1.0 - 0.9 * std::abs(res) / std::sqrt(p.norm()) <= 0.9) {
      continue;
    }
    double w = w_fixed;
    if (o.mahalanobis) {
      // EAROL Eq. (9): r / √(nᵀΣn + σ_r²). The point's own noise is taken isotropic: its
      // projection (nᵀu)² on the beam u would give grazing ground returns, whose footprint
      // error is largest, the largest weight (measured worse on the real pair).
      w = 1.0 / (pl.normal.dot(pl.covariance * pl.normal) + o.range_var_m2 + 1e-5);
    }
    if (o.robust_scale_m > 0.0) {
      // Cauchy M-estimator by iteratively reweighted least squares: the weight is
      // ρ'(r²) = 1 / (1 + r²/c²), recomputed at every iterate of the update.
      w /= 1.0 + square(res / o.robust_scale_m);
    }
    const Vec6 J = point_to_plane_jacobian(x.R_world_imu, p, pl.normal);
    lin.HtWH.noalias() += (w * J) * J.transpose();
    lin.HtWz.noalias() += (w * res) * J;
    lin.sum_sq_weighted += w * res * res;
    lin.weight_sum += w;
    sum_abs += std::abs(res);
    st.coarse_matches += cache.from_coarse[i];
    ++lin.num_matches;
  }
  st.matches = lin.num_matches;
  st.mean_abs_residual_m = st.matches > 0 ? sum_abs / st.matches : 0.0;
  return st;
}

}  // namespace earol::lio
