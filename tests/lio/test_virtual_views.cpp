// Views rendered from the map (issue 21): the depth buffer against a closed-form occlusion of
// two parallel walls, and, on simulated MID360 clouds of the built-in outdoor world, a restart
// at a heading the mapping flight never had is nearer (Scan Context) to the view rendered at
// its heading than to the keyframe taken at the same place.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/lio/relocalizer.hpp"
#include "earol/lio/virtual_views.hpp"
#ifdef EAROL_TEST_HAVE_SIM
#include "earol/core/platform.hpp"
#include "earol/sim/flight_path.hpp"
#include "earol/sim/mid360.hpp"
#include "earol/sim/world.hpp"
#include "earol/yaw/visibility.hpp"
#endif

namespace earol::lio {
namespace {

// A near wall x = 2, |y| ≤ 1, |z| ≤ 1 and a far wall x = 6, |y| ≤ 6, |z| ≤ 3, points every
// 0.05 m, seen from the origin: a far point is hidden exactly when the ray to it crosses the
// near wall, i.e. when |y|·2/6 ≤ 1 and |z|·2/6 ≤ 1.
TEST(VirtualViews, OcclusionOfTwoWallsAgainstClosedForm) {
  std::vector<Vec3> pts;
  for (double y = -1.0; y <= 1.0 + 1e-9; y += 0.05)
    for (double z = -1.0; z <= 1.0 + 1e-9; z += 0.05) pts.emplace_back(2.0, y, z);
  const std::size_t near_count = pts.size();
  for (double y = -6.0; y <= 6.0 + 1e-9; y += 0.05)
    for (double z = -3.0; z <= 3.0 + 1e-9; z += 0.05) pts.emplace_back(6.0, y, z);
  VirtualViewConfig c;
  c.point_spacing_m = 0.05;
  const std::vector<Vec3> seen = render_visible_points(pts, Vec3::Zero(), c);
  int near_seen = 0, far_seen_hidden = 0, far_seen_clear = 0, far_clear_total = 0;
  const double margin = 0.1;  // a band near the near wall's silhouette either way
  for (std::size_t i = near_count; i < pts.size(); ++i) {
    const double sy = std::abs(pts[i].y()) / 3.0, sz = std::abs(pts[i].z()) / 3.0;
    if (std::max(sy, sz) > 1.0 + margin) ++far_clear_total;
  }
  for (const Vec3& p : seen) {
    if (p.x() < 3.0) {
      ++near_seen;
      continue;
    }
    const double sy = std::abs(p.y()) / 3.0, sz = std::abs(p.z()) / 3.0;
    if (std::max(sy, sz) < 1.0 - margin) ++far_seen_hidden;
    if (std::max(sy, sz) > 1.0 + margin) ++far_seen_clear;
  }
  EXPECT_EQ(far_seen_hidden, 0) << "points behind the near wall came through";
  // At 2 m the near wall's points are 1.4° apart, more than a 0.5° bin: every one is seen.
  EXPECT_EQ(near_seen, static_cast<int>(near_count));
  // The far wall outside the shadow: at 6 m a 0.5° bin is 5.2 cm, about one point each (one
  // point per bin is kept).
  EXPECT_GT(far_seen_clear, 0.4 * far_clear_total);
  EXPECT_LE(seen.size(), pts.size());

  VirtualViewConfig bad;
  bad.bin_deg = 0.0;
  EXPECT_THROW(bad.validate(), Error);
  bad = VirtualViewConfig{};
  bad.headings = -1;
  EXPECT_THROW(bad.validate(), Error);
  EXPECT_THROW(render_virtual_keyframes(pts, {Vec3::Zero()}, FieldOfView{}, VirtualViewConfig{},
                                        RelocalizerConfig{}),
               Error);
}

#ifdef EAROL_TEST_HAVE_SIM
std::vector<Vec3> render(const sim::World& world, const LidarParams& lidar,
                         const Eigen::Isometry3d& T_world_body, double t0_s) {
  sim::Mid360Config mc;
  mc.seed = 3;
  const sim::Mid360 sensor(lidar, mc);
  const Eigen::Isometry3d T_body_lidar = lidar.T_body_lidar();
  const Eigen::Isometry3d T_world_lidar = T_world_body * T_body_lidar;
  std::vector<Vec3> out;
  for (int f = 0; f < 3; ++f) {
    const LidarScan scan = sensor.scan(
        world, [&](double) { return T_world_lidar; }, t0_s + 0.1 * f, world.info().crop_above_m);
    for (const LidarPoint& p : scan.points) out.push_back(T_body_lidar * p.position());
  }
  return out;
}

TEST(VirtualViews, RenderedHeadingMatchesARestartBetterThanTheKeyframe) {
  const sim::World world = sim::World::builtin("outdoor", false);
  const sim::FlightPath path = sim::FlightPath::builtin("outdoor", 1);
  LidarParams lidar;
  lidar.mount = LidarMount::kTilted;
  RelocalizerConfig rc;
  rc.lidar_origin_body = lidar.T_body_lidar().translation();
  std::vector<Vec3> map_points;
  std::vector<Eigen::Isometry3d> poses;
  Vec3 last(1e9, 0, 0);
  for (double t = 4.0; t < 30.0; t += 0.1) {
    const Eigen::Isometry3d T = path.evaluate(t).T_world_body();
    if ((T.translation() - last).norm() < 1.0) continue;
    last = T.translation();
    for (const Vec3& p : render(world, lidar, T, t)) {
      if (p.norm() >= rc.min_range_m) map_points.push_back(T * p);
    }
    poses.push_back(T);
  }
  ASSERT_GE(poses.size(), 10u);
  const yaw::MountVisibility visibility(lidar);
  const FieldOfView fov = [&](const Vec3& p, double yaw) { return visibility.is_visible(p, yaw); };
  VirtualViewConfig vc;
  vc.headings = 8;
  vc.sensor_height_m = rc.lidar_origin_body.z();
  int better = 0, trials = 0;
  for (std::size_t k = 2; k + 2 < poses.size(); k += 3) {
    const Vec3 p = poses[k].translation();
    const std::vector<Keyframe> views = render_virtual_keyframes(map_points, {p}, fov, vc, rc);
    ASSERT_EQ(views.size(), 8u);
    // The restart: the same place, turned by 135° against the flight's heading.
    const double yaw_kf = std::atan2(poses[k].linear()(1, 0), poses[k].linear()(0, 0));
    const double yaw_q = so3::wrap_angle(yaw_kf + deg_to_rad(135.0));
    Eigen::Isometry3d T_q = Eigen::Isometry3d::Identity();
    T_q.linear() = so3::rot_z(yaw_q);
    T_q.translation() = p;
    const Keyframe q = make_keyframe(render(world, lidar, T_q, 900.0 + k), T_q, rc);
    const Keyframe kf = make_keyframe(render(world, lidar, poses[k], 950.0 + k), poses[k], rc);
    const int h = static_cast<int>(std::lround((yaw_q + kPi) / (2.0 * kPi / 8))) % 8;
    const double d_view = scan_context_distance(q.scan_context, views[h].scan_context).distance;
    const double d_kf = scan_context_distance(q.scan_context, kf.scan_context).distance;
    const double d_sh_view = descriptor_distance(q.sh, views[h].sh);
    const double d_sh_kf = descriptor_distance(q.sh, kf.sh);
    ++trials;
    better += d_view < d_kf;
    std::printf("keyframe %zu: Scan Context view %.3f keyframe %.3f, SH view %.3f keyframe %.3f\n",
                k, d_view, d_kf, d_sh_view, d_sh_kf);
  }
  ASSERT_GE(trials, 3);
  EXPECT_GE(better, (2 * trials + 2) / 3) << better << " of " << trials;
}
#else
TEST(VirtualViews, RenderedHeadingMatchesARestartBetterThanTheKeyframe) {
  GTEST_SKIP() << "earol::sim not built";
}
#endif

}  // namespace
}  // namespace earol::lio
