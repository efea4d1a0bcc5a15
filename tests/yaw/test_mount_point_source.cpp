// MountPointSource (supplied weighted points through the tilted MID360's field of view) against
// the brute-force sum with MountVisibility::is_visible per point and yaw.
#include <gtest/gtest.h>

#include <random>

#include "earol/core/error.hpp"
#include "earol/core/platform.hpp"
#include "earol/yaw/angles.hpp"
#include "earol/yaw/mount_point_source.hpp"

namespace {

using earol::kPi;
using earol::yaw::MountPointSource;
using earol::yaw::MountVisibility;
using earol::yaw::WeightedPoint;

std::vector<WeightedPoint> random_points(std::mt19937& rng, int count) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<WeightedPoint> points;
  for (int n = 0; n < count; ++n) {
    const double a = 2.0 * kPi * u(rng), r = 0.3 + 9.7 * u(rng);
    points.push_back({Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 3.0 * u(rng)), u(rng)});
  }
  return points;
}

double brute_force(const std::vector<WeightedPoint>& points, const MountVisibility& vis,
                   const Eigen::Vector3d& p, double yaw) {
  double sum = 0.0;
  for (const WeightedPoint& q : points)
    if (vis.is_visible(q.p_world - p, yaw)) sum += q.weight;
  return sum;
}

TEST(MountPointSource, MatchesBruteForceWithinBinningTolerance) {
  std::mt19937 rng(11);
  const std::vector<WeightedPoint> points = random_points(rng, 20000);
  const MountVisibility vis{earol::LidarParams{}};
  int calls = 0;
  const MountPointSource source(
      vis,
      [&](const Eigen::Vector3d&, std::vector<WeightedPoint>& out) {
        ++calls;
        out.insert(out.end(), points.begin(), points.end());
      },
      1.0);
  double worst_rel = 0.0, sum_rel = 0.0;
  int n = 0;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.03, -0.04, 1.0), Eigen::Vector3d(1.27, 0.61, 1.52),
        Eigen::Vector3d(-3.5, 2.2, 0.8)}) {
    std::vector<double> fast(24);
    source.sector_entropies(p, -kPi + 0.1, 2.0 * kPi / 24, 24, fast.data());
    for (int y = 0; y < 24; ++y) {
      const double yaw = -kPi + 0.1 + y * 2.0 * kPi / 24;
      const double ref = brute_force(points, vis, p, yaw);
      ASSERT_GT(ref, 100.0);
      const double rel = std::abs(fast[static_cast<std::size_t>(y)] - ref) / ref;
      worst_rel = std::max(worst_rel, rel);
      sum_rel += rel;
      ++n;
      // The same sources of difference as MountEntropySource (1° × 0.5° bins, the far-field
      // band without the sensor's 0.1 m horizontal offset), on points out to 10 m.
      EXPECT_LT(rel, 0.04) << "p = " << p.transpose() << " yaw = " << yaw;
      EXPECT_NEAR(source.sector_entropy(p, yaw), fast[static_cast<std::size_t>(y)], 1e-9);
    }
  }
  EXPECT_LT(sum_rel / n, 0.02) << "worst " << worst_rel;
  EXPECT_EQ(calls, 3) << "one supplier call per position (the scalar queries reuse it)";
  RecordProperty("worst_relative_error", std::to_string(worst_rel));
  RecordProperty("mean_relative_error", std::to_string(sum_rel / n));
}

TEST(MountPointSource, AheadAtAltitudeOnlyTheForwardYawsSee) {
  // One point 5 m along +x at the sensor's height: the forward band covers it, the backward
  // band (−72°…−13°) does not.
  const MountVisibility vis{earol::LidarParams{}};
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  const Eigen::Vector3d x = p + Eigen::Vector3d(5.0, 0.0, vis.T_body_lidar().translation().z());
  const MountPointSource source(
      vis,
      [&](const Eigen::Vector3d&, std::vector<WeightedPoint>& out) {
        out.push_back({x, 2.0});
      },
      2.0);
  EXPECT_NEAR(source.sector_entropy(p, 0.0), 2.0, 1e-9);
  EXPECT_NEAR(source.sector_entropy(p, kPi), 0.0, 1e-9);
  EXPECT_EQ(source.sector_entropy(p, 0.0) > 0.0, vis.is_visible(x - p, 0.0));
  EXPECT_EQ(source.sector_entropy(p, kPi) > 0.0, vis.is_visible(x - p, kPi));
}

TEST(MountPointSource, RejectsBadInputAndReturnsNanForNonFinitePositions) {
  const MountVisibility vis{earol::LidarParams{}};
  auto none = [](const Eigen::Vector3d&, std::vector<WeightedPoint>&) {};
  EXPECT_THROW(MountPointSource(vis, none, 0.0), earol::Error);
  EXPECT_THROW(MountPointSource(vis, nullptr, 1.0), earol::Error);
  const MountPointSource source(vis, none, 1.0);
  EXPECT_TRUE(std::isnan(source.sector_entropy(Eigen::Vector3d(NAN, 0, 1), 0.0)));
  EXPECT_EQ(source.sector_entropy(Eigen::Vector3d(0, 0, 1), 0.0), 0.0);
}

}  // namespace
