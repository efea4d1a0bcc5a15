// Kernels of earol::yaw: the layered search (DP and Dijkstra, pruned and not) and a full
// receding-horizon step with node costs from a real earol::mapping entropy map.
#include <benchmark/benchmark.h>

#include <random>

#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/occupancy_grid.hpp"
#include "earol/yaw/entropy_map_source.hpp"
#include "earol/yaw/yaw_planner.hpp"

namespace {

using namespace earol;

yaw::LayeredYawGraph random_graph(int layers, int yaws, bool prune) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  yaw::LayeredYawGraph g;
  g.resize(layers, yaws);
  g.anchor = yaws / 3;
  const double dyaw = 2.0 * kPi / yaws;
  g.max_step = prune ? static_cast<int>(std::floor(0.2 / dyaw)) : yaws / 2;
  for (double& c : g.node_cost) c = u(rng);
  for (int d = 0; d <= yaws / 2; ++d)
    g.step_cost[static_cast<std::size_t>(d)] = 0.1 * square(d * dyaw);
  return g;
}

void BM_LayeredDp(benchmark::State& state) {
  const auto g = random_graph(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                              state.range(2) != 0);
  yaw::SearchWorkspace ws;
  yaw::SearchResult r;
  for (auto _ : state) {
    yaw::layered_dp(g, ws, r);
    benchmark::DoNotOptimize(r.cost);
  }
  state.counters["nodes_expanded"] = static_cast<double>(r.nodes_expanded);
}
BENCHMARK(BM_LayeredDp)
    ->Args({10, 72, 1})
    ->Args({10, 72, 0})
    ->Args({20, 180, 1})
    ->Args({20, 180, 0})
    ->Unit(benchmark::kMicrosecond);

void BM_Dijkstra(benchmark::State& state) {
  const auto g = random_graph(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                              state.range(2) != 0);
  yaw::SearchWorkspace ws;
  yaw::SearchResult r;
  for (auto _ : state) {
    yaw::dijkstra(g, ws, r);
    benchmark::DoNotOptimize(r.cost);
  }
  state.counters["nodes_expanded"] = static_cast<double>(r.nodes_expanded);
}
BENCHMARK(BM_Dijkstra)
    ->Args({10, 72, 1})
    ->Args({10, 72, 0})
    ->Args({20, 180, 1})
    ->Args({20, 180, 0})
    ->Unit(benchmark::kMicrosecond);

/// A grid scanned over the front half from (0, 0, 1): what a drone has seen after a few scans.
mapping::OccupancyGrid scanned_grid() {
  mapping::OccupancyGrid grid;
  const Eigen::Vector3d o(0, 0, 1);
  std::vector<Eigen::Vector3d> pts;
  for (double a = -0.5 * kPi; a <= 0.5 * kPi; a += deg_to_rad(1.0))
    for (double z = 0.0; z <= 2.0; z += 0.05)
      pts.emplace_back(3.0 * std::cos(a), 3.0 * std::sin(a), z);
  for (int s = 0; s < 3; ++s) grid.insert_scan(o, pts);
  return grid;
}

void BM_PlanWithEntropyMap(benchmark::State& state) {
  const mapping::OccupancyGrid grid = scanned_grid();
  mapping::EntropyMap map;
  map.update(grid, Eigen::Vector3d(0, 0, 1));
  const yaw::EntropyMapSource source(map, grid.resolution());
  yaw::Config cfg;
  cfg.layers = static_cast<int>(state.range(0));
  cfg.yaw_resolution_deg = 360.0 / static_cast<double>(state.range(1));
  cfg.layer_dt_s = 2.0 / cfg.layers;  // 2 s horizon
  yaw::YawPlanner planner(cfg);
  const Trajectory traj =
      Trajectory::rest_to_rest(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(3, 1, 1), 4.0);
  TargetEstimate target;
  target.p_world = Eigen::Vector3d(2, 3, 0.5);
  target.v_world = Eigen::Vector3d(0.5, 0, 0);
  target.tracked = true;
  yaw::YawRequest req;
  req.trajectory = &traj;
  req.yaw_rad = 0.3;
  req.target = &target;
  req.entropy = &source;
  yaw::YawPlan plan;
  for (auto _ : state) {
    planner.plan(req, plan);
    benchmark::DoNotOptimize(plan.cost);
  }
  state.counters["nodes_expanded"] = static_cast<double>(plan.nodes_expanded);
}
BENCHMARK(BM_PlanWithEntropyMap)->Args({10, 72})->Args({20, 180})->Unit(benchmark::kMicrosecond);

void BM_EntropyTable(benchmark::State& state) {
  // The map side, for scale: one sector table (a pass over the 5 m box), done per map update.
  const mapping::OccupancyGrid grid = scanned_grid();
  const mapping::EntropyMap map;
  for (auto _ : state)
    benchmark::DoNotOptimize(map.compute_sectors(grid, Eigen::Vector3d(0.01, 0.02, 1.0)));
}
BENCHMARK(BM_EntropyTable)->Unit(benchmark::kMillisecond);

}  // namespace
