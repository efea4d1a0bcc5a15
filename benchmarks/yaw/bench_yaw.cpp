// Kernels of earol::yaw: the layered search (DP and Dijkstra, pruned and not) and a full
// receding-horizon step with node costs from a real earol::mapping entropy map.
#include <benchmark/benchmark.h>

#include <random>

#include "earol/yaw/benchmark_scenario.hpp"
#include "earol/yaw/mount_entropy_source.hpp"
#include "earol/yaw/layered_graph.hpp"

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

/// One search on the random graph of the benchmark's arguments (layers, yaws, pruned).
void time_search(benchmark::State& state,
                 void (*search)(const yaw::LayeredYawGraph&, yaw::SearchWorkspace&,
                                yaw::SearchResult&)) {
  const auto g = random_graph(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                              state.range(2) != 0);
  yaw::SearchWorkspace ws;
  yaw::SearchResult r;
  for (auto _ : state) {
    search(g, ws, r);
    benchmark::DoNotOptimize(r.cost);
  }
  state.counters["nodes_expanded"] = static_cast<double>(r.nodes_expanded);
}

/// 10 layers × 72 yaws and 20 × 180, pruned (ω_max = 0.2 rad per layer) and not.
void search_cases(benchmark::internal::Benchmark* b) {
  b->Args({10, 72, 1})->Args({10, 72, 0})->Args({20, 180, 1})->Args({20, 180, 0});
  b->Unit(benchmark::kMicrosecond);
}

void BM_LayeredDp(benchmark::State& state) { time_search(state, yaw::layered_dp); }
BENCHMARK(BM_LayeredDp)->Apply(search_cases);

void BM_Dijkstra(benchmark::State& state) { time_search(state, yaw::dijkstra); }
BENCHMARK(BM_Dijkstra)->Apply(search_cases);

void BM_PlanWithEntropyMap(benchmark::State& state) {
  const yaw::BenchmarkScenario scene;
  yaw::YawPlanner planner(yaw::benchmark_config(static_cast<int>(state.range(0)),
                                                static_cast<int>(state.range(1))));
  const yaw::YawRequest req = scene.request();
  yaw::YawPlan plan;
  for (auto _ : state) {
    planner.plan(req, plan);
    benchmark::DoNotOptimize(plan.cost);
  }
  state.counters["nodes_expanded"] = static_cast<double>(plan.nodes_expanded);
}
BENCHMARK(BM_PlanWithEntropyMap)->Args({10, 72})->Args({20, 180})->Unit(benchmark::kMicrosecond);

/// The same step with the entropy through the mount's FOV at every layer's p(t)
/// (MountEntropySource on the scene's 100 × 100 × 40 grid at 0.1 m, 5 m box), FOV tracking and
/// the view constraint. Arg 2 = 1 changes the grid before every plan, so the cell entropies are
/// refreshed each time (what happens in flight, where every scan changes the grid).
void BM_PlanWithMountEntropy(benchmark::State& state) {
  yaw::BenchmarkScenario scene;
  const yaw::MountVisibility vis{LidarParams{}};
  const yaw::MountEntropySource source(scene.grid, vis);
  yaw::YawPlanner planner(yaw::benchmark_config(static_cast<int>(state.range(0)),
                                                static_cast<int>(state.range(1))));
  yaw::YawRequest req = scene.request();
  req.entropy = &source;
  req.visibility = &vis;
  yaw::YawPlan plan;
  const Eigen::Vector3i cell = scene.grid.global_index(Eigen::Vector3d(-3, -3, 0.5));
  bool toggle = false;
  for (auto _ : state) {
    if (state.range(2) != 0) {
      scene.grid.set_cell(cell, toggle ? mapping::CellState::kFree : mapping::CellState::kUnknown);
      toggle = !toggle;
    }
    planner.plan(req, plan);
    benchmark::DoNotOptimize(plan.cost);
  }
  state.counters["nodes_expanded"] = static_cast<double>(plan.nodes_expanded);
}
BENCHMARK(BM_PlanWithMountEntropy)
    ->Args({10, 72, 0})
    ->Args({10, 72, 1})
    ->Unit(benchmark::kMillisecond);

void BM_EntropyTable(benchmark::State& state) {
  // The map side, for scale: one sector table (a pass over the 5 m box), done per map update.
  const yaw::BenchmarkScenario scene;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        scene.entropy_map.compute_sectors(scene.grid, Eigen::Vector3d(0.01, 0.02, 1.0)));
  }
}
BENCHMARK(BM_EntropyTable)->Unit(benchmark::kMillisecond);

}  // namespace
