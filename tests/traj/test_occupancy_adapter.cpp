// The OccupancyGrid adapter against a brute-force dilation, and A* on a mapping grid.
#include <gtest/gtest.h>

#include <random>

#include "earol/traj/front_end.hpp"
#include "earol/traj/occupancy_adapter.hpp"

namespace earol::traj {
namespace {

TEST(InflatedOccupancy, MatchesBruteForceDilation) {
  mapping::OccupancyGridConfig gc;
  gc.resolution_m = 0.1;
  gc.size_cells = Eigen::Vector3i(30, 20, 8);
  mapping::OccupancyGrid grid(gc);
  grid.place_window(Eigen::Vector3d(0, 0, 0));
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> ux(0, 29), uy(0, 19), uz(0, 7);
  std::vector<Eigen::Vector3i> occupied;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Vector3i local(ux(rng), uy(rng), uz(rng));
    ASSERT_TRUE(grid.set_cell(grid.window_min_index() + local, mapping::CellState::kOccupied));
    occupied.push_back(local);
  }
  const double inflation = 0.25;
  const InflatedOccupancy view(grid, inflation);
  ASSERT_EQ(view.dimensions(), gc.size_cells);
  int blocked = 0;
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 30; ++x) {
        const Eigen::Vector3i c(x, y, z);
        bool near = false;
        for (const auto& o : occupied) {
          if ((c - o).cast<double>().norm() * 0.1 <= inflation + 1e-9) near = true;
        }
        EXPECT_EQ(view.is_free(c), !near) << c.transpose();
        blocked += near ? 1 : 0;
      }
  EXPECT_GT(blocked, 12);
  EXPECT_FALSE(view.is_free(Eigen::Vector3i(-1, 0, 0)));
  // Cell centres in the view and in the grid agree.
  const Eigen::Vector3i c(3, 4, 5);
  EXPECT_LT((view.center_of(c) - grid.cell_center(grid.window_min_index() + c)).norm(), 1e-12);
}

TEST(InflatedOccupancy, DrivesTheSearchAroundAWall) {
  mapping::OccupancyGridConfig gc;
  gc.resolution_m = 0.1;
  gc.size_cells = Eigen::Vector3i(60, 40, 10);
  mapping::OccupancyGrid grid(gc);
  grid.place_window(Eigen::Vector3d(0, 0, 0));
  grid.set_box(Eigen::Vector3d(2.95, 0.0, 0.0), Eigen::Vector3d(3.05, 3.0, 1.0),
               mapping::CellState::kOccupied);
  const InflatedOccupancy view(grid, 0.3);
  const SearchResult r = astar_search(view, {1.0, 1.0, 0.5}, {5.0, 1.0, 0.5}, 1000000);
  ASSERT_EQ(r.status, SearchStatus::kFound) << r.message;
  // The wall spans y ∈ [0, 3]; the way round passes above y = 3.3.
  double max_y = 0.0;
  for (const auto& p : r.path) max_y = std::max(max_y, p.y());
  EXPECT_GT(max_y, 3.3);
}

}  // namespace
}  // namespace earol::traj
