// The body pose covariance that RunRecorder stores (for the NEES of `earol bench
// localization`) against a Monte Carlo of the IMU error state through the exact body pose.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <random>

#include "earol/core/so3.hpp"
#include "earol/lio/run_recorder.hpp"

namespace earol::lio {
namespace {

TEST(RunRecorder, BodyPoseCovarianceMatchesMonteCarlo) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  // The tilted, upside-down mount (IMU 160° about y from the body) with a lever arm long
  // enough (0.8 m) that its coupling of attitude into position is well above the Monte Carlo
  // noise.
  Eigen::Isometry3d T_body_imu = Eigen::Isometry3d::Identity();
  T_body_imu.linear() = Eigen::AngleAxisd(160.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T_body_imu.translation() = Eigen::Vector3d(0.6, 0.3, -0.4);
  Eigen::Isometry3d T_world_map = Eigen::Isometry3d::Identity();  // a levelling of 0.5°
  T_world_map.linear() = Eigen::AngleAxisd(0.0087, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  Eigen::Isometry3d T_map_imu = Eigen::Isometry3d::Identity();
  T_map_imu.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  T_map_imu.translation() = Eigen::Vector3d(4.0, -2.0, 1.5);

  Eigen::Matrix<double, 6, 6> A;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) A(r, c) = 0.4 * g(rng);
  A.diagonal().array() += 1.0;
  const Eigen::Matrix<double, 6, 6> P6 = 1e-6 * A * A.transpose();  // mm and mrad
  OdometryState s;
  s.covariance.setIdentity();
  s.covariance.topLeftCorner<6, 6>() = P6;
  s.T_world_body = T_world_map * T_map_imu * T_body_imu.inverse();
  const Eigen::Matrix<double, 6, 6> C = body_pose_covariance(s, T_body_imu, T_world_map);

  const Eigen::Matrix<double, 6, 6> L = P6.llt().matrixL();
  const int n = 40000;
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();
  for (int k = 0; k < n; ++k) {
    Eigen::Matrix<double, 6, 1> z;
    for (int i = 0; i < 6; ++i) z(i) = g(rng);
    const Eigen::Matrix<double, 6, 1> d = L * z;
    Eigen::Isometry3d T = T_map_imu;
    T.translation() += d.head<3>();
    T.linear() = T_map_imu.linear() * so3::exp(d.tail<3>());
    const Eigen::Isometry3d T_wb = T_world_map * T * T_body_imu.inverse();
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = T_wb.translation() - s.T_world_body.translation();
    e.tail<3>() = so3::log(s.T_world_body.linear().transpose() * T_wb.linear());
    S += e * e.transpose() / n;
  }
  // Monte Carlo error of a covariance entry ≈ √(2/n) of its scale: 0.7 %; the linearisation
  // error at mrad is far below it.
  const double scale = C.diagonal().maxCoeff();
  EXPECT_LT((S - C).cwiseAbs().maxCoeff(), 0.03 * scale) << "formula\n" << C << "\nMonte Carlo\n" << S;
  // Not the IMU covariance itself: the mount rotates and the lever arm couples.
  EXPECT_GT((C - P6).cwiseAbs().maxCoeff(), 0.2 * scale);
}

}  // namespace
}  // namespace earol::lio
