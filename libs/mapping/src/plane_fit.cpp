#include "earol/mapping/plane_fit.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"

namespace earol::mapping {

namespace {

// Fills normal, eigenvalues, thickness and the isotropic-noise parameter covariance from
// fit.covariance and fit.num_points; validity except the per-point distance check.
void finish_from_covariance(PlaneFit& fit, const PlaneFitConfig& config, double point_sigma_m) {
  // Closed-form 3×3 eigen decomposition (Eigen's computeDirect: trigonometric eigenvalues,
  // cross-product eigenvectors), exact enough in double for a plane's smallest eigenvector.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(fit.covariance);
  fit.eigenvalues = eig.eigenvalues().cwiseMax(0.0);
  const Eigen::Matrix3d& u = eig.eigenvectors();
  fit.normal = u.col(0).normalized();
  fit.thickness_m = std::sqrt(fit.eigenvalues(0));
  const double l1 = fit.eigenvalues(0), l2 = fit.eigenvalues(1), l3 = fit.eigenvalues(2);
  fit.valid = fit.num_points >= config.min_points && fit.normal.allFinite() && l3 > 0.0 &&
              l2 >= config.min_spread_ratio * l3 && l2 > l1 &&
              l1 <= config.max_flatness_ratio * l2;

  fit.has_param_covariance = false;
  fit.param_covariance.setZero();
  if (point_sigma_m > 0.0 && fit.valid) {
    // First-order propagation of isotropic noise σ on each of the N points (VoxelMap, Yuan et
    // al. 2022, Eq. 6 summed over the points). With d_i = p_i − c and Σ_i d_i = 0 the sum has
    // a closed form in the eigen decomposition:
    //   Σ_n = σ²/N Σ_{m=2,3} (λ_1 + λ_m)/(λ_m − λ_1)² u_m u_mᵀ,  Σ_c = σ²/N I,  Σ_nc = 0.
    const double s2n = point_sigma_m * point_sigma_m / fit.num_points;
    Eigen::Matrix3d cov_n = Eigen::Matrix3d::Zero();
    for (int m = 1; m < 3; ++m) {
      const double lm = fit.eigenvalues(m);
      cov_n += (l1 + lm) / ((lm - l1) * (lm - l1)) * u.col(m) * u.col(m).transpose();
    }
    fit.param_covariance.topLeftCorner<3, 3>() = s2n * cov_n;
    fit.param_covariance.bottomRightCorner<3, 3>() = s2n * Eigen::Matrix3d::Identity();
    fit.has_param_covariance = true;
  }
}

}  // namespace

void PlaneFitConfig::validate() const {
  EAROL_CHECK(min_points >= 3, "PlaneFitConfig.min_points must be at least 3, got " << min_points);
  EAROL_CHECK(std::isfinite(max_point_distance_m),
              "PlaneFitConfig.max_point_distance_m must be finite, got " << max_point_distance_m);
  EAROL_CHECK(std::isfinite(min_spread_ratio) && min_spread_ratio >= 0.0 && min_spread_ratio < 1.0,
              "PlaneFitConfig.min_spread_ratio must be in [0, 1), got " << min_spread_ratio);
  EAROL_CHECK(std::isfinite(max_flatness_ratio) && max_flatness_ratio > 0.0 &&
                  max_flatness_ratio <= 1.0,
              "PlaneFitConfig.max_flatness_ratio must be in (0, 1], got " << max_flatness_ratio);
}

PlaneFit fit_plane(const Eigen::Vector3d* points, int n, const PlaneFitConfig& config,
                   double point_sigma_m) {
  PlaneFit fit;
  fit.num_points = std::max(n, 0);
  if (n < 3 || points == nullptr) return fit;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) sum += points[i];
  fit.centroid = sum / n;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = points[i] - fit.centroid;
    scatter.noalias() += d * d.transpose();
  }
  fit.covariance = scatter / n;
  if (!fit.covariance.allFinite()) return fit;
  finish_from_covariance(fit, config, point_sigma_m);
  double max_d = 0.0;
  for (int i = 0; i < n; ++i)
    max_d = std::max(max_d, std::abs(fit.normal.dot(points[i] - fit.centroid)));
  fit.max_distance_m = max_d;
  if (config.max_point_distance_m > 0.0 && max_d > config.max_point_distance_m) fit.valid = false;
  if (!fit.valid) fit.has_param_covariance = false;
  return fit;
}

PlaneFit plane_from_moments(int n, const Eigen::Vector3d& centroid,
                            const Eigen::Matrix3d& covariance, const PlaneFitConfig& config,
                            double point_sigma_m) {
  PlaneFit fit;
  fit.num_points = std::max(n, 0);
  fit.centroid = centroid;
  fit.covariance = covariance;
  if (n < 3 || !centroid.allFinite() || !covariance.allFinite()) return fit;
  finish_from_covariance(fit, config, point_sigma_m);
  if (config.max_point_distance_m > 0.0 && fit.thickness_m > config.max_point_distance_m) {
    fit.valid = false;
    fit.has_param_covariance = false;
  }
  return fit;
}

Eigen::Matrix3d range_bearing_covariance(const Eigen::Vector3d& p_sensor, double sigma_range_m,
                                         double sigma_bearing_rad) {
  const double range = p_sensor.norm();
  if (!(range > 0.0)) return Eigen::Matrix3d::Identity() * sigma_range_m * sigma_range_m;
  const Eigen::Vector3d d = p_sensor / range;
  const Eigen::Matrix3d along = d * d.transpose();
  const double across = range * sigma_bearing_rad;
  return sigma_range_m * sigma_range_m * along +
         across * across * (Eigen::Matrix3d::Identity() - along);
}

double residual_variance(const PlaneFit& plane, const Eigen::Vector3d& p_world,
                         const Eigen::Matrix3d& cov_p_world) {
  const Eigen::Vector3d& n = plane.normal;
  double var = n.dot(cov_p_world * n);
  if (plane.has_param_covariance) {
    Eigen::Matrix<double, 6, 1> j;
    j.head<3>() = p_world - plane.centroid;  // ∂r/∂n
    j.tail<3>() = -n;                        // ∂r/∂c
    var += j.dot(plane.param_covariance * j);
  } else {
    var += plane.eigenvalues(0);  // nᵀ Σ_scatter n = λ_min
  }
  return var;
}

}  // namespace earol::mapping
