// SE(3) helpers against finite differences, the 4×4 matrix exponential and closed forms.
#include <gtest/gtest.h>

#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "common/jacobian_tester.hpp"
#include "earol/core/se3.hpp"

namespace {

using earol::se3::Mat6;
using earol::se3::Pose;
using earol::se3::Vec6;
using earol::testing::jacobians_match;
using earol::testing::numeric_jacobian;

std::vector<Vec6> sample_twists() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec6> out;
  Vec6 small;
  small << 0.3, -0.2, 0.1, 1e-7, -2e-7, 1e-7;
  out.push_back(small);
  out.push_back(Vec6::Zero());
  for (int i = 0; i < 15; ++i) {
    Vec6 xi;
    for (int k = 0; k < 6; ++k) xi(k) = 2.0 * u(rng);
    out.push_back(xi);
  }
  return out;
}

Pose retract_pose(const Pose& T, const Eigen::VectorXd& d) { return T * earol::se3::exp(Vec6(d)); }
Eigen::VectorXd local_pose(const Pose& a, const Pose& b) { return earol::se3::log(b.inverse() * a); }
Vec6 retract_vec(const Vec6& x, const Eigen::VectorXd& d) { return x + Vec6(d); }
Eigen::VectorXd local_vec(const Vec6& a, const Vec6& b) { return a - b; }

TEST(Se3, ExpMatchesMatrixExponential) {
  for (const Vec6& xi : sample_twists()) {
    const Eigen::Matrix4d ref = earol::se3::hat(xi).exp();
    EXPECT_TRUE(earol::se3::exp(xi).matrix().isApprox(ref, 1e-10)) << xi.transpose();
  }
}

TEST(Se3, LogInvertsExp) {
  for (const Vec6& xi : sample_twists()) {
    if (xi.tail<3>().norm() > 3.0) continue;
    EXPECT_LT((earol::se3::log(earol::se3::exp(xi)) - xi).norm(), 1e-9) << xi.transpose();
  }
}

TEST(Se3, RightJacobianMatchesFiniteDifferences) {
  for (const Vec6& xi : sample_twists()) {
    Mat6 J;
    earol::se3::exp(xi, &J);
    const Eigen::MatrixXd Jn = numeric_jacobian<Vec6, Pose>(
        xi, 6, 6, [](const Vec6& x) { return earol::se3::exp(x); }, retract_vec, local_pose);
    EXPECT_TRUE(jacobians_match(J, Jn, 1e-6)) << xi.transpose();
    EXPECT_TRUE((earol::se3::right_jacobian(xi) * earol::se3::right_jacobian_inverse(xi))
                    .isApprox(Mat6::Identity(), 1e-9));
  }
}

TEST(Se3, LogJacobianMatchesFiniteDifferences) {
  for (const Vec6& xi : sample_twists()) {
    if (xi.tail<3>().norm() > 2.8) continue;
    const Pose T = earol::se3::exp(xi);
    Mat6 J;
    earol::se3::log(T, &J);
    const Eigen::MatrixXd Jn = numeric_jacobian<Pose, Vec6>(
        T, 6, 6, [](const Pose& x) { return earol::se3::log(x); }, retract_pose, local_vec);
    EXPECT_TRUE(jacobians_match(J, Jn, 1e-6)) << xi.transpose();
  }
}

TEST(Se3, AdjointConjugatesTwists) {
  const Pose T = earol::se3::exp((Vec6() << 1.0, -2.0, 0.5, 0.3, 0.2, -0.7).finished());
  const Vec6 xi = (Vec6() << 0.1, 0.4, -0.3, 0.2, -0.1, 0.5).finished();
  const Pose lhs = T * earol::se3::exp(xi) * T.inverse();
  const Pose rhs = earol::se3::exp(earol::se3::adjoint(T) * xi);
  EXPECT_TRUE(lhs.matrix().isApprox(rhs.matrix(), 1e-10));
}

TEST(Se3, PlusMinusJacobiansMatchFiniteDifferences) {
  const Pose T = earol::se3::exp((Vec6() << 1.0, 2.0, -0.5, 0.4, -0.3, 0.9).finished());
  for (const Vec6& d : sample_twists()) {
    if (d.tail<3>().norm() > 2.5) continue;
    Mat6 J_T, J_d;
    const Pose Ta = earol::se3::plus(T, d, &J_T, &J_d);
    EXPECT_TRUE(jacobians_match(
        J_T, numeric_jacobian<Pose, Pose>(T, 6, 6, [&](const Pose& x) { return earol::se3::plus(x, d); },
                                          retract_pose, local_pose), 1e-6));
    EXPECT_TRUE(jacobians_match(
        J_d, numeric_jacobian<Vec6, Pose>(d, 6, 6, [&](const Vec6& x) { return earol::se3::plus(T, x); },
                                          retract_vec, local_pose), 1e-6));
    Mat6 J_a, J_b;
    const Vec6 diff = earol::se3::minus(Ta, T, &J_a, &J_b);
    EXPECT_LT((diff - d).norm(), 1e-9);
    EXPECT_TRUE(jacobians_match(
        J_a, numeric_jacobian<Pose, Vec6>(Ta, 6, 6, [&](const Pose& x) { return earol::se3::minus(x, T); },
                                          retract_pose, local_vec), 1e-6));
    EXPECT_TRUE(jacobians_match(
        J_b, numeric_jacobian<Pose, Vec6>(T, 6, 6, [&](const Pose& x) { return earol::se3::minus(Ta, x); },
                                          retract_pose, local_vec), 1e-6));
  }
}

TEST(Se3, TesterCatchesASignError) {
  const Vec6 xi = (Vec6() << 0.5, -0.4, 0.3, 0.6, 0.2, -0.9).finished();
  const Eigen::MatrixXd Jn = numeric_jacobian<Vec6, Pose>(
      xi, 6, 6, [](const Vec6& x) { return earol::se3::exp(x); }, retract_vec, local_pose);
  EXPECT_FALSE(jacobians_match(earol::se3::left_jacobian(xi), Jn, 1e-6));
}

}  // namespace
