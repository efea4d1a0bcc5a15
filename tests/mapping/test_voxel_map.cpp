// VoxelHashMap against brute force (random clouds and a real outdoor scan read with PCL).
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "common/data_dir.hpp"
#include "earol/core/error.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::mapping {
namespace {

std::vector<Eigen::Vector3d> random_cloud(std::size_t n, double half_extent, std::uint32_t seed,
                                          const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half_extent, half_extent);
  std::vector<Eigen::Vector3d> pts(n);
  for (auto& p : pts) p = offset + Eigen::Vector3d(u(rng), u(rng), u(rng));
  return pts;
}

// Sorted squared distances of the k nearest points within max_dist (brute force).
std::vector<double> brute_knn(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& q,
                              int k, double max_dist) {
  std::vector<double> d2;
  for (const auto& p : pts) {
    const double d = (p - q).squaredNorm();
    if (d <= max_dist * max_dist) d2.push_back(d);
  }
  std::sort(d2.begin(), d2.end());
  if (d2.size() > static_cast<std::size_t>(k)) d2.resize(static_cast<std::size_t>(k));
  return d2;
}

void expect_matches_brute_force(const VoxelHashMap& map,
                                const std::vector<Eigen::Vector3d>& queries, int k,
                                double max_dist) {
  const std::vector<Eigen::Vector3d> stored = map.points();
  NeighborBuffer out;
  int nonempty = 0;
  for (const auto& q : queries) {
    const std::size_t n = map.knn(q, k, max_dist, out);
    const std::vector<double> ref = brute_knn(stored, q, k, max_dist);
    ASSERT_EQ(n, ref.size()) << "query " << q.transpose();
    for (std::size_t i = 0; i < n; ++i) {
      // Distances are computed in float from voxel-relative offsets: agree to ~1e-6 m².
      EXPECT_NEAR(out.sq_dists_m2[i], ref[i], 1e-6 * std::max(1.0, ref[i]));
      EXPECT_NEAR((out.points[i] - q).squaredNorm(), out.sq_dists_m2[i], 1e-6);
      if (i > 0) {
        EXPECT_LE(out.sq_dists_m2[i - 1], out.sq_dists_m2[i]);
      }
    }
    nonempty += n > 0;
  }
  EXPECT_GT(nonempty, static_cast<int>(queries.size()) / 2);  // the test exercised something
}

TEST(VoxelMapConfig, RejectsNonsense) {
  VoxelMapConfig c;
  EXPECT_NO_THROW(c.validate());
  c.voxel_size_m = -1.0;
  EXPECT_THROW(c.validate(), Error);
  c = VoxelMapConfig{};
  c.max_points_per_voxel = 0;
  EXPECT_THROW(c.validate(), Error);
  c = VoxelMapConfig{};
  c.min_point_spacing_m = 1.0;  // ≥ voxel size
  EXPECT_THROW(VoxelHashMap{c}, Error);
}

TEST(VoxelHashMap, KnnEqualsBruteForceOnRandomCloud) {
  VoxelMapConfig c;
  c.voxel_size_m = 0.5;
  c.max_points_per_voxel = 30;
  c.min_point_spacing_m = 0.02;
  VoxelHashMap map(c);
  map.insert(random_cloud(20000, 5.0, 1));
  EXPECT_GT(map.num_points(), 10000u);
  // Radii below, equal to and above the voxel size; k from 1 to the maximum.
  const auto queries = random_cloud(300, 5.5, 2);
  expect_matches_brute_force(map, queries, 5, 0.25);
  expect_matches_brute_force(map, queries, 5, 0.5);
  expect_matches_brute_force(map, queries, 1, 0.9);
  expect_matches_brute_force(map, queries, kMaxNeighbors, 1.3);
}

TEST(VoxelHashMap, KnnExactFarFromOriginAndAcrossNegativeCoordinates) {
  VoxelMapConfig c;
  c.voxel_size_m = 1.0;
  c.min_point_spacing_m = 0.0;
  VoxelHashMap map(c);
  const Eigen::Vector3d far(-12345.25, 54321.5, -250.75);
  map.insert(random_cloud(5000, 3.0, 3, far));
  expect_matches_brute_force(map, random_cloud(200, 3.0, 4, far), 5, 0.5);
}

TEST(VoxelHashMap, CapAndSpacingLimitEveryVoxel) {
  VoxelMapConfig c;
  c.voxel_size_m = 1.0;
  c.max_points_per_voxel = 7;
  c.min_point_spacing_m = 0.1;
  VoxelHashMap map(c);
  const auto cloud = random_cloud(50000, 4.0, 5);
  map.insert(cloud);
  map.insert(cloud);  // a second pass adds nothing: voxels are full
  std::vector<Eigen::Vector3d> pts;
  std::size_t total = 0;
  for (const VoxelKey& key : map.voxel_keys()) {
    pts.clear();
    const std::size_t n = map.voxel_points(key, pts);
    EXPECT_LE(n, 7u);
    total += n;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      EXPECT_EQ(voxel_key(pts[i], 1.0), key);
      for (std::size_t j = 0; j < i; ++j) EXPECT_GE((pts[i] - pts[j]).norm(), 0.1 - 1e-6);
    }
  }
  EXPECT_EQ(total, map.num_points());
  EXPECT_EQ(map.num_voxels(), 512u);  // 8 m cube of 1 m voxels, all reached by 50k points
  EXPECT_EQ(map.num_points(), 512u * 7u);
}

// A 0.2 m-thick wall (faces y = 0.4 and 0.6: inside one row of 1 m voxels, where the spacing
// test applies) sampled on a 0.1 m grid, each face with the view of a sensor on its side.
void thin_wall(double y_face, double view_y, std::vector<Eigen::Vector3d>& pts,
               std::vector<Eigen::Vector3d>& views) {
  for (double x = -2.0; x <= 2.0; x += 0.1) {
    for (double z = 0.05; z <= 1.5; z += 0.1) {
      pts.emplace_back(x, y_face, z);
      // From a sensor 3 m away on the face's side, at 1 m height.
      views.push_back((Eigen::Vector3d(0.0, 0.5 + view_y * 3.0, 1.0) - pts.back()).normalized());
    }
  }
}

TEST(VoxelHashMap, ViewDirectionsKeepBothFacesOfAThinWall) {
  std::vector<Eigen::Vector3d> south, south_views, north, north_views;
  thin_wall(0.4, -1.0, south, south_views);
  thin_wall(0.6, 1.0, north, north_views);
  for (const bool with_views : {false, true}) {
    VoxelMapConfig c;
    c.voxel_size_m = 1.0;
    c.max_points_per_voxel = 60;
    c.min_point_spacing_m = 0.3;  // coarser than the wall is thick
    c.view_directions = with_views;
    VoxelHashMap map(c);
    map.insert(south, south_views);
    const std::size_t n_south = map.num_points();
    map.insert(north, north_views);
    const std::size_t n_north = map.num_points() - n_south;
    int stored_north = 0;
    for (const auto& p : map.points()) stored_north += p.y() > 0.5;
    if (!with_views) {
      // Most north points lie within 0.3 m of a south one: the north face is mostly lost
      // (only points more than 0.22 m in-plane from every kept south point get in).
      EXPECT_LT(n_north, n_south / 2) << n_south;
      EXPECT_EQ(stored_north, static_cast<int>(n_north));
    } else {
      // Both faces, each as dense as one face alone.
      EXPECT_EQ(n_north, n_south);
      EXPECT_EQ(stored_north, static_cast<int>(n_north));
    }
    // A query on the north face, seen from the north: the view-filtered k-NN returns north
    // points only (brute force over the compatible points), carrying their views.
    NeighborBuffer out;
    const Eigen::Vector3d q(0.33, 0.6, 0.72);
    const Eigen::Vector3d view = (Eigen::Vector3d(0.0, 3.5, 1.0) - q).normalized();
    const std::size_t n = map.knn(q, view, 5, 1.0, out);
    if (with_views) {
      std::vector<Eigen::Vector3d> compatible;
      for (const auto& p : map.points())
        if (p.y() > 0.5) compatible.push_back(p);
      const std::vector<double> ref = brute_knn(compatible, q, 5, 1.0);
      ASSERT_EQ(n, ref.size());
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_GT(out.points[i].y(), 0.5);
        EXPECT_NEAR(out.sq_dists_m2[i], ref[i], 1e-6);
        EXPECT_GT(out.views[i].y(), 0.5);  // the stored view came back (int8 quantised)
        EXPECT_NEAR(out.views[i].norm(), 1.0, 0.02);
      }
      // The unfiltered k-NN still sees both faces.
      map.knn(q, 32, 1.0, out);
      int south_found = 0;
      for (int i = 0; i < out.size; ++i) south_found += out.points[i].y() < 0.5;
      EXPECT_GT(south_found, 0);
    } else {
      // Views off: the filtered query is the plain one, and it returns south points too.
      const std::vector<double> ref = brute_knn(map.points(), q, 5, 1.0);
      ASSERT_EQ(n, ref.size());
      int south_found = 0;
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_NEAR(out.sq_dists_m2[i], ref[i], 1e-6);
        south_found += out.points[i].y() < 0.5;
      }
      EXPECT_GT(south_found, 0);
    }
  }
  // Size mismatch is an error naming both counts.
  VoxelMapConfig c;
  c.view_directions = true;
  VoxelHashMap map(c);
  EXPECT_THROW(map.insert(south, std::vector<Eigen::Vector3d>(3)), Error);
}

TEST(VoxelHashMap, ViewsSurviveRemovalOfOtherVoxels) {
  VoxelMapConfig c;
  c.voxel_size_m = 1.0;
  c.min_point_spacing_m = 0.0;
  c.view_directions = true;
  VoxelHashMap map(c);
  // Voxel A near the origin seen from +x, voxel B far away seen from -x, inserted first so
  // that removing it moves A's block.
  std::vector<Eigen::Vector3d> far_pts{{20.5, 0.5, 0.5}}, far_views{{-1.0, 0.0, 0.0}};
  std::vector<Eigen::Vector3d> pts{{0.5, 0.5, 0.5}, {0.6, 0.5, 0.5}}, views{{1, 0, 0}, {1, 0, 0}};
  map.insert(far_pts, far_views);
  map.insert(pts, views);
  EXPECT_EQ(map.remove_far_from(Eigen::Vector3d::Zero(), 5.0), 1u);
  NeighborBuffer out;
  ASSERT_EQ(map.knn(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(1, 0, 0), 2, 0.5, out), 2u);
  EXPECT_NEAR(out.views[0].x(), 1.0, 0.01);
  EXPECT_NEAR(out.views[1].x(), 1.0, 0.01);
  EXPECT_EQ(map.knn(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(-1, 0, 0), 2, 0.5, out), 0u);
}

TEST(VoxelHashMap, DropsNonFinitePointsAndQueries) {
  VoxelHashMap map;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(map.insert({Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, inf, 0),
                        Eigen::Vector3d(1e300, 0, 0), Eigen::Vector3d(0.1, 0.2, 0.3)}),
            1u);
  NeighborBuffer out;
  EXPECT_EQ(map.knn(Eigen::Vector3d(nan, 0, 0), 5, 1.0, out), 0u);
  EXPECT_EQ(map.knn(Eigen::Vector3d(0.1, 0.2, 0.3), 5, 1.0, out), 1u);
  EXPECT_EQ(map.knn(Eigen::Vector3d(5, 5, 5), 5, 1.0, out), 0u);
}

TEST(VoxelHashMap, RemoveFarFromKeepsExactlyTheNearVoxels) {
  VoxelMapConfig c;
  c.voxel_size_m = 0.5;
  VoxelHashMap map(c);
  map.insert(random_cloud(30000, 10.0, 6));
  const auto keys_before = map.voxel_keys();
  const Eigen::Vector3d center(2.0, -1.0, 0.5);
  const double radius = 4.0;
  std::size_t expected_kept = 0;
  for (const auto& k : keys_before)
    expected_kept += (voxel_center(k, 0.5) - center).norm() <= radius;
  const std::size_t removed = map.remove_far_from(center, radius);
  EXPECT_EQ(map.num_voxels(), expected_kept);
  EXPECT_EQ(removed, keys_before.size() - expected_kept);
  std::size_t total = 0;
  std::vector<Eigen::Vector3d> pts;
  for (const auto& k : map.voxel_keys()) {
    EXPECT_LE((voxel_center(k, 0.5) - center).norm(), radius);
    pts.clear();
    total += map.voxel_points(k, pts);
  }
  EXPECT_EQ(total, map.num_points());
  // The compacted map still answers queries exactly.
  expect_matches_brute_force(map, random_cloud(200, 3.0, 7, center), 5, 0.5);
  map.clear();
  EXPECT_TRUE(map.empty());
  EXPECT_EQ(map.num_voxels(), 0u);
}

TEST(VoxelHashMap, KnnEqualsBruteForceOnRealScan) {
  EAROL_REQUIRE_DATA("lidar_pair", dir);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/251370668.pcd", cloud), 0);
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : cloud) pts.emplace_back(p.x, p.y, p.z);
  ASSERT_GT(pts.size(), 60000u);
  VoxelMapConfig c;
  c.voxel_size_m = 1.0;
  c.max_points_per_voxel = 20;
  c.min_point_spacing_m = 0.05;
  VoxelHashMap map(c);
  map.insert(pts);
  // Queries: scan points of the other scan (real geometry, realistic query distribution).
  pcl::PointCloud<pcl::PointXYZ> other;
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/251371071.pcd", other), 0);
  std::vector<Eigen::Vector3d> queries;
  for (std::size_t i = 0; i < other.size(); i += 97)
    queries.emplace_back(other[i].x, other[i].y, other[i].z);
  expect_matches_brute_force(map, queries, 5, 1.0);
}

}  // namespace
}  // namespace earol::mapping
