// The adapter to earol::mapping's entropy map, and α = 1 planning on a real occupancy grid.
#include <gtest/gtest.h>

#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/occupancy_grid.hpp"
#include "earol/yaw/angles.hpp"
#include "earol/yaw/entropy_map_source.hpp"
#include "earol/yaw/yaw_planner.hpp"

namespace {

namespace em = earol::mapping;
using earol::deg_to_rad;
using earol::kPi;
using earol::yaw::angle_diff;

/// Rays from `origin` to a 3 m cylinder over bearings [lo, hi], heights 0 … 2 m.
std::vector<Eigen::Vector3d> fan(const Eigen::Vector3d& origin, double lo, double hi) {
  std::vector<Eigen::Vector3d> pts;
  for (double a = lo; a <= hi; a += deg_to_rad(1.0))
    for (double z = 0.0; z <= 2.0; z += 0.05)
      pts.emplace_back(origin.x() + 3.0 * std::cos(a), origin.y() + 3.0 * std::sin(a), z);
  return pts;
}

TEST(EntropyMapSource, MatchesTheMapsSectorTableAndNormalisesToOneWhenAllUnknown) {
  em::OccupancyGrid grid;  // untouched: all unknown
  const Eigen::Vector3d p(0.03, -0.04, 1.0);
  em::EntropyMapConfig cfg;
  em::EntropyMap map(cfg);
  map.update(grid, p);
  const earol::yaw::EntropyMapSource source(map, grid.resolution(), deg_to_rad(40.0));
  ASSERT_EQ(source.table_count(), 1u);
  double lo = 1.0, hi = 0.0;
  for (double yaw = -kPi; yaw < kPi; yaw += 0.1) {
    EXPECT_NEAR(source.sector_entropy(p, yaw), map.vehicle_sectors().sum(yaw, deg_to_rad(40.0)),
                1e-12);
    const double h = source.sector_entropy(p, yaw) / source.max_sector_entropy();
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  EXPECT_LE(hi, 1.0 + 1e-9);
  EXPECT_GT(lo, 0.9);  // an unknown box: H̄ ≈ 1 in every direction, up to the box shape:
  // the square box favours its diagonals by several percent (documented limitation).
  const double axis = source.sector_entropy(p, 0.0),
               diagonal = source.sector_entropy(p, 0.25 * kPi);
  EXPECT_GT(diagonal, 1.03 * axis);
  EXPECT_LT(diagonal, 1.12 * axis);
  std::vector<double> batch(8);
  source.sector_entropies(p, 0.1, 0.2, 8, batch.data());
  for (int k = 0; k < 8; ++k)
    EXPECT_NEAR(batch[static_cast<std::size_t>(k)], source.sector_entropy(p, 0.1 + 0.2 * k), 1e-12);

  // Without a table the source answers NaN (the planner then falls back).
  const earol::yaw::EntropyMapSource empty(cfg, grid.resolution());
  EXPECT_TRUE(std::isnan(empty.sector_entropy(p, 0.0)));
}

TEST(EntropyMapSource, NearestTableAnswers) {
  em::OccupancyGrid grid;
  const Eigen::Vector3d origin(0.0, 0.0, 1.0);
  for (int s = 0; s < 3; ++s)
    ASSERT_TRUE(grid.insert_scan(origin, fan(origin, -0.5 * kPi, 0.5 * kPi)).ok());
  em::EntropyMapConfig cfg;
  earol::yaw::EntropyMapSource source(cfg, grid.resolution());
  const Eigen::Vector3d a(0, 0, 1), b(2, 0, 1);
  source.add_table(grid, a);
  source.add_table(grid, b);
  const em::EntropyMap map(cfg);
  EXPECT_NEAR(source.sector_entropy(Eigen::Vector3d(0.4, 0, 1), 1.0),
              map.compute_sectors(grid, a).sum(1.0, cfg.default_half_fov_rad), 1e-9);
  EXPECT_NEAR(source.sector_entropy(Eigen::Vector3d(1.6, 0, 1), 1.0),
              map.compute_sectors(grid, b).sum(1.0, cfg.default_half_fov_rad), 1e-9);
}

TEST(EntropyMapSource, AlphaOneTurnsTowardsTheUnobservedSideOfARealGrid) {
  // The front half (|bearing| ≤ 90°) was scanned; behind is unknown. With α = 1 the plan
  // turns round to look at the unknown half, whichever way it started.
  const Eigen::Vector3d origin(0.0, 0.0, 1.0);
  for (double front : {0.0, 0.5 * kPi, -2.0}) {
    em::OccupancyGrid grid;
    for (int s = 0; s < 3; ++s)
      ASSERT_TRUE(grid.insert_scan(origin, fan(origin, front - 0.5 * kPi, front + 0.5 * kPi)).ok());
    em::EntropyMap map;
    map.update(grid, origin);
    const earol::yaw::EntropyMapSource source(map, grid.resolution());
    // Sanity of the scene: the unobserved side holds more entropy.
    EXPECT_GT(source.sector_entropy(origin, front + kPi),
              1.05 * source.sector_entropy(origin, front));

    earol::yaw::Config cfg;
    cfg.alpha = 1.0;
    cfg.beta = 0.0;
    cfg.gamma = 0.0;
    cfg.layers = 20;
    earol::yaw::YawPlanner planner(cfg);
    const earol::Trajectory traj = earol::Trajectory::hold(origin, 10.0);
    earol::yaw::YawRequest req;
    req.trajectory = &traj;
    req.yaw_rad = front;
    req.entropy = &source;
    const earol::yaw::YawPlan plan = planner.plan(req);
    ASSERT_EQ(plan.status, earol::yaw::YawPlan::Status::kOk) << plan.message;
    EXPECT_LT(std::abs(angle_diff(plan.layer_yaws_rad.back(), front + kPi)), deg_to_rad(45.0))
        << "front " << front << " ended at " << plan.layer_yaws_rad.back();
  }
}

}  // namespace
