// The LIO's voxel maps against PCL on the same points: k-NN (k = 5) of VoxelHashMap vs
// pcl::KdTreeFLANN, insertion of a 20,000-point scan, downsampling vs pcl::VoxelGrid; the
// export map (DownsampledCloud) against a one-point-per-voxel VoxelHashMap in memory.
// Real geometry from $EAROL_DATA_DIR/lidar_pair (outdoor scans, ~69,000 points each), or a
// synthetic room scan when the data is absent (the benchmark's label says which).
#include <benchmark/benchmark.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "earol/mapping/downsampled_cloud.hpp"
#include "earol/mapping/dual_layer_map.hpp"
#include "earol/mapping/plane_fit.hpp"
#include "earol/mapping/voxel_filter.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace {

using earol::mapping::DualLayerMap;
using earol::mapping::NeighborBuffer;
using earol::mapping::VoxelDownsampler;
using earol::mapping::VoxelHashMap;
using earol::mapping::VoxelMapConfig;

std::vector<Eigen::Vector3d> synthetic_room(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d lo(-20, -15, -1.5), hi(30, 15, 6);
  std::vector<Eigen::Vector3d> pts;
  while (pts.size() < n) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (d(a) > 1e-9) t = std::min(t, hi(a) / d(a));
      if (d(a) < -1e-9) t = std::min(t, lo(a) / d(a));
    }
    pts.push_back(t * d + 0.01 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  return pts;
}

struct Scans {
  std::vector<Eigen::Vector3d> target, source;
  std::string label;
};

const Scans& scans() {
  static const Scans s = [] {
    Scans out;
    const char* root = std::getenv("EAROL_DATA_DIR");
    if (root && *root) {
      pcl::PointCloud<pcl::PointXYZ> a, b;
      const std::string dir = std::string(root) + "/lidar_pair/";
      if (pcl::io::loadPCDFile(dir + "251370668.pcd", a) == 0 &&
          pcl::io::loadPCDFile(dir + "251371071.pcd", b) == 0) {
        // The source scan in the target frame (reference T_target_source): queries land on
        // the map's surfaces as they do in a converged LIO.
        Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
        std::ifstream rel(dir + "relative.txt");
        for (int i = 0; i < 16; ++i) rel >> T(i / 4, i % 4);
        for (const auto& p : a) out.target.emplace_back(p.x, p.y, p.z);
        for (const auto& p : b)
          out.source.push_back(T.topLeftCorner<3, 3>() * Eigen::Vector3d(p.x, p.y, p.z) +
                               T.topRightCorner<3, 1>());
        out.label = "real lidar_pair";
        return out;
      }
    }
    out.target = synthetic_room(69000, 1);
    out.source = synthetic_room(69000, 2);
    out.label = "synthetic room (EAROL_DATA_DIR unset)";
    return out;
  }();
  return s;
}

// Every step-th point: a 20,000-point scan out of the 69,000-point one.
std::vector<Eigen::Vector3d> subsample(const std::vector<Eigen::Vector3d>& pts, std::size_t n) {
  std::vector<Eigen::Vector3d> out;
  const double step = static_cast<double>(pts.size()) / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(pts[static_cast<std::size_t>(i * step)]);
  return out;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const std::vector<Eigen::Vector3d>& pts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->reserve(pts.size());
  for (const auto& p : pts)
    c->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                               static_cast<float>(p.z())));
  return c;
}

VoxelMapConfig map_config(double voxel_size) {
  VoxelMapConfig c;
  c.voxel_size_m = voxel_size;
  c.max_points_per_voxel = 20;
  c.min_point_spacing_m = 0.05;
  return c;
}

// Queries: the source scan downsampled at 0.5 m (what the LIO matches per iteration).
const std::vector<Eigen::Vector3d>& queries() {
  static const std::vector<Eigen::Vector3d> q =
      earol::mapping::voxel_downsample(scans().source, 0.5);
  return q;
}

// k-NN, k = 5, within max_dist of the query; args: voxel size [cm], max dist [cm].
void BM_Knn5_VoxelHashMap(benchmark::State& state) {
  const double voxel = state.range(0) / 100.0, max_dist = state.range(1) / 100.0;
  VoxelHashMap map(map_config(voxel));
  map.insert(scans().target);
  const auto& q = queries();
  NeighborBuffer nb;
  std::size_t found = 0;
  for (auto _ : state) {
    for (const auto& p : q) found += map.knn(p, 5, max_dist, nb);
    benchmark::DoNotOptimize(found);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * q.size()));
  state.counters["map_points"] = static_cast<double>(map.num_points());
  state.counters["mean_found"] =
      static_cast<double>(found) / static_cast<double>(state.iterations() * q.size());
  state.SetLabel(scans().label);
}
BENCHMARK(BM_Knn5_VoxelHashMap)
    ->Args({100, 50})
    ->Args({50, 50})
    ->Args({100, 100})
    ->Args({100, 220})
    ->Unit(benchmark::kMicrosecond);

// The same stored points (map.points()) in a FLANN kd-tree; unbounded 5-NN.
void BM_Knn5_PclKdTreeFlann(benchmark::State& state) {
  const double voxel = state.range(0) / 100.0;
  VoxelHashMap map(map_config(voxel));
  map.insert(scans().target);
  const auto cloud = to_pcl(map.points());
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  const auto q = to_pcl(queries());
  std::vector<int> idx(5);
  std::vector<float> d2(5);
  std::size_t found = 0;
  for (auto _ : state) {
    for (const auto& p : *q) found += static_cast<std::size_t>(tree.nearestKSearch(p, 5, idx, d2));
    benchmark::DoNotOptimize(found);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * q->size()));
  state.counters["map_points"] = static_cast<double>(cloud->size());
  state.SetLabel(scans().label);
}
BENCHMARK(BM_Knn5_PclKdTreeFlann)->Arg(100)->Arg(50)->Unit(benchmark::kMicrosecond);

// k-NN + plane fit per query: the LIO's correspondence step.
void BM_Knn5PlaneFit_VoxelHashMap(benchmark::State& state) {
  VoxelHashMap map(map_config(1.0));
  map.insert(scans().target);
  const auto& q = queries();
  NeighborBuffer nb;
  int valid = 0;
  for (auto _ : state) {
    for (const auto& p : q) {
      if (map.knn(p, 5, 0.5, nb) == 5) valid += earol::mapping::fit_plane(nb).valid;
    }
    benchmark::DoNotOptimize(valid);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * q.size()));
  state.SetLabel(scans().label);
}
BENCHMARK(BM_Knn5PlaneFit_VoxelHashMap)->Unit(benchmark::kMicrosecond);

// Insertion of a 20,000-point scan: into an empty map, and into the map of the other scan.
void BM_Insert20k_IntoEmpty(benchmark::State& state) {
  const auto scan = subsample(scans().source, 20000);
  VoxelHashMap map(map_config(state.range(0) / 100.0));
  for (auto _ : state) {
    map.clear();
    benchmark::DoNotOptimize(map.insert(scan));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * scan.size()));
}
BENCHMARK(BM_Insert20k_IntoEmpty)->Arg(100)->Arg(50)->Unit(benchmark::kMicrosecond);

// The global export map (one point per 0.1 m voxel, as the LIO keeps for map.pcd): both real
// scans inserted, memory held afterwards. Arg 0 = DownsampledCloud, 1 = VoxelHashMap with one
// point per voxel (what the LIO used before). Counters: bytes per stored point, stored points.
void BM_ExportMap_Insert138k(benchmark::State& state) {
  const bool block_layout = state.range(0) == 0;
  std::size_t bytes = 0, stored = 0;
  for (auto _ : state) {
    if (block_layout) {
      earol::mapping::DownsampledCloud cloud(earol::mapping::DownsampledCloudConfig{0.1});
      cloud.insert(scans().target);
      cloud.insert(scans().source);
      bytes = cloud.memory_bytes();
      stored = cloud.size();
    } else {
      VoxelMapConfig c;
      c.voxel_size_m = 0.1;
      c.max_points_per_voxel = 1;
      c.min_point_spacing_m = 0.0;
      VoxelHashMap map(c);
      map.insert(scans().target);
      map.insert(scans().source);
      bytes = map.memory_bytes();
      stored = map.num_points();
    }
  }
  state.counters["bytes_per_point"] = static_cast<double>(bytes) / static_cast<double>(stored);
  state.counters["points"] = static_cast<double>(stored);
  state.SetItemsProcessed(
      static_cast<std::int64_t>(state.iterations() * (scans().target.size() + scans().source.size())));
  state.SetLabel(scans().label + (block_layout ? ", DownsampledCloud" : ", VoxelHashMap 1/voxel"));
}
BENCHMARK(BM_ExportMap_Insert138k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Insert20k_IntoPopulated(benchmark::State& state) {
  const auto scan = subsample(scans().source, 20000);
  VoxelHashMap map(map_config(state.range(0) / 100.0));
  for (auto _ : state) {
    state.PauseTiming();
    map.clear();
    map.insert(scans().target);
    state.ResumeTiming();
    benchmark::DoNotOptimize(map.insert(scan));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * scan.size()));
}
BENCHMARK(BM_Insert20k_IntoPopulated)->Arg(100)->Arg(50)->Unit(benchmark::kMicrosecond);

// Dual-layer update (fine + coarse + eviction check) of a 20,000-point scan.
void BM_DualLayerUpdate20k(benchmark::State& state) {
  const auto scan = subsample(scans().source, 20000);
  DualLayerMap map;
  map.update(scans().target, Eigen::Vector3d::Zero());
  for (auto _ : state) benchmark::DoNotOptimize(map.update(scan, Eigen::Vector3d::Zero()));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * scan.size()));
}
BENCHMARK(BM_DualLayerUpdate20k)->Unit(benchmark::kMicrosecond);

// Downsampling a 20,000-point scan at 0.5 m.
void BM_Downsample20k_Earol(benchmark::State& state) {
  const auto scan = subsample(scans().source, 20000);
  VoxelDownsampler ds;
  std::vector<Eigen::Vector3d> out;
  const auto rep = state.range(0) == 0 ? earol::mapping::VoxelRepresentative::kNearestToCenter
                                       : earol::mapping::VoxelRepresentative::kCentroid;
  for (auto _ : state) {
    ds.apply(scan, 0.5, out, nullptr, rep);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * scan.size()));
  state.counters["out_points"] = static_cast<double>(out.size());
  state.SetLabel(state.range(0) == 0 ? "nearest to centre" : "centroid");
}
BENCHMARK(BM_Downsample20k_Earol)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_Downsample20k_PclVoxelGrid(benchmark::State& state) {
  const auto cloud = to_pcl(subsample(scans().source, 20000));
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(0.5f, 0.5f, 0.5f);
  pcl::PointCloud<pcl::PointXYZ> out;
  for (auto _ : state) {
    grid.setInputCloud(cloud);
    grid.filter(out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * cloud->size()));
  state.counters["out_points"] = static_cast<double>(out.size());
}
BENCHMARK(BM_Downsample20k_PclVoxelGrid)->Unit(benchmark::kMicrosecond);

}  // namespace
