// Esdf incremental updates against a full recomputation (and brute force) on random sequences
// of occupancy changes: boxes appearing and disappearing, single cells forgotten, ray-cast
// scans, and window shifts along every axis in both directions, with both readings of unknown.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "earol/mapping/esdf.hpp"

namespace em = earol::mapping;
using Eigen::Vector3d;
using Eigen::Vector3i;

namespace {

/// Brute force: signed distance between cell centres, truncated (as the Esdf defines it).
double brute_phi(const em::OccupancyGrid& grid, const Vector3i& g, double dmax,
                 bool unknown_is_occupied) {
  auto occupied = [&](const Vector3i& h) {
    const em::CellState s = grid.state_at(h);
    return s == em::CellState::kOccupied || (unknown_is_occupied && s == em::CellState::kUnknown);
  };
  const bool occ = occupied(g);
  double best = std::numeric_limits<double>::infinity();
  const Vector3i& n = grid.size_cells();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Vector3i h = grid.window_min_index() + Vector3i(i, j, k);
        if (occupied(h) != occ)
          best = std::min(best, (h - g).cast<double>().norm() * grid.resolution());
      }
  return std::clamp(occ ? -best : best, -dmax, dmax);
}

struct Case {
  double max_distance_m;
  bool unknown_is_occupied;
  std::uint32_t seed;
};

class EsdfIncremental : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(EsdfIncremental, EqualsAFullRecomputationOnRandomSequences) {
  const Case tc = GetParam();
  std::mt19937 rng(tc.seed);
  em::OccupancyGridConfig gcfg;
  gcfg.resolution_m = 0.1;
  gcfg.size_cells = Vector3i(40, 34, 18);
  em::OccupancyGrid grid(gcfg);
  Vector3d centre(0.05, -0.02, 0.03);
  grid.recenter(centre);
  // A cluttered start: scattered occupied cells everywhere, so that cells leaving the window
  // often were some cell's nearest obstacle.
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  {
    const Vector3d lo = grid.window_min_world(), ext = grid.window_max_world() - lo;
    for (int i = 0; i < 500; ++i)
      grid.set_cell(
          grid.global_index(lo + Vector3d(u01(rng), u01(rng), u01(rng)).cwiseProduct(ext)),
          em::CellState::kOccupied);
  }
  em::EsdfConfig cfg;
  cfg.max_distance_m = tc.max_distance_m;
  cfg.unknown_is_occupied = tc.unknown_is_occupied;
  em::Esdf incremental(cfg);
  EXPECT_EQ(incremental.update(grid).status, em::EsdfUpdateResult::Status::kFull);

  std::uniform_int_distribution<int> shift_cells(-4, 4);
  int incremental_updates = 0, shifted_updates = 0, distance_changes = 0;
  const Vector3i& n = grid.size_cells();
  std::vector<double> before(static_cast<std::size_t>(n.prod()));
  for (int step = 0; step < 36; ++step) {
    const Vector3d lo = grid.window_min_world(), ext = grid.window_max_world() - lo;
    auto random_point = [&] {
      return Vector3d(lo + Vector3d(u01(rng), u01(rng), u01(rng)).cwiseProduct(ext));
    };
    const int kind = step % 6;
    if (kind == 0 || kind == 3) {
      // An obstacle appears.
      const Vector3d c = random_point();
      const Vector3d h = 0.05 * Vector3d::Ones() + 0.3 * Vector3d(u01(rng), u01(rng), u01(rng));
      grid.set_box(c - h, c + h, em::CellState::kOccupied);
      for (int i = 0; i < 40; ++i)
        grid.set_cell(grid.global_index(random_point()), em::CellState::kOccupied);
    } else if (kind == 1) {
      // Part of the map is seen free, a few cells are forgotten.
      const Vector3d c = random_point();
      grid.set_box(c, c + Vector3d(0.5, 0.4, 0.4), em::CellState::kFree);
      for (int i = 0; i < 10; ++i)
        grid.set_cell(grid.global_index(random_point()), em::CellState::kUnknown);
    } else if (kind == 2) {
      // A ray-cast scan from inside the window.
      const Vector3d origin =
          grid.window_center_world() + 0.2 * Vector3d(u01(rng), u01(rng), u01(rng));
      std::vector<Vector3d> pts;
      for (int i = 0; i < 300; ++i) pts.push_back(random_point());
      ASSERT_TRUE(grid.insert_scan(origin, pts).ok());
    } else {
      // The window follows the vehicle: a shift of up to 4 cells per axis, either way.
      const Vector3i s(shift_cells(rng), shift_cells(rng), step % 2 ? shift_cells(rng) : 0);
      centre += s.cast<double>() * gcfg.resolution_m;
      grid.recenter(centre);
    }
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i)
          before[static_cast<std::size_t>(i + n.x() * (j + n.y() * k))] =
              incremental.distance_at_index(grid.window_min_index() + Vector3i(i, j, k));
    const Vector3i old_min = incremental.window_min_index();
    const em::EsdfUpdateResult r = incremental.update(grid);
    incremental_updates += r.status == em::EsdfUpdateResult::Status::kIncremental;
    shifted_updates += r.cells_entered > 0;
    distance_changes += r.cells_distance_changed;

    em::Esdf full(cfg);
    full.rebuild(grid);
    int mismatches = 0, changed_outside_box = 0, changed = 0;
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          const Vector3i l(i, j, k);
          const Vector3i g = grid.window_min_index() + l;
          const double phi = incremental.distance_at_index(g);
          mismatches += phi != full.distance_at_index(g);
          // φ changed here (a cell that was not in the old window always counts as changed).
          const Vector3i old_l = g - old_min;
          const bool was_inside = (old_l.array() >= 0).all() && (old_l.array() < n.array()).all();
          const double old_phi = was_inside && grid.window_min_index() == old_min
                                     ? before[static_cast<std::size_t>(i + n.x() * (j + n.y() * k))]
                                     : std::numeric_limits<double>::quiet_NaN();
          if (grid.window_min_index() == old_min && phi != old_phi) {
            ++changed;
            if ((l.array() < r.region_min_local.array()).any() ||
                (l.array() > r.region_max_local.array()).any())
              ++changed_outside_box;
          }
        }
    EXPECT_EQ(mismatches, 0) << "step " << step;
    if (grid.window_min_index() == old_min) {
      // Without a shift the reported change count and box are exact.
      EXPECT_EQ(changed, r.cells_distance_changed) << "step " << step;
      EXPECT_EQ(changed_outside_box, 0) << "step " << step;
    }
  }
  EXPECT_GE(incremental_updates, 30);
  EXPECT_GE(shifted_updates, 4);
  EXPECT_GT(distance_changes, 0);

  // The end state also matches brute force on a sample of cells.
  std::uniform_int_distribution<int> ui(0, n.x() - 1), uj(0, n.y() - 1), uk(0, n.z() - 1);
  for (int t = 0; t < 60; ++t) {
    const Vector3i g = grid.window_min_index() + Vector3i(ui(rng), uj(rng), uk(rng));
    EXPECT_NEAR(incremental.distance_at_index(g),
                brute_phi(grid, g, cfg.max_distance_m, cfg.unknown_is_occupied), 1e-6)
        << g.transpose();
  }
}

// Truncation reach (max_distance / resolution) of 5, 15 and 30 cells in a 40-cell window:
// partial line ranges that stay apart, that nearly meet, and that cover whole lines.
INSTANTIATE_TEST_SUITE_P(Reaches, EsdfIncremental,
                         ::testing::Values(Case{0.5, false, 1}, Case{1.5, false, 2},
                                           Case{3.0, false, 3}, Case{0.8, true, 4}));

TEST(EsdfIncrementalStatus, JumpsAndGeometryChangesRebuild) {
  em::OccupancyGridConfig gcfg;
  gcfg.size_cells = Vector3i(20, 20, 10);
  em::OccupancyGrid grid(gcfg);
  grid.recenter(Vector3d::Zero());
  grid.set_box(Vector3d(0.2, 0.2, 0.0), Vector3d(0.4, 0.4, 0.3), em::CellState::kOccupied);
  em::Esdf esdf;
  EXPECT_EQ(esdf.update(grid).status, em::EsdfUpdateResult::Status::kFull);
  EXPECT_EQ(esdf.update(grid).status, em::EsdfUpdateResult::Status::kUnchanged);
  // A small move is incremental, a jump beyond the window size is not.
  grid.recenter(Vector3d(0.35, 0.0, 0.0));
  const em::EsdfUpdateResult small = esdf.update(grid);
  EXPECT_EQ(small.status, em::EsdfUpdateResult::Status::kIncremental);
  EXPECT_EQ(small.cells_entered, 3 * 20 * 10);
  grid.recenter(Vector3d(30.0, 0.0, 0.0));
  EXPECT_EQ(esdf.update(grid).status, em::EsdfUpdateResult::Status::kFull);
  // place_window resets the ring buffer: rebuilt, not mistaken for a shift.
  grid.place_window(Vector3d(28.0, -1.0, -0.5));
  grid.set_cell(grid.global_index(Vector3d(29.5, 0.0, 0.0)), em::CellState::kOccupied);
  EXPECT_EQ(esdf.update(grid).status, em::EsdfUpdateResult::Status::kFull);
  EXPECT_NEAR(esdf.distance_at_index(grid.global_index(Vector3d(29.8, 0.0, 0.0))), 0.3, 1e-6);
  // A grid of another size.
  em::OccupancyGridConfig other = gcfg;
  other.size_cells = Vector3i(12, 12, 6);
  em::OccupancyGrid small_grid(other);
  EXPECT_EQ(esdf.update(small_grid).status, em::EsdfUpdateResult::Status::kFull);
  EXPECT_EQ(esdf.size_cells(), other.size_cells);
}

namespace {

/// A 40 × 10 × 10 window whose x slab [x_from, x_to) (local cells) is set to `inside` and the
/// rest to `outside` (kUnknown leaves it untouched), then moved by +3 cells along x.
struct ShiftScene {
  em::OccupancyGrid grid;
  explicit ShiftScene(em::CellState inside, int x_from, int x_to, em::CellState outside)
      : grid([] {
          em::OccupancyGridConfig c;
          c.size_cells = Vector3i(40, 10, 10);
          return c;
        }()) {
    grid.recenter(Vector3d(0.05, 0.05, 0.05));
    const Vector3i& n = grid.size_cells();
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          const em::CellState s = i >= x_from && i < x_to ? inside : outside;
          if (s != em::CellState::kUnknown)
            grid.set_cell(grid.window_min_index() + Vector3i(i, j, k), s);
        }
  }
  void shift() { grid.recenter(grid.window_center_world() + Vector3d(0.35, 0.0, 0.0)); }  // 3 cells
};

int mismatches(const em::Esdf& a, const em::EsdfConfig& cfg, const em::OccupancyGrid& grid) {
  em::Esdf full(cfg);
  full.rebuild(grid);
  int count = 0;
  const Vector3i& n = grid.size_cells();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Vector3i g = grid.window_min_index() + Vector3i(i, j, k);
        count += a.distance_at_index(g) != full.distance_at_index(g);
      }
  return count;
}

}  // namespace

// The lines along a shifted axis whose occupancy did not change are recomputed only near
// their ends: these scenes put the only change of φ right there.
TEST(EsdfIncrementalStatus, EnteringObstaclesReachIntoTheWindow) {
  // Unknown counts as occupied: the 3 entering (unknown) layers are obstacles next to free space.
  ShiftScene scene(em::CellState::kFree, 3, 40, em::CellState::kUnknown);
  em::EsdfConfig cfg;
  cfg.max_distance_m = 1.0;
  cfg.unknown_is_occupied = true;
  em::Esdf esdf(cfg);
  esdf.update(scene.grid);
  const Vector3i probe =
      scene.grid.window_min_index() + Vector3i(33, 5, 5);  // 3 cells before the entering slab
  EXPECT_NEAR(esdf.distance_at_index(probe), 1.0,
              1e-6);  // 31 cells from the unknown slab: truncated
  scene.shift();
  const em::EsdfUpdateResult r = esdf.update(scene.grid);
  EXPECT_EQ(r.status, em::EsdfUpdateResult::Status::kIncremental);
  EXPECT_EQ(mismatches(esdf, cfg, scene.grid), 0);
  // After the move the probe (same global cell) has local x = 30 and the entering unknown
  // slab starts at 37: φ = 0.7 m.
  EXPECT_NEAR(esdf.distance_at_index(probe), 0.7, 1e-6);
}

TEST(EsdfIncrementalStatus, LeavingFreeSpaceDeepensAnObstacle) {
  // An obstacle filling local x ≥ 3 with free space before it; after the move its inside
  // (negative distances) no longer sees the free cells that left the window, and the cells
  // entering at the far end are unknown, i.e. not occupied.
  ShiftScene scene(em::CellState::kOccupied, 3, 40, em::CellState::kFree);
  em::EsdfConfig cfg;
  cfg.max_distance_m = 1.0;
  em::Esdf esdf(cfg);
  esdf.update(scene.grid);
  const Vector3i probe = scene.grid.window_min_index() + Vector3i(3, 5, 5);
  EXPECT_NEAR(esdf.distance_at_index(probe), -0.1, 1e-6);
  scene.shift();
  const em::EsdfUpdateResult r = esdf.update(scene.grid);
  EXPECT_EQ(r.status, em::EsdfUpdateResult::Status::kIncremental);
  EXPECT_EQ(mismatches(esdf, cfg, scene.grid), 0);
  // Now at local x = 0 of the block [0, 37): truncated; 8 cells further in, 9 cells before
  // the change, now truncated as well (the reach of the truncation is 10 cells).
  EXPECT_NEAR(esdf.distance_at_index(probe), -1.0, 1e-6);
  EXPECT_NEAR(esdf.distance_at_index(probe + Vector3i(8, 0, 0)), -1.0, 1e-6);
}
