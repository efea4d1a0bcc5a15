// Scan-to-map registration of the real outdoor LiDAR pair ($EAROL_DATA_DIR/lidar_pair) with
// the matching map (earol::mapping::VoxelHashMap), the point-to-plane residuals and the
// iterated update of the odometry: within 5 cm and 1° of the reference T_target_source.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>

#include "common/data_dir.hpp"
#include "earol/lio/registration.hpp"
#include "earol/mapping/voxel_filter.hpp"
#ifdef EAROL_TEST_HAVE_IO
#include "earol/io/pcd.hpp"
#endif

namespace earol::lio {
namespace {

// Points of the axis-aligned rectangle {x ∈ [x0, x1], y ∈ [y0, y1], z ∈ [z0, z1]} (one
// extent zero) on a `step` grid, with the view towards `sensor`.
void patch(double x0, double x1, double y0, double y1, double z0, double z1, double step,
           const Vec3& sensor, std::vector<Vec3>& pts, std::vector<Vec3>* views) {
  for (double x = x0; x <= x1 + 1e-9; x += x1 > x0 ? step : 1.0)
    for (double y = y0; y <= y1 + 1e-9; y += y1 > y0 ? step : 1.0)
      for (double z = z0; z <= z1 + 1e-9; z += z1 > z0 ? step : 1.0) {
        pts.emplace_back(x, y, z);
        if (views) views->push_back((sensor - pts.back()).normalized());
      }
}

// Gauss–Newton step of the pose at the true pose (zero when the matches are unbiased).
Vec6 step_at_truth(const NavState& x, const std::vector<Vec3>& scan_imu,
                   const mapping::VoxelHashMap& map, const MatchOptions& opt, int* matches) {
  MatchCache cache;
  LinearizedMeasurement lin;
  *matches = linearize_point_to_plane(x, scan_imu, map, nullptr, opt, true, cache, lin).matches;
  return -lin.HtWH.ldlt().solve(lin.HtWz);
}

// The maze seed 1 failure (RESULTS.md, lio): a 0.2 m wall whose south face is in the map (seen
// from the corridor) while the vehicle, north of it, scans its north face. With the map's
// points 0.3 m apart the north face never got in; its scan points then match the south face
// 0.2 m behind and pull the pose south. The view check rejects those planes.
TEST(Registration, ThinWallBackFaceDoesNotPullThePose) {
  const Vec3 south_sensor(0.0, -4.0, 1.0), north_sensor(0.0, 4.0, 1.0);
  std::vector<Vec3> map_pts, map_views;
  patch(-3, 3, -3.9, -0.1, 0, 0, 0.1, south_sensor, map_pts, &map_views);      // floor south
  patch(-3, 3, -0.1, -0.1, 0, 1.5, 0.1, south_sensor, map_pts, &map_views);    // wall, south face
  patch(-3, 3, 0.1, 8.9, 0, 0, 0.1, north_sensor, map_pts, &map_views);        // floor north
  patch(-3, 3, 8.9, 8.9, 0, 1.5, 0.1, north_sensor, map_pts, &map_views);      // far wall
  patch(2.9, 2.9, 0.1, 8.9, 0, 1.5, 0.1, north_sensor, map_pts, &map_views);   // side wall
  patch(-2.9, -2.9, 0.1, 8.9, 0, 1.5, 0.1, north_sensor, map_pts, &map_views); // side wall
  mapping::VoxelMapConfig mc;
  mc.voxel_size_m = 1.0;
  mc.max_points_per_voxel = 400;
  mc.min_point_spacing_m = 0.05;
  mc.view_directions = true;
  mapping::VoxelHashMap map(mc);
  map.insert(map_pts, map_views);

  // The scan from the north, at the true pose (IMU = LiDAR at north_sensor, level): the north
  // face, the floor and walls of the north room, offset half a grid step from the map's points.
  std::vector<Vec3> scan;
  patch(-2.45, 2.45, 0.1, 0.1, 0.05, 1.45, 0.1, north_sensor, scan, nullptr);  // north face
  patch(-2.45, 2.45, 0.65, 8.45, 0, 0, 0.3, north_sensor, scan, nullptr);
  patch(-2.45, 2.45, 8.9, 8.9, 0.05, 1.45, 0.3, north_sensor, scan, nullptr);
  patch(2.9, 2.9, 0.65, 8.45, 0.05, 1.45, 0.3, north_sensor, scan, nullptr);
  patch(-2.9, -2.9, 0.65, 8.45, 0.05, 1.45, 0.3, north_sensor, scan, nullptr);
  for (Vec3& p : scan) p -= north_sensor;
  NavState x;
  x.p_world_imu = north_sensor;

  MatchOptions opt = MatchOptions::from(Config::baseline());  // plain least squares
  opt.lidar_origin_imu = Vec3::Zero();
  int matches_plain = 0, matches_views = 0;
  opt.view_consistent = false;
  const Vec6 plain = step_at_truth(x, scan, map, opt, &matches_plain);
  opt.view_consistent = true;
  const Vec6 views = step_at_truth(x, scan, map, opt, &matches_views);
  std::cout << "step at the truth: plain y " << plain(1) * 100 << " cm (" << matches_plain
            << " matches), view-consistent y " << views(1) * 100 << " cm (" << matches_views
            << " matches)\n  plain " << plain.transpose() << "\n  views " << views.transpose() << "\n";
  // The back face pulls the pose south by most of the wall's thickness; the view check drops
  // the north-face matches (most of its 50 × 15 points) and the pose stays within millimetres
  // along y. (The z/roll part of the step, 1.6 cm / 0.5°, is the same in both: this scene's
  // floor seams, not the wall.)
  EXPECT_LT(plain(1), -0.10);
  EXPECT_LT(std::abs(views(1)), 0.005);
  EXPECT_GT(matches_plain - matches_views, 500);
  EXPECT_LT((plain - views).tail<3>().norm(), 1e-3);
}

#ifdef EAROL_TEST_HAVE_IO
std::vector<Vec3> load_downsampled(const std::string& path, double voxel) {
  const std::vector<Eigen::Vector3f> raw = io::read_pcd_points(path);
  std::vector<Vec3> pts;
  for (const auto& p : raw) pts.push_back(p.cast<double>());
  mapping::VoxelDownsampler f;
  std::vector<Vec3> out;
  f.apply(pts, voxel, out, nullptr, mapping::VoxelRepresentative::kFirst);
  return out;
}

void register_pair(bool mahalanobis, bool views = false) {
  EAROL_REQUIRE_DATA("lidar_pair", dir);
  const std::vector<Vec3> target = load_downsampled(dir + "/251370668.pcd", 0.2);
  const std::vector<Vec3> source = load_downsampled(dir + "/251371071.pcd", 0.2);
  ASSERT_GT(target.size(), 5000u);
  ASSERT_GT(source.size(), 5000u);
  Eigen::Matrix4d T_ref;
  std::ifstream in(dir + "/relative.txt");
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> T_ref(r, c);
  ASSERT_TRUE(in.good() || in.eof());

  Config config;
  mapping::VoxelMapConfig mc;
  mc.voxel_size_m = config.map_voxel_m;
  mc.max_points_per_voxel = config.map_points_per_voxel;
  mc.min_point_spacing_m = 0.05;
  mc.view_directions = views;
  mapping::VoxelHashMap map(mc);
  if (views) {
    // Seen from the target scan's sensor at its origin.
    std::vector<Vec3> v(target.size());
    for (std::size_t i = 0; i < target.size(); ++i) v[i] = -target[i].normalized();
    map.insert(target, v);
  } else {
    map.insert(target);
  }

  // The target is the map; the source is a scan seen by a static sensor at the identity with
  // a weak prior, so the update is the registration itself.
  NavState x;
  Mat18 P = Mat18::Identity();
  P.block<3, 3>(kP, kP) *= 1.0;
  P.block<3, 3>(kR, kR) *= 0.1;
  MatchOptions opt = MatchOptions::from(config);
  opt.mahalanobis = mahalanobis;
  opt.view_consistent = views;
  opt.lidar_origin_imu = Vec3::Zero();  // the clouds are in the sensor frame
  MatchCache cache;
  const IeskfResult res = iterated_update(
      x, P, 30, 1e-5, 50,
      [&](const NavState& s, LinearizedMeasurement& lin) {
        return linearize_point_to_plane(s, source, map, nullptr, opt, true, cache, lin).matches > 0;
      },
      [](const LinearizedMeasurement&) { return Mat6::Zero(); });
  ASSERT_NE(res.status, IeskfResult::Status::kTooFewMatches);
  const Vec3 t_err = x.p_world_imu - T_ref.block<3, 1>(0, 3);
  const double r_err = so3::log(T_ref.block<3, 3>(0, 0).transpose() * x.R_world_imu).norm();
 std::cout << (mahalanobis ? "mahalanobis" : "fixed-weight") << (views ? ", views" : "") << ": " << res.iterations
            << " iterations, " << res.num_matches << " matches, error " << t_err.norm() * 100
            << " cm, " << rad_to_deg(r_err) << " deg\n";
  EXPECT_LT(t_err.norm(), 0.05);
  EXPECT_LT(r_err, deg_to_rad(1.0));
  // The posterior is a proper covariance and tighter than the prior on the pose.
  Eigen::SelfAdjointEigenSolver<Mat18> es(P);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  EXPECT_LT((P.block<3, 3>(kP, kP).trace()), 0.01);
}

TEST(Registration, RealLidarPairFixedWeights) { register_pair(false); }
TEST(Registration, RealLidarPairMahalanobisWeights) { register_pair(true); }
TEST(Registration, RealLidarPairViewConsistentMap) { register_pair(true, true); }
#else
TEST(Registration, RealLidarPair) { GTEST_SKIP() << "earol::io (PCD reader) not built"; }
#endif

}  // namespace
}  // namespace earol::lio
