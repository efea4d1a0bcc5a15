#include "earol/lio/imu_propagation.hpp"

namespace earol::lio {

NavState propagate_state(const NavState& x, const Vec3& gyro_imu, const Vec3& acc_imu,
                         double dt_s) {
  // EAROL Eq. (3)–(4) as corrected in docs/paper-notes.md (gravity added, β_1 read as β_a).
  const Vec3 omega = gyro_imu - x.bias_gyro;
  const Vec3 a_world = x.R_world_imu * (acc_imu - x.bias_acc) + x.gravity_world;
  NavState out = x;
  out.p_world_imu = x.p_world_imu + x.v_world * dt_s + 0.5 * a_world * dt_s * dt_s;
  out.v_world = x.v_world + a_world * dt_s;
  out.R_world_imu = x.R_world_imu * so3::exp(omega * dt_s);
  return out;
}

void propagation_jacobians(const NavState& x, const Vec3& gyro_imu, const Vec3& acc_imu,
                           double dt_s, Mat18* F_x, Mat18x12* F_w) {
  const Vec3 omega_dt = (gyro_imu - x.bias_gyro) * dt_s;
  const Vec3 a = acc_imu - x.bias_acc;
  const Mat3& R = x.R_world_imu;
  const Mat3 Jr = so3::right_jacobian(omega_dt);
  const Mat3 R_hat_a = R * so3::hat(a);
  const double dt2 = 0.5 * dt_s * dt_s;
  if (F_x) {
    Mat18& F = *F_x;
    F.setIdentity();
    F.block<3, 3>(kP, kR) = -R_hat_a * dt2;
    F.block<3, 3>(kP, kV) = Mat3::Identity() * dt_s;
    F.block<3, 3>(kP, kBa) = -R * dt2;
    F.block<3, 3>(kP, kG) = Mat3::Identity() * dt2;
    F.block<3, 3>(kR, kR) = so3::exp(-omega_dt);
    F.block<3, 3>(kR, kBg) = -Jr * dt_s;
    F.block<3, 3>(kV, kR) = -R_hat_a * dt_s;
    F.block<3, 3>(kV, kBa) = -R * dt_s;
    F.block<3, 3>(kV, kG) = Mat3::Identity() * dt_s;
  }
  if (F_w) {
    Mat18x12& G = *F_w;
    G.setZero();
    G.block<3, 3>(kR, 0) = -Jr * dt_s;
    G.block<3, 3>(kP, 3) = -R * dt2;
    G.block<3, 3>(kV, 3) = -R * dt_s;
    G.block<3, 3>(kBg, 6) = Mat3::Identity() * dt_s;
    G.block<3, 3>(kBa, 9) = Mat3::Identity() * dt_s;
  }
}

void propagate_covariance(const Mat18& F_x, const Mat18x12& F_w, const ImuNoise& noise,
                          Mat18& P) {
  Eigen::Matrix<double, 12, 1> q;
  q << Vec3::Constant(noise.gyr_cov), Vec3::Constant(noise.acc_cov),
      Vec3::Constant(noise.b_gyr_cov), Vec3::Constant(noise.b_acc_cov);
  // Only the first 9 rows of F_x differ from the identity: update those rows/cols only.
  const Eigen::Matrix<double, 9, kStateDim> F_top = F_x.topRows<9>();
  const Eigen::Matrix<double, 9, kStateDim> FP_top = F_top * P;  // rows 0..8 of F P
  Mat18 out = P;
  out.topRows<9>() = FP_top;                                     // F P (rows 9.. unchanged)
  out.leftCols<9>() = out * F_top.transpose();                   // (F P) Fᵀ, cols 0..8
  out.noalias() += F_w * q.asDiagonal() * F_w.transpose();
  P = 0.5 * (out + out.transpose());
}

void propagate(NavState& x, Mat18& P, const Vec3& gyro_imu, const Vec3& acc_imu, double dt_s,
               const ImuNoise& noise) {
  Mat18 F_x;
  Mat18x12 F_w;
  propagation_jacobians(x, gyro_imu, acc_imu, dt_s, &F_x, &F_w);
  x = propagate_state(x, gyro_imu, acc_imu, dt_s);
  propagate_covariance(F_x, F_w, noise, P);
}

}  // namespace earol::lio
