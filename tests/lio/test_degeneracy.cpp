// Degeneracy detection on the information matrix of synthetic scenes: a corridor is flagged
// along its axis, an open field in x, y and yaw, a junction not at all.
#include <gtest/gtest.h>

#include <random>

#include "earol/core/odometry_state.hpp"
#include "earol/lio/config.hpp"
#include "earol/lio/degeneracy.hpp"
#include "earol/lio/odometry.hpp"

namespace earol::lio {
namespace {

struct Scene {
  Mat6 info = Mat6::Zero();
  std::mt19937 rng{1};
  void add(const Vec3& p, const Vec3& n) {
    // Weight of the baseline residual, 1 / laser_point_cov.
    const Vec6 J = point_to_plane_jacobian(Mat3::Identity(), p, n);
    info += (1.0 / Config{}.laser_point_cov) * J * J.transpose();
  }
  void floor(int count, double half) {
    std::uniform_real_distribution<double> u(-half, half);
    for (int i = 0; i < count; ++i) add(Vec3(u(rng), u(rng), -1.0), Vec3::UnitZ());
  }
  void floor_strip(int count, double half_x, double half_y) {
    std::uniform_real_distribution<double> ux(-half_x, half_x), uy(-half_y, half_y);
    for (int i = 0; i < count; ++i) add(Vec3(ux(rng), uy(rng), -1.0), Vec3::UnitZ());
  }
  /// Wall at y = y0 along x (normal y), from z = −1 to 0.5 (returns above removed).
  void wall_along_x(int count, double y0, double x_min, double x_max) {
    std::uniform_real_distribution<double> ux(x_min, x_max), uz(-1.0, 0.5);
    for (int i = 0; i < count; ++i) add(Vec3(ux(rng), y0, uz(rng)), Vec3::UnitY());
  }
  void wall_along_y(int count, double x0, double y_min, double y_max) {
    std::uniform_real_distribution<double> uy(y_min, y_max), uz(-1.0, 0.5);
    for (int i = 0; i < count; ++i) add(Vec3(x0, uy(rng), uz(rng)), Vec3::UnitX());
  }
};

unsigned flags(const Mat6& info) {
  const Config c;
  const DegeneracyResult r = detect_degeneracy(info, degeneracy_options(c));
  return degenerate_axes(r.directions, Mat3::Identity(), Mat3::Identity());
}

TEST(Degeneracy, EntropyOfNormalisedEigenvalues) {
  EXPECT_NEAR(eigenvalue_entropy(Vec3::Constant(1.0 / 3.0)), std::log(3.0), 1e-12);
  EXPECT_NEAR(eigenvalue_entropy(Vec3(0.0, 0.5, 0.5)), std::log(2.0), 1e-12);
  EXPECT_NEAR(eigenvalue_entropy(Vec3(0.0, 0.0, 1.0)), 0.0, 1e-12);
}

TEST(Degeneracy, CorridorFlaggedAlongItsAxis) {
  Scene s;
  s.floor_strip(2000, 10.0, 1.0);
  s.wall_along_x(1500, 1.0, -10.0, 10.0);
  s.wall_along_x(1500, -1.0, -10.0, 10.0);
  EXPECT_EQ(degenerate_axes_to_string(flags(s.info)), "x");
}

TEST(Degeneracy, OpenFieldFlaggedInXYAndYaw) {
  Scene s;
  s.floor(5000, 15.0);
  EXPECT_EQ(degenerate_axes_to_string(flags(s.info)), "x,y,yaw");
}

TEST(Degeneracy, JunctionNotFlagged) {
  Scene s;
  s.floor(2000, 4.0);
  s.wall_along_x(700, 1.0, 1.0, 6.0);
  s.wall_along_x(700, -1.0, 1.0, 6.0);
  s.wall_along_x(700, 1.0, -6.0, -1.0);
  s.wall_along_x(700, -1.0, -6.0, -1.0);
  s.wall_along_y(700, 1.0, 1.0, 6.0);
  s.wall_along_y(700, -1.0, 1.0, 6.0);
  s.wall_along_y(700, 1.0, -6.0, -1.0);
  s.wall_along_y(700, -1.0, -6.0, -1.0);
  EXPECT_EQ(flags(s.info), 0u);
}

TEST(Degeneracy, ProjectorSpansTheDegenerateDirections) {
  Scene s;
  s.floor(3000, 10.0);
  const DegeneracyResult r = detect_degeneracy(s.info, degeneracy_options(Config{}));
  ASSERT_EQ(r.directions.size(), 3u);
  // P_degen is a projector (P² = P) of rank 3 and the damping only acts inside it.
  EXPECT_LT((r.P_degen * r.P_degen - r.P_degen).norm(), 1e-9);
  EXPECT_NEAR(r.P_degen.trace(), 3.0, 1e-9);
  const Mat6 outside = Mat6::Identity() - r.P_degen;
  EXPECT_LT((outside * r.damping).norm(), 1e-6 * r.damping.norm());
}

}  // namespace
}  // namespace earol::lio
