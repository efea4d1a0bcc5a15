// Voxel downsampling against a brute-force count of occupied voxels, and the adaptive voxel
// size of EAROL Eq. (12) settling to the target density.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "earol/lio/voxel_filter.hpp"

namespace earol::lio {
namespace {

std::vector<Vec3> room_points(int n, std::mt19937& rng) {
  // A 10 × 8 × 3 m room sampled uniformly over its floor and walls.
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    const int face = i % 3;
    const double a = u(rng), b = u(rng);
    if (face == 0) pts.emplace_back(10 * a, 8 * b, 0.0);
    if (face == 1) pts.emplace_back(10 * a, (i % 2) ? 0.0 : 8.0, 3 * b);
    if (face == 2) pts.emplace_back((i % 2) ? 0.0 : 10.0, 8 * a, 3 * b);
  }
  return pts;
}

TEST(VoxelFilter, OnePointPerOccupiedVoxel) {
  std::mt19937 rng(2);
  std::vector<Vec3> pts = room_points(20000, rng);
  pts.push_back(Vec3(std::nan(""), 0, 0));
  VoxelFilter f;
  for (const double d : {0.2, 0.5}) {
    const std::vector<std::uint32_t>& kept = f.filter(pts, d);
    std::set<std::tuple<long, long, long>> voxels;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      voxels.insert({std::lround(std::floor(pts[i].x() / d)), std::lround(std::floor(pts[i].y() / d)),
                     std::lround(std::floor(pts[i].z() / d))});
    }
    EXPECT_EQ(kept.size(), voxels.size());
    std::set<std::tuple<long, long, long>> seen;
    for (const std::uint32_t i : kept) {
      ASSERT_TRUE(pts[i].allFinite());
      EXPECT_TRUE(seen.insert({std::lround(std::floor(pts[i].x() / d)),
                               std::lround(std::floor(pts[i].y() / d)),
                               std::lround(std::floor(pts[i].z() / d))}).second);
    }
  }
}

TEST(AdaptiveVoxel, SettlesAtTargetDensity) {
  std::mt19937 rng(4);
  const std::vector<Vec3> pts = room_points(20000, rng);
  VoxelFilter f;
  const double target = 4.0;
  for (const double d0 : {0.15, 0.8}) {
    double d = d0, last = d0, density = 0.0;
    for (int k = 0; k < 40; ++k) {
      const std::size_t n = f.filter(pts, d).size();
      density = static_cast<double>(pts.size()) / n;
      last = d;
      d = adapt_voxel_size(d, density, target, 0.3, 0.05, 2.0);
    }
    EXPECT_LT(std::abs(d - last), 2e-3) << "from " << d0;
    EXPECT_NEAR(density, target, 0.4) << "from " << d0;
  }
  // The sign of Eq. (12): dense → finer, sparse → coarser.
  EXPECT_LT(adapt_voxel_size(0.5, 8.0, 4.0, 0.3, 0.1, 1.0), 0.5);
  EXPECT_GT(adapt_voxel_size(0.5, 2.0, 4.0, 0.3, 0.1, 1.0), 0.5);
}

}  // namespace
}  // namespace earol::lio
