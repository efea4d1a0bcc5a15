#pragma once
/// \file
/// SO(3) on Eigen: hat/vee, exp/log, right and left Jacobians and their inverses, and the
/// boxplus/boxminus of the error-state filter. Conventions follow Solà et al., "A micro Lie
/// theory" (2018): R ⊞ δ = R·Exp(δ) (right perturbation), R_a ⊟ R_b = Log(R_b⁻¹ R_a).
/// Jacobians are optional out-parameters named J_out_in.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "earol/core/math.hpp"

namespace earol::so3 {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using earol::kPi;

/// Skew-symmetric matrix: hat(w)·v = w × v.
inline Mat3 hat(const Vec3& w) {
  Mat3 m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

/// Inverse of hat (reads the skew part; the symmetric part is ignored).
inline Vec3 vee(const Mat3& m) {
  return Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)) * 0.5;
}

namespace detail {
// Coefficients of the closed forms, each accurate to machine precision at every angle: the
// textbook expressions cancel catastrophically for small θ, so below a threshold a Taylor
// series is used (truncation error below 1e-16 relative there).
inline double sinc(double t) { return t < 1e-4 ? 1.0 - t * t / 6.0 : std::sin(t) / t; }
/// (1 − cos θ)/θ², written as 2 sin²(θ/2)/θ² to avoid cancellation.
inline double one_minus_cos_over_t2(double t) {
  if (t < 1e-4) return 0.5 - t * t / 24.0;
  const double s = std::sin(0.5 * t);
  return 2.0 * s * s / (t * t);
}
/// (θ − sin θ)/θ³.
inline double t_minus_sin_over_t3(double t) {
  const double t2 = t * t;
  if (t < 0.05) return 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
  return (t - std::sin(t)) / (t2 * t);
}
/// 1/θ² − (1 + cos θ)/(2θ sin θ), the W² coefficient of Jr⁻¹.
inline double jr_inverse_coefficient(double t) {
  const double t2 = t * t;
  if (t < 0.05) return 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  return 1.0 / t2 - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
}
}  // namespace detail

/// Right Jacobian Jr(w): Exp(w + δ) ≈ Exp(w)·Exp(Jr(w) δ).
inline Mat3 right_jacobian(const Vec3& w) {
  const double theta = w.norm();
  const Mat3 W = hat(w);
  return Mat3::Identity() - detail::one_minus_cos_over_t2(theta) * W +
         detail::t_minus_sin_over_t3(theta) * W * W;
}

/// Inverse of the right Jacobian (valid for θ < 2π).
inline Mat3 right_jacobian_inverse(const Vec3& w) {
  const Mat3 W = hat(w);
  return Mat3::Identity() + 0.5 * W + detail::jr_inverse_coefficient(w.norm()) * W * W;
}

/// Left Jacobian Jl(w) = Jr(−w).
inline Mat3 left_jacobian(const Vec3& w) { return right_jacobian(-w); }
inline Mat3 left_jacobian_inverse(const Vec3& w) { return right_jacobian_inverse(-w); }

/// Exp: rotation vector → rotation matrix (Rodrigues). J_R_w is the right Jacobian.
inline Mat3 exp(const Vec3& w, Mat3* J_R_w = nullptr) {
  if (J_R_w) *J_R_w = right_jacobian(w);
  const double theta = w.norm();
  const Mat3 W = hat(w);
  return Mat3::Identity() + detail::sinc(theta) * W + detail::one_minus_cos_over_t2(theta) * W * W;
}

/// Exp(w)·v without forming the matrix (Rodrigues on the vector): what deskewing needs per
/// point, where the rotation changes with every point.
inline Vec3 rotate(const Vec3& w, const Vec3& v) {
  const double theta = w.norm();
  const Vec3 wv = w.cross(v);
  return v + detail::sinc(theta) * wv + detail::one_minus_cos_over_t2(theta) * w.cross(wv);
}

/// Log: rotation matrix → rotation vector in [0, π]. J_w_R is the inverse right Jacobian.
inline Vec3 log(const Mat3& R, Mat3* J_w_R = nullptr) {
  // The quaternion route is stable at every angle, including near π.
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 xyz = q.vec();
  const double s = xyz.norm();
  Vec3 w;
  if (s < 1e-12) {
    w = 2.0 * xyz / q.w();
  } else {
    const double theta = 2.0 * std::atan2(s, q.w());
    w = xyz * (theta / s);
  }
  if (J_w_R) *J_w_R = right_jacobian_inverse(w);
  return w;
}

/// R ⊞ δ = R·Exp(δ). Jacobians with respect to the right perturbation of R and to δ.
inline Mat3 plus(const Mat3& R, const Vec3& delta, Mat3* J_out_R = nullptr,
                 Mat3* J_out_delta = nullptr) {
  const Mat3 dR = exp(delta, J_out_delta);
  if (J_out_R) *J_out_R = dR.transpose();
  return R * dR;
}

/// R_a ⊟ R_b = Log(R_bᵀ R_a). Jacobians with respect to right perturbations of R_a and R_b.
inline Vec3 minus(const Mat3& R_a, const Mat3& R_b, Mat3* J_out_a = nullptr,
                  Mat3* J_out_b = nullptr) {
  const Vec3 d = log(R_b.transpose() * R_a);
  if (J_out_a || J_out_b) {
    const Mat3 Jr_inv = right_jacobian_inverse(d);
    if (J_out_a) *J_out_a = Jr_inv;
    if (J_out_b) *J_out_b = -right_jacobian_inverse(-d);
  }
  return d;
}

/// Rotation about one body axis, in radians.
inline Mat3 rot_x(double a) { return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(); }
inline Mat3 rot_y(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }
inline Mat3 rot_z(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }

/// Project a nearly orthonormal matrix back onto SO(3) (after long integration).
inline Mat3 normalized(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  return q.toRotationMatrix();
}

/// Z-Y-X Euler angles (roll, pitch, yaw) of R = Rz(yaw)·Ry(pitch)·Rx(roll).
inline Vec3 roll_pitch_yaw(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Vec3(roll, pitch, yaw);
}

inline Mat3 from_roll_pitch_yaw(double roll, double pitch, double yaw) {
  return rot_z(yaw) * rot_y(pitch) * rot_x(roll);
}

/// Wrap an angle into [−π, π).
inline double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace earol::so3
