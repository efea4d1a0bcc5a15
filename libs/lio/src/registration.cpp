#include "earol/lio/registration.hpp"

#include <cmath>

#include "earol/core/math.hpp"

namespace earol::lio {

MatchStats linearize_point_to_plane(const NavState& x, const std::vector<Vec3>& p_imu,
                                    const mapping::VoxelHashMap& map, const CoarseLayer* coarse,
                                    const MatchOptions& o, bool research, MatchCache& cache,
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
  MatchStats st;
  double sum_abs = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = p_imu[i];
    const Vec3 p_world = x.R_world_imu * p + x.p_world_imu;
    if (research) {
      const std::size_t found =
          map.knn(p_world, o.num_neighbors, o.max_neighbor_dist_m, cache.neighbors);
      if (static_cast<int>(found) == o.num_neighbors) {
        cache.ok[i] = fit_plane(cache.neighbors.points.data(), o.num_neighbors,
                                o.plane_thickness_m, cache.planes[i]);
      } else if (coarse) {
        // Dual-layer map: the coarse summary when the fine layer has no neighbours.
        cache.ok[i] = coarse->plane_at(p_world, o.plane_thickness_m, cache.planes[i]);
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
    sum_abs += std::abs(res);
    st.coarse_matches += cache.from_coarse[i];
    ++lin.num_matches;
  }
  st.matches = lin.num_matches;
  st.mean_abs_residual_m = st.matches > 0 ? sum_abs / st.matches : 0.0;
  return st;
}

}  // namespace earol::lio
