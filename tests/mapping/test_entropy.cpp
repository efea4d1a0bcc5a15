// EntropyMap: EAROL Eq. (H_i) per cell, sector sums against brute force, global entropy and
// its 2-D projection, PNG output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/png.hpp"

namespace em = earol::mapping;
using Eigen::Vector3d;
using Eigen::Vector3i;

namespace {

em::OccupancyGridConfig grid_config() {
  em::OccupancyGridConfig c;
  c.resolution_m = 0.1;
  c.size_cells = Vector3i(70, 60, 30);
  return c;
}

/// Brute force: Σ e^{−R}·H(p) over the cells of the local box whose azimuth lies in [a, b)
/// (a, b measured in [−π, π)).
double brute_sector_sum(const em::OccupancyGrid& grid, const em::EntropyMapConfig& cfg,
                        const Vector3d& p, double a, double b) {
  const double res = grid.resolution();
  double sum = 0.0;
  const Vector3d half(0.5 * cfg.local_side_m, 0.5 * cfg.local_side_m, 0.5 * cfg.local_height_m);
  const Vector3i lo = grid.global_index(p - half) - Vector3i::Ones();
  const Vector3i hi = grid.global_index(p + half) + Vector3i::Ones();
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i) {
        const Vector3i g(i, j, k);
        const Vector3d d = grid.cell_center(g) - p;
        if ((d.cwiseAbs() - half).maxCoeff() > 0.0) continue;
        const double az = std::atan2(d.y(), d.x());
        const bool in = a <= b ? (az >= a && az < b) : (az >= a || az < b);  // wraps through ±π
        if (!in) continue;
        sum += em::cell_entropy_bits(grid.probability_at(g), d.norm(), cfg.attenuation_per_m);
      }
  (void)res;
  return sum;
}

}  // namespace

TEST(Entropy, BinaryEntropyClosedForms) {
  EXPECT_DOUBLE_EQ(em::binary_entropy_bits(0.5), 1.0);
  EXPECT_DOUBLE_EQ(em::binary_entropy_bits(0.0), 0.0);
  EXPECT_DOUBLE_EQ(em::binary_entropy_bits(1.0), 0.0);
  EXPECT_NEAR(em::binary_entropy_bits(0.25), 0.811278124459, 1e-12);
  EXPECT_NEAR(em::binary_entropy_bits(0.25), em::binary_entropy_bits(0.75), 1e-15);
  // EAROL Eq. (H_i) for an untouched cell: e^{−R}·1 bit.
  for (double R : {0.0, 0.5, 1.0, 2.5}) EXPECT_NEAR(em::cell_entropy_bits(0.5, R), std::exp(-R), 1e-15);
  EXPECT_THROW(em::binary_entropy_bits(1.5), earol::Error);
}

TEST(Entropy, UntouchedCellIsOneAttenuatedBitAndEvidenceDrivesItToZero) {
  em::OccupancyGridConfig cfg = grid_config();
  cfg.prob_clamp_max = 0.99999;
  cfg.prob_clamp_min = 0.00001;
  em::OccupancyGrid grid(cfg);
  grid.recenter(Vector3d::Zero());
  em::EntropyMapConfig ecfg;
  ecfg.sector_count = 36;
  em::EntropyMap map(ecfg);
  const Vector3d vehicle(0.01, 0.02, 0.03);
  // One cell, alone in its sector: the only contribution to a narrow query around it.
  const Vector3d cell(1.55, 0.05, 0.05);
  const double R = (grid.cell_center(grid.global_index(cell)) - vehicle).norm();

  // Sum of e^{−R} of all untouched cells in the sector equals the table's value.
  map.update(grid, vehicle);
  const double w = 2.0 * earol::kPi / 36.0;  // sector [0, w) holds the cell
  const double untouched = map.sector_entropy(0.5 * w, 0.5 * w);
  EXPECT_NEAR(untouched, brute_sector_sum(grid, ecfg, vehicle, 0.0, w), 1e-9);

  double previous = untouched;
  double cell_bits = std::exp(-R);
  for (int scan = 0; scan < 40; ++scan) {
    const em::InsertResult r = grid.insert_scan(cell + Vector3d(0.3, 0.0, 0.0), {cell});
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(map.update(grid, vehicle));
    const double now = map.sector_entropy(0.5 * w, 0.5 * w);
    EXPECT_LT(now, previous + 1e-12);  // evidence never adds entropy here
    previous = now;
    cell_bits = em::cell_entropy_bits(grid.probability(cell), R);
  }
  EXPECT_LT(cell_bits, 1e-3 * std::exp(-R));
  EXPECT_NEAR(grid.probability(cell), cfg.prob_clamp_max, 1e-6);
  EXPECT_FALSE(map.update(grid, vehicle));  // cached: nothing changed
}

TEST(Entropy, SectorSumsMatchBruteForce) {
  std::mt19937 rng(17);
  em::OccupancyGrid grid(grid_config());
  grid.recenter(Vector3d(0.3, -0.2, 0.5));
  std::uniform_real_distribution<double> u(-3.0, 3.0), uz(-1.0, 2.0);
  // Random observed structure: several scans from random origins.
  for (int s = 0; s < 5; ++s) {
    std::vector<Vector3d> pts;
    for (int i = 0; i < 800; ++i) pts.push_back(Vector3d(u(rng), u(rng), uz(rng)));
    ASSERT_TRUE(grid.insert_scan(Vector3d(u(rng) * 0.3, u(rng) * 0.3, 0.5), pts).ok());
  }
  em::EntropyMapConfig cfg;
  cfg.sector_count = 72;
  const em::EntropyMap map(cfg);
  const Vector3d vehicle(0.27, -0.13, 0.61);
  const em::SectorEntropy table = map.compute_sectors(grid, vehicle);
  const double w = 2.0 * earol::kPi / cfg.sector_count;
  std::uniform_int_distribution<int> sector(0, cfg.sector_count - 1), width(1, 30);
  for (int q = 0; q < 12; ++q) {
    const int s0 = sector(rng), n = width(rng);
    const double a = -earol::kPi + s0 * w;
    const double b_raw = a + n * w;
    const double b = b_raw >= earol::kPi ? b_raw - 2.0 * earol::kPi : b_raw;
    const double yaw = a + 0.5 * n * w, half = 0.5 * n * w;
    const double reference = brute_sector_sum(grid, cfg, vehicle, a, b);
    EXPECT_NEAR(table.sum(yaw, half), reference, 1e-6 * (1.0 + reference)) << "sectors " << s0 << "+" << n;
    // Shifting the yaw by a whole turn changes nothing.
    EXPECT_NEAR(table.sum(yaw + 2.0 * earol::kPi, half), table.sum(yaw, half), 1e-9);
  }
  // The whole turn is the total, which equals the brute-force sum over the local box.
  const double total = brute_sector_sum(grid, cfg, vehicle, -earol::kPi, earol::kPi);
  EXPECT_NEAR(table.sum(0.3, earol::kPi), total, 1e-6 * total);
  EXPECT_NEAR(table.total_bits(), total, 1e-6 * total);
  // A partial sector contributes in proportion: between the sums over the enclosing whole sectors.
  const double partial = table.sum(0.1 * w, 2.3 * w);
  EXPECT_GT(partial, table.sum(0.5 * w, 1.5 * w) - 1e-9);
  EXPECT_LT(partial, table.sum(0.5 * w, 3.5 * w) + 1e-9);
}

TEST(Entropy, GlobalEntropyAndProjection) {
  em::OccupancyGridConfig cfg = grid_config();
  cfg.size_cells = Vector3i(40, 30, 10);
  em::OccupancyGrid grid(cfg);
  grid.place_window(Vector3d(0.0, 0.0, 0.0));
  const double n = static_cast<double>(grid.cell_count());
  EXPECT_DOUBLE_EQ(em::global_entropy_bits(grid), n);  // all unknown: 1 bit each, unattenuated
  grid.set_box(Vector3d(1.0, 1.0, 0.0), Vector3d(2.0, 2.0, 1.0), em::CellState::kOccupied);
  std::vector<Vector3d> pts;
  for (int i = 0; i < 50; ++i) pts.push_back(Vector3d(3.9, 0.05 + 0.05 * i, 0.5));
  ASSERT_TRUE(grid.insert_scan(Vector3d(0.2, 1.0, 0.5), pts).ok());
  // Brute force over the window.
  double reference = 0.0;
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 40; ++i)
        reference += em::binary_entropy_bits(grid.probability_at(grid.window_min_index() + Vector3i(i, j, k)));
  const double global = em::global_entropy_bits(grid);
  EXPECT_NEAR(global, reference, 1e-6 * reference);
  EXPECT_LT(global, n);
  const em::EntropyImage image = em::project_entropy_2d(grid);
  ASSERT_EQ(image.width, 40);
  ASSERT_EQ(image.height, 30);
  EXPECT_NEAR(image.total_bits(), global, 1e-6 * global);
  EXPECT_DOUBLE_EQ(image.at(39, 29), 10.0);  // never observed column
  EXPECT_LT(image.at(15, 15), 10.0 * 0.5);   // inside the occupied box

  const std::string path = (std::filesystem::temp_directory_path() / "earol_test_entropy.png").string();
  em::write_entropy_png(image, path);
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in.good());
  unsigned char sig[8] = {};
  in.read(reinterpret_cast<char*>(sig), 8);
  EXPECT_EQ(sig[1], 'P');
  EXPECT_EQ(sig[2], 'N');
  EXPECT_EQ(sig[3], 'G');
  std::filesystem::remove(path);
  EXPECT_THROW(em::write_entropy_png(em::EntropyImage{}, path), earol::Error);
  EXPECT_THROW(em::write_entropy_png(image, "/nonexistent-dir/x.png"), earol::Error);
}

TEST(Entropy, ConfigValidation) {
  em::EntropyMapConfig cfg;
  cfg.sector_count = 0;
  EXPECT_THROW(em::EntropyMap{cfg}, earol::Error);
  cfg = em::EntropyMapConfig();
  cfg.local_side_m = -1.0;
  EXPECT_THROW(cfg.validate(), earol::Error);
}
