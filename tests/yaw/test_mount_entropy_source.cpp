// MountEntropySource (the entropy term through the tilted MID360's field of view) against a
// brute-force sum over every cell with MountVisibility::is_visible per cell and yaw.
#include <gtest/gtest.h>

#include <random>

#include "earol/core/platform.hpp"
#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/occupancy_grid.hpp"
#include "earol/yaw/angles.hpp"
#include "earol/yaw/mount_entropy_source.hpp"

namespace {

namespace em = earol::mapping;
using earol::kPi;
using earol::yaw::MountEntropySource;
using earol::yaw::MountVisibility;

/// Whether the segment from the sensor to the centre of `idx` crosses an occupied cell before
/// it (ray marching at a tenth of a cell): the occlusion the depth buffer approximates.
bool occluded(const em::OccupancyGrid& grid, const Eigen::Vector3d& sensor, const Eigen::Vector3i& idx) {
  const Eigen::Vector3d target = grid.cell_center(idx);
  const double len = (target - sensor).norm();
  const double step = 0.1 * grid.resolution();
  for (double s = 0.0; s < len; s += step) {
    const Eigen::Vector3d q = sensor + (target - sensor) * (s / len);
    const Eigen::Vector3i c = grid.global_index(q);
    if (c == idx) return false;  // reached the cell itself
    if (grid.state_at(c) == em::CellState::kOccupied) return true;
  }
  return false;
}

/// The sum MountEntropySource approximates (its header): every cell of the local box, e^{−R}·H
/// where the mount sees it; with `occlusion`, only cells the sensor sees past every occupied
/// cell (the sensor at the mount's height over p, its horizontal offset ignored, as
/// MountEntropySource does with Config::fov_occlusion).
double brute_force(const em::OccupancyGrid& grid, const MountVisibility& vis,
                   const em::EntropyMapConfig& box, const Eigen::Vector3d& p, double yaw,
                   bool occlusion = false) {
  const double res = grid.resolution();
  const Eigen::Vector3d sensor = p + Eigen::Vector3d(0, 0, vis.T_body_lidar().translation().z());
  const Eigen::Vector3d half(0.5 * box.local_side_m, 0.5 * box.local_side_m,
                             0.5 * box.local_height_m);
  double sum = 0.0;
  for (int k = static_cast<int>(std::ceil((p.z() - half.z()) / res - 0.5));
       k <= static_cast<int>(std::floor((p.z() + half.z()) / res - 0.5)); ++k)
    for (int j = static_cast<int>(std::ceil((p.y() - half.y()) / res - 0.5));
         j <= static_cast<int>(std::floor((p.y() + half.y()) / res - 0.5)); ++j)
      for (int i = static_cast<int>(std::ceil((p.x() - half.x()) / res - 0.5));
           i <= static_cast<int>(std::floor((p.x() + half.x()) / res - 0.5)); ++i) {
        const Eigen::Vector3i idx(i, j, k);
        const Eigen::Vector3d d = grid.cell_center(idx) - p;
        if (!vis.is_visible(d, yaw)) continue;
        if (occlusion && occluded(grid, sensor, idx)) continue;
        const double h = grid.state_at(idx) == em::CellState::kUnknown
                             ? 1.0
                             : em::binary_entropy_bits(grid.probability_at(idx));
        sum += std::exp(-box.attenuation_per_m * d.norm()) * h;
      }
  return sum;
}

/// The default 100 × 100 × 40 grid at 0.1 m around (0, 0, 1.5): random known cells (free and
/// occupied at the clamps) and a few scans for intermediate log-odds; the rest unknown.
em::OccupancyGrid random_grid(std::mt19937& rng) {
  em::OccupancyGrid grid;
  grid.recenter(Eigen::Vector3d(0, 0, 1.5));
  std::uniform_int_distribution<int> state(0, 2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3i lo = grid.window_min_index(), hi = grid.window_max_index();
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i)
        if (u(rng) < 0.5)
          grid.set_cell(Eigen::Vector3i(i, j, k), static_cast<em::CellState>(state(rng)));
  std::vector<Eigen::Vector3d> pts;
  for (int n = 0; n < 3000; ++n) {
    const double a = 2.0 * kPi * u(rng);
    pts.emplace_back(4.0 * std::cos(a), 4.0 * std::sin(a), 3.0 * u(rng));
  }
  grid.insert_scan(Eigen::Vector3d(0.3, -0.2, 1.2), pts);
  return grid;
}

TEST(MountEntropySource, MatchesBruteForceWithinBinningTolerance) {
  std::mt19937 rng(5);
  const em::OccupancyGrid grid = random_grid(rng);
  const MountVisibility vis{earol::LidarParams{}};
  const em::EntropyMapConfig box;
  const MountEntropySource source(grid, vis, box);
  double worst_rel = 0.0, sum_rel = 0.0;
  int n = 0;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.03, -0.04, 1.0),
                                   Eigen::Vector3d(1.27, 0.61, 1.52),
                                   Eigen::Vector3d(-3.5, 2.2, 0.8)}) {  // box leaves the window
    std::vector<double> fast(24);
    source.sector_entropies(p, -kPi + 0.1, 2.0 * kPi / 24, 24, fast.data());
    for (int y = 0; y < 24; ++y) {
      const double yaw = -kPi + 0.1 + y * 2.0 * kPi / 24;
      const double ref = brute_force(grid, vis, box, p, yaw);
      ASSERT_GT(ref, 1.0);
      const double rel = std::abs(fast[static_cast<std::size_t>(y)] - ref) / ref;
      worst_rel = std::max(worst_rel, rel);
      sum_rel += rel;
      ++n;
      // Tolerance 4 %: 1° × 0.5° bins with a linear share at the band's edges (≲ 0.5 %), and
      // the far-field band seen from the body origin at the sensor's height: the sensor sits
      // 0.10 m ahead of it, which shifts a cell at R by up to 0.1/R rad (6° at 1 m) across the
      // band's edges; the e^{−R}-weighted mass is mostly at R ≈ 1 … 2.5 m. Measured on this
      // grid: worst ≈ 2.2 %, mean ≈ 1 %.
      EXPECT_LT(rel, 0.04) << "p = " << p.transpose() << " yaw = " << yaw << " fast "
                           << fast[static_cast<std::size_t>(y)] << " brute " << ref;
      EXPECT_NEAR(source.sector_entropy(p, yaw), fast[static_cast<std::size_t>(y)], 1e-9);
    }
  }
  EXPECT_LT(sum_rel / n, 0.02) << "worst " << worst_rel;
  RecordProperty("worst_relative_error", std::to_string(worst_rel));
  RecordProperty("mean_relative_error", std::to_string(sum_rel / n));
}

TEST(MountEntropySource, TheBackwardBandSeesOnlyTheGround) {
  // Everything known (free) except the air behind the vehicle above its altitude (x < 0,
  // z > 1.2 m). Facing +x the backward band (−72°…−13°) looks only at the known ground behind:
  // almost nothing to gain. Facing −x the forward band (−32°…+27°) reaches into that air.
  // A ±45° wedge over all heights would score both yaws' own halves the same way.
  em::OccupancyGrid grid;
  grid.recenter(Eigen::Vector3d(0, 0, 1.5));
  grid.set_box(Eigen::Vector3d(-6, -6, -1), Eigen::Vector3d(6, 6, 4), em::CellState::kFree);
  for (int k = -10; k < 40; ++k)
    for (int j = -60; j < 60; ++j)
      for (int i = -60; i < 0; ++i)
        if ((k + 0.5) * 0.1 > 1.2) grid.set_cell(Eigen::Vector3i(i, j, k), em::CellState::kUnknown);
  const MountVisibility vis{earol::LidarParams{}};
  const MountEntropySource source(grid, vis);
  const Eigen::Vector3d p(0.02, 0.01, 1.0);
  const double facing_ahead = source.sector_entropy(p, 0.0);
  const double facing_back = source.sector_entropy(p, kPi);
  const double ref_ahead = brute_force(grid, vis, em::EntropyMapConfig(), p, 0.0);
  const double ref_back = brute_force(grid, vis, em::EntropyMapConfig(), p, kPi);
  // Free cells at the clamp still hold H(0.12) ≈ 0.53 bit, so the unknown air adds on top.
  EXPECT_GT(ref_back - ref_ahead, 0.05 * ref_ahead);  // the geometry the test is about
  EXPECT_NEAR(facing_back - facing_ahead, ref_back - ref_ahead, 0.25 * (ref_back - ref_ahead));
  EXPECT_NEAR(facing_back, ref_back, 0.04 * ref_back);
  EXPECT_NEAR(facing_ahead, ref_ahead, 0.04 * ref_ahead);
}

TEST(MountEntropySource, NormaliserIsTheUnknownBoxAndTheCacheFollowsTheGrid) {
  em::OccupancyGrid grid;  // all unknown
  grid.recenter(Eigen::Vector3d(0, 0, 1.5));
  const MountVisibility vis{earol::LidarParams{}};
  const MountEntropySource source(grid, vis);
  const Eigen::Vector3d p(0.031, 0.042, 1.013);
  double best = 0.0;
  for (double yaw = -kPi; yaw < kPi; yaw += 0.01) best = std::max(best, source.sector_entropy(p, yaw));
  // The normaliser is taken at one sub-cell offset; elsewhere the box holds a slightly
  // different set of cells.
  EXPECT_NEAR(best / source.max_sector_entropy(), 1.0, 0.01);
  // A change of the grid is seen on the next query (version-keyed cache).
  const double before = source.sector_entropy(p, 0.0);
  EXPECT_NEAR(before, brute_force(grid, vis, em::EntropyMapConfig(), p, 0.0), 0.04 * before);
  grid.set_box(Eigen::Vector3d(0.5, -1, 0), Eigen::Vector3d(2.5, 1, 2), em::CellState::kFree);
  const double after = source.sector_entropy(p, 0.0);
  EXPECT_LT(after, 0.97 * before);  // free cells at the clamp still hold H(0.12) ≈ 0.53 bit
  EXPECT_NEAR(after, brute_force(grid, vis, em::EntropyMapConfig(), p, 0.0), 0.04 * after);
  // Bad bins are named.
  earol::yaw::Config cfg;
  cfg.fov_azimuth_bins = 3;
  EXPECT_THROW(MountEntropySource(grid, vis, em::EntropyMapConfig(), cfg), earol::Error);
  EXPECT_NE(cfg.problem().find("fov_azimuth_bins"), std::string::npos);
  cfg.fov_azimuth_bins = 360;
  cfg.fov_elevation_bin_deg = 0.0;
  EXPECT_NE(cfg.problem().find("fov_elevation_bin_deg"), std::string::npos);
}

}  // namespace

// A wall 1.5 m ahead, unknown space behind it: with Config::fov_occlusion the cells behind the
// wall no longer count, as a ray-marched brute force says; looking away, nothing changes.
TEST(MountEntropySource, OcclusionMatchesRayMarchedBruteForce) {
  em::OccupancyGrid grid;
  grid.recenter(Eigen::Vector3d(0, 0, 1.5));
  const Eigen::Vector3d p(0.03, -0.04, 1.0);
  const double res = grid.resolution();
  const Eigen::Vector3i lo = grid.window_min_index(), hi = grid.window_max_index();
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i) {
        const double x = (i + 0.5) * res;
        if (x > p.x() + 1.5 && x < p.x() + 1.6)
          grid.set_cell(Eigen::Vector3i(i, j, k), em::CellState::kOccupied);
        else if (x > p.x() - 0.5 && x < p.x() + 1.5)
          grid.set_cell(Eigen::Vector3i(i, j, k), em::CellState::kFree);
      }
  const MountVisibility vis{earol::LidarParams{}};
  const em::EntropyMapConfig box;
  earol::yaw::Config with;
  with.fov_occlusion = true;
  const MountEntropySource plain(grid, vis, box), occluding(grid, vis, box, with);
  const double ahead_plain = plain.sector_entropy(p, 0.0);
  const double ahead = occluding.sector_entropy(p, 0.0);
  const double ref_ahead = brute_force(grid, vis, box, p, 0.0, true);
  EXPECT_NEAR(ahead_plain, brute_force(grid, vis, box, p, 0.0), 0.04 * ahead_plain);
  EXPECT_NEAR(ahead, ref_ahead, 0.08 * ref_ahead) << "plain " << ahead_plain;
  EXPECT_LT(ref_ahead, 0.9 * ahead_plain);  // the wall hides a fifth of what lies ahead
  EXPECT_LT(ahead, 0.9 * ahead_plain);
  // Facing away: the mount's backward band still sees the ground beyond the wall (at the
  // body's back), partly hidden by it.
  const double back_plain = plain.sector_entropy(p, kPi), back = occluding.sector_entropy(p, kPi);
  const double ref_back = brute_force(grid, vis, box, p, kPi, true);
  EXPECT_NEAR(back, ref_back, 0.08 * ref_back) << "plain " << back_plain;
  EXPECT_LE(back, back_plain);
}
