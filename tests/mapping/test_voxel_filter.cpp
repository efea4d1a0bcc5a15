// Voxel downsampling against pcl::VoxelGrid and direct per-voxel computation; the adaptive
// voxel filter's control loop (EAROL Sec. IV) settles and moves the right way.
#include <gtest/gtest.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "common/data_dir.hpp"
#include "earol/core/error.hpp"
#include "earol/mapping/voxel_filter.hpp"

namespace earol::mapping {
namespace {

using KeyTuple = std::tuple<int, int, int>;

KeyTuple tuple_of(const VoxelKey& k) { return {k.x, k.y, k.z}; }

// Float-representable points so PCL (float) and earol (double) see the same input.
std::vector<Eigen::Vector3d> random_float_cloud(std::size_t n, float half, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-half, half);
  std::vector<Eigen::Vector3d> pts(n);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), u(rng)).cast<double>();
  return pts;
}

// Points a LiDAR at `origin` sees inside a 20 × 10 × 4 m box room (random directions).
std::vector<Eigen::Vector3d> room_scan(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d lo(-8, -4, -1), hi(12, 6, 3);
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(n);
  while (pts.size() < n) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (d(a) > 1e-9) t = std::min(t, hi(a) / d(a));
      if (d(a) < -1e-9) t = std::min(t, lo(a) / d(a));
    }
    // Rounded to float so that PCL (float) sees exactly the same points.
    pts.push_back((t * d).cast<float>().cast<double>());
  }
  return pts;
}

std::set<KeyTuple> pcl_voxel_grid_keys(const std::vector<Eigen::Vector3d>& pts, float leaf,
                                       std::size_t* count) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : pts)
    in->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                static_cast<float>(p.z())));
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(in);
  grid.setLeafSize(leaf, leaf, leaf);
  pcl::PointCloud<pcl::PointXYZ> out;
  grid.filter(out);
  *count = out.size();
  std::set<KeyTuple> keys;
  for (const auto& p : out)
    keys.insert(tuple_of(voxel_key(Eigen::Vector3d(p.x, p.y, p.z), 1.0 / leaf)));
  return keys;
}

void expect_same_occupancy_as_pcl(const std::vector<Eigen::Vector3d>& pts, float leaf) {
  std::size_t pcl_count = 0;
  const std::set<KeyTuple> ref = pcl_voxel_grid_keys(pts, leaf, &pcl_count);
  for (const auto rep : {VoxelRepresentative::kNearestToCenter, VoxelRepresentative::kCentroid}) {
    const auto out = voxel_downsample(pts, leaf, rep);
    std::set<KeyTuple> mine;
    for (const auto& p : out) mine.insert(tuple_of(voxel_key(p, 1.0 / leaf)));
    EXPECT_EQ(out.size(), pcl_count);
    EXPECT_EQ(mine.size(), out.size()) << "one representative per voxel";
    EXPECT_TRUE(mine == ref) << "occupied voxel sets differ from pcl::VoxelGrid";
  }
}

TEST(VoxelDownsample, SameOccupiedVoxelsAsPclVoxelGrid) {
  const auto pts = random_float_cloud(50000, 10.0f, 11);
  expect_same_occupancy_as_pcl(pts, 0.5f);
  expect_same_occupancy_as_pcl(pts, 0.25f);
  expect_same_occupancy_as_pcl(room_scan(20000, 12), 0.5f);
}

TEST(VoxelDownsample, SameOccupiedVoxelsAsPclOnRealScan) {
  EAROL_REQUIRE_DATA("lidar_pair", dir);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/251370668.pcd", cloud), 0);
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : cloud) pts.emplace_back(p.x, p.y, p.z);
  expect_same_occupancy_as_pcl(pts, 0.5f);
}

TEST(VoxelDownsample, RepresentativesMatchDirectComputation) {
  const auto pts = random_float_cloud(20000, 3.0f, 13);
  const double s = 0.5;
  // Direct: group by voxel.
  std::map<KeyTuple, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < pts.size(); ++i)
    groups[tuple_of(voxel_key(pts[i], 1 / s))].push_back(i);

  VoxelDownsampler ds;
  std::vector<Eigen::Vector3d> out;
  std::vector<std::uint32_t> idx;
  ds.apply(pts, s, out, &idx, VoxelRepresentative::kNearestToCenter);
  ASSERT_EQ(out.size(), groups.size());
  for (std::size_t c = 0; c < out.size(); ++c) {
    const VoxelKey key = voxel_key(out[c], 1 / s);
    const Eigen::Vector3d center = voxel_center(key, s);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i : groups.at(tuple_of(key)))
      best = std::min(best, (pts[i] - center).squaredNorm());
    EXPECT_DOUBLE_EQ((out[c] - center).squaredNorm(), best);
    EXPECT_EQ(out[c], pts[idx[c]]);
  }
  ds.apply(pts, s, out, &idx, VoxelRepresentative::kCentroid);  // buffers reused
  ASSERT_EQ(out.size(), groups.size());
  for (std::size_t c = 0; c < out.size(); ++c) {
    const auto& g = groups.at(tuple_of(voxel_key(pts[idx[c]], 1 / s)));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t i : g) mean += pts[i];
    mean /= static_cast<double>(g.size());
    EXPECT_LT((out[c] - mean).norm(), 1e-12);
    EXPECT_EQ(g.front(), idx[c]);  // index of the voxel's first point
  }
}

TEST(VoxelDownsample, SkipsNonFiniteAndRejectsBadSize) {
  std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d(0.1, 0.1, 0.1),
                                      Eigen::Vector3d(std::nan(""), 0, 0),
                                      Eigen::Vector3d(0.2, 0.2, 0.2), Eigen::Vector3d(5, 5, 5)};
  EXPECT_EQ(voxel_downsample(pts, 1.0).size(), 2u);
  EXPECT_TRUE(voxel_downsample({}, 1.0).empty());
  EXPECT_THROW(voxel_downsample(pts, 0.0), Error);
  EXPECT_THROW(voxel_downsample(pts, std::nan("")), Error);
}

TEST(AdaptiveVoxelFilter, ConfigValidation) {
  AdaptiveVoxelFilterConfig c;
  EXPECT_NO_THROW(c.validate());
  c.min_size_m = 3.0;  // > max
  EXPECT_THROW(c.validate(), Error);
  c = AdaptiveVoxelFilterConfig{};
  c.target_density = 0.5;
  EXPECT_THROW(AdaptiveVoxelFilter{c}, Error);
  c = AdaptiveVoxelFilterConfig{};
  c.gain = -0.1;
  EXPECT_THROW(c.validate(), Error);
}

TEST(AdaptiveVoxelFilter, UpdateLawSignAndClamp) {
  AdaptiveVoxelFilterConfig c;  // target 4, gain 0.3, [0.1, 2]
  EXPECT_DOUBLE_EQ(adaptive_voxel_size(0.5, 4.0, c), 0.5);
  EXPECT_NEAR(adaptive_voxel_size(0.5, 8.0, c), 0.5 * std::exp(-0.3), 1e-15);  // dense → finer
  EXPECT_NEAR(adaptive_voxel_size(0.5, 2.0, c), 0.5 * std::exp(0.15), 1e-15);  // sparse → coarser
  EXPECT_DOUBLE_EQ(adaptive_voxel_size(1.9, 1.0, c), 2.0);
  EXPECT_DOUBLE_EQ(adaptive_voxel_size(0.11, 1000.0, c), 0.1);
}

// Runs the filter `scans` times on the same input; returns the edge after each scan.
std::vector<double> run(AdaptiveVoxelFilter& f, const std::vector<Eigen::Vector3d>& pts,
                        int scans) {
  std::vector<double> sizes;
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < scans; ++i) {
    f.filter(pts, out);
    sizes.push_back(f.voxel_size_m());
  }
  return sizes;
}

TEST(AdaptiveVoxelFilter, SettlesOnStationaryInputAndCoarsensWhenSparser) {
  AdaptiveVoxelFilterConfig c;
  c.initial_size_m = 0.2;
  c.min_size_m = 0.05;
  c.max_size_m = 5.0;
  c.target_density = 4.0;
  c.gain = 0.3;
  const auto dense = room_scan(20000, 21);
  AdaptiveVoxelFilter f(c);
  const auto sizes = run(f, dense, 40);
  // Settled: the last ten edges agree within 1 %, the density is near the target.
  for (int i = 30; i < 40; ++i) EXPECT_NEAR(sizes[i], sizes[39], 0.01 * sizes[39]) << i;
  EXPECT_NEAR(f.last_density(), c.target_density, 0.15 * c.target_density);
  EXPECT_GT(std::abs(sizes[39] - c.initial_size_m), 0.05) << "the loop actually moved";
  const double dense_size = sizes[39];

  // A sparser scene (every 4th point): the same voxels hold fewer points → coarser voxels.
  std::vector<Eigen::Vector3d> sparse;
  for (std::size_t i = 0; i < dense.size(); i += 4) sparse.push_back(dense[i]);
  const auto sizes_sparse = run(f, sparse, 40);
  EXPECT_GT(sizes_sparse[0], dense_size) << "reacts at the first sparse scan";
  EXPECT_GT(sizes_sparse[39], 1.5 * dense_size);
  EXPECT_NEAR(f.last_density(), c.target_density, 0.15 * c.target_density);
  for (int i = 30; i < 40; ++i)
    EXPECT_NEAR(sizes_sparse[i], sizes_sparse[39], 0.01 * sizes_sparse[39]);

  // Back to dense: finer again.
  const auto sizes_back = run(f, dense, 40);
  EXPECT_NEAR(sizes_back[39], dense_size, 0.03 * dense_size);
}

TEST(AdaptiveVoxelFilter, EmptyScanLeavesTheEdgeAlone) {
  AdaptiveVoxelFilter f;
  std::vector<Eigen::Vector3d> out;
  f.filter({}, out);
  EXPECT_TRUE(out.empty());
  EXPECT_DOUBLE_EQ(f.voxel_size_m(), f.config().initial_size_m);
}

}  // namespace
}  // namespace earol::mapping

namespace earol::mapping {
namespace {

TEST(AdaptiveVoxelFilter, SettlesOnARealScan) {
  EAROL_REQUIRE_DATA("lidar_pair", dir);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/251370668.pcd", cloud), 0);
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : cloud) pts.emplace_back(p.x, p.y, p.z);
  AdaptiveVoxelFilterConfig c;
  c.initial_size_m = 0.3;
  c.min_size_m = 0.02;
  c.max_size_m = 5.0;
  AdaptiveVoxelFilter f(c);
  std::vector<Eigen::Vector3d> out;
  std::vector<double> sizes;
  for (int i = 0; i < 40; ++i) {
    f.filter(pts, out);
    sizes.push_back(f.voxel_size_m());
  }
  for (int i = 30; i < 40; ++i) EXPECT_NEAR(sizes[i], sizes[39], 0.01 * sizes[39]) << i;
  EXPECT_NEAR(f.last_density(), c.target_density, 0.15 * c.target_density);
  // Settled by the law itself, not by a clamp.
  EXPECT_GT(sizes[39], 1.05 * c.min_size_m);
  EXPECT_LT(sizes[39], 0.95 * c.max_size_m);
}

}  // namespace
}  // namespace earol::mapping
