#pragma once
/// \file
/// IMU propagation of the state and its error covariance, EAROL section IV-B with the
/// docs/paper-notes.md corrections: the measured specific force ã − β_a is rotated to the world and
/// gravity is added, v ← v + (R(ã − β_a) + g)Δt, p ← p + vΔt + ½(R(ã − β_a) + g)Δt²,
/// R ← R·Exp((ω̃ − β_g)Δt). Biases and gravity are constant (bias random walks in Q).

#include <Eigen/Core>

#include "earol/lio/nav_state.hpp"

namespace earol::lio {

using Mat18x12 = Eigen::Matrix<double, kStateDim, 12>;

/// Discrete white-noise variances, FAST-LIO semantics: the covariance grows by
/// F_w diag(gyr, acc, b_gyr, b_acc) F_wᵀ with F_w ∝ Δt (noise order [n_g, n_a, n_bg, n_ba]).
struct ImuNoise {
  double gyr_cov = 0.1;    ///< [(rad/s)²]
  double acc_cov = 0.1;    ///< [(m/s²)²]
  double b_gyr_cov = 1e-4; ///< [(rad/s)²]
  double b_acc_cov = 1e-4; ///< [(m/s²)²]
};

/// One Euler step of the kinematics with the input held constant over dt_s.
NavState propagate_state(const NavState& x, const Vec3& gyro_imu, const Vec3& acc_imu,
                         double dt_s);

/// Jacobians of `propagate_state` with respect to the error state (F_x) and the noise
/// [n_g, n_a, n_bg, n_ba] (F_w), evaluated at x.
void propagation_jacobians(const NavState& x, const Vec3& gyro_imu, const Vec3& acc_imu,
                           double dt_s, Mat18* F_x, Mat18x12* F_w);

/// P ← F_x P F_xᵀ + F_w Q F_wᵀ, exploiting that F_x is identity outside a few blocks.
void propagate_covariance(const Mat18& F_x, const Mat18x12& F_w, const ImuNoise& noise, Mat18& P);

/// State and covariance together, the step the filter takes at every IMU sample.
void propagate(NavState& x, Mat18& P, const Vec3& gyro_imu, const Vec3& acc_imu, double dt_s,
               const ImuNoise& noise);

}  // namespace earol::lio
