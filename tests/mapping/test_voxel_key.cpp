// Voxel keys, the spatial hash and the open-addressing VoxelTable (against std::unordered_map).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>
#include <vector>

#include "earol/mapping/voxel_key.hpp"

namespace earol::mapping {
namespace {

TEST(VoxelKey, FloorsTowardsMinusInfinity) {
  EXPECT_EQ(voxel_key(Eigen::Vector3d(0.0, 0.49, 0.5), 2.0), (VoxelKey{0, 0, 1}));
  EXPECT_EQ(voxel_key(Eigen::Vector3d(-0.01, -0.5, -0.51), 2.0), (VoxelKey{-1, -1, -2}));
  const VoxelKey k{-3, 4, 7};
  EXPECT_EQ(voxel_key(voxel_center(k, 0.3), 1.0 / 0.3), k);
  EXPECT_EQ(voxel_key(voxel_origin(k, 0.25) + Eigen::Vector3d::Constant(1e-9), 4.0), k);
}

TEST(VoxelKey, FastFloorEqualsStdFloor) {
  std::mt19937 rng(50);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int i = 0; i < 100000; ++i) {
    const double v = (i % 3 == 0) ? std::round(u(rng)) : u(rng) / ((i % 7) + 1);
    ASSERT_EQ(floor_to_int(v), static_cast<std::int32_t>(std::floor(v))) << v;
  }
  EXPECT_EQ(floor_to_int(-0.0), 0);
  EXPECT_EQ(floor_to_int(-1e-300), -1);
  EXPECT_EQ(floor_to_int(-2.0), -2);
}

TEST(VoxelKeyHash, SpreadsADenseBlockOfKeysUniformlyOverLowBits) {
  // 64³ neighbouring keys into 2^16 buckets (mean 4): a Poisson-like spread has about
  // e^-4 = 1.8 % empty buckets and a maximum near 14.
  constexpr std::size_t kBuckets = 1 << 16;
  std::vector<int> load(kBuckets, 0);
  for (int x = -32; x < 32; ++x)
    for (int y = -32; y < 32; ++y)
      for (int z = -32; z < 32; ++z) ++load[VoxelKeyHash{}(VoxelKey{x, y, z}) & (kBuckets - 1)];
  const auto empty = std::count(load.begin(), load.end(), 0);
  EXPECT_GT(empty, static_cast<long>(kBuckets * 0.010));
  EXPECT_LT(empty, static_cast<long>(kBuckets * 0.030));
  EXPECT_LE(*std::max_element(load.begin(), load.end()), 20);
}

struct StdKeyHash {
  std::size_t operator()(const VoxelKey& k) const { return VoxelKeyHash{}(k); }
};

TEST(VoxelTable, AgreesWithUnorderedMapUnderRandomOperations) {
  std::mt19937 rng(51);
  std::uniform_int_distribution<int> coord(-20, 20);
  std::uniform_int_distribution<int> op(0, 9);
  VoxelTable<int> table;
  std::unordered_map<VoxelKey, int, StdKeyHash> ref;
  for (int i = 0; i < 200000; ++i) {
    const VoxelKey k{coord(rng), coord(rng), coord(rng) / 4};
    const int o = op(rng);
    if (o < 5) {
      const auto [v, created] = table.try_emplace(k, i);
      const auto [it, ref_created] = ref.try_emplace(k, i);
      ASSERT_EQ(created, ref_created);
      ASSERT_EQ(*v, it->second);
    } else if (o < 8) {
      ASSERT_EQ(table.erase(k), ref.erase(k) == 1);
    } else {
      const int* v = table.find(k);
      const auto it = ref.find(k);
      ASSERT_EQ(v != nullptr, it != ref.end());
      if (v) {
        ASSERT_EQ(*v, it->second);
      }
    }
    ASSERT_EQ(table.size(), ref.size());
    if (i == 100000) {  // O(1) clear, then keep going on the same slots
      table.clear();
      ref.clear();
    }
  }
  std::size_t visited = 0;
  table.for_each([&](const VoxelKey& k, int v) {
    ++visited;
    ASSERT_EQ(ref.at(k), v);
  });
  EXPECT_EQ(visited, ref.size());
  EXPECT_LE(2 * table.size(), table.capacity());
}

TEST(VoxelTable, ManyClearsReuseTheSlots) {
  VoxelTable<int> table;
  for (int round = 0; round < 1000; ++round) {
    table.clear();
    for (int i = 0; i < 100; ++i) table.try_emplace(VoxelKey{i, round, 0}, i);
    ASSERT_EQ(table.size(), 100u);
    ASSERT_EQ(table.find(VoxelKey{0, round - 1, 0}), nullptr);
  }
  EXPECT_LE(table.capacity(), 256u);
}

}  // namespace
}  // namespace earol::mapping
