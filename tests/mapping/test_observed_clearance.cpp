// ObservedClearance: the ESDF where the local map observed, brute force over the global grid
// beyond it, 0 wherever nothing was observed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "earol/core/error.hpp"
#include "earol/mapping/observed_clearance.hpp"

namespace em = earol::mapping;
using Eigen::Vector3d;
using Eigen::Vector3i;

namespace {

/// Brute force over every occupied global cell: distance to its near face, capped at reach.
double brute_global(const em::OccupancyGrid& g, const Vector3d& p, double reach) {
  double best = reach;
  for (const Vector3d& c : g.occupied_cells_world()) {
    const double d = (c - p).norm();
    if (d - 0.5 * g.resolution() <= reach) best = std::min(best, std::max(0.0, d - 0.5 * g.resolution()));
  }
  return best;
}

TEST(ObservedClearance, LocalEsdfGlobalBruteForceAndIgnorance) {
  em::OccupancyGridConfig lc;
  lc.resolution_m = 0.1;
  lc.size_cells = Vector3i(20, 20, 10);  // 2 × 2 × 1 m at the origin
  em::OccupancyGrid local(lc);
  local.place_window(Vector3d::Zero());
  em::OccupancyGridConfig gc;
  gc.resolution_m = 0.2;
  gc.size_cells = Vector3i(40, 20, 10);  // 8 × 4 × 2 m
  em::OccupancyGrid global(gc);
  global.place_window(Vector3d(-1, -1, -0.5));
  // Observed free everywhere, then a wall in both grids at x ∈ [1.5, 1.6] and a post far out.
  local.set_box(local.window_min_world(), local.window_max_world(), em::CellState::kFree);
  global.set_box(global.window_min_world(), global.window_max_world(), em::CellState::kFree);
  local.set_box(Vector3d(1.5, 0, 0), Vector3d(1.6, 2, 1), em::CellState::kOccupied);
  global.set_box(Vector3d(1.5, -1, -0.5), Vector3d(1.6, 3, 1.5), em::CellState::kOccupied);
  global.set_box(Vector3d(5.0, 1.0, 0.0), Vector3d(5.2, 1.2, 1.0), em::CellState::kOccupied);
  // A corner of the global grid nobody looked at.
  global.set_box(Vector3d(6.4, 2.4, -0.5), Vector3d(7.0, 3.0, 1.5), em::CellState::kUnknown);
  em::EsdfConfig ec;
  ec.max_distance_m = 2.0;
  em::Esdf esdf(ec);
  esdf.update(local);
  const double reach = 0.3;
  const em::ObservedClearance field(esdf, local, global, reach);

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-0.9, 6.9), uy(-0.9, 2.9), uz(-0.4, 1.4);
  int local_checked = 0, global_checked = 0;
  for (int i = 0; i < 400; ++i) {
    const Vector3d p(ux(rng), uy(rng), uz(rng));
    ASSERT_TRUE(field.contains(p));
    Eigen::Vector3d grad = Vector3d::Ones();
    const double d = field.distance(p, &grad);
    EXPECT_EQ(grad, Vector3d::Zero());
    if (esdf.contains(p) && local.contains(p)) {
      EXPECT_DOUBLE_EQ(d, esdf.distance(p));
      ++local_checked;
    } else if (global.state(p) == em::CellState::kUnknown) {
      EXPECT_EQ(d, 0.0);
    } else {
      EXPECT_NEAR(d, brute_global(global, p, reach), 1e-12) << p.transpose();
      ++global_checked;
    }
  }
  EXPECT_GT(local_checked, 20);
  EXPECT_GT(global_checked, 200);
  // Ignorance is not a hole: an unobserved local cell and the unobserved global corner give 0.
  local.set_cell(local.global_index(Vector3d(0.55, 0.55, 0.55)), em::CellState::kUnknown);
  esdf.update(local);
  EXPECT_EQ(field.distance(Vector3d(0.55, 0.55, 0.55)), 0.0);
  EXPECT_EQ(field.distance(Vector3d(6.7, 2.7, 0.5)), 0.0);
  // Far from anything in the global grid: the reach.
  EXPECT_DOUBLE_EQ(field.distance(Vector3d(3.5, 0.5, 0.5)), reach);
  EXPECT_FALSE(field.contains(Vector3d(20, 0, 0)));
  EXPECT_THROW(em::ObservedClearance(esdf, local, global, 0.0), earol::Error);
}

}  // namespace
