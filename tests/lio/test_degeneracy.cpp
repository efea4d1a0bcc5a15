// Degeneracy detection on the information matrix of synthetic scenes: a corridor is flagged
// along its axis, an open field in x, y and yaw, a junction not at all; the verdict does not
// depend on how many points see the same geometry, and coupling counts.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <random>

#include "earol/core/odometry_state.hpp"
#include "earol/lio/config.hpp"
#include "earol/lio/degeneracy.hpp"
#include "earol/lio/odometry.hpp"

namespace earol::lio {
namespace {

struct Scene {
  Mat6 info = Mat6::Zero();
  double weight_sum = 0.0;
  std::mt19937 rng{1};
  void add(const Vec3& p, const Vec3& n, double w = 1.0 / Config{}.laser_point_cov) {
    // Default weight: the baseline residual's, 1 / laser_point_cov.
    const Vec6 J = point_to_plane_jacobian(Mat3::Identity(), p, n);
    info += w * J * J.transpose();
    weight_sum += w;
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

unsigned flags(const Scene& s) {
  const Config c;
  const DegeneracyResult r = detect_degeneracy(s.info, s.weight_sum, degeneracy_options(c));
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
  EXPECT_EQ(degenerate_axes_to_string(flags(s)), "x");
}

TEST(Degeneracy, OpenFieldFlaggedInXYAndYaw) {
  Scene s;
  s.floor(5000, 15.0);
  EXPECT_EQ(degenerate_axes_to_string(flags(s)), "x,y,yaw");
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
  EXPECT_EQ(flags(s), 0u);
}

TEST(Degeneracy, ProjectorSpansTheDegenerateDirections) {
  Scene s;
  s.floor(3000, 10.0);
  const DegeneracyResult r = detect_degeneracy(s.info, s.weight_sum, degeneracy_options(Config{}));
  ASSERT_EQ(r.directions.size(), 3u);
  // P_degen is a projector (P² = P) of rank 3 and the damping only acts inside it.
  EXPECT_LT((r.P_degen * r.P_degen - r.P_degen).norm(), 1e-9);
  EXPECT_NEAR(r.P_degen.trace(), 3.0, 1e-9);
  const Mat6 outside = Mat6::Identity() - r.P_degen;
  EXPECT_LT((outside * r.damping).norm(), 1e-6 * r.damping.norm());
}

TEST(Degeneracy, DuplicatingEveryPointChangesNothing) {
  // The same corridor seen through 1× and 3× the points (every point repeated, as a denser
  // scan voxel would give): the information triples, the verdict and the directions do not
  // change. With a floor on the absolute information (σ = 1/√λ below 1 cm, the detection
  // before issue 20), the 1× corridor's walls are too weak and the 3× one's are not.
  for (const int copies : {1, 3, 10}) {
    Scene one, many;
    one.floor_strip(200, 10.0, 1.0);
    one.wall_along_x(60, 1.0, -10.0, 10.0);
    one.wall_along_x(60, -1.0, -10.0, 10.0);
    many.rng = std::mt19937{1};
    for (int c = 0; c < copies; ++c) {
      many.rng = std::mt19937{1};
      many.floor_strip(200, 10.0, 1.0);
      many.wall_along_x(60, 1.0, -10.0, 10.0);
      many.wall_along_x(60, -1.0, -10.0, 10.0);
    }
    EXPECT_LT((many.info - copies * one.info).norm(), 1e-9 * many.info.norm());
    const DegeneracyOptions o = degeneracy_options(Config{});
    const DegeneracyResult a = detect_degeneracy(one.info, one.weight_sum, o);
    const DegeneracyResult b = detect_degeneracy(many.info, many.weight_sum, o);
    EXPECT_EQ(degenerate_axes_to_string(flags(one)), "x") << copies;
    EXPECT_EQ(flags(one), flags(many)) << copies;
    EXPECT_LT((a.P_degen - b.P_degen).norm(), 1e-9) << copies;
    EXPECT_LT((a.info_translation - b.info_translation).norm(), 1e-12);
    EXPECT_LT((a.info_rotation - b.info_rotation).norm(), 1e-9);
    // The damping stays relative to the (tripled) information it acts on.
    EXPECT_LT((b.damping - copies * a.damping).norm(), 1e-6 * b.damping.norm() + 1e-9);
  }
  // Before issue 20 a direction also had to be weaker than σ = 1/√λ = 2 mrad in absolute
  // terms: the corridor's roll (short lever arms, γ ≈ 0.005) has 1/0.002² = 2.5e5 of
  // information somewhere between 1× and 10× the points, so that test flagged roll on the
  // sparse copy and not on the dense one. Per unit weight it is the same 0.1–0.5 m².
  Scene one, ten;
  for (Scene* s : {&one, &ten}) {
    for (int c = 0; c < (s == &one ? 1 : 10); ++c) {
      s->rng = std::mt19937{1};
      s->floor_strip(200, 10.0, 1.0);
      s->wall_along_x(60, 1.0, -10.0, 10.0);
      s->wall_along_x(60, -1.0, -10.0, 10.0);
    }
  }
  const double roll_1 = one.info(3, 3), roll_10 = ten.info(3, 3);
  EXPECT_LT(roll_1, 1.0 / (0.002 * 0.002));
  EXPECT_GT(roll_10, 1.0 / (0.002 * 0.002));
  const DegeneracyResult r1 = detect_degeneracy(one.info, one.weight_sum, degeneracy_options(Config{}));
  EXPECT_GT(r1.info_rotation(0), 0.1);
  EXPECT_LT(r1.info_rotation(0), 0.5);
}

TEST(Degeneracy, CouplingCountsThroughTheSchurComplement) {
  // Points all over a sphere of radius 2 centred 4 m ahead: every normal points away from
  // the centre, so a rotation about the centre moves no point off the surface. Both 3×3
  // blocks alone are well conditioned (normals in every direction, lever arms of metres)
  // but for the roll about the line of sight, yet a shift across the line of sight is undone
  // by a rotation: the Schur complements flag the two cross shifts and all three rotations.
  Scene s;
  std::normal_distribution<double> g(0.0, 1.0);
  const Vec3 centre(4.0, 0.0, 0.0);
  for (int i = 0; i < 3000; ++i) {
    const Vec3 n = Vec3(g(s.rng), g(s.rng), g(s.rng)).normalized();
    s.add(centre + 2.0 * n, n);
  }
  const Mat6 I = s.info / s.weight_sum;
  Eigen::SelfAdjointEigenSolver<Mat3> tt(I.topLeftCorner<3, 3>()), rr(I.bottomRightCorner<3, 3>());
  EXPECT_GT(tt.eigenvalues()(0), 0.25);  // about 1/3 each
  // Alone, the rotation block misses only the roll about the line of sight (a symmetry of
  // the sphere); pitch and yaw have lever arms of metres.
  EXPECT_LT(rr.eigenvalues()(0), 1e-9);
  EXPECT_GT(rr.eigenvalues()(1), 1.0);
  const DegeneracyResult r = detect_degeneracy(s.info, s.weight_sum, degeneracy_options(Config{}));
  EXPECT_EQ(degenerate_axes_to_string(degenerate_axes(r.directions, Mat3::Identity(), Mat3::Identity())),
            "y,z,roll,pitch,yaw");
  EXPECT_LT(r.info_translation(1), 1e-9);
  EXPECT_GT(r.info_translation(2), 0.25);  // along the line of sight
}

}  // namespace
}  // namespace earol::lio
