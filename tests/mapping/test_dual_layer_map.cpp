// Dual-layer map: coarse summaries against direct computation, dynamic activation, the
// fine → coarse plane fallback, and bounded memory over a long drive.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/mapping/dual_layer_map.hpp"

namespace earol::mapping {
namespace {

using KeyTuple = std::tuple<int, int, int>;

// A scan seen from `vehicle`: ground z = 0 and two walls y = ±8 around it, plus clutter.
std::vector<Eigen::Vector3d> corridor_scan(const Eigen::Vector3d& vehicle, std::size_t n,
                                           double range, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = vehicle.x() + range * u(rng);
    switch (i % 4) {
      case 0:
      case 1:
        pts.emplace_back(x, vehicle.y() + 7.9 * u(rng), 0.01 * u(rng));
        break;
      case 2:
        pts.emplace_back(x, 8.0 + 0.01 * u(rng), 2.0 + 2.0 * u(rng));
        break;
      default:
        pts.emplace_back(x, vehicle.y() + range * u(rng), 1.5 + 1.5 * u(rng));
        break;
    }
  }
  return pts;
}

TEST(DualLayerMapConfig, RejectsNonsense) {
  DualLayerMapConfig c;
  EXPECT_NO_THROW(c.validate());
  c.coarse_voxel_size_m = 0.1;  // finer than the fine layer
  EXPECT_THROW(c.validate(), Error);
  c = DualLayerMapConfig{};
  c.active_radius_m = 0.0;
  EXPECT_THROW(DualLayerMap{c}, Error);
  c = DualLayerMapConfig{};
  c.fine.max_points_per_voxel = -3;
  EXPECT_THROW(DualLayerMap{c}, Error);
}

TEST(DualLayerMap, CoarseSummariesEqualDirectComputation) {
  DualLayerMapConfig c;
  c.active_radius_m = 25.0;
  c.eviction_margin_m = 1000.0;  // nothing evicted: every active point stays summarised
  DualLayerMap map(c);
  std::mt19937 rng(41);
  std::map<KeyTuple, std::vector<Eigen::Vector3d>> direct;
  std::size_t active_expected = 0;
  for (int step = 0; step < 5; ++step) {
    const Eigen::Vector3d vehicle(1000.0 + 7.0 * step, -3.0, 1.0);  // far from the origin
    const auto scan = corridor_scan(vehicle, 8000, 30.0, rng);
    const DualLayerUpdateStats stats = map.update(scan, vehicle);
    std::size_t active = 0;
    for (const auto& p : scan) {
      if ((p - vehicle).norm() > c.active_radius_m) continue;
      ++active;
      const VoxelKey k = voxel_key(p, 1.0 / c.coarse_voxel_size_m);
      direct[{k.x, k.y, k.z}].push_back(p);
    }
    EXPECT_EQ(stats.points_active, active);
    EXPECT_LT(active, scan.size()) << "some points were outside the active radius";
    active_expected += active;
  }
  ASSERT_EQ(map.num_coarse_voxels(), direct.size());
  std::size_t total = 0;
  for (const CoarseVoxel& v : map.coarse_voxels()) {
    const auto& pts = direct.at({v.key.x, v.key.y, v.key.z});
    ASSERT_EQ(v.count, pts.size());
    total += v.count;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    cov /= static_cast<double>(pts.size());
    const Eigen::Vector3d center = voxel_center(v.key, c.coarse_voxel_size_m);
    EXPECT_LT((v.centroid(center) - mean).norm(), 1e-9);
    EXPECT_LT((v.covariance() - cov).norm(), 1e-9);
    const CoarseVoxel* found = map.coarse_voxel_at(mean);
    ASSERT_NE(found, nullptr);
    EXPECT_EQ(found->key, v.key);
  }
  EXPECT_EQ(total, active_expected);
  // The fine layer holds only active points too.
  const auto fine_points = map.fine().points();
  ASSERT_FALSE(fine_points.empty());
  for (const auto& p : fine_points) EXPECT_LT(std::abs(p.y() + 3.0), 25.0 + 1e-9);
}

TEST(DualLayerMap, FallsBackToTheCoarsePlaneWhereTheFineLayerIsSparse) {
  DualLayerMapConfig c;
  c.fine.voxel_size_m = 0.5;
  c.coarse_voxel_size_m = 2.0;
  c.min_coarse_points = 10;
  DualLayerMap map(c);
  // A sparse tilted wall (0.45 m spacing) and a dense floor (0.05 m spacing).
  const Eigen::Vector3d n_wall = Eigen::Vector3d(1.0, 0.0, 0.2).normalized();
  const Eigen::Vector3d u_wall = n_wall.unitOrthogonal(), v_wall = n_wall.cross(u_wall);
  const Eigen::Vector3d wall_origin(10.3, 0.1, 1.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j)
      pts.push_back(wall_origin + 0.45 * i * u_wall + 0.45 * j * v_wall);
  for (int i = -40; i <= 40; ++i)
    for (int j = -40; j <= 40; ++j) pts.emplace_back(0.05 * i, 0.05 * j, -1.0);
  map.update(pts, Eigen::Vector3d::Zero());

  NeighborBuffer nb;
  PlaneFitConfig fit;
  fit.min_points = 5;
  // Dense floor: the fine layer answers.
  const PlaneMatch floor = map.find_plane(Eigen::Vector3d(0.31, -0.22, -0.98), 5, 0.3, nb, fit);
  ASSERT_EQ(floor.source, PlaneSource::kFine);
  EXPECT_NEAR(std::abs(floor.plane.normal.z()), 1.0, 1e-6);
  // Sparse wall: fewer than 5 fine neighbours within 0.3 m, the coarse summary answers.
  const Eigen::Vector3d on_wall = wall_origin + 0.2 * u_wall + 0.1 * v_wall;
  EXPECT_LT(map.knn(on_wall, 5, 0.3, nb), 5u);
  const PlaneMatch wall = map.find_plane(on_wall, 5, 0.3, nb, fit, 0.02);
  ASSERT_EQ(wall.source, PlaneSource::kCoarse);
  EXPECT_NEAR(std::abs(wall.plane.normal.dot(n_wall)), 1.0, 1e-9);
  EXPECT_NEAR(wall.plane.signed_distance(on_wall), 0.0, 1e-9);
  EXPECT_TRUE(wall.plane.has_param_covariance);
  // Nothing there at all.
  EXPECT_EQ(map.find_plane(Eigen::Vector3d(30, 30, 30), 5, 0.3, nb, fit).source,
            PlaneSource::kNone);
}

TEST(DualLayerMap, MemoryStaysBoundedOverALongDrive) {
  DualLayerMapConfig c;
  c.fine.voxel_size_m = 0.5;
  c.active_radius_m = 30.0;
  c.eviction_margin_m = 5.0;
  c.eviction_interval_m = 2.0;
  DualLayerMap map(c);
  std::mt19937 rng(42);
  const double keep = c.active_radius_m + c.eviction_margin_m + c.eviction_interval_m;
  std::size_t steady_voxels = 0, steady_bytes = 0, max_voxels_late = 0, max_bytes_late = 0;
  const int steps = 400;  // 2 km at 5 m per scan
  for (int step = 0; step < steps; ++step) {
    const Eigen::Vector3d vehicle(5.0 * step, 0.0, 1.0);
    map.update(corridor_scan(vehicle, 4000, 40.0, rng), vehicle);
    if (step >= 40 && step < 80) {
      steady_voxels = std::max(steady_voxels, map.fine().num_voxels());
      steady_bytes = std::max(steady_bytes, map.memory_bytes());
    }
    if (step >= 300) {
      max_voxels_late = std::max(max_voxels_late, map.fine().num_voxels());
      max_bytes_late = std::max(max_bytes_late, map.memory_bytes());
    }
  }
  // Everything left is near the vehicle ...
  const Eigen::Vector3d last(5.0 * (steps - 1), 0.0, 1.0);
  for (const auto& key : map.fine().voxel_keys())
    EXPECT_LE((voxel_center(key, c.fine.voxel_size_m) - last).norm(), keep);
  for (const auto& v : map.coarse_voxels())
    EXPECT_LE((voxel_center(v.key, c.coarse_voxel_size_m) - last).norm(), keep);
  // ... and the map is no bigger after 2 km than after 300 m.
  EXPECT_GT(steady_voxels, 1000u);
  EXPECT_LE(max_voxels_late, steady_voxels * 11 / 10);
  EXPECT_LE(max_bytes_late, steady_bytes * 11 / 10);
  // An unbounded map would have kept every voxel of the 2 km corridor.
  EXPECT_LT(max_voxels_late * 10, static_cast<std::size_t>(steps) * 5 * 40 * 2 * 16 / 10);
}

TEST(DualLayerMap, ViewsReachTheFineLayerAndTheCoarseLayerCanBeOff) {
  // The update with views keeps every point's view (the fine layer's view-aware k-NN sees it
  // from one side only), and coarse_layer = false leaves the coarse layer empty with the same
  // fine layer.
  DualLayerMapConfig c;
  c.fine.view_directions = true;
  DualLayerMapConfig fine_only = c;
  fine_only.coarse_layer = false;
  DualLayerMap a(c), b(fine_only);
  std::mt19937 rng(3);
  const Eigen::Vector3d vehicle(0.0, 0.0, 1.0);
  const std::vector<Eigen::Vector3d> scan = corridor_scan(vehicle, 4000, 10.0, rng);
  std::vector<Eigen::Vector3d> views(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) views[i] = (vehicle - scan[i]).normalized();
  a.update(scan, views, vehicle);
  b.update(scan, views, vehicle);
  EXPECT_GT(a.num_coarse_voxels(), 10u);
  EXPECT_EQ(b.num_coarse_voxels(), 0u);
  EXPECT_EQ(a.fine().num_points(), b.fine().num_points());
  // The ground seen from above: found with a view from above, not from below.
  NeighborBuffer nb;
  const Eigen::Vector3d q(1.0, 0.5, 0.0);
  EXPECT_EQ(a.fine().knn(q, Eigen::Vector3d::UnitZ(), 5, 0.5, nb), 5u);
  EXPECT_EQ(a.fine().knn(q, -Eigen::Vector3d::UnitZ(), 5, 0.5, nb), 0u);
  EXPECT_FALSE(b.coarse_plane(q).valid);
  EXPECT_THROW(a.update(scan, std::vector<Eigen::Vector3d>(3), vehicle), Error);
}

TEST(DualLayerMap, CoarseFlatnessRatioRejectsThickSummaries) {
  // A coarse voxel filled by a 2 × 2 × 0.4 m slab: λ_min/λ_mid ≈ 0.04 (uniform: 0.4²/2²).
  DualLayerMapConfig c;
  c.max_coarse_thickness_m = 1.0;  // only the ratio decides
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> slab;
  for (int i = 0; i < 3000; ++i) slab.emplace_back(2.0 * u(rng), 2.0 * u(rng), 0.4 * u(rng));
  const Eigen::Vector3d q(1.0, 1.0, 0.2);
  for (const double ratio : {0.02, 0.08}) {
    c.max_coarse_flatness_ratio = ratio;
    DualLayerMap m(c);
    m.update(slab, Eigen::Vector3d(1.0, 1.0, 1.0));
    const CoarseVoxel* v = m.coarse_voxel_at(q);
    ASSERT_NE(v, nullptr);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(v->covariance());
    const double rel = es.eigenvalues()(0) / es.eigenvalues()(1);
    EXPECT_NEAR(rel, 0.04, 0.01);
    EXPECT_EQ(m.coarse_plane(q).valid, rel <= ratio) << "λ_min/λ_mid " << rel << ", ratio " << ratio;
  }
}

TEST(DualLayerMap, RejectsNonFiniteVehicleAndSkipsNonFinitePoints) {
  DualLayerMap map;
  EXPECT_THROW(map.update({}, Eigen::Vector3d(std::nan(""), 0, 0)), Error);
  const auto stats = map.update({Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d(1, 2, 3)},
                                Eigen::Vector3d::Zero());
  EXPECT_EQ(stats.points_in, 2u);
  EXPECT_EQ(stats.points_active, 1u);
  EXPECT_EQ(map.fine().num_points(), 1u);
  map.clear();
  EXPECT_EQ(map.num_coarse_voxels(), 0u);
  EXPECT_EQ(map.fine().num_points(), 0u);
}

}  // namespace
}  // namespace earol::mapping
