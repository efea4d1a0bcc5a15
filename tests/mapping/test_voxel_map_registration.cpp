// End-to-end check of the map and the plane fits on real geometry: point-to-plane
// Gauss-Newton registration of the real lidar_pair (source scan downsampled with
// voxel_downsample, target scan in a VoxelHashMap, planes from fit_plane) lands on the
// reference transform within the data set's own tolerance (5 cm, 1°).
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "common/data_dir.hpp"
#include "earol/mapping/plane_fit.hpp"
#include "earol/mapping/voxel_filter.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::mapping {
namespace {

std::vector<Eigen::Vector3d> load(const std::string& file) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  EXPECT_EQ(pcl::io::loadPCDFile(file, cloud), 0) << file;
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : cloud) pts.emplace_back(p.x, p.y, p.z);
  return pts;
}

TEST(VoxelMapRegistration, RealScanPairLandsOnTheReferenceTransform) {
  EAROL_REQUIRE_DATA("lidar_pair", dir);
  const auto target = load(dir + "/251370668.pcd");
  const auto source = voxel_downsample(load(dir + "/251371071.pcd"), 0.5);
  Eigen::Matrix4d T_ref = Eigen::Matrix4d::Identity();
  std::ifstream rel(dir + "/relative.txt");
  for (int i = 0; i < 16; ++i) rel >> T_ref(i / 4, i % 4);
  ASSERT_TRUE(rel.good() || rel.eof());

  VoxelMapConfig mc;
  mc.voxel_size_m = 1.0;
  mc.max_points_per_voxel = 20;
  mc.min_point_spacing_m = 0.05;
  VoxelHashMap map(mc);
  map.insert(target);

  PlaneFitConfig pc;
  pc.max_point_distance_m = 0.1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // from identity: 0.49 m, 0.7° away
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  NeighborBuffer nb;
  int used = 0;
  for (int iter = 0; iter < 30; ++iter) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    used = 0;
    const double search = iter < 5 ? 2.0 : 1.0;
    for (const auto& p : source) {
      const Eigen::Vector3d q = R * p + t;
      if (map.knn(q, 5, search, nb) < 5) continue;
      const PlaneFit plane = fit_plane(nb, pc);
      if (!plane.valid) continue;
      const double r = plane.signed_distance(q);
      if (std::abs(r) > 0.5) continue;
      Eigen::Matrix<double, 6, 1> J;  // q' = Exp(δθ) q + δt
      J.head<3>() = q.cross(plane.normal);
      J.tail<3>() = plane.normal;
      const double w = std::abs(r) < 0.05 ? 1.0 : 0.05 / std::abs(r);  // Huber
      H += w * J * J.transpose();
      g += w * J * r;
      ++used;
    }
    ASSERT_GT(used, 1000);
    const Eigen::Matrix<double, 6, 1> dx = -H.ldlt().solve(g);
    const Eigen::Matrix3d dR =
        dx.head<3>().norm() > 0
            ? Eigen::AngleAxisd(dx.head<3>().norm(), dx.head<3>().normalized()).toRotationMatrix()
            : Eigen::Matrix3d::Identity();
    R = dR * R;
    t = dR * t + dx.tail<3>();
    if (dx.norm() < 1e-6) break;
  }
  const Eigen::Vector3d dt = t - T_ref.topRightCorner<3, 1>();
  const double angle_deg =
      Eigen::AngleAxisd(R.transpose() * T_ref.topLeftCorner<3, 3>()).angle() * 180.0 / M_PI;
  RecordProperty("translation_error_m", std::to_string(dt.norm()));
  RecordProperty("rotation_error_deg", std::to_string(angle_deg));
  std::printf("registration error %.4f m, %.4f deg, %d residuals of %zu points\n", dt.norm(),
              angle_deg, used, source.size());
  EXPECT_LT(dt.norm(), 0.05) << "translation error " << dt.transpose();
  EXPECT_LT(angle_deg, 1.0);
  EXPECT_GT(used, static_cast<int>(source.size()) / 4);
}

}  // namespace
}  // namespace earol::mapping
