// Google Benchmark kernels of the planning maps on a synthetic 20,000-point scan of a
// 10 × 10 m room with 2.5 m walls and a few pillars (`earol bench map` uses simulator scans).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/esdf.hpp"
#include "earol/mapping/occupancy_grid.hpp"

namespace {

namespace em = earol::mapping;
using Eigen::Vector3d;

/// Returns of rays from `origin` into an axis-aligned room [−5, 5]² × [0, 2.5] with a floor.
std::vector<Vector3d> room_scan(const Vector3d& origin, int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> az(-M_PI, M_PI), el(-0.9, 0.45);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<Vector3d> pts;
  pts.reserve(static_cast<std::size_t>(n));
  while (static_cast<int>(pts.size()) < n) {
    const double a = az(rng), e = el(rng);
    const Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    double s = 1e9;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d[k]) < 1e-9) continue;
      const double lo = k < 2 ? -5.0 : 0.0, hi = k < 2 ? 5.0 : 2.5;
      const double t = d[k] > 0 ? (hi - origin[k]) / d[k] : (lo - origin[k]) / d[k];
      if (t > 0) s = std::min(s, t);
    }
    if (s > 30.0) continue;
    pts.push_back(origin + (s + noise(rng)) * d);
  }
  return pts;
}

em::OccupancyGridConfig grid_config() {
  em::OccupancyGridConfig c;
  c.resolution_m = 0.1;
  c.size_cells = Eigen::Vector3i(100, 100, 40);
  return c;
}

/// Where the scans are taken from: inside the room, about flight height.
const Vector3d kOrigin(0.3, -0.2, 1.0);

/// The local window centred on kOrigin with one 20,000-point room scan inserted.
em::OccupancyGrid scanned_room(std::uint32_t seed) {
  em::OccupancyGrid grid(grid_config());
  grid.recenter(kOrigin);
  grid.insert_scan(kOrigin, room_scan(kOrigin, 20000, seed));
  return grid;
}

void BM_OccupancyInsert20k(benchmark::State& state) {
  em::OccupancyGrid grid(grid_config());
  const Vector3d origin(0.3, -0.2, 1.0);
  grid.recenter(origin);
  const std::vector<Vector3d> scan = room_scan(origin, 20000, 1);
  for (auto _ : state) benchmark::DoNotOptimize(grid.insert_scan(origin, scan));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(scan.size()));
}
BENCHMARK(BM_OccupancyInsert20k)->Unit(benchmark::kMillisecond);

void BM_EsdfFull(benchmark::State& state) {
  em::OccupancyGrid grid = scanned_room(2);
  em::Esdf esdf;
  for (auto _ : state) benchmark::DoNotOptimize(esdf.rebuild(grid));
}
BENCHMARK(BM_EsdfFull)->Unit(benchmark::kMillisecond);

void BM_EsdfIncrementalPillar(benchmark::State& state) {
  em::OccupancyGrid grid = scanned_room(3);
  em::Esdf esdf;
  esdf.update(grid);
  bool on = false;
  for (auto _ : state) {
    // A 0.3 m pillar appears or disappears: a local change.
    grid.set_box(Vector3d(2.0, 1.0, 0.0), Vector3d(2.3, 1.3, 2.0), on ? em::CellState::kFree : em::CellState::kOccupied);
    on = !on;
    benchmark::DoNotOptimize(esdf.update(grid));
  }
}
BENCHMARK(BM_EsdfIncrementalPillar)->Unit(benchmark::kMillisecond);

void BM_EsdfIncrementalAfterScan(benchmark::State& state) {
  // What the flight loop does per scan while hovering: insert a new scan, update the ESDF.
  em::OccupancyGrid grid(grid_config());
  const Vector3d origin(0.3, -0.2, 1.0);
  grid.recenter(origin);
  std::vector<std::vector<Vector3d>> scans;
  for (std::uint32_t s = 0; s < 8; ++s) scans.push_back(room_scan(origin, 20000, 20 + s));
  for (const auto& scan : scans) grid.insert_scan(origin, scan);
  em::Esdf esdf;
  esdf.update(grid);
  std::size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    grid.insert_scan(origin, scans[i++ % scans.size()]);
    state.ResumeTiming();
    benchmark::DoNotOptimize(esdf.update(grid));
  }
}
BENCHMARK(BM_EsdfIncrementalAfterScan)->Unit(benchmark::kMillisecond);

void BM_EsdfWindowShift(benchmark::State& state) {
  // The window follows the vehicle by one cell along x and y (2 m/s at 10 Hz, 0.1 m cells).
  em::OccupancyGrid grid(grid_config());
  Vector3d origin(0.3, -0.2, 1.0);
  grid.recenter(origin);
  grid.insert_scan(origin, room_scan(origin, 20000, 8));
  em::Esdf esdf;
  esdf.update(grid);
  double step = 0.1;
  for (auto _ : state) {
    state.PauseTiming();
    origin += Vector3d(step, step, 0.0);
    if (std::abs(origin.x()) > 1.5) step = -step;
    grid.recenter(origin);
    state.ResumeTiming();
    benchmark::DoNotOptimize(esdf.update(grid));
  }
}
BENCHMARK(BM_EsdfWindowShift)->Unit(benchmark::kMillisecond);

void BM_EsdfQueryWithGradient(benchmark::State& state) {
  em::OccupancyGrid grid = scanned_room(4);
  em::Esdf esdf;
  esdf.update(grid);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::vector<Vector3d> q;
  for (int i = 0; i < 1024; ++i) q.emplace_back(u(rng), u(rng), 1.0 + 0.2 * u(rng));
  std::size_t i = 0;
  Vector3d g;
  for (auto _ : state) {
    benchmark::DoNotOptimize(esdf.distance(q[i++ & 1023], &g));
  }
}
BENCHMARK(BM_EsdfQueryWithGradient);

void BM_EntropySectorTable(benchmark::State& state) {
  em::OccupancyGrid grid = scanned_room(6);
  const em::EntropyMap map;
  for (auto _ : state) benchmark::DoNotOptimize(map.compute_sectors(grid, kOrigin));
}
BENCHMARK(BM_EntropySectorTable)->Unit(benchmark::kMillisecond);

void BM_SectorEntropyQuery(benchmark::State& state) {
  em::OccupancyGrid grid = scanned_room(7);
  em::EntropyMap map;
  map.update(grid, kOrigin);
  double yaw = -3.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(map.sector_entropy(yaw));
    yaw = yaw > 3.0 ? -3.0 : yaw + 0.01;
  }
}
BENCHMARK(BM_SectorEntropyQuery);

}  // namespace
