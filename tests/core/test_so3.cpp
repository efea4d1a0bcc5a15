// SO(3) helpers against finite differences on the manifold and closed forms.
#include <gtest/gtest.h>

#include <random>

#include "common/jacobian_tester.hpp"
#include "earol/core/so3.hpp"

namespace {

using earol::so3::Mat3;
using earol::so3::Vec3;
using earol::testing::jacobians_match;
using earol::testing::numeric_jacobian;

std::vector<Vec3> sample_rotation_vectors() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> out = {Vec3::Zero(), Vec3(1e-8, -2e-8, 3e-9), Vec3(0.0, 0.0, 3.0)};
  for (int i = 0; i < 20; ++i) {
    Vec3 w(u(rng), u(rng), u(rng));
    out.push_back(w.normalized() * (0.01 + 3.0 * std::abs(u(rng))));
  }
  return out;
}

Mat3 retract_rot(const Mat3& R, const Eigen::VectorXd& d) { return R * earol::so3::exp(Vec3(d)); }
Eigen::VectorXd local_rot(const Mat3& a, const Mat3& b) { return earol::so3::log(b.transpose() * a); }
Eigen::VectorXd local_vec(const Vec3& a, const Vec3& b) { return a - b; }
Vec3 retract_vec(const Vec3& x, const Eigen::VectorXd& d) { return x + Vec3(d); }

TEST(So3, HatVeeRoundTripAndCrossProduct) {
  const Vec3 w(0.3, -1.2, 2.0), v(-0.7, 0.1, 0.4);
  EXPECT_TRUE(earol::so3::vee(earol::so3::hat(w)).isApprox(w));
  EXPECT_TRUE((earol::so3::hat(w) * v).isApprox(w.cross(v)));
}

TEST(So3, ExpMatchesEigenAngleAxis) {
  for (const Vec3& w : sample_rotation_vectors()) {
    const double theta = w.norm();
    const Mat3 ref = theta > 0 ? Eigen::AngleAxisd(theta, w / theta).toRotationMatrix()
                               : Mat3::Identity();
    EXPECT_TRUE(earol::so3::exp(w).isApprox(ref, 1e-12)) << w.transpose();
  }
}

TEST(So3, RotateMatchesEigenAngleAxisOnVectors) {
  const Vec3 v(0.7, -2.5, 1.3);
  for (const Vec3& w : sample_rotation_vectors()) {
    const double theta = w.norm();
    const Mat3 ref = theta > 0 ? Eigen::AngleAxisd(theta, w / theta).toRotationMatrix()
                               : Mat3::Identity();
    EXPECT_LT((earol::so3::rotate(w, v) - ref * v).norm(), 1e-12 * v.norm()) << w.transpose();
  }
}

TEST(So3, LogInvertsExpIncludingNearPi) {
  for (const Vec3& w : sample_rotation_vectors()) {
    const Vec3 back = earol::so3::log(earol::so3::exp(w));
    EXPECT_LT((back - w).norm(), 1e-9) << w.transpose();
  }
  const Vec3 near_pi = Vec3(1, 2, 3).normalized() * (earol::kPi - 1e-7);
  EXPECT_LT((earol::so3::log(earol::so3::exp(near_pi)) - near_pi).norm(), 1e-6);
}

TEST(So3, RightJacobianOfExpMatchesFiniteDifferences) {
  for (const Vec3& w : sample_rotation_vectors()) {
    Mat3 J;
    earol::so3::exp(w, &J);
    const Eigen::MatrixXd Jn = numeric_jacobian<Vec3, Mat3>(
        w, 3, 3, [](const Vec3& x) { return earol::so3::exp(x); }, retract_vec, local_rot);
    EXPECT_TRUE(jacobians_match(J, Jn, 1e-7)) << w.transpose();
  }
}

TEST(So3, InverseRightJacobianOfLogMatchesFiniteDifferences) {
  for (const Vec3& w : sample_rotation_vectors()) {
    if (w.norm() > 3.0) continue;  // Log is discontinuous at π
    const Mat3 R = earol::so3::exp(w);
    Mat3 J;
    earol::so3::log(R, &J);
    const Eigen::MatrixXd Jn = numeric_jacobian<Mat3, Vec3>(
        R, 3, 3, [](const Mat3& x) { return earol::so3::log(x); }, retract_rot, local_vec);
    EXPECT_TRUE(jacobians_match(J, Jn, 1e-7)) << w.transpose();
    EXPECT_TRUE((earol::so3::right_jacobian(w) * earol::so3::right_jacobian_inverse(w))
                    .isApprox(Mat3::Identity(), 1e-10));
  }
}

TEST(So3, LeftJacobianIsTransposeRelatedToRight) {
  // Jl(w) = R(w)·Jr(w), a closed-form identity that catches sign errors in either.
  for (const Vec3& w : sample_rotation_vectors()) {
    const Mat3 lhs = earol::so3::left_jacobian(w);
    const Mat3 rhs = earol::so3::exp(w) * earol::so3::right_jacobian(w);
    EXPECT_TRUE(lhs.isApprox(rhs, 1e-10)) << w.transpose();
  }
}

TEST(So3, PlusAndMinusJacobiansMatchFiniteDifferences) {
  const Mat3 R = earol::so3::exp(Vec3(0.4, -0.9, 1.3));
  for (const Vec3& d : sample_rotation_vectors()) {
    if (d.norm() > 2.5) continue;
    Mat3 J_R, J_d;
    earol::so3::plus(R, d, &J_R, &J_d);
    const Eigen::MatrixXd Jn_R = numeric_jacobian<Mat3, Mat3>(
        R, 3, 3, [&](const Mat3& x) { return earol::so3::plus(x, d); }, retract_rot, local_rot);
    const Eigen::MatrixXd Jn_d = numeric_jacobian<Vec3, Mat3>(
        d, 3, 3, [&](const Vec3& x) { return earol::so3::plus(R, x); }, retract_vec, local_rot);
    EXPECT_TRUE(jacobians_match(J_R, Jn_R, 1e-7));
    EXPECT_TRUE(jacobians_match(J_d, Jn_d, 1e-7));

    const Mat3 Ra = earol::so3::plus(R, d);
    Mat3 J_a, J_b;
    const Vec3 diff = earol::so3::minus(Ra, R, &J_a, &J_b);
    EXPECT_LT((diff - d).norm(), 1e-9);
    const Eigen::MatrixXd Jn_a = numeric_jacobian<Mat3, Vec3>(
        Ra, 3, 3, [&](const Mat3& x) { return earol::so3::minus(x, R); }, retract_rot, local_vec);
    const Eigen::MatrixXd Jn_b = numeric_jacobian<Mat3, Vec3>(
        R, 3, 3, [&](const Mat3& x) { return earol::so3::minus(Ra, x); }, retract_rot, local_vec);
    EXPECT_TRUE(jacobians_match(J_a, Jn_a, 1e-6));
    EXPECT_TRUE(jacobians_match(J_b, Jn_b, 1e-6));
  }
}

TEST(So3, TesterCatchesATransposedJacobian) {
  // The shared tester must be able to fail: a transposed Jr is rejected.
  const Vec3 w(0.5, -0.8, 1.1);
  const Eigen::MatrixXd Jn = numeric_jacobian<Vec3, Mat3>(
      w, 3, 3, [](const Vec3& x) { return earol::so3::exp(x); }, retract_vec, local_rot);
  EXPECT_FALSE(jacobians_match(earol::so3::right_jacobian(w).transpose(), Jn, 1e-7));
  EXPECT_FALSE(jacobians_match(-earol::so3::right_jacobian(w), Jn, 1e-7));
}

TEST(So3, RollPitchYawRoundTripAndWrap) {
  const Mat3 R = earol::so3::from_roll_pitch_yaw(0.2, -0.4, 2.9);
  const Vec3 rpy = earol::so3::roll_pitch_yaw(R);
  EXPECT_NEAR(rpy.x(), 0.2, 1e-12);
  EXPECT_NEAR(rpy.y(), -0.4, 1e-12);
  EXPECT_NEAR(rpy.z(), 2.9, 1e-12);
  EXPECT_NEAR(earol::so3::wrap_angle(3.5 * earol::kPi), -0.5 * earol::kPi, 1e-12);
  EXPECT_NEAR(earol::so3::wrap_angle(-0.25), -0.25, 1e-15);
}

}  // namespace
