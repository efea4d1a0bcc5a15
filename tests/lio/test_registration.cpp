// Scan-to-map registration of the real outdoor LiDAR pair ($EAROL_DATA_DIR/lidar_pair) with
// the matching map (earol::mapping::VoxelHashMap), the point-to-plane residuals and the
// iterated update of the odometry: within 5 cm and 1° of the reference T_target_source.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <fstream>

#include "common/data_dir.hpp"
#include "earol/lio/registration.hpp"
#include "earol/lio/voxel_filter.hpp"
#ifdef EAROL_TEST_HAVE_IO
#include "earol/io/pcd.hpp"
#endif

namespace earol::lio {
namespace {

#ifdef EAROL_TEST_HAVE_IO
std::vector<Vec3> load_downsampled(const std::string& path, double voxel) {
  const std::vector<Eigen::Vector3f> raw = io::read_pcd_points(path);
  std::vector<Vec3> pts;
  for (const auto& p : raw) pts.push_back(p.cast<double>());
  VoxelFilter f;
  std::vector<Vec3> out;
  for (const std::uint32_t i : f.filter(pts, voxel)) out.push_back(pts[i]);
  return out;
}

void register_pair(bool mahalanobis) {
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
  mapping::VoxelHashMap map(mc);
  map.insert(target);

  // The target is the map; the source is a scan seen by a static sensor at the identity with
  // a weak prior, so the update is the registration itself.
  NavState x;
  Mat18 P = Mat18::Identity();
  P.block<3, 3>(kP, kP) *= 1.0;
  P.block<3, 3>(kR, kR) *= 0.1;
  MatchOptions opt = MatchOptions::from(config);
  opt.mahalanobis = mahalanobis;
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
  std::cout << (mahalanobis ? "mahalanobis" : "fixed-weight") << ": " << res.iterations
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
#else
TEST(Registration, RealLidarPair) { GTEST_SKIP() << "earol::io (PCD reader) not built"; }
#endif

}  // namespace
}  // namespace earol::lio
