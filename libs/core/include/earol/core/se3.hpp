#pragma once
/// \file
/// SE(3) on Eigen::Isometry3d with twist ξ = (ρ, φ): translation part first, rotation second.
/// Exp(ξ) = [Exp(φ), Jl(φ)ρ; 0, 1]; T ⊞ ξ = T·Exp(ξ); T_a ⊟ T_b = Log(T_b⁻¹ T_a).
/// Right Jacobian: Exp(ξ + δ) ≈ Exp(ξ)·Exp(Jr(ξ)δ) (Barfoot, "State Estimation for
/// Robotics", 2017, §7.1.5, with the Q(ρ, φ) block).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "earol/core/so3.hpp"

namespace earol::se3 {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat4 = Eigen::Matrix4d;
using Pose = Eigen::Isometry3d;

/// 4×4 matrix of the Lie algebra element ξ.
inline Mat4 hat(const Vec6& xi) {
  Mat4 m = Mat4::Zero();
  m.topLeftCorner<3, 3>() = so3::hat(xi.tail<3>());
  m.topRightCorner<3, 1>() = xi.head<3>();
  return m;
}

inline Vec6 vee(const Mat4& m) {
  Vec6 xi;
  xi.head<3>() = m.topRightCorner<3, 1>();
  xi.tail<3>() = so3::vee(m.topLeftCorner<3, 3>());
  return xi;
}

namespace detail {
/// Barfoot's Q(ρ, φ), the coupling block of the left Jacobian of SE(3).
inline Mat3 q_block(const Vec3& rho, const Vec3& phi) {
  const Mat3 P = so3::hat(phi);
  const Mat3 Rh = so3::hat(rho);
  const double theta = phi.norm();
  double c1, c2, c3;
  if (theta < 0.05) {
    // Taylor series: the closed forms below cancel catastrophically at small angles.
    const double t2 = theta * theta, t4 = t2 * t2;
    c1 = 1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0;
    c2 = 1.0 / 24.0 - t2 / 720.0 + t4 / 40320.0;
    c3 = 1.0 / 120.0 - t2 / 2520.0 + t4 / 120960.0;
  } else {
    const double s = std::sin(theta), c = std::cos(theta);
    const double t2 = theta * theta, t3 = t2 * theta, t4 = t3 * theta, t5 = t4 * theta;
    c1 = (theta - s) / t3;
    c2 = (t2 + 2.0 * c - 2.0) / (2.0 * t4);
    c3 = (2.0 * theta - 3.0 * s + theta * c) / (2.0 * t5);
  }
  return 0.5 * Rh + c1 * (P * Rh + Rh * P + P * Rh * P) +
         c2 * (P * P * Rh + Rh * P * P - 3.0 * P * Rh * P) +
         c3 * (P * Rh * P * P + P * P * Rh * P);
}
}  // namespace detail

/// Left Jacobian of SE(3).
inline Mat6 left_jacobian(const Vec6& xi) {
  const Mat3 Jl = so3::left_jacobian(xi.tail<3>());
  Mat6 J = Mat6::Zero();
  J.topLeftCorner<3, 3>() = Jl;
  J.bottomRightCorner<3, 3>() = Jl;
  J.topRightCorner<3, 3>() = detail::q_block(xi.head<3>(), xi.tail<3>());
  return J;
}

inline Mat6 left_jacobian_inverse(const Vec6& xi) {
  const Mat3 Jl_inv = so3::left_jacobian_inverse(xi.tail<3>());
  Mat6 J = Mat6::Zero();
  J.topLeftCorner<3, 3>() = Jl_inv;
  J.bottomRightCorner<3, 3>() = Jl_inv;
  J.topRightCorner<3, 3>() = -Jl_inv * detail::q_block(xi.head<3>(), xi.tail<3>()) * Jl_inv;
  return J;
}

/// Right Jacobian Jr(ξ) = Jl(−ξ).
inline Mat6 right_jacobian(const Vec6& xi) { return left_jacobian(-xi); }
inline Mat6 right_jacobian_inverse(const Vec6& xi) { return left_jacobian_inverse(-xi); }

/// Adjoint: T·Exp(ξ)·T⁻¹ = Exp(Ad(T)ξ).
inline Mat6 adjoint(const Pose& T) {
  const Mat3 R = T.rotation();
  Mat6 A = Mat6::Zero();
  A.topLeftCorner<3, 3>() = R;
  A.bottomRightCorner<3, 3>() = R;
  A.topRightCorner<3, 3>() = so3::hat(T.translation()) * R;
  return A;
}

inline Pose exp(const Vec6& xi, Mat6* J_T_xi = nullptr) {
  if (J_T_xi) *J_T_xi = right_jacobian(xi);
  Pose T = Pose::Identity();
  T.linear() = so3::exp(xi.tail<3>());
  T.translation() = so3::left_jacobian(xi.tail<3>()) * xi.head<3>();
  return T;
}

inline Vec6 log(const Pose& T, Mat6* J_xi_T = nullptr) {
  Vec6 xi;
  xi.tail<3>() = so3::log(T.rotation());
  xi.head<3>() = so3::left_jacobian_inverse(xi.tail<3>()) * T.translation();
  if (J_xi_T) *J_xi_T = right_jacobian_inverse(xi);
  return xi;
}

/// T ⊞ ξ = T·Exp(ξ).
inline Pose plus(const Pose& T, const Vec6& xi, Mat6* J_out_T = nullptr,
                 Mat6* J_out_xi = nullptr) {
  const Pose dT = exp(xi, J_out_xi);
  if (J_out_T) *J_out_T = adjoint(dT.inverse());
  return T * dT;
}

/// T_a ⊟ T_b = Log(T_b⁻¹ T_a), with Jacobians to right perturbations of T_a and T_b.
inline Vec6 minus(const Pose& T_a, const Pose& T_b, Mat6* J_out_a = nullptr,
                  Mat6* J_out_b = nullptr) {
  const Vec6 d = log(T_b.inverse() * T_a);
  if (J_out_a) *J_out_a = right_jacobian_inverse(d);
  if (J_out_b) *J_out_b = -left_jacobian_inverse(d);
  return d;
}

/// Build a pose from a rotation and a translation.
inline Pose make_pose(const Mat3& R, const Vec3& t) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

}  // namespace earol::se3
