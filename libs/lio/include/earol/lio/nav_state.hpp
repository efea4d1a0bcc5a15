#pragma once
/// \file
/// The filter state x = [p, R, v, b_a, b_g, g] of EAROL section IV-B on the manifold
/// R³ × SO(3) × R³ × R³ × R³ × R³, its 18-dim error state and the ⊞ / ⊟ operators.
///
/// Gravity is kept in R³ (EAROL writes γ_W ∈ R³), not on S² as FAST-LIO2 does: the error
/// state stays 18-dim as `OdometryState::covariance` documents. Its norm is weakly observable,
/// so the initial gravity covariance is small and gravity has no process noise
/// (docs/paper-notes.md: "either is fine if documented").

#include <Eigen/Core>

#include "earol/core/so3.hpp"

namespace earol::lio {

constexpr int kStateDim = 18;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec18 = Eigen::Matrix<double, kStateDim, 1>;
using Mat18 = Eigen::Matrix<double, kStateDim, kStateDim>;

/// Offsets of the blocks in the error state [δp, δθ, δv, δb_a, δb_g, δg].
enum StateIndex : int { kP = 0, kR = 3, kV = 6, kBa = 9, kBg = 12, kG = 15 };

/// State of the IMU in the world frame (EAROL ξ = [t_W^I, φ_W^I, v_W^I, β_a, β_g, γ_W]).
struct NavState {
  Vec3 p_world_imu = Vec3::Zero();               ///< position of the IMU [m]
  Mat3 R_world_imu = Mat3::Identity();           ///< attitude of the IMU
  Vec3 v_world = Vec3::Zero();                   ///< velocity of the IMU [m/s]
  Vec3 bias_acc = Vec3::Zero();                  ///< accelerometer bias β_a [m/s²]
  Vec3 bias_gyro = Vec3::Zero();                 ///< gyro bias β_g [rad/s]
  Vec3 gravity_world{0.0, 0.0, -9.81};           ///< gravity γ_W [m/s²]

  /// x ⊞ δ: additive on the vector blocks, right perturbation R·Exp(δθ) on the attitude.
  NavState boxplus(const Vec18& delta) const {
    NavState out = *this;
    out.p_world_imu += delta.segment<3>(kP);
    out.R_world_imu = so3::normalized(R_world_imu * so3::exp(delta.segment<3>(kR)));
    out.v_world += delta.segment<3>(kV);
    out.bias_acc += delta.segment<3>(kBa);
    out.bias_gyro += delta.segment<3>(kBg);
    out.gravity_world += delta.segment<3>(kG);
    return out;
  }

  /// x ⊟ y: the δ with y ⊞ δ = x.
  Vec18 boxminus(const NavState& y) const {
    Vec18 d;
    d.segment<3>(kP) = p_world_imu - y.p_world_imu;
    d.segment<3>(kR) = so3::log(y.R_world_imu.transpose() * R_world_imu);
    d.segment<3>(kV) = v_world - y.v_world;
    d.segment<3>(kBa) = bias_acc - y.bias_acc;
    d.segment<3>(kBg) = bias_gyro - y.bias_gyro;
    d.segment<3>(kG) = gravity_world - y.gravity_world;
    return d;
  }

  bool all_finite() const {
    return p_world_imu.allFinite() && R_world_imu.allFinite() && v_world.allFinite() &&
           bias_acc.allFinite() && bias_gyro.allFinite() && gravity_world.allFinite();
  }
};

}  // namespace earol::lio
