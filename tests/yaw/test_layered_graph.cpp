// The layered-graph searches against brute-force enumeration of every yaw sequence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "earol/core/error.hpp"
#include "earol/yaw/layered_graph.hpp"

namespace {

using earol::yaw::LayeredYawGraph;
using earol::yaw::SearchResult;
using earol::yaw::SearchWorkspace;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Enumerate all N^L sequences, keep the cheapest feasible one.
double brute_force(const LayeredYawGraph& g, std::vector<int>* best_path = nullptr) {
  std::vector<int> path(static_cast<std::size_t>(g.layers), 0);
  double best = kInf;
  for (;;) {
    const double c = g.path_cost(path);
    if (c < best) {
      best = c;
      if (best_path) *best_path = path;
    }
    int k = 0;
    while (k < g.layers && ++path[static_cast<std::size_t>(k)] == g.yaws) {
      path[static_cast<std::size_t>(k)] = 0;
      ++k;
    }
    if (k == g.layers) break;
  }
  return best;
}

LayeredYawGraph random_graph(std::mt19937& rng, int layers, int yaws, double infeasible_fraction) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LayeredYawGraph g;
  g.resize(layers, yaws);
  g.anchor = std::uniform_int_distribution<int>(0, yaws - 1)(rng);
  g.max_step = std::uniform_int_distribution<int>(0, yaws / 2)(rng);
  for (double& c : g.node_cost) c = u(rng) < infeasible_fraction ? kInf : u(rng);
  const double gamma = u(rng);
  const double dyaw = 2.0 * 3.14159265358979 / yaws;
  for (int d = 0; d <= yaws / 2; ++d)
    g.step_cost[static_cast<std::size_t>(d)] = gamma * d * d * dyaw * dyaw;
  return g;
}

TEST(LayeredGraph, DijkstraAndDpEqualBruteForceOnRandomGraphs) {
  std::mt19937 rng(8);
  SearchWorkspace ws;
  SearchResult dij, dp;
  int found = 0, not_found = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int layers = 1 + trial % 4;      // 1 … 4
    const int yaws = 4 + (trial / 4) % 5;  // 4 … 8 (odd and even rings)
    const double infeasible = (trial % 3 == 0) ? 0.45 : 0.0;
    const LayeredYawGraph g = random_graph(rng, layers, yaws, infeasible);
    const double ref = brute_force(g);
    earol::yaw::dijkstra(g, ws, dij);
    earol::yaw::layered_dp(g, ws, dp);
    ASSERT_EQ(dij.found, std::isfinite(ref)) << "trial " << trial;
    ASSERT_EQ(dp.found, std::isfinite(ref)) << "trial " << trial;
    if (!std::isfinite(ref)) {
      ++not_found;
      continue;
    }
    ++found;
    EXPECT_NEAR(dij.cost, ref, 1e-12) << "trial " << trial;
    EXPECT_NEAR(dp.cost, ref, 1e-12) << "trial " << trial;
    // The returned paths are feasible and cost what is reported.
    EXPECT_NEAR(g.path_cost(dij.path), dij.cost, 1e-12);
    EXPECT_NEAR(g.path_cost(dp.path), dp.cost, 1e-12);
  }
  EXPECT_GT(found, 300);
  EXPECT_GT(not_found, 5);  // the infeasible cases were exercised too
}

TEST(LayeredGraph, OptimalPathCrossesPlusMinusPi) {
  // 12 yaws, anchor at index 0 (−π); the cheap band is at indices 10, 11 (just below +π),
  // reachable only by stepping "down" across the seam.
  LayeredYawGraph g;
  const int n = 12, layers = 5;
  g.resize(layers, n);
  g.anchor = 0;
  g.max_step = 1;
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < n; ++j)
      g.node_cost[static_cast<std::size_t>(k * n + j)] = (j == 10) ? 0.0 : 1.0;
  for (int d = 0; d <= n / 2; ++d) g.step_cost[static_cast<std::size_t>(d)] = 0.01 * d * d;
  SearchWorkspace ws;
  SearchResult dij, dp;
  std::vector<int> ref_path;
  const double ref = brute_force(g, &ref_path);
  earol::yaw::dijkstra(g, ws, dij);
  earol::yaw::layered_dp(g, ws, dp);
  ASSERT_TRUE(dij.found && dp.found);
  EXPECT_NEAR(dij.cost, ref, 1e-12);
  EXPECT_NEAR(dp.cost, ref, 1e-12);
  // 0 → 11 → 10 → 10 …: one step across the seam, then stay on the cheap node.
  const std::vector<int> expected{11, 10, 10, 10, 10};
  EXPECT_EQ(dp.path, expected);
  EXPECT_EQ(dij.path, expected);
  EXPECT_EQ(ref_path, expected);
}

TEST(LayeredGraph, PruningBoundsEveryStepAndReducesExpansions) {
  std::mt19937 rng(81);
  SearchWorkspace ws;
  SearchResult pruned, full;
  for (int trial = 0; trial < 50; ++trial) {
    LayeredYawGraph g = random_graph(rng, 10, 72, 0.0);
    g.max_step = 3;
    earol::yaw::dijkstra(g, ws, pruned);
    ASSERT_TRUE(pruned.found);
    int prev = g.anchor;
    for (int j : pruned.path) {
      EXPECT_LE(LayeredYawGraph::circular_distance(prev, j, g.yaws), 3);
      prev = j;
    }
    g.max_step = 36;
    earol::yaw::dijkstra(g, ws, full);
    EXPECT_LE(full.cost, pruned.cost + 1e-12);  // a relaxation can only get cheaper
    EXPECT_LT(pruned.edges_relaxed, full.edges_relaxed);
  }
}

TEST(LayeredGraph, EnvelopeDpEqualsDijkstraOnLargeUnprunedRings) {
  // The unpruned DP with quadratic γE uses the O(N) parabola envelope; Dijkstra relaxes every
  // edge. Also a non-quadratic step cost, which takes the DP's generic O(N²) path.
  std::mt19937 rng(99);
  SearchWorkspace ws;
  SearchResult dij, dp;
  for (int trial = 0; trial < 40; ++trial) {
    const int yaws = trial % 2 ? 72 : 45;
    LayeredYawGraph g = random_graph(rng, 6, yaws, trial % 4 == 0 ? 0.3 : 0.0);
    g.max_step = yaws / 2;
    if (trial % 5 == 0) {
      for (int d = 0; d <= yaws / 2; ++d)
        g.step_cost[static_cast<std::size_t>(d)] = 0.05 * std::sqrt(d);
    }
    if (trial % 7 == 0) std::fill(g.step_cost.begin(), g.step_cost.end(), 0.0);  // γ = 0
    earol::yaw::dijkstra(g, ws, dij);
    earol::yaw::layered_dp(g, ws, dp);
    ASSERT_EQ(dij.found, dp.found);
    if (!dij.found) continue;
    EXPECT_NEAR(dp.cost, dij.cost, 1e-9) << "trial " << trial;
    EXPECT_NEAR(g.path_cost(dp.path), dp.cost, 1e-9) << "trial " << trial;
  }
}

TEST(LayeredGraph, RejectsMismatchedArrays) {
  LayeredYawGraph g;
  g.resize(3, 8);
  g.node_cost.pop_back();
  SearchWorkspace ws;
  SearchResult r;
  EXPECT_THROW(earol::yaw::dijkstra(g, ws, r), earol::Error);
  EXPECT_THROW(earol::yaw::layered_dp(g, ws, r), earol::Error);
}

}  // namespace
