#pragma once
/// \file
/// Plane fits from map neighbours and the point-to-plane residual of EAROL Eq. (9).
///
/// r_j = nᵀ(p_world − c) with the plane's normal n and centroid c. The baseline weights every
/// residual with FAST-LIO2's fixed variance (laser_point_cov); the Mahalanobis form divides
/// by √(nᵀΣn + σ_r²(nᵀu)²): Σ the neighbours' scatter covariance (nᵀΣn is the plane's
/// thickness variance) and u the beam direction carrying the point's own range noise
/// (docs/paper-notes.md "Residual").

#include <Eigen/Core>

#include "earol/lio/nav_state.hpp"
#include "earol/mapping/plane_fit.hpp"

namespace earol::lio {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// A local plane (mapping::fit_plane, or a coarse voxel's summary): unit normal, centroid,
/// scatter covariance of the points it was fitted to.
using PlaneFit = mapping::PlaneFit;

/// Jacobian row of r = nᵀ(R p_imu + p − c) with respect to the pose error [δp, δθ]
/// (θ the right perturbation of R_world_imu): [nᵀ, (p_imu × Rᵀn)ᵀ].
inline Vec6 point_to_plane_jacobian(const Mat3& R_world_imu, const Vec3& p_imu, const Vec3& n) {
  Vec6 J;
  J.head<3>() = n;
  J.tail<3>() = p_imu.cross(R_world_imu.transpose() * n);
  return J;
}

}  // namespace earol::lio
