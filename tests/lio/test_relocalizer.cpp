// Relocalization (issue 21): levelling from gravity, and lio::Relocalizer on simulated MID360
// clouds of the built-in outdoor world: a restart at a known pose with an unknown yaw is found
// within 0.1 m and 1°, a cloud of another site (the maze) is refused, and bad input is
// reported as data.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/lio/relocalizer.hpp"
#include "earol/mapping/voxel_map.hpp"
#ifdef EAROL_TEST_HAVE_SIM
#include "earol/core/platform.hpp"
#include "earol/sim/flight_path.hpp"
#include "earol/sim/mid360.hpp"
#include "earol/sim/world.hpp"
#include "earol/yaw/visibility.hpp"
#endif

namespace earol::lio {
namespace {

TEST(Relocalizer, LevelFromGravity) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Vec3 g(n(rng), n(rng), n(rng));
    const Mat3 R = level_from_gravity(9.81 * g);
    EXPECT_NEAR((R * g.normalized() - Vec3(0, 0, -1)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((R.transpose() * R - Mat3::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  }
  EXPECT_NEAR((level_from_gravity(Vec3(0, 0, -9.8)) - Mat3::Identity()).norm(), 0.0, 1e-12);
  EXPECT_THROW(level_from_gravity(Vec3::Zero()), Error);
  EXPECT_THROW(level_from_gravity(Vec3(NAN, 0, -1)), Error);
}

TEST(Relocalizer, EmptyDatabaseAndTooFewPoints) {
  const RelocalizerConfig cfg;
  KeyframeDatabase db;
  const mapping::VoxelHashMap map;
  const Relocalizer empty(cfg, db, map);
  EXPECT_EQ(empty.relocalize({Vec3(1, 2, 3)}, Vec3(0, 0, -1)).status,
            RelocalizationResult::Status::kNoKeyframes);
  std::vector<Vec3> cloud;
  for (int i = 0; i < 100; ++i) cloud.emplace_back(2.0 + 0.5 * i, 0.0, -1.0);
  db.add(make_keyframe(cloud, Eigen::Isometry3d::Identity(), cfg));
  const Relocalizer one(cfg, db, map);
  const RelocalizationResult r = one.relocalize(cloud, Vec3(0, 0, -1));
  EXPECT_EQ(r.status, RelocalizationResult::Status::kTooFewPoints);
  EXPECT_FALSE(r.accepted());
  RelocalizerConfig bad;
  bad.min_inlier_ratio = 1.5;
  EXPECT_THROW(Relocalizer(bad, db, map), Error);
  bad = RelocalizerConfig{};
  bad.abandon_inlier_fraction = 1.5;
  EXPECT_THROW(bad.validate(), Error);
  bad = RelocalizerConfig{};
  bad.abandon_after_iterations = -1;
  EXPECT_THROW(bad.validate(), Error);
  bad = RelocalizerConfig{};
  bad.sh_candidates = 0;
  bad.scan_context_candidates = 0;
  EXPECT_THROW(bad.validate(), Error);
}

#ifdef EAROL_TEST_HAVE_SIM
struct Site {
  sim::World world;
  KeyframeDatabase db;
  mapping::VoxelHashMap map;
  std::vector<Eigen::Isometry3d> poses;
};

std::vector<Vec3> render(const sim::World& world, const Eigen::Isometry3d& T_world_body,
                         double t0_s, std::uint64_t seed) {
  LidarParams lidar;
  lidar.mount = LidarMount::kTilted;
  sim::Mid360Config mc;
  mc.seed = seed;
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

// Keyframes every 1 m over 12 s of the built-in path's flight phase.
void map_site(const std::string& name, const RelocalizerConfig& cfg, Site& site) {
  site.world = sim::World::builtin(name, false);
  const sim::FlightPath path = sim::FlightPath::builtin(name, 1);
  Eigen::Vector3d last(1e9, 0, 0);
  for (double t = 4.0; t < 16.0; t += 0.1) {
    const Eigen::Isometry3d T = path.evaluate(t).T_world_body();
    if ((T.translation() - last).norm() < 1.0) continue;
    last = T.translation();
    const std::vector<Vec3> cloud = render(site.world, T, t, 3);
    site.db.add(make_keyframe(cloud, T, cfg));
    std::vector<Vec3> w;
    for (const Vec3& p : cloud) w.push_back(T * p);
    site.map.insert(w);
    site.poses.push_back(T);
  }
}

TEST(Relocalizer, FindsARestartWithUnknownYawAndRefusesAnotherSite) {
  const RelocalizerConfig cfg;
  Site outdoor;
  map_site("outdoor", cfg, outdoor);
  ASSERT_GE(outdoor.db.size(), 5u);
  const Relocalizer reloc(cfg, outdoor.db, outdoor.map);

  // Between two keyframes, 0.3 m aside, a heading the mapping run never had, slightly tilted.
  const std::size_t k = outdoor.poses.size() / 2;
  Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
  T_true.translation() =
      0.5 * (outdoor.poses[k].translation() + outdoor.poses[k + 1].translation()) +
      Vec3(0.0, 0.3, 0.1);
  T_true.linear() = so3::from_roll_pitch_yaw(deg_to_rad(1.5), deg_to_rad(-1.0), deg_to_rad(137.0));
  const std::vector<Vec3> query = render(outdoor.world, T_true, 500.0, 9);
  const Vec3 g_body = T_true.linear().transpose() * Vec3(0, 0, -9.81);
  const RelocalizationResult r = reloc.relocalize(query, g_body);
  ASSERT_TRUE(r.accepted()) << "rejected: " << to_string(r.reason) << ", inlier ratio "
                            << r.inlier_ratio << ", structure inliers " << r.structure_inliers
                            << " (" << r.structure_inlier_ratio << ")";
  EXPECT_LT((r.T_world_body.translation() - T_true.translation()).norm(), 0.1);
  EXPECT_LT(rad_to_deg(so3::log(r.T_world_body.linear().transpose() * T_true.linear()).norm()),
            1.0);
  EXPECT_GE(r.inlier_ratio, cfg.min_inlier_ratio);
  ASSERT_FALSE(r.sh_candidates.empty());
  ASSERT_FALSE(r.scan_context_candidates.empty());

  // Abandoning hopeless registrations early saves time, not decisions: the same restart
  // with every registration run to the end gives the same pose.
  RelocalizerConfig full = cfg;
  full.abandon_after_iterations = 0;
  const RelocalizationResult r_full =
      Relocalizer(full, outdoor.db, outdoor.map).relocalize(query, g_body);
  ASSERT_TRUE(r_full.accepted()) << "rejected: " << to_string(r_full.reason);
  EXPECT_LT((r_full.T_world_body.translation() - r.T_world_body.translation()).norm(), 1e-6);

  // With the mount's field of view the relocalizer also checks that the map's structure in
  // view at the pose was seen: at the right pose most of it was.
  LidarParams lidar;
  lidar.mount = LidarMount::kTilted;
  const yaw::MountVisibility visibility(lidar);
  const Relocalizer with_fov(cfg, outdoor.db, outdoor.map, [&](const Vec3& p, double yaw) {
    return visibility.is_visible(p, yaw);
  });
  const RelocalizationResult r_fov = with_fov.relocalize(query, g_body);
  ASSERT_TRUE(r_fov.accepted()) << "rejected: " << to_string(r_fov.reason) << ", view coverage "
                                << r_fov.view_coverage;
  EXPECT_GE(r_fov.view_coverage, cfg.min_view_coverage);
  EXPECT_LE(r_fov.view_coverage, 1.0);
  EXPECT_EQ(r.view_coverage, -1.0);  // not computed without a field of view

  // A cloud of the maze is no place of the outdoor map: verification must refuse it.
  const sim::World maze = sim::World::builtin("maze", false);
  const sim::FlightPath maze_path = sim::FlightPath::builtin("maze", 1);
  for (double t : {6.0, 12.0, 18.0}) {
    const Eigen::Isometry3d T = maze_path.evaluate(t).T_world_body();
    const RelocalizationResult wrong =
        reloc.relocalize(render(maze, T, 700.0 + t, 5), T.linear().transpose() * Vec3(0, 0, -1));
    EXPECT_FALSE(wrong.accepted()) << "maze cloud at t = " << t << " accepted at keyframe "
                                   << wrong.keyframe << " with inlier ratio " << wrong.inlier_ratio;
    EXPECT_EQ(wrong.status, RelocalizationResult::Status::kRejected);
    EXPECT_NE(wrong.reason, RelocalizationResult::Reason::kNone);
  }
}
#else
TEST(Relocalizer, FindsARestartWithUnknownYawAndRefusesAnotherSite) {
  GTEST_SKIP() << "earol::sim not built";
}
#endif

}  // namespace
}  // namespace earol::lio
