// VoxelRepresentative::kFirst (the LIO's downsampling) against a brute-force first point per
// voxel. (Its own file: added to test_voxel_filter.cpp it changed that file's code generation
// enough to move points lying exactly on voxel faces in the PCL comparison there.)
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include "earol/mapping/voxel_filter.hpp"

namespace earol::mapping {
namespace {

using KeyTuple = std::tuple<int, int, int>;
KeyTuple tuple_of(const VoxelKey& k) { return {k.x, k.y, k.z}; }

std::vector<Eigen::Vector3d> random_cloud(std::size_t n, double half, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half, half);
  std::vector<Eigen::Vector3d> pts(n);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return pts;
}

TEST(VoxelDownsample, FirstRepresentativeIsTheVoxelsFirstInputPoint) {
  // kFirst, the LIO's default (the kept point keeps its own time stamp): one point per
  // occupied voxel, the one of smallest input index, in input order; non-finite skipped.
  auto pts = random_cloud(20000, 3.0, 17);
  pts.insert(pts.begin() + 5, Eigen::Vector3d(std::nan(""), 0.0, 0.0));
  const double s = 0.3;
  std::map<KeyTuple, std::size_t> first;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (pts[i].allFinite()) first.emplace(tuple_of(voxel_key(pts[i], 1 / s)), i);

  VoxelDownsampler ds;
  std::vector<Eigen::Vector3d> out;
  std::vector<std::uint32_t> idx;
  ds.apply(pts, s, out, &idx, VoxelRepresentative::kFirst);
  ASSERT_EQ(out.size(), first.size());
  EXPECT_EQ(ds.last_num_finite(), pts.size() - 1);
  for (std::size_t c = 0; c < out.size(); ++c) {
    EXPECT_EQ(idx[c], first.at(tuple_of(voxel_key(pts[idx[c]], 1 / s))));
    EXPECT_EQ(out[c], pts[idx[c]]);
    if (c > 0) EXPECT_LT(idx[c - 1], idx[c]);
  }
}

}  // namespace
}  // namespace earol::mapping
