// OccupancyGrid: ray casting against a brute-force segment/box reference, clamping, moving
// objects, rolling window, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "earol/core/error.hpp"
#include "earol/mapping/occupancy_grid.hpp"

namespace em = earol::mapping;
using Eigen::Vector3d;
using Eigen::Vector3i;

namespace {

/// Whether the segment a→b meets the closed box [lo, hi] (slab test).
bool segment_hits_box(const Vector3d& a, const Vector3d& b, const Vector3d& lo, const Vector3d& hi) {
  double t0 = 0.0, t1 = 1.0;
  const Vector3d d = b - a;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

using Key = std::tuple<int, int, int>;
Key key(const Vector3i& v) { return {v.x(), v.y(), v.z()}; }

em::OccupancyGridConfig small_config() {
  em::OccupancyGridConfig c;
  c.resolution_m = 0.1;
  c.size_cells = Vector3i(32, 28, 16);
  c.max_range_m = 2.5;
  c.min_range_m = 0.05;
  return c;
}

}  // namespace

TEST(OccupancyGrid, SingleScanMatchesBruteForceOnRandomScenes) {
  std::mt19937 rng(7);
  for (int scene = 0; scene < 6; ++scene) {
    const em::OccupancyGridConfig cfg = small_config();
    em::OccupancyGrid grid(cfg);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Vector3d centre(u(rng) * 3.0, u(rng) * 3.0, u(rng));
    grid.recenter(centre);
    const Vector3d wmin = grid.window_min_world(), wmax = grid.window_max_world();
    const Vector3d ext = wmax - wmin;
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const Vector3d origin = wmin + (0.25 * Vector3d::Ones() + 0.5 * Vector3d(u01(rng), u01(rng), u01(rng))).cwiseProduct(ext);
    // Endpoints: inside the window, outside it, and beyond the maximum range.
    std::vector<Vector3d> points;
    for (int i = 0; i < 150; ++i)
      points.push_back(wmin - 0.3 * ext + 1.6 * Vector3d(u01(rng), u01(rng), u01(rng)).cwiseProduct(ext));
    const em::InsertResult r = grid.insert_scan(origin, points);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r.points_inserted, 150 - r.points_too_close);
    EXPECT_GT(r.points_truncated, 0);
    EXPECT_GT(r.points_clipped, 0);

    // Reference: hits = cells of in-range endpoints; misses = cells any (range-truncated)
    // segment meets, minus hits.
    std::set<Key> hits, misses;
    const Vector3i n = cfg.size_cells;
    for (const Vector3d& p : points) {
      const Vector3d d = p - origin;
      if (d.norm() < cfg.min_range_m) continue;
      if (d.norm() <= cfg.max_range_m) {
        const Vector3i g = grid.global_index(p);
        if (grid.contains_index(g)) hits.insert(key(g));
      }
    }
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          const Vector3i g = grid.window_min_index() + Vector3i(i, j, k);
          if (hits.count(key(g))) continue;
          const Vector3d lo = g.cast<double>() * cfg.resolution_m;
          const Vector3d hi = lo + Vector3d::Constant(cfg.resolution_m);
          for (const Vector3d& p : points) {
            Vector3d d = p - origin;
            if (d.norm() < cfg.min_range_m) continue;
            if (d.norm() > cfg.max_range_m) d *= cfg.max_range_m / d.norm();
            if (segment_hits_box(origin, origin + d, lo, hi)) {
              misses.insert(key(g));
              break;
            }
          }
        }
    int mismatches = 0;
    int occupied = 0, free_cells = 0;
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          const Vector3i g = grid.window_min_index() + Vector3i(i, j, k);
          const em::CellState expected = hits.count(key(g)) ? em::CellState::kOccupied
                                         : misses.count(key(g)) ? em::CellState::kFree
                                                                : em::CellState::kUnknown;
          const em::CellState got = grid.state_at(g);
          if (got != expected) ++mismatches;
          occupied += got == em::CellState::kOccupied;
          free_cells += got == em::CellState::kFree;
        }
    EXPECT_EQ(mismatches, 0) << "scene " << scene;
    EXPECT_EQ(occupied, static_cast<int>(hits.size()));
    EXPECT_EQ(free_cells, static_cast<int>(misses.size()));
    EXPECT_EQ(r.cells_hit, static_cast<int>(hits.size()));
    EXPECT_EQ(r.cells_missed, static_cast<int>(misses.size()));
  }
}

TEST(OccupancyGrid, TraverseCellsMatchesSegmentBoxReference) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    const double res = 0.25;
    const auto cells = em::traverse_cells(a, b, res);
    // Consecutive cells are face neighbours, the path starts and ends in the right cells.
    for (std::size_t i = 1; i < cells.size(); ++i) EXPECT_EQ((cells[i] - cells[i - 1]).cwiseAbs().sum(), 1);
    const Vector3i ca = (a / res).array().floor().cast<int>(), cb = (b / res).array().floor().cast<int>();
    EXPECT_EQ(cells.front(), ca);
    EXPECT_EQ(cells.back(), cb);
    // Every cell in the path is met by the segment and the count equals the reference's.
    std::set<Key> path;
    for (const Vector3i& c : cells) {
      path.insert(key(c));
      EXPECT_TRUE(segment_hits_box(a, b, c.cast<double>() * res, (c.cast<double>() + Vector3d::Ones()) * res));
    }
    int reference = 0;
    const Vector3i lo = ca.cwiseMin(cb), hi = ca.cwiseMax(cb);
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Vector3d blo = Vector3d(x, y, z) * res;
          reference += segment_hits_box(a, b, blo, blo + Vector3d::Constant(res));
        }
    EXPECT_EQ(static_cast<int>(path.size()), reference);
  }
}

TEST(OccupancyGrid, ClampingAndMovingObjectIsCleared) {
  em::OccupancyGridConfig cfg = small_config();
  em::OccupancyGrid grid(cfg);
  grid.recenter(Vector3d::Zero());
  const Vector3d origin(-1.0, 0.02, 0.03);
  const Vector3d object(0.5, 0.02, 0.03);
  for (int s = 0; s < 30; ++s) grid.insert_scan(origin, {object});
  EXPECT_EQ(grid.state(object), em::CellState::kOccupied);
  EXPECT_NEAR(grid.probability(object), cfg.prob_clamp_max, 1e-6);
  EXPECT_NEAR(grid.probability(Vector3d(0.0, 0.02, 0.03)), cfg.prob_clamp_min, 1e-6);
  // The object leaves: rays now end behind it. Clamping bounds the number of scans needed:
  // ceil(l_max / −l_miss) + 1.
  const Vector3d behind(1.2, 0.02, 0.03);
  const int needed = static_cast<int>(std::ceil(grid.log_odds_max() / -grid.log_odds_miss())) + 1;
  int scans = 0;
  while (grid.state(object) == em::CellState::kOccupied && scans < 100) {
    grid.insert_scan(origin, {behind});
    ++scans;
  }
  EXPECT_EQ(grid.state(object), em::CellState::kFree);
  EXPECT_LE(scans, needed);
  EXPECT_GE(scans, needed - 2);
}

TEST(OccupancyGrid, HitWinsOverMissInTheSameScan) {
  em::OccupancyGrid grid(small_config());
  grid.recenter(Vector3d::Zero());
  const Vector3d origin(-1.0, 0.05, 0.05);
  // The second ray passes through the first ray's end cell.
  const em::InsertResult r = grid.insert_scan(origin, {Vector3d(0.05, 0.05, 0.05), Vector3d(0.8, 0.05, 0.05)});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(grid.state(Vector3d(0.05, 0.05, 0.05)), em::CellState::kOccupied);
  EXPECT_NEAR(grid.probability(Vector3d(0.05, 0.05, 0.05)), grid.config().prob_hit, 1e-6);
}

TEST(OccupancyGrid, RollingWindowKeepsAndForgetsLikeAReferenceMap) {
  em::OccupancyGridConfig cfg = small_config();
  em::OccupancyGrid grid(cfg);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> shift(-9, 9);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::map<Key, em::CellState> reference;  // global index → state, for cells in the window
  Vector3d centre = Vector3d::Zero();
  grid.recenter(centre);
  for (int step = 0; step < 40; ++step) {
    // Set a few random cells inside the current window.
    for (int c = 0; c < 30; ++c) {
      const Vector3i l((int)(u01(rng) * cfg.size_cells.x()), (int)(u01(rng) * cfg.size_cells.y()),
                       (int)(u01(rng) * cfg.size_cells.z()));
      const Vector3i g = grid.window_min_index() + l;
      const em::CellState s = u01(rng) < 0.5 ? em::CellState::kOccupied : em::CellState::kFree;
      ASSERT_TRUE(grid.set_cell(g, s));
      reference[key(g)] = s;
    }
    centre += Vector3d(shift(rng), shift(rng), shift(rng) / 3) * cfg.resolution_m;
    if (step == 20) centre += Vector3d(10.0, 0.0, 0.0);  // jump farther than the window
    grid.recenter(centre);
    for (auto it = reference.begin(); it != reference.end();) {
      const Vector3i g(std::get<0>(it->first), std::get<1>(it->first), std::get<2>(it->first));
      it = grid.contains_index(g) ? std::next(it) : reference.erase(it);
    }
    // Every cell of the window agrees with the reference.
    int mismatches = 0;
    const Vector3i& n = cfg.size_cells;
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          const Vector3i g = grid.window_min_index() + Vector3i(i, j, k);
          const auto it = reference.find(key(g));
          const em::CellState expected = it == reference.end() ? em::CellState::kUnknown : it->second;
          mismatches += grid.state_at(g) != expected;
        }
    ASSERT_EQ(mismatches, 0) << "step " << step;
    EXPECT_TRUE(grid.contains(centre));
  }
}

TEST(OccupancyGrid, RollingWindowRayCastingMatchesAFixedGrid) {
  // Scans confined to the region every window covers: the ring buffer must give exactly the
  // cells of a fixed grid, whatever the wrap-around offsets are.
  em::OccupancyGridConfig cfg = small_config();
  em::OccupancyGrid rolling(cfg);
  em::OccupancyGridConfig big_cfg = cfg;
  big_cfg.size_cells = Vector3i(100, 100, 40);
  em::OccupancyGrid fixed(big_cfg);
  fixed.place_window(Vector3d(-5.0, -5.0, -2.0));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> box(-0.6, 0.6), move(-0.35, 0.35);
  for (int s = 0; s < 25; ++s) {
    const Vector3d pos(move(rng), move(rng), 0.0);
    rolling.recenter(pos);
    std::vector<Vector3d> pts;
    for (int i = 0; i < 300; ++i) pts.push_back(Vector3d(box(rng), box(rng), 0.5 * box(rng)));
    const Vector3d origin = 0.5 * pos;
    ASSERT_TRUE(rolling.insert_scan(origin, pts).ok());
    ASSERT_TRUE(fixed.insert_scan(origin, pts).ok());
  }
  int compared = 0, mismatches = 0;
  const Vector3i& n = cfg.size_cells;
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Vector3i g = rolling.window_min_index() + Vector3i(i, j, k);
        if (rolling.state_at(g) == em::CellState::kUnknown && fixed.state_at(g) == em::CellState::kUnknown) continue;
        ++compared;
        mismatches += rolling.state_at(g) != fixed.state_at(g);
        mismatches += std::abs(rolling.probability_at(g) - fixed.probability_at(g)) > 1e-6;
      }
  EXPECT_GT(compared, 500);
  EXPECT_EQ(mismatches, 0);
}

TEST(OccupancyGrid, BadInputGivesAClearStatus) {
  em::OccupancyGrid grid(small_config());
  grid.recenter(Vector3d::Zero());
  const double nan = std::numeric_limits<double>::quiet_NaN();

  em::InsertResult r = grid.insert_scan(Vector3d::Zero(), {});
  EXPECT_EQ(r.status, em::InsertResult::Status::kEmptyScan);
  EXPECT_FALSE(r.message.empty());

  r = grid.insert_scan(Vector3d::Zero(), {Vector3d(nan, 0, 0), Vector3d(0.5, 0.1, 0.0), Vector3d(0, nan, 1)});
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.points_non_finite, 2);
  EXPECT_EQ(r.points_inserted, 1);

  r = grid.insert_scan(Vector3d::Zero(), {Vector3d(nan, nan, nan)});
  EXPECT_EQ(r.status, em::InsertResult::Status::kNoValidPoints);
  EXPECT_NE(r.message.find("non-finite"), std::string::npos);

  const std::uint64_t version = grid.version();
  r = grid.insert_scan(Vector3d(50.0, 0.0, 0.0), {Vector3d(50.5, 0.0, 0.0)});
  EXPECT_EQ(r.status, em::InsertResult::Status::kOriginOutsideWindow);
  EXPECT_NE(r.message.find("outside the window"), std::string::npos);
  EXPECT_EQ(grid.version(), version);

  r = grid.insert_scan(Vector3d(nan, 0.0, 0.0), {Vector3d(0.5, 0.0, 0.0)});
  EXPECT_EQ(r.status, em::InsertResult::Status::kInvalidOrigin);

  em::OccupancyGridConfig bad = small_config();
  bad.resolution_m = 0.0;
  EXPECT_THROW(em::OccupancyGrid{bad}, earol::Error);
  bad = small_config();
  bad.prob_hit = 0.4;
  EXPECT_THROW(bad.validate(), earol::Error);
  EXPECT_THROW(grid.recenter(Vector3d(nan, 0, 0)), earol::Error);
}
