// Esdf: exact distances at cell centres vs brute force, interpolation within half a cell,
// gradients vs finite differences, incremental updates equal a full rebuild.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "earol/core/error.hpp"
#include "earol/mapping/esdf.hpp"

namespace em = earol::mapping;
using Eigen::Vector3d;
using Eigen::Vector3i;

namespace {

em::OccupancyGridConfig grid_config() {
  em::OccupancyGridConfig c;
  c.resolution_m = 0.1;
  c.size_cells = Vector3i(30, 26, 14);
  return c;
}

void random_obstacles(em::OccupancyGrid& grid, std::mt19937& rng, int boxes, int singles) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vector3d lo = grid.window_min_world(), ext = grid.window_max_world() - lo;
  for (int b = 0; b < boxes; ++b) {
    const Vector3d c = lo + Vector3d(u01(rng), u01(rng), u01(rng)).cwiseProduct(ext);
    const Vector3d h = Vector3d(u01(rng), u01(rng), u01(rng)) * 0.25 + Vector3d::Constant(0.05);
    grid.set_box(c - h, c + h, em::CellState::kOccupied);
  }
  for (int s = 0; s < singles; ++s) {
    const Vector3d p = lo + Vector3d(u01(rng), u01(rng), u01(rng)).cwiseProduct(ext);
    grid.set_cell(grid.global_index(p), em::CellState::kOccupied);
  }
}

/// Brute force: signed distance between cell centres, truncated.
double brute_phi(const em::OccupancyGrid& grid, const Vector3i& g, double dmax) {
  const Vector3d c = grid.cell_center(g);
  const bool occ = grid.state_at(g) == em::CellState::kOccupied;
  double best = std::numeric_limits<double>::infinity();
  const Vector3i& n = grid.size_cells();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Vector3i h = grid.window_min_index() + Vector3i(i, j, k);
        const bool hocc = grid.state_at(h) == em::CellState::kOccupied;
        if (hocc != occ) best = std::min(best, (grid.cell_center(h) - c).norm());
      }
  return std::clamp(occ ? -best : best, -dmax, dmax);
}

/// Brute force: distance from a point to the nearest occupied cell centre.
double brute_point_distance(const em::OccupancyGrid& grid, const Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Vector3d& c : grid.occupied_cells_world()) best = std::min(best, (c - p).norm());
  return best;
}

}  // namespace

TEST(Esdf, OneDimensionalTransformMatchesBruteForce) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 1 + trial % 23;
    std::vector<double> f(n), out(n), z(n + 1);
    std::vector<int> v(n);
    for (double& x : f) x = u(rng) < 0.3 ? u(rng) * 20.0 : 1e20;
    em::distance_transform_1d(f.data(), n, out.data(), v.data(), z.data());
    for (int q = 0; q < n; ++q) {
      double best = std::numeric_limits<double>::infinity();
      for (int p = 0; p < n; ++p) best = std::min(best, (q - p) * double(q - p) + f[p]);
      EXPECT_NEAR(out[q], best, 1e-9 * std::max(1.0, best));
    }
  }
}

TEST(Esdf, ExactAtCellCentres) {
  std::mt19937 rng(4);
  em::OccupancyGrid grid(grid_config());
  grid.recenter(Vector3d(0.4, -0.3, 0.2));
  random_obstacles(grid, rng, 4, 10);
  em::EsdfConfig cfg;
  cfg.max_distance_m = 1.0;
  em::Esdf esdf(cfg);
  const em::EsdfUpdateResult r = esdf.update(grid);
  EXPECT_EQ(r.status, em::EsdfUpdateResult::Status::kFull);
  int checked = 0, negative = 0;
  const Vector3i& n = grid.size_cells();
  for (int k = 0; k < n.z(); k += 2)
    for (int j = 0; j < n.y(); j += 2)
      for (int i = 0; i < n.x(); i += 2) {
        const Vector3i g = grid.window_min_index() + Vector3i(i, j, k);
        const double ref = brute_phi(grid, g, cfg.max_distance_m);
        ASSERT_NEAR(esdf.distance_at_index(g), ref, 1e-5) << "cell " << g.transpose();
        // At the centre the interpolated query gives the same value.
        ASSERT_NEAR(esdf.distance(grid.cell_center(g)), ref, 1e-5);
        ++checked;
        negative += ref < 0.0;
      }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(negative, 5);  // signed: occupied cells are negative
}

TEST(Esdf, WithinHalfACellElsewhereAndGradientsMatchFiniteDifferences) {
  std::mt19937 rng(8);
  em::OccupancyGrid grid(grid_config());
  grid.recenter(Vector3d::Zero());
  random_obstacles(grid, rng, 3, 5);
  em::EsdfConfig cfg;
  cfg.max_distance_m = 5.0;  // no truncation inside this window
  em::Esdf esdf(cfg);
  esdf.update(grid);
  const double res = grid.resolution();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vector3d lo = grid.window_min_world() + Vector3d::Constant(res);
  const Vector3d ext = grid.window_max_world() - grid.window_min_world() - Vector3d::Constant(2 * res);
  int checked = 0;
  for (int trial = 0; trial < 3000 && checked < 400; ++trial) {
    const Vector3d p = lo + Vector3d(u01(rng), u01(rng), u01(rng)).cwiseProduct(ext);
    // Only where all 8 interpolation corners are free (the field is then the distance to the
    // nearest occupied centre at each corner).
    const Vector3d uc = p / res - Vector3d::Constant(0.5);
    const Vector3i i0 = uc.array().floor().cast<int>();
    bool all_free = true;
    for (int c = 0; c < 8; ++c) {
      const Vector3i g = i0 + Vector3i(c & 1, (c >> 1) & 1, (c >> 2) & 1);
      all_free &= grid.state_at(g) != em::CellState::kOccupied;
    }
    if (!all_free) continue;
    Vector3d grad;
    const double d = esdf.distance(p, &grad);
    EXPECT_NEAR(d, brute_point_distance(grid, p), 0.5 * res) << "at " << p.transpose();
    // Finite differences of the interpolant, away from cell-centre planes (kinks).
    const Vector3d frac = uc - i0.cast<double>();
    if ((frac.array() < 0.02).any() || (frac.array() > 0.98).any()) continue;
    const double h = 1e-6;
    for (int a = 0; a < 3; ++a) {
      Vector3d e = Vector3d::Zero();
      e[a] = h;
      const double fd = (esdf.distance(p + e) - esdf.distance(p - e)) / (2 * h);
      EXPECT_NEAR(grad[a], fd, 1e-5) << "axis " << a << " at " << p.transpose();
    }
    EXPECT_LT(grad.norm(), std::sqrt(3.0) + 1e-9);  // each component of a 1-Lipschitz field's interpolant is ≤ 1
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Esdf, IncrementalUpdateEqualsRebuild) {
  std::mt19937 rng(12);
  em::OccupancyGridConfig gcfg = grid_config();
  gcfg.size_cells = Vector3i(60, 50, 20);
  em::OccupancyGrid grid(gcfg);
  grid.recenter(Vector3d::Zero());
  random_obstacles(grid, rng, 6, 20);
  em::EsdfConfig cfg;
  cfg.max_distance_m = 0.8;
  em::Esdf incremental(cfg);
  incremental.update(grid);
  std::uniform_real_distribution<double> u(-2.0, 2.0), uz(-0.8, 0.8);
  int incremental_updates = 0;
  for (int step = 0; step < 8; ++step) {
    // Local changes: add a small box, remove a few cells, or a ray-cast scan.
    const Vector3d c(u(rng), u(rng), uz(rng));
    if (step % 3 == 0) grid.set_box(c, c + Vector3d(0.2, 0.1, 0.3), em::CellState::kOccupied);
    if (step % 3 == 1) grid.set_box(c, c + Vector3d(0.4, 0.4, 0.4), em::CellState::kFree);
    if (step % 3 == 2) {
      std::vector<Vector3d> pts;
      for (int i = 0; i < 50; ++i) pts.push_back(c + 0.3 * Vector3d(u(rng), u(rng), uz(rng)));
      grid.insert_scan(c + Vector3d(0.0, 0.0, 0.1), pts);
    }
    const em::EsdfUpdateResult r = incremental.update(grid);
    incremental_updates += r.status == em::EsdfUpdateResult::Status::kIncremental;
    em::Esdf full(cfg);
    full.rebuild(grid);
    double max_err = 0.0;
    const Vector3i& n = grid.size_cells();
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          const Vector3i g = grid.window_min_index() + Vector3i(i, j, k);
          max_err = std::max(max_err, std::abs(incremental.distance_at_index(g) - full.distance_at_index(g)));
        }
    EXPECT_EQ(max_err, 0.0) << "step " << step;
  }
  EXPECT_GE(incremental_updates, 5);
  // A moved window is followed incrementally (test_esdf_incremental.cpp covers it in depth).
  grid.recenter(Vector3d(1.0, 0.0, 0.0));
  EXPECT_EQ(incremental.update(grid).status, em::EsdfUpdateResult::Status::kIncremental);
  EXPECT_EQ(incremental.update(grid).status, em::EsdfUpdateResult::Status::kUnchanged);
}

TEST(Esdf, OutsideTheWindowAndBeforeTheFirstUpdate) {
  em::Esdf esdf;
  EXPECT_FALSE(esdf.contains(Vector3d::Zero()));
  Vector3d g(1, 1, 1);
  EXPECT_DOUBLE_EQ(esdf.distance(Vector3d::Zero(), &g), esdf.config().max_distance_m);
  EXPECT_TRUE(g.isZero());
  em::OccupancyGrid grid(grid_config());
  esdf.update(grid);
  EXPECT_TRUE(esdf.contains(grid.window_center_world()));
  EXPECT_FALSE(esdf.contains(Vector3d(100, 0, 0)));
  EXPECT_FALSE(esdf.contains(Vector3d(std::nan(""), 0, 0)));
  // Empty world: everything at the truncation distance.
  EXPECT_DOUBLE_EQ(esdf.distance(grid.window_center_world()), esdf.config().max_distance_m);
  em::EsdfConfig bad;
  bad.max_distance_m = 0.0;
  EXPECT_THROW(em::Esdf{bad}, earol::Error);
}
