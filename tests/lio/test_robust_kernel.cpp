// The Cauchy M-estimator on point-to-plane residuals: scan points on a surface the map does
// not hold (within FAST-LIO2's residual gate) bias the plain least-squares update; the robust
// update stays at the true pose. Reference: the closed-form answer, the identity.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "earol/lio/registration.hpp"

namespace earol::lio {
namespace {

struct Scene {
  std::vector<Vec3> map_world;
  std::vector<Vec3> scan_imu;
};

/// A floor (z = 0) and two perpendicular walls (x = 4, y = 4) in the map; the scan sees the
/// same surfaces from the identity pose plus a patch 12 cm above the floor that the map lacks
/// (a mat, a box lid: what the nearest map plane does not describe).
Scene make_scene(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-4.0, 4.0), h(0.0, 2.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  Scene s;
  auto surface_point = [&](int which) {
    switch (which) {
      case 0: return Vec3(u(rng), u(rng), noise(rng));
      case 1: return Vec3(4.0 + noise(rng), u(rng), h(rng));
      default: return Vec3(u(rng), 4.0 + noise(rng), h(rng));
    }
  };
  for (int i = 0; i < 6000; ++i) s.map_world.push_back(surface_point(i % 3));
  for (int i = 0; i < 900; ++i) s.scan_imu.push_back(surface_point(i % 3));
  std::uniform_real_distribution<double> patch(0.5, 2.5);
  for (int i = 0; i < 150; ++i) s.scan_imu.push_back(Vec3(patch(rng), patch(rng), 0.12 + noise(rng)));
  return s;
}

/// The iterated update from the true pose with a weak prior: where the residuals take it.
NavState register_scene(const Scene& scene, double robust_scale_m) {
  mapping::VoxelMapConfig mc;
  mc.voxel_size_m = 1.0;
  mc.max_points_per_voxel = 60;
  mc.min_point_spacing_m = 0.05;
  mapping::VoxelHashMap map(mc);
  map.insert(scene.map_world);
  MatchOptions opt;
  opt.robust_scale_m = robust_scale_m;
  MatchCache cache;
  NavState x;
  Mat18 P = Mat18::Identity();
  P.block<3, 3>(kR, kR) *= 0.01;
  int it = 0;
  iterated_update(
      x, P, 10, 1e-6, 20,
      [&](const NavState& s, LinearizedMeasurement& lin) {
        return linearize_point_to_plane(s, scene.scan_imu, map, nullptr, opt, it++ < 2, cache,
                                        lin).matches > 0;
      },
      [](const LinearizedMeasurement&) { return Mat6::Zero(); });
  return x;
}

TEST(RobustKernel, OffSurfacePatchBiasesLeastSquaresNotCauchy) {
  for (const std::uint32_t seed : {1u, 2u, 3u}) {
    const Scene scene = make_scene(seed);
    const NavState ls = register_scene(scene, 0.0);
    const NavState cauchy = register_scene(scene, 0.02);
    const double ls_tilt = so3::log(ls.R_world_imu).head<2>().norm();
    const double cauchy_tilt = so3::log(cauchy.R_world_imu).head<2>().norm();
    // 150 of 1050 points 12 cm off: least squares lifts and tilts the pose measurably.
    EXPECT_GT(std::abs(ls.p_world_imu.z()), 0.005) << "seed " << seed;
    EXPECT_LT(std::abs(cauchy.p_world_imu.z()), 0.002) << "seed " << seed;
    EXPECT_LT(cauchy.p_world_imu.norm(), 0.3 * ls.p_world_imu.norm()) << "seed " << seed;
    std::cout << "seed " << seed << ": least squares z " << ls.p_world_imu.z() * 100 << " cm, tilt "
              << rad_to_deg(ls_tilt) << " deg; Cauchy z " << cauchy.p_world_imu.z() * 100
              << " cm, tilt " << rad_to_deg(cauchy_tilt) << " deg\n";
    EXPECT_LT(cauchy_tilt, deg_to_rad(0.1)) << "seed " << seed;
    EXPECT_LT(cauchy_tilt, 0.5 * ls_tilt) << "seed " << seed;
  }
}

TEST(RobustKernel, CleanSceneGivesTheSameAnswer) {
  // Without the off-surface patch both estimators sit at the truth.
  Scene scene = make_scene(7);
  scene.scan_imu.resize(900);
  const NavState ls = register_scene(scene, 0.0);
  const NavState cauchy = register_scene(scene, 0.02);
  EXPECT_LT(ls.p_world_imu.norm(), 0.003);
  EXPECT_LT(cauchy.p_world_imu.norm(), 0.003);
  EXPECT_LT((ls.p_world_imu - cauchy.p_world_imu).norm(), 0.002);
}

}  // namespace
}  // namespace earol::lio
