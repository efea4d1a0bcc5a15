// DownsampledCloud against a brute-force voxel grid (std::map of the first point per voxel) and
// against VoxelHashMap keeping one point per voxel.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/mapping/downsampled_cloud.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::mapping {
namespace {

using Cell = std::array<long long, 3>;

// The reference: first point of every voxel, voxel = floor(p / edge) computed as the grid does.
std::map<Cell, Eigen::Vector3d> brute_first_points(const std::vector<Eigen::Vector3d>& pts,
                                                   double edge) {
  std::map<Cell, Eigen::Vector3d> cells;
  for (const auto& p : pts) {
    if (!p.allFinite()) continue;
    const Cell c{static_cast<long long>(std::floor(p.x() * (1.0 / edge))),
                 static_cast<long long>(std::floor(p.y() * (1.0 / edge))),
                 static_cast<long long>(std::floor(p.z() * (1.0 / edge)))};
    cells.emplace(c, p);  // keeps the first
  }
  return cells;
}

// Points around the origin (both signs, so blocks with negative keys are exercised), a third of
// them snapped onto voxel faces, where the quantisation must not move a point across.
std::vector<Eigen::Vector3d> test_cloud(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3.2, 3.2);
  std::vector<Eigen::Vector3d> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i] = Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (i % 3 == 0) pts[i].x() = std::round(pts[i].x() * 10.0) / 10.0;
    if (i % 3 == 1) pts[i].z() = std::round(pts[i].z() * 0.125 * 10.0) / (0.125 * 10.0);
  }
  return pts;
}

// Every reference voxel holds exactly one point in `cloud`, within `tol` per axis of the
// reference's; returns how many voxels were checked.
std::size_t expect_voxels_match(const DownsampledCloud& cloud,
                                const std::map<Cell, Eigen::Vector3d>& ref, double tol) {
  std::size_t checked = 0;
  std::vector<Eigen::Vector3d> found;
  for (const auto& [cell, p] : ref) {
    found.clear();
    const VoxelKey key{static_cast<std::int32_t>(cell[0]), static_cast<std::int32_t>(cell[1]),
                       static_cast<std::int32_t>(cell[2])};
    EXPECT_EQ(cloud.voxel_points(key, found), 1u);
    if (found.size() != 1) continue;
    EXPECT_LE((found[0] - p).cwiseAbs().maxCoeff(), tol)
        << "voxel " << cell[0] << "," << cell[1] << "," << cell[2];
    ++checked;
  }
  return checked;
}

TEST(DownsampledCloud, KeepsTheFirstPointOfEveryVoxelAsBruteForceDoes) {
  const double edge = 0.1;
  DownsampledCloud cloud(DownsampledCloudConfig{edge});
  const auto pts = test_cloud(60000, 3);
  // Insert in three batches: the first point of a voxel must win across calls too.
  std::size_t stored = 0;
  for (std::size_t b = 0; b < 3; ++b) {
    std::vector<Eigen::Vector3d> batch(pts.begin() + static_cast<long>(b * 20000),
                                       pts.begin() + static_cast<long>((b + 1) * 20000));
    stored += cloud.insert(batch);
  }
  const auto ref = brute_first_points(pts, edge);
  ASSERT_EQ(stored, ref.size());
  ASSERT_EQ(cloud.size(), ref.size());
  const double tol = 0.5 * cloud.position_resolution_m() + 1e-12;
  EXPECT_LT(cloud.position_resolution_m(), 2e-5);
  EXPECT_EQ(expect_voxels_match(cloud, ref, tol), ref.size());
  // points(): every one in a distinct reference voxel, and in that same voxel.
  std::map<Cell, int> seen;
  for (const auto& q : cloud.points()) {
    const Cell c{static_cast<long long>(std::floor(q.x() * (1.0 / edge))),
                 static_cast<long long>(std::floor(q.y() * (1.0 / edge))),
                 static_cast<long long>(std::floor(q.z() * (1.0 / edge)))};
    ASSERT_EQ(ref.count(c), 1u) << q.transpose();
    EXPECT_EQ(++seen[c], 1);
  }
  EXPECT_EQ(seen.size(), ref.size());
  // An empty voxel answers nothing.
  std::vector<Eigen::Vector3d> found;
  EXPECT_EQ(cloud.voxel_points(VoxelKey{1000, 1000, 1000}, found), 0u);
}

TEST(DownsampledCloud, SameVoxelsAsAVoxelHashMapWithOnePointPerVoxel) {
  const double edge = 0.25;
  VoxelMapConfig mc;
  mc.voxel_size_m = edge;
  mc.max_points_per_voxel = 1;
  mc.min_point_spacing_m = 0.0;
  VoxelHashMap map(mc);
  DownsampledCloud cloud(DownsampledCloudConfig{edge});
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 0.02);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 40000; ++i) pts.emplace_back(u(rng), u(rng), 1.3 + n(rng));  // a floor
  EXPECT_EQ(cloud.insert(pts), map.insert(pts));
  for (const VoxelKey& k : map.voxel_keys()) {
    std::vector<Eigen::Vector3d> a, b;
    ASSERT_EQ(map.voxel_points(k, a), 1u);
    ASSERT_EQ(cloud.voxel_points(k, b), 1u);
    // Quantisation (half a step) plus the map's float offsets.
    EXPECT_LE((a[0] - b[0]).cwiseAbs().maxCoeff(), 0.5 * cloud.position_resolution_m() + 1e-6);
  }
  // The point of the block layout: a floor costs a fraction of the per-voxel table's memory.
  EXPECT_LT(cloud.memory_bytes() * 4, map.memory_bytes())
      << cloud.memory_bytes() << " vs " << map.memory_bytes();
}

// With min_spacing_m, against the greedy brute force it implements: in input order, keep a
// point if its voxel is empty and no kept point lies closer than the spacing. Inputs whose
// pairwise distance is within 0.1 mm of the spacing are removed first, so that the cloud's
// 12 µm quantisation cannot tip a decision either way.
TEST(DownsampledCloud, MinSpacingKeepsWhatGreedyBruteForceKeeps) {
  const double edge = 0.1, spacing = 0.08;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  std::normal_distribution<double> n(0.0, 0.02);
  std::vector<Eigen::Vector3d> raw;
  for (int i = 0; i < 3000; ++i) raw.emplace_back(u(rng), u(rng), n(rng));  // a noisy floor
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    bool borderline = false;
    for (std::size_t j = 0; j < raw.size() && !borderline; ++j)
      borderline = j != i && std::abs((raw[i] - raw[j]).norm() - spacing) < 1e-4;
    if (!borderline) pts.push_back(raw[i]);
  }
  std::map<Cell, Eigen::Vector3d> ref;
  std::vector<Eigen::Vector3d> kept;
  for (const auto& p : pts) {
    const Cell c{static_cast<long long>(std::floor(p.x() * (1.0 / edge))),
                 static_cast<long long>(std::floor(p.y() * (1.0 / edge))),
                 static_cast<long long>(std::floor(p.z() * (1.0 / edge)))};
    if (ref.count(c)) continue;
    bool close = false;
    for (const auto& k : kept) close = close || (k - p).norm() < spacing;
    if (close) continue;
    ref.emplace(c, p);
    kept.push_back(p);
  }
  DownsampledCloud cloud(DownsampledCloudConfig{edge, spacing});
  EXPECT_EQ(cloud.insert(pts), kept.size());
  ASSERT_GT(kept.size(), 100u);
  EXPECT_LT(kept.size(), brute_first_points(pts, edge).size());  // the spacing did drop some
  EXPECT_EQ(expect_voxels_match(cloud, ref, 0.5 * cloud.position_resolution_m() + 1e-12),
            ref.size());
  // No two stored points closer than the spacing (up to the quantisation).
  const auto stored = cloud.points();
  for (std::size_t i = 0; i < stored.size(); ++i)
    for (std::size_t j = i + 1; j < stored.size(); ++j)
      ASSERT_GE((stored[i] - stored[j]).norm(), spacing - 1e-4);
}

TEST(DownsampledCloud, DropsNonFiniteAndAbsurdPointsAndDuplicates) {
  DownsampledCloud cloud;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Eigen::Vector3d> pts{{0.05, 0.05, 0.05}, {nan, 0.0, 0.0},
                                         {0.0, inf, 0.0},    {0.0, 0.0, 1e300},
                                         {0.06, 0.04, 0.01}, {-0.05, 0.05, 0.05}};
  EXPECT_EQ(cloud.insert(pts), 2u);  // (0.05, …) and (−0.05, …); (0.06, …) shares a voxel
  EXPECT_EQ(cloud.insert(pts), 0u);
  EXPECT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.num_blocks(), 2u);  // x = ±0.05 lie in blocks −1 and 0
  cloud.clear();
  EXPECT_TRUE(cloud.empty());
  EXPECT_EQ(cloud.points().size(), 0u);
  EXPECT_EQ(cloud.insert(pts), 2u);
}

TEST(DownsampledCloud, RejectsABadVoxelSizeOrSpacing) {
  EXPECT_THROW(DownsampledCloud(DownsampledCloudConfig{0.1, 0.2}), Error);
  EXPECT_THROW(DownsampledCloud(DownsampledCloudConfig{0.1, -0.01}), Error);
  EXPECT_THROW(DownsampledCloud(DownsampledCloudConfig{0.0}), Error);
  EXPECT_THROW(DownsampledCloud(DownsampledCloudConfig{-0.1}), Error);
  EXPECT_THROW(DownsampledCloud(DownsampledCloudConfig{std::numeric_limits<double>::quiet_NaN()}),
               Error);
}

}  // namespace
}  // namespace earol::mapping
