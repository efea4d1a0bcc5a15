#pragma once
/// \file
/// Plane fits from the k nearest map points, and their uncertainty for the LIO's
/// Mahalanobis-weighted point-to-plane residual (issue 4 part 4, issue 5 part 3).
///
/// The residual of a point p against a plane (n, c) is r = nᵀ(p − c); EAROL weights it by
/// 1/√(σ_r²) (docs/paper-notes.md "Residual": r_j = nᵀ(p − c)/√(nᵀΣn) plus the point's own range
/// noise). Two readings of Σ are provided, and residual_variance() combines them:
///  - the paper's: Σ = the neighbours' scatter covariance, so nᵀΣn = λ_min, the plane's
///    squared thickness (always available);
///  - a first-order propagation of the neighbours' measurement noise into the plane
///    parameters (n, c), as in VoxelMap (Yuan et al., RA-L 2022, Sec. III-B): a 6×6
///    covariance of [n; c], so that σ_r² = J Σ_nc Jᵀ with J = [(p − c)ᵀ, −nᵀ] (computed when
///    fit_plane is given a point noise).
/// The point's own noise adds nᵀ Σ_p n, Σ_p from range_bearing_covariance().

#include <Eigen/Core>
#include <vector>

#include "earol/mapping/voxel_map.hpp"

namespace earol::mapping {

/// Acceptance of a plane fit.
struct PlaneFitConfig {
  int min_points = 3;                 ///< fewer neighbours never make a plane
  double max_point_distance_m = 0.1;  ///< every neighbour within this of the plane [m]
                                      ///< (FAST-LIO2's check); ≤ 0 disables it
  double min_spread_ratio = 1e-3;     ///< λ_mid / λ_max below this = collinear, not a plane
  /// λ_min / λ_mid above this = no dominant plane (1: only λ_min < λ_mid is required). The
  /// LIO asks for 0.25 on k-NN fits and 0.1 on coarse summaries.
  double max_flatness_ratio = 1.0;

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// A plane through a point set: normal (unit, sign arbitrary), centroid, scatter.
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();      ///< unit normal (sign arbitrary)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();     ///< mean of the points [m]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();   ///< (1/N) Σ (p−c)(p−c)ᵀ [m²]
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  ///< of `covariance`, ascending [m²]
  double thickness_m = 0.0;     ///< √λ_min: RMS distance of the points to the plane [m]
  double max_distance_m = 0.0;  ///< largest |nᵀ(p_i − c)| [m] (0 for a moment-only fit)
  int num_points = 0;
  bool valid = false;  ///< passed PlaneFitConfig's checks
  /// Covariance of [n; c] from the neighbours' noise (first order), when computed.
  Eigen::Matrix<double, 6, 6> param_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool has_param_covariance = false;

  /// nᵀ(p − c) [m].
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p - centroid); }
};

/// Least-squares plane of points[0..n): the eigenvector of the smallest eigenvalue of the
/// scatter matrix (closed-form 3×3 eigen decomposition). If `point_sigma_m` > 0 the plane
/// parameter covariance is propagated from isotropic noise of that standard deviation on
/// every neighbour.
PlaneFit fit_plane(const Eigen::Vector3d* points, int n, const PlaneFitConfig& config = {},
                   double point_sigma_m = 0.0);

inline PlaneFit fit_plane(const NeighborBuffer& neighbors, const PlaneFitConfig& config = {},
                          double point_sigma_m = 0.0) {
  return fit_plane(neighbors.points.data(), neighbors.size, config, point_sigma_m);
}

inline PlaneFit fit_plane(const std::vector<Eigen::Vector3d>& points,
                          const PlaneFitConfig& config = {}, double point_sigma_m = 0.0) {
  return fit_plane(points.data(), static_cast<int>(points.size()), config, point_sigma_m);
}

/// The plane of a point set known only by its moments (count, centroid, covariance), e.g. a
/// coarse voxel summary. max_distance_m is unknown (0): validity uses min_points, the spread
/// ratio and thickness_m ≤ max_point_distance_m. If `point_sigma_m` > 0 the parameter
/// covariance is approximated from the moments (isotropic noise on N points spread as the
/// covariance says).
PlaneFit plane_from_moments(int n, const Eigen::Vector3d& centroid,
                            const Eigen::Matrix3d& covariance, const PlaneFitConfig& config = {},
                            double point_sigma_m = 0.0);

/// Covariance [m²] of a LiDAR point measured at `p_sensor` (sensor frame) with range noise
/// `sigma_range_m` along the beam and bearing noise `sigma_bearing_rad` across it:
/// σ_r² d dᵀ + (ρ σ_θ)² (I − d dᵀ), d = p/ρ. Rotate it to the world frame (R Σ Rᵀ).
Eigen::Matrix3d range_bearing_covariance(const Eigen::Vector3d& p_sensor, double sigma_range_m,
                                         double sigma_bearing_rad);

/// Variance [m²] of r = nᵀ(p − c) for the point `p_world` with covariance `cov_p_world`:
/// nᵀ Σ_p n + (J Σ_nc Jᵀ if the fit has a parameter covariance, else λ_min, the paper's
/// nᵀΣn with Σ the neighbours' scatter).
double residual_variance(const PlaneFit& plane, const Eigen::Vector3d& p_world,
                         const Eigen::Matrix3d& cov_p_world);

}  // namespace earol::mapping
