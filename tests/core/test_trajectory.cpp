// Trajectory evaluation against finite differences of itself and closed forms.
#include <gtest/gtest.h>

#include <random>

#include "earol/core/trajectory.hpp"

namespace {

earol::Trajectory random_trajectory(unsigned seed, int pieces, int degree) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  earol::Trajectory traj;
  for (int i = 0; i < pieces; ++i) {
    earol::Trajectory::Coefficients c(3, degree + 1);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k <= degree; ++k) c(r, k) = u(rng);
    traj.add_piece(0.5 + 0.5 * std::abs(u(rng)), c);
  }
  return traj;
}

TEST(Trajectory, DerivativesMatchCentralDifferences) {
  const earol::Trajectory traj = random_trajectory(3, 4, 7);
  const double h = 1e-5;
  for (double t = 0.05; t < traj.duration() - 0.05; t += 0.137) {
    // Stay away from piece joints, where the random pieces are discontinuous.
    const auto [i, tau] = traj.locate(t);
    if (tau < 2 * h || tau > traj.piece(i).duration_s - 2 * h) continue;
    for (int order = 0; order < 4; ++order) {
      const Eigen::Vector3d fd =
          (traj.derivative(t + h, order) - traj.derivative(t - h, order)) / (2 * h);
      EXPECT_LT((traj.derivative(t, order + 1) - fd).norm(), 1e-5 * (1 + fd.norm()))
          << "order " << order << " at t=" << t;
    }
  }
}

TEST(Trajectory, RestToRestIsAtRestAtBothEndsAndReachesTheGoal) {
  const Eigen::Vector3d a(1, 2, 3), b(4, -1, 2);
  const earol::Trajectory traj = earol::Trajectory::rest_to_rest(a, b, 2.0);
  EXPECT_LT((traj.position(0) - a).norm(), 1e-12);
  EXPECT_LT((traj.position(2.0) - b).norm(), 1e-12);
  EXPECT_LT(traj.velocity(0).norm() + traj.velocity(2.0).norm(), 1e-12);
  EXPECT_LT(traj.acceleration(0).norm() + traj.acceleration(2.0).norm(), 1e-12);
  // Quintic rest-to-rest: peak speed 15/8 · |b − a| / T at the midpoint.
  EXPECT_NEAR(traj.velocity(1.0).norm(), 15.0 / 8.0 * (b - a).norm() / 2.0, 1e-12);
}

TEST(Trajectory, MovingToRestMeetsItsBoundaryConditions) {
  const Eigen::Vector3d a(1, 2, 3), v(0.8, -0.3, 0.1), b(1.5, 1.8, 3.0);
  const double T = 1.6;
  const earol::Trajectory traj = earol::Trajectory::moving_to_rest(a, v, b, T);
  EXPECT_LT((traj.position(0) - a).norm(), 1e-12);
  EXPECT_LT((traj.velocity(0) - v).norm(), 1e-12);
  EXPECT_LT(traj.acceleration(0).norm(), 1e-12);
  EXPECT_LT((traj.position(T) - b).norm(), 1e-12);
  EXPECT_LT(traj.velocity(T).norm(), 1e-12);
  EXPECT_LT(traj.acceleration(T).norm(), 1e-12);
  // At rest at the start it is the minimum-jerk blend a + (b − a)(10s³ − 15s⁴ + 6s⁵).
  const earol::Trajectory m2r = earol::Trajectory::moving_to_rest(a, Eigen::Vector3d::Zero(), b, T);
  for (double t = 0.0; t <= T; t += 0.1) {
    const double s = t / T;
    const Eigen::Vector3d expected = a + (b - a) * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s);
    EXPECT_LT((m2r.position(t) - expected).norm(), 1e-12) << t;
  }
  // Stopping over d = v T / 2: the speed falls monotonically as v (1 − 3s² + 2s³), s = t / T
  // (the cubic Hermite blend, derived by hand).
  const earol::Trajectory stop = earol::Trajectory::moving_to_rest(a, v, a + 0.5 * T * v, T);
  for (double t = 0.0; t <= T; t += 0.05) {
    const double s = t / T;
    EXPECT_LT((stop.velocity(t) - v * (1.0 - 3.0 * s * s + 2.0 * s * s * s)).norm(), 1e-12) << t;
  }
}

TEST(Trajectory, LocatesPiecesAndClampsTime) {
  earol::Trajectory traj;
  earol::Trajectory::Coefficients c = earol::Trajectory::Coefficients::Zero(3, 2);
  c.col(1) = Eigen::Vector3d(1, 0, 0);
  traj.add_piece(1.0, c);
  c.col(0) = Eigen::Vector3d(1, 0, 0);
  traj.add_piece(2.0, c);
  EXPECT_DOUBLE_EQ(traj.duration(), 3.0);
  EXPECT_EQ(traj.locate(0.5).first, 0u);
  EXPECT_EQ(traj.locate(1.5).first, 1u);
  EXPECT_NEAR(traj.position(2.5).x(), 2.5, 1e-15);
  EXPECT_NEAR(traj.position(10.0).x(), 3.0, 1e-15);  // clamped at the end
  EXPECT_NEAR(traj.position(-1.0).x(), 0.0, 1e-15);  // clamped at the start
}

TEST(Trajectory, RejectsBadPiecesAndEmptyQueries) {
  earol::Trajectory traj;
  EXPECT_THROW(traj.position(0.0), earol::Error);
  earol::Trajectory::Coefficients c = earol::Trajectory::Coefficients::Zero(3, 2);
  EXPECT_THROW(traj.add_piece(0.0, c), earol::Error);
  EXPECT_THROW(traj.add_piece(-1.0, c), earol::Error);
  c(0, 0) = std::nan("");
  EXPECT_THROW(traj.add_piece(1.0, c), earol::Error);
}

}  // namespace
