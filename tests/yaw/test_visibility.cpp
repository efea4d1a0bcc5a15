// The mount visibility model against brute-force ray geometry and the docs/paper-notes.md figures.
#include <gtest/gtest.h>

#include <random>

#include "earol/core/so3.hpp"
#include "earol/yaw/angles.hpp"
#include "earol/yaw/visibility.hpp"

namespace {

using earol::deg_to_rad;
using earol::rad_to_deg;
using earol::yaw::MountVisibility;

earol::LidarParams tilted() {
  earol::LidarParams p;
  p.mount = earol::LidarMount::kTilted;
  return p;
}

TEST(Visibility, AheadAtSensorHeightVisibleBehindNot) {
  const MountVisibility vis(tilted());
  const double z = vis.T_body_lidar().translation().z();
  for (double yaw : {0.0, 1.0, -2.5, 3.1}) {
    const Eigen::Vector3d ahead = earol::so3::rot_z(yaw) * Eigen::Vector3d(5.0, 0.0, z);
    const Eigen::Vector3d behind = earol::so3::rot_z(yaw) * Eigen::Vector3d(-5.0, 0.0, z);
    EXPECT_TRUE(vis.is_visible(ahead, yaw)) << yaw;
    EXPECT_FALSE(vis.is_visible(behind, yaw)) << yaw;
  }
  earol::LidarParams up = tilted();
  up.mount = earol::LidarMount::kUpright;
  const MountVisibility vis_up(up);
  // The upright mount sees a point 1 m above the sensor 5 m away in every direction.
  EXPECT_TRUE(vis_up.is_visible(Eigen::Vector3d(-5.0, 0.0, 1.0), 0.0));
  EXPECT_FALSE(vis.is_visible(Eigen::Vector3d(-5.0, 0.0, 1.0), 0.0));
}

TEST(Visibility, BodyElevationBandsMatchPaperNotes) {
  const MountVisibility vis(tilted());
  double lo, hi;
  ASSERT_TRUE(vis.body_elevation_band(0.0, lo, hi));  // forward: −32° … +27°
  EXPECT_NEAR(rad_to_deg(lo), -32.0, 0.05);
  EXPECT_NEAR(rad_to_deg(hi), 27.0, 0.05);
  ASSERT_TRUE(vis.body_elevation_band(earol::kPi, lo, hi));  // backward: −72° … −13°
  EXPECT_NEAR(rad_to_deg(lo), -72.0, 0.05);
  EXPECT_NEAR(rad_to_deg(hi), -13.0, 0.05);
  ASSERT_TRUE(vis.body_elevation_band(0.5 * earol::kPi, lo, hi));  // sides: about −56° … +7°
  EXPECT_NEAR(rad_to_deg(lo), -56.0, 2.0);
  EXPECT_NEAR(rad_to_deg(hi), 7.0, 2.0);
}

TEST(Visibility, AgreesWithBruteForceRays) {
  // Rays of the sensor's FOV, every 0.25° in azimuth and elevation, expressed in the world for
  // a given yaw; a point is seen when some ray passes within a quarter-grid of its direction.
  const earol::LidarParams params = tilted();
  const MountVisibility vis(params);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double step = deg_to_rad(0.25);
  int checked_visible = 0, checked_hidden = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const double yaw = u(rng) * earol::kPi;
    const Eigen::Matrix3d R_world_lidar = earol::so3::rot_z(yaw) * params.R_body_lidar();
    const Eigen::Vector3d o_world = earol::so3::rot_z(yaw) * params.t_body_lidar;
    std::vector<Eigen::Vector3d> rays;
    for (double el = deg_to_rad(params.min_elevation_deg);
         el <= deg_to_rad(params.max_elevation_deg) + 1e-12; el += step)
      for (double az = -earol::kPi; az < earol::kPi; az += step)
        rays.push_back(R_world_lidar * Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                       std::cos(el) * std::sin(az), std::sin(el)));
    for (int q = 0; q < 25; ++q) {
      const Eigen::Vector3d p(u(rng) * 8.0, u(rng) * 8.0, u(rng) * 3.0);
      const Eigen::Vector3d dir = (p - o_world).normalized();
      double best = -1.0;
      for (const Eigen::Vector3d& r : rays) best = std::max(best, r.dot(dir));
      const double nearest_ray_deg = rad_to_deg(std::acos(std::min(1.0, best)));
      // Skip points within 1° of the band's edges, where the ray grid decides.
      const double el = rad_to_deg(vis.sensor_elevation_rad(p, yaw));
      if (std::abs(el - params.min_elevation_deg) < 1.0 ||
          std::abs(el - params.max_elevation_deg) < 1.0)
        continue;
      if ((p - o_world).norm() < 0.5) continue;
      if (vis.is_visible(p, yaw)) {
        EXPECT_LT(nearest_ray_deg, 0.25) << "visible point far from every ray";
        ++checked_visible;
      } else {
        EXPECT_GT(nearest_ray_deg, 0.5) << "hidden point next to a ray";
        ++checked_hidden;
      }
    }
  }
  EXPECT_GT(checked_visible, 100);
  EXPECT_GT(checked_hidden, 100);
}

TEST(Visibility, VisibleYawsFaceTheTargetForAGroundTargetAtHeight) {
  const MountVisibility vis(tilted());
  // A target 4 m away, 0.3 m below the body: seen ahead and to the sides (the side band
  // reaches +7°), never from behind (the backward band ends at −13°).
  const Eigen::Vector3d p(0.0, 4.0, -0.3);
  const std::vector<double> yaws = vis.visible_yaws(p, deg_to_rad(1.0));
  ASSERT_FALSE(yaws.empty());
  for (double yaw : yaws) {
    EXPECT_LT(std::abs(earol::yaw::angle_diff(yaw, 0.5 * earol::kPi)), deg_to_rad(130.0));
  }
  EXPECT_GT(yaws.size(), 180u);  // more than ±90° of yaws see it
  EXPECT_TRUE(vis.is_visible(p, 0.5 * earol::kPi));
  EXPECT_TRUE(vis.is_visible(p, 0.0));  // side-on
  EXPECT_FALSE(vis.is_visible(p, -0.5 * earol::kPi));
  EXPECT_NEAR(MountVisibility::fov_offset_rad(p, 0.0), 0.5 * earol::kPi, 1e-12);
}

}  // namespace
