// Front end: A* against a brute-force Dijkstra, shortening, time allocation.
#include <gtest/gtest.h>

#include <queue>
#include <random>

#include "earol/core/error.hpp"
#include "earol/traj/front_end.hpp"
#include "earol/traj/primitive_field.hpp"

namespace earol::traj {
namespace {

// A small explicit grid (true = free).
class TestGrid : public OccupancyView {
 public:
  TestGrid(Eigen::Vector3i dim, double res) : dim_(dim), res_(res), free_(dim.prod(), 1) {}
  Eigen::Vector3i dimensions() const override { return dim_; }
  double resolution_m() const override { return res_; }
  Eigen::Vector3d origin_world() const override { return Eigen::Vector3d::Zero(); }
  bool is_free(const Eigen::Vector3i& c) const override {
    return in_bounds(c) && free_[idx(c)] != 0;
  }
  double traversal_cost(const Eigen::Vector3i& c) const override {
    return cost_.empty() ? 1.0 : cost_[idx(c)];
  }
  void set(const Eigen::Vector3i& c, bool f) { free_[idx(c)] = f ? 1 : 0; }
  void set_cost(const Eigen::Vector3i& c, double k) {
    if (cost_.empty()) cost_.assign(free_.size(), 1.0);
    cost_[idx(c)] = k;
  }
  int idx(const Eigen::Vector3i& c) const { return c.x() + dim_.x() * (c.y() + dim_.y() * c.z()); }

 private:
  Eigen::Vector3i dim_;
  double res_;
  std::vector<char> free_;
  std::vector<double> cost_;  // empty: every step costs its length
};

// Plain Dijkstra over all cells with the same 26-neighbourhood and step costs (length ×
// traversal cost of the entered cell).
double dijkstra_cost(const TestGrid& g, const Eigen::Vector3i& s, const Eigen::Vector3i& t) {
  const Eigen::Vector3i dim = g.dimensions();
  std::vector<double> dist(dim.prod(), std::numeric_limits<double>::infinity());
  using E = std::pair<double, int>;
  std::priority_queue<E, std::vector<E>, std::greater<E>> q;
  dist[g.idx(s)] = 0;
  q.emplace(0.0, g.idx(s));
  while (!q.empty()) {
    auto [d, i] = q.top();
    q.pop();
    if (d > dist[i]) continue;
    const Eigen::Vector3i c(i % dim.x(), (i / dim.x()) % dim.y(), i / (dim.x() * dim.y()));
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
          if ((dx | dy | dz) == 0 || !g.is_free(n)) continue;
          const double nd = d + std::sqrt(double(dx * dx + dy * dy + dz * dz)) * g.traversal_cost(n);
          if (nd < dist[g.idx(n)]) {
            dist[g.idx(n)] = nd;
            q.emplace(nd, g.idx(n));
          }
        }
  }
  return dist[g.idx(t)];
}

// A random 14 × 12 × 3 grid of 0.5 m cells, blocked with p_blocked; with p_dear > 0, cells
// cost 3 with that probability (else 1). Start (0, 0, 1) and goal (13, 11, 1) are free.
TestGrid random_grid(std::mt19937& rng, double p_blocked, double p_dear) {
  std::bernoulli_distribution blocked(p_blocked), dear(p_dear);
  TestGrid g(Eigen::Vector3i(14, 12, 3), 0.5);
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 12; ++y)
      for (int x = 0; x < 14; ++x) {
        g.set({x, y, z}, !blocked(rng));
        if (p_dear > 0.0) g.set_cost({x, y, z}, dear(rng) ? 3.0 : 1.0);
      }
  g.set({0, 0, 1}, true);
  g.set({13, 11, 1}, true);
  return g;
}

TEST(AStar, MatchesBruteForceDijkstraOnRandomGrids) {
  std::mt19937 rng(42);
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const TestGrid g = random_grid(rng, 0.3, 0.0);
    const Eigen::Vector3i s(0, 0, 1), t(13, 11, 1);
    const double ref = dijkstra_cost(g, s, t);
    const SearchResult r = astar_search(g, g.center_of(s), g.center_of(t), 1000000, 0);
    if (std::isinf(ref)) {
      EXPECT_EQ(r.status, SearchStatus::kNoPath);
      continue;
    }
    ASSERT_EQ(r.status, SearchStatus::kFound) << r.message;
    EXPECT_NEAR(r.length_m, 0.5 * ref, 1e-4);
    for (std::size_t i = 1; i < r.path.size(); ++i) {
      EXPECT_TRUE(g.is_free(g.cell_of(r.path[i])));
      EXPECT_LE((r.path[i] - r.path[i - 1]).norm(), 0.5 * std::sqrt(3.0) + 1e-9);
    }
    ++compared;
  }
  EXPECT_GT(compared, 5);
}

// Weighted path cost of a returned path (cell centres): Σ step length × cost of entered cell.
double weighted_cost(const TestGrid& g, const std::vector<Eigen::Vector3d>& path) {
  double c = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    c += (path[i] - path[i - 1]).norm() / g.resolution_m() * g.traversal_cost(g.cell_of(path[i]));
  }
  return c;
}

TEST(AStar, TraversalCostsMatchBruteForceDijkstra) {
  std::mt19937 rng(7);
  int compared = 0, detours = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const TestGrid g = random_grid(rng, 0.2, 0.4);
    const Eigen::Vector3i s(0, 0, 1), t(13, 11, 1);
    const double ref = dijkstra_cost(g, s, t);
    const SearchResult r = astar_search(g, g.center_of(s), g.center_of(t), 1000000, 0);
    if (std::isinf(ref)) {
      EXPECT_EQ(r.status, SearchStatus::kNoPath);
      continue;
    }
    ASSERT_EQ(r.status, SearchStatus::kFound) << r.message;
    EXPECT_NEAR(weighted_cost(g, r.path), ref, 1e-3);
    // length_m stays the geometric length of the path.
    double len = 0.0;
    for (std::size_t i = 1; i < r.path.size(); ++i) len += (r.path[i] - r.path[i - 1]).norm();
    EXPECT_NEAR(r.length_m, len, 1e-9);
    if (r.length_m > 0.5 * 13.0 * std::sqrt(2.0) + 1.0) ++detours;
    ++compared;
  }
  EXPECT_GT(compared, 5);
  EXPECT_GT(detours, 0);  // the costs did change some routes
}

TEST(AStar, DearCellsAreAvoidedOnlyWhenTheDetourIsCheaper) {
  // A 1-cell-thick band of dear cells across the direct line; a gap in it at the far end.
  TestGrid g(Eigen::Vector3i(11, 11, 1), 1.0);
  for (int y = 0; y < 10; ++y) g.set_cost({5, y, 0}, 3.0);
  const Eigen::Vector3d s(0.5, 0.5, 0.5), t(10.5, 0.5, 0.5);
  SearchResult r = astar_search(g, s, t, 100000, 0);
  ASSERT_EQ(r.status, SearchStatus::kFound);
  EXPECT_NEAR(r.length_m, 10.0, 1e-6);  // crossing one dear cell (+2) beats a 20-cell detour
  for (int y = 0; y < 10; ++y) g.set_cost({5, y, 0}, 40.0);
  r = astar_search(g, s, t, 100000, 0);
  ASSERT_EQ(r.status, SearchStatus::kFound);
  for (const Eigen::Vector3d& p : r.path) EXPECT_NE(g.cell_of(p), Eigen::Vector3i(5, 0, 0));
  EXPECT_GT(r.length_m, 15.0);  // through the gap at y = 10
}

TEST(AStar, ReportsBlockedGoalAndNoPath) {
  TestGrid g(Eigen::Vector3i(10, 10, 1), 1.0);
  for (int y = 0; y < 10; ++y) g.set({5, y, 0}, false);  // a full wall
  SearchResult r = astar_search(g, {0.5, 0.5, 0.5}, {9.5, 9.5, 0.5}, 100000, 0);
  EXPECT_EQ(r.status, SearchStatus::kNoPath);
  EXPECT_FALSE(r.message.empty());
  r = astar_search(g, {0.5, 0.5, 0.5}, {5.5, 5.5, 0.5}, 100000, 0);
  EXPECT_EQ(r.status, SearchStatus::kGoalBlocked);
  r = astar_search(g, {0.5, 0.5, 0.5}, {std::nan(""), 0.0, 0.0}, 100000, 0);
  EXPECT_EQ(r.status, SearchStatus::kNoPath);
}

TEST(FrontEnd, ShortenedForestPathIsCollisionFreeAndShorter) {
  PrimitiveField::ForestSpec spec;
  spec.count = 25;
  spec.centers_min = {1.0, -4.0};
  spec.centers_max = {15.0, 4.0};
  spec.radius_min_m = 0.3;
  spec.radius_max_m = 0.6;
  spec.keep_free = {{0, 0, 1}, {16, 0, 1}};
  const PrimitiveField field = PrimitiveField::random_forest(7, spec);
  const DistanceFieldOccupancy grid(field, {-1, -5, 0.5}, {17, 5, 1.5}, 0.1, 0.3);
  const SearchResult r = astar_search(grid, {0, 0, 1}, {16, 0, 1}, 1000000);
  ASSERT_EQ(r.status, SearchStatus::kFound) << r.message;
  const auto short_path = shorten_path(grid, r.path);
  EXPECT_LT(short_path.size(), r.path.size());
  double len = 0.0;
  for (std::size_t i = 1; i < short_path.size(); ++i) {
    len += (short_path[i] - short_path[i - 1]).norm();
    // Every shortened segment keeps the inflation distance from the true obstacles
    // (up to half a cell of discretisation).
    for (double u = 0.0; u <= 1.0; u += 0.01) {
      const Eigen::Vector3d p = short_path[i - 1] + u * (short_path[i] - short_path[i - 1]);
      EXPECT_GT(field.distance(p), 0.3 - 0.1);
    }
  }
  EXPECT_LE(len, r.length_m + 1e-9);
  EXPECT_GE(len, 16.0 - 1e-9);
}

TEST(FrontEnd, TrapezoidTimeAndInitialGuess) {
  // 10 m at v = 2, a = 1: ramps take 2 s each over 4 m; 6 m cruise at 2 m/s = 3 s → 7 s.
  EXPECT_NEAR(trapezoid_time(10.0, 2.0, 1.0), 7.0, 1e-12);
  // Triangle: 1 m at a = 1 → 2 sqrt(1) = 2 s.
  EXPECT_NEAR(trapezoid_time(1.0, 2.0, 1.0), 2.0, 1e-12);
  const std::vector<Eigen::Vector3d> path{{0, 0, 0}, {6, 0, 0}, {6, 4, 0}};
  const InitialGuess g = make_initial_guess(path, 0, 1.5, 2.0, 1.0);
  // Vertices are kept: 6 m → 4 pieces, 4 m → 3 pieces.
  ASSERT_EQ(g.durations_s.size(), 7);
  EXPECT_NEAR((g.inner_waypoints.col(3) - Eigen::Vector3d(6, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(g.durations_s.sum(), trapezoid_time(10.0, 2.0, 1.0), 1e-9);
  const InitialGuess g9 = make_initial_guess(path, 9, 1.5, 2.0, 1.0);
  EXPECT_EQ(g9.durations_s.size(), 9);
  EXPECT_EQ(g9.inner_waypoints.cols(), 8);
  EXPECT_THROW(make_initial_guess({{0, 0, 0}}, 0, 1.5, 2.0, 1.0), Error);
}

}  // namespace
}  // namespace earol::traj
