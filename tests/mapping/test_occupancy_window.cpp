// OccupancyGrid window helpers: recentering with a tolerance, the storage-order occupancy
// mask that incremental consumers mirror, and the changed-cell box of insert_scan().
#include <gtest/gtest.h>

#include <random>

#include "earol/core/error.hpp"
#include "earol/mapping/occupancy_grid.hpp"

namespace em = earol::mapping;
using Eigen::Vector3d;
using Eigen::Vector3i;

namespace {
em::OccupancyGridConfig config() {
  em::OccupancyGridConfig c;
  c.resolution_m = 0.1;
  c.size_cells = Vector3i(30, 24, 12);
  return c;
}
}  // namespace

TEST(OccupancyGridWindow, RecenterWithToleranceMovesOnlyWhenFarFromTheCentre) {
  em::OccupancyGrid grid(config());
  grid.recenter(Vector3d(0.05, 0.05, 0.05));
  const Vector3i centre_cell = grid.window_min_index() + grid.size_cells() / 2;
  const Vector3i tol(3, 3, 2);
  // Within the tolerance on every axis: nothing moves.
  EXPECT_FALSE(grid.recenter(grid.cell_center(centre_cell + Vector3i(3, -3, 2)), tol));
  EXPECT_EQ(grid.window_min_index() + grid.size_cells() / 2, centre_cell);
  // One axis beyond it: the window re-centres exactly on the new cell, as recenter() does.
  const Vector3d p = grid.cell_center(centre_cell + Vector3i(4, 1, 0));
  EXPECT_TRUE(grid.recenter(p, tol));
  EXPECT_EQ(grid.window_min_index() + grid.size_cells() / 2, grid.global_index(p));
  em::OccupancyGrid plain(config());
  plain.recenter(p);
  EXPECT_EQ(plain.window_min_index(), grid.window_min_index());
  // Zero tolerance behaves like recenter().
  EXPECT_TRUE(
      grid.recenter(grid.cell_center(grid.global_index(p) + Vector3i(0, 0, 1)), Vector3i::Zero()));
  EXPECT_THROW(grid.recenter(p, Vector3i(-1, 0, 0)), earol::Error);
}

TEST(OccupancyGridWindow, StorageMaskAndChangedBoxMatchTheCellStates) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  em::OccupancyGrid grid(config());
  grid.recenter(Vector3d(0.3, -0.2, 0.1));
  grid.recenter(Vector3d(0.75, 0.2, 0.0));  // a non-zero ring offset
  ASSERT_FALSE(grid.ring_offset().isZero());
  const Vector3i& n = grid.size_cells();
  auto states = [&] {
    std::vector<em::CellState> s;
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) s.push_back(grid.state_local(i, j, k));
    return s;
  };
  std::vector<std::uint8_t> mask, mask_unknown;
  grid.occupancy_mask_storage(false, mask);
  grid.occupancy_mask_storage(true, mask_unknown);
  for (int scan = 0; scan < 4; ++scan) {
    const std::vector<em::CellState> before = states();
    const Vector3d origin = grid.window_center_world();
    std::vector<Vector3d> pts;
    for (int i = 0; i < 400; ++i)
      pts.push_back(origin + Vector3d(1.4 * u(rng), 1.1 * u(rng), 0.5 * u(rng)));
    const em::InsertResult r = grid.insert_scan(origin, pts);
    ASSERT_TRUE(r.ok()) << r.message;
    const std::vector<em::CellState> after = states();
    // Flipped cells (occupied ↔ not): count and bounding box.
    int flipped = 0, outside_box = 0;
    std::size_t idx = 0;
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i, ++idx) {
          const bool was = before[idx] == em::CellState::kOccupied,
                     is = after[idx] == em::CellState::kOccupied;
          if (was == is) continue;
          ++flipped;
          const Vector3i g = grid.window_min_index() + Vector3i(i, j, k);
          outside_box += (g.array() < r.changed_min_index.array()).any() ||
                         (g.array() > r.changed_max_index.array()).any();
        }
    EXPECT_EQ(r.cells_changed_state, flipped);
    EXPECT_EQ(outside_box, 0);
    EXPECT_GT(flipped, 0);
    // The refreshed masks report exactly the slots whose mask value changed, and then equal
    // the cell states slot for slot.
    std::vector<std::uint32_t> changed, changed_unknown;
    grid.refresh_occupancy_mask_storage(false, mask, changed);
    grid.refresh_occupancy_mask_storage(true, mask_unknown, changed_unknown);
    EXPECT_EQ(static_cast<int>(changed.size()), flipped);
    EXPECT_GE(changed_unknown.size(), 1u);
    int wrong = 0;
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          const std::size_t s = grid.storage_index(i, j, k);
          EXPECT_EQ(grid.local_of_storage(s), Vector3i(i, j, k));
          const em::CellState st = grid.state_local(i, j, k);
          wrong += mask[s] != (st == em::CellState::kOccupied);
          wrong += mask_unknown[s] != (st != em::CellState::kFree);
        }
    EXPECT_EQ(wrong, 0);
  }
  std::vector<std::uint8_t> small(3);
  std::vector<std::uint32_t> changed;
  EXPECT_THROW(grid.refresh_occupancy_mask_storage(false, small, changed), earol::Error);
}
