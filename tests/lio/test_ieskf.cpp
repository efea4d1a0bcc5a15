// The iterated update against the closed-form Kalman update on a linear measurement, the
// prior term, and the honest posterior under damping.
#include <gtest/gtest.h>

#include <random>

#include "earol/lio/ieskf.hpp"

namespace earol::lio {
namespace {

TEST(Ieskf, LinearPositionMeasurementEqualsKalmanUpdate) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  NavState x;
  x.p_world_imu = Vec3(1.0, 2.0, 3.0);
  x.v_world = Vec3(0.5, 0.0, -0.2);
  Eigen::Matrix<double, 18, 18> A = Eigen::Matrix<double, 18, 18>::Random();
  Mat18 P = 0.01 * (A * A.transpose()) + 0.01 * Mat18::Identity();
  // Attitude uncorrelated with the rest, so the update leaves it at δθ = 0 and J^κ = I: then
  // the iterated update must equal the Kalman update exactly (with δθ ≠ 0 it differs by the
  // Jr(δθ) re-projection of the prior, which is the point of the IESKF).
  const Mat3 P_rr = P.block<3, 3>(kR, kR);
  P.middleRows<3>(kR).setZero();
  P.middleCols<3>(kR).setZero();
  P.block<3, 3>(kR, kR) = P_rr;
  const Vec3 z_meas(1.3, 1.8, 3.1);
  const double w = 50.0;  // 1/σ²
  // Closed form: H = [I 0 ...], R = I/w.
  Eigen::Matrix<double, 3, 18> H = Eigen::Matrix<double, 3, 18>::Zero();
  H.leftCols<3>().setIdentity();
  const Eigen::Matrix3d S = H * P * H.transpose() + Mat3::Identity() / w;
  const Eigen::Matrix<double, 18, 3> K = P * H.transpose() * S.inverse();
  const Vec18 dx = K * (z_meas - x.p_world_imu);
  const Mat18 P_kf = (Mat18::Identity() - K * H) * P;

  NavState xi = x;
  Mat18 Pi = P;
  auto measure = [&](const NavState& s, LinearizedMeasurement& lin) {
    // r = p − z, J = [I 0]: three residual rows summed into HᵀWH, HᵀWz.
    for (int k = 0; k < 3; ++k) {
      Vec6 J = Vec6::Zero();
      J(k) = 1.0;
      const double r = s.p_world_imu(k) - z_meas(k);
      lin.HtWH += w * J * J.transpose();
      lin.HtWz += w * r * J;
    }
    lin.num_matches = 3;
    return true;
  };
  const IeskfResult res =
      iterated_update(xi, Pi, 5, 1e-10, 1, measure, [](const LinearizedMeasurement&) {
        return Mat6::Zero();
      });
  EXPECT_EQ(res.status, IeskfResult::Status::kConverged);
  EXPECT_LT((xi.boxminus(x) - dx).norm(), 1e-9);
  EXPECT_LT((Pi - P_kf).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Ieskf, DampingSlowsTheStepButNotTheCovariance) {
  NavState x;
  Mat18 P = Mat18::Identity() * 0.1;
  auto measure = [&](const NavState& s, LinearizedMeasurement& lin) {
    Vec6 J = Vec6::Zero();
    J(0) = 1.0;
    lin.HtWH += 100.0 * J * J.transpose();
    lin.HtWz += 100.0 * (s.p_world_imu.x() - 1.0) * J;
    lin.num_matches = 10;
    return true;
  };
  NavState x_free = x, x_damped = x;
  Mat18 P_free = P, P_damped = P;
  iterated_update(x_free, P_free, 1, 1e-12, 1, measure,
                  [](const LinearizedMeasurement&) { return Mat6::Zero(); });
  iterated_update(x_damped, P_damped, 1, 1e-12, 1, measure, [](const LinearizedMeasurement&) {
    Mat6 D = Mat6::Zero();
    D(0, 0) = 1000.0;
    return D;
  });
  EXPECT_GT(x_free.p_world_imu.x(), 0.9);
  EXPECT_LT(x_damped.p_world_imu.x(), 0.2 * x_free.p_world_imu.x());
  EXPECT_LT((P_free - P_damped).norm(), 1e-12);  // posterior from the undamped information
}

TEST(Ieskf, DegenerateDirectionKeepsItsPriorCovarianceInClosedForm) {
  // A scan that constrains x strongly (1e4) and y only weakly (ε = 50, flagged degenerate):
  // with the y information removed (UpdateDamping::keep = I − e_y e_yᵀ) the posterior along y
  // is the prior's σ² exactly and the mean does not move along it, while x follows the
  // closed-form Kalman update 1/(1/σ² + I_x). Keeping the weak information instead shrinks
  // y to 1/(1/σ² + ε) with the mean held back by the damping: the inconsistency of issue 20.
  const double sigma2 = 0.04, info_x = 1e4, eps = 50.0;
  const Vec3 target(0.3, 0.2, 0.0);
  auto measure = [&](const NavState& s, LinearizedMeasurement& lin) {
    for (int k : {0, 1}) {
      Vec6 J = Vec6::Zero();
      J(k) = 1.0;
      const double w = k == 0 ? info_x : eps;
      lin.HtWH += w * J * J.transpose();
      lin.HtWz += w * (s.p_world_imu(k) - target(k)) * J;
    }
    lin.num_matches = 100;
    return true;
  };
  Mat6 P_degen = Mat6::Zero();
  P_degen(1, 1) = 1.0;
  NavState x_remap, x_old;
  Mat18 P_remap = Mat18::Identity() * sigma2, P_old = P_remap;
  iterated_update(x_remap, P_remap, 4, 1e-12, 1, measure, [&](const LinearizedMeasurement&) {
    UpdateDamping d;
    d.damping = 1e5 * P_degen;
    d.keep = Mat6::Identity() - P_degen;
    return d;
  });
  EXPECT_NEAR(P_remap(kP + 1, kP + 1), sigma2, 1e-15);
  EXPECT_NEAR(x_remap.p_world_imu.y(), 0.0, 1e-15);
  EXPECT_NEAR(P_remap(kP, kP), 1.0 / (1.0 / sigma2 + info_x), 1e-12);
  EXPECT_NEAR(x_remap.p_world_imu.x(), target.x() * info_x / (1.0 / sigma2 + info_x), 1e-9);
  // The step-only damping (keep = I) of before: y held back, yet its covariance shrank.
  iterated_update(x_old, P_old, 4, 1e-12, 1, measure, [&](const LinearizedMeasurement&) {
    return Mat6(1e5 * P_degen);
  });
  EXPECT_LT(x_old.p_world_imu.y(), 0.1 * target.y());
  EXPECT_NEAR(P_old(kP + 1, kP + 1), 1.0 / (1.0 / sigma2 + eps), 1e-12);
  EXPECT_LT(P_old(kP + 1, kP + 1), 0.7 * sigma2);
}

TEST(Ieskf, TooFewMatchesLeavesThePrior) {
  NavState x;
  x.p_world_imu = Vec3(1, 2, 3);
  Mat18 P = Mat18::Identity();
  const IeskfResult r = iterated_update(
      x, P, 4, 1e-6, 20,
      [](const NavState&, LinearizedMeasurement& lin) {
        lin.num_matches = 5;
        return true;
      },
      [](const LinearizedMeasurement&) { return Mat6::Zero(); });
  EXPECT_EQ(r.status, IeskfResult::Status::kTooFewMatches);
  EXPECT_EQ(x.p_world_imu, Vec3(1, 2, 3));
  EXPECT_EQ(P, Mat18::Identity());
}

}  // namespace
}  // namespace earol::lio
