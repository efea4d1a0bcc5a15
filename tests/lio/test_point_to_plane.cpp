// The analytic Jacobians of the update against central finite differences on the manifold:
// the point-to-plane row of EAROL Eq. (9) and the re-projection J^κ of the IESKF prior.
#include <gtest/gtest.h>

#include <random>

#include "earol/lio/ieskf.hpp"
#include "earol/lio/point_to_plane.hpp"

namespace earol::lio {
namespace {

NavState random_state(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  NavState x;
  x.p_world_imu = Vec3(n(rng), n(rng), n(rng));
  x.R_world_imu = so3::exp(Vec3(n(rng), n(rng), n(rng)));
  x.v_world = Vec3(n(rng), n(rng), n(rng));
  x.bias_acc = 0.05 * Vec3(n(rng), n(rng), n(rng));
  x.bias_gyro = 0.01 * Vec3(n(rng), n(rng), n(rng));
  x.gravity_world = Vec3(0.1 * n(rng), 0.1 * n(rng), -9.81);
  return x;
}

TEST(PointToPlane, JacobianMatchesFiniteDifferencesOnTheManifold) {
  std::mt19937 rng(20);
  std::normal_distribution<double> n(0.0, 1.0);
  constexpr double kStep = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const NavState x = random_state(rng);
    const Vec3 p_imu = 5.0 * Vec3(n(rng), n(rng), n(rng));
    const Vec3 normal = Vec3(n(rng), n(rng), n(rng)).normalized();
    const Vec3 centroid = 3.0 * Vec3(n(rng), n(rng), n(rng));
    const auto residual = [&](const NavState& s) {
      return normal.dot(s.R_world_imu * p_imu + s.p_world_imu - centroid);
    };
    const Vec6 J = point_to_plane_jacobian(x.R_world_imu, p_imu, normal);
    for (int k = 0; k < 6; ++k) {
      Vec18 d = Vec18::Zero();
      d(k) = kStep;  // [δp, δθ] are the first six error-state components
      const double fd = (residual(x.boxplus(d)) - residual(x.boxplus(-d))) / (2.0 * kStep);
      EXPECT_NEAR(J(k), fd, 1e-6 * (1.0 + std::abs(fd))) << "trial " << trial << " column " << k;
    }
  }
}

TEST(Ieskf, BoxminusJacobianInverseMatchesFiniteDifferences) {
  // J^κ = ∂((x^κ ⊞ Δ) ⊟ x̂)/∂Δ at Δ = 0, by central differences; the update uses its inverse.
  // The attitude part is Jr⁻¹(δθ), so far from the prior (δθ of 0.3–1.2 rad) it is far from
  // the identity and the check can fail.
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  constexpr double kStep = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const NavState x_prior = random_state(rng);
    Vec18 delta = Vec18::Zero();
    for (int k = 0; k < 18; ++k) delta(k) = 0.1 * n(rng);
    const Vec3 dtheta = Vec3(n(rng), n(rng), n(rng)).normalized() * (0.3 + 0.1 * trial);
    delta.segment<3>(kR) = dtheta;
    const NavState x = x_prior.boxplus(delta);
    Mat18 J_fd;
    for (int k = 0; k < 18; ++k) {
      Vec18 d = Vec18::Zero();
      d(k) = kStep;
      J_fd.col(k) =
          (x.boxplus(d).boxminus(x_prior) - x.boxplus(-d).boxminus(x_prior)) / (2.0 * kStep);
    }
    const Mat18 Jinv = boxminus_jacobian_inverse(x.boxminus(x_prior));
    EXPECT_LT((Jinv * J_fd - Mat18::Identity()).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
    // It is not the identity: a test of an identity-only J^κ would fail here.
    EXPECT_GT((J_fd - Mat18::Identity()).cwiseAbs().maxCoeff(), 0.05) << "trial " << trial;
  }
}

}  // namespace
}  // namespace earol::lio
