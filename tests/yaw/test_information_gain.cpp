// The exploration term's information gain (yaw::Config::fov_information_gain) and its height
// limits (fov_z_min_m / fov_z_max_m): information_gain() against the occupancy grid's own hit
// and miss updates, and MountEntropySource against a per-cell, per-yaw brute force.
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
using earol::yaw::information_gain;
using earol::yaw::MountEntropySource;
using earol::yaw::MountVisibility;

double log_odds_at(const em::OccupancyGrid& grid, const Eigen::Vector3i& idx) {
  const double p = grid.probability_at(idx);
  return std::log(p / (1.0 - p));
}

TEST(InformationGain, EqualsTheExpectationOverTheGridsOwnUpdates) {
  // A cell driven through many states by scans that end in it (hit) or pass through it (miss);
  // at each state, the gain is H now minus the expected H after one more scan of either kind,
  // each applied to a copy of the grid by insert_scan itself.
  em::OccupancyGrid grid;
  grid.recenter(Eigen::Vector3d(0, 0, 1.0));
  const Eigen::Vector3d origin(-1.55, 0.05, 1.05);
  const Eigen::Vector3d in_cell(0.05, 0.05, 1.05);  // a cell centre at 0.1 m resolution
  const Eigen::Vector3i idx = grid.global_index(in_cell);
  const std::vector<Eigen::Vector3d> hit{in_cell}, miss{Eigen::Vector3d(1.55, 0.05, 1.05)};
  std::mt19937 rng(3);
  std::bernoulli_distribution coin(0.5);
  int checked = 0;
  for (int step = 0; step < 40; ++step) {
    if (step > 0) grid.insert_scan(origin, coin(rng) ? hit : miss);
    const double l = log_odds_at(grid, idx);
    const double p = grid.probability_at(idx);
    em::OccupancyGrid after_hit = grid, after_miss = grid;
    after_hit.insert_scan(origin, hit);
    after_miss.insert_scan(origin, miss);
    const double expected = em::binary_entropy_bits(p) -
                            p * em::binary_entropy_bits(after_hit.probability_at(idx)) -
                            (1.0 - p) * em::binary_entropy_bits(after_miss.probability_at(idx));
    EXPECT_NEAR(information_gain(l, grid.log_odds_hit(), grid.log_odds_miss(), grid.log_odds_min(),
                                 grid.log_odds_max()),
                expected, 1e-5)
        << "step " << step << " l = " << l;
    ++checked;
  }
  EXPECT_EQ(checked, 40);
  // Unknown: the largest gain; at a clamp the gain is what the other update would remove.
  const double g0 = information_gain(0.0, grid.log_odds_hit(), grid.log_odds_miss(),
                                     grid.log_odds_min(), grid.log_odds_max());
  EXPECT_GT(g0, information_gain(grid.log_odds_min(), grid.log_odds_hit(), grid.log_odds_miss(),
                                 grid.log_odds_min(), grid.log_odds_max()));
  EXPECT_GT(g0, 0.0);
}

/// The sum MountEntropySource approximates with fov_information_gain and height limits: every
/// cell of the local box with its centre in [z_min, z_max], weighted e^{−R}, valued by its
/// expected gain (unknown: the gain at l = 0), where the mount sees it.
double brute_force_gain(const em::OccupancyGrid& grid, const MountVisibility& vis,
                        const em::EntropyMapConfig& box, const Eigen::Vector3d& p, double yaw,
                        double z_min, double z_max) {
  const double res = grid.resolution();
  const Eigen::Vector3d half(0.5 * box.local_side_m, 0.5 * box.local_side_m,
                             0.5 * box.local_height_m);
  auto gain = [&](double l) {
    return information_gain(l, grid.log_odds_hit(), grid.log_odds_miss(), grid.log_odds_min(),
                            grid.log_odds_max());
  };
  double sum = 0.0;
  for (int k = static_cast<int>(std::ceil((p.z() - half.z()) / res - 0.5));
       k <= static_cast<int>(std::floor((p.z() + half.z()) / res - 0.5)); ++k) {
    const double z = (k + 0.5) * res;
    if (z < z_min || z > z_max) continue;
    for (int j = static_cast<int>(std::ceil((p.y() - half.y()) / res - 0.5));
         j <= static_cast<int>(std::floor((p.y() + half.y()) / res - 0.5)); ++j)
      for (int i = static_cast<int>(std::ceil((p.x() - half.x()) / res - 0.5));
           i <= static_cast<int>(std::floor((p.x() + half.x()) / res - 0.5)); ++i) {
        const Eigen::Vector3i idx(i, j, k);
        const Eigen::Vector3d d = grid.cell_center(idx) - p;
        if (!vis.is_visible(d, yaw)) continue;
        const double g = grid.state_at(idx) == em::CellState::kUnknown
                             ? gain(0.0)
                             : gain(log_odds_at(grid, idx));
        sum += std::exp(-box.attenuation_per_m * d.norm()) * g;
      }
  }
  return sum;
}

TEST(MountEntropySource, GainAndHeightLimitsMatchBruteForce) {
  // Random known cells (free and occupied at the clamps, intermediate log-odds from a few
  // scans), the rest unknown; cells below z = 0.2 m and above 2.0 m do not count.
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> state(0, 2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  em::OccupancyGrid grid;
  grid.recenter(Eigen::Vector3d(0, 0, 1.5));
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

  const MountVisibility vis{earol::LidarParams{}};
  const em::EntropyMapConfig box;
  earol::yaw::Config cfg;
  cfg.fov_information_gain = true;
  cfg.fov_z_min_m = 0.2;
  cfg.fov_z_max_m = 2.0;
  const MountEntropySource source(grid, vis, box, cfg), plain(grid, vis, box);
  double worst = 0.0;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.03, -0.04, 1.0), Eigen::Vector3d(1.27, 0.61, 1.52)}) {
    for (int y = 0; y < 12; ++y) {
      const double yaw = -kPi + 0.2 + y * 2.0 * kPi / 12;
      const double ref = brute_force_gain(grid, vis, box, p, yaw, cfg.fov_z_min_m, cfg.fov_z_max_m);
      const double all_heights = brute_force_gain(grid, vis, box, p, yaw, -1e9, 1e9);
      ASSERT_GT(ref, 0.1);
      ASSERT_LT(ref, 0.95 * all_heights) << "the height limits must cut something here";
      const double fast = source.sector_entropy(p, yaw);
      worst = std::max(worst, std::abs(fast - ref) / ref);
      // The entropy sum's sources of difference (test_mount_entropy_source.cpp: bins, and the
      // far-field band and blind radius taken around the body's axis instead of the sensor,
      // which sits 0.1 m ahead of it). The latter is a near-field error; with the far heights
      // cut away it is a larger share of the sum: measured worst 4.4 % at p = (0, 0, 1).
      EXPECT_NEAR(fast, ref, 0.06 * ref) << "p = " << p.transpose() << " yaw = " << yaw;
      EXPECT_NE(fast, plain.sector_entropy(p, yaw));
    }
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
  // The normaliser is the unknown box's gain without height limits: H̄ stays within [0, 1].
  EXPECT_GT(source.max_sector_entropy(), 0.0);
  EXPECT_LT(source.max_sector_entropy(), plain.max_sector_entropy());
  cfg.fov_z_max_m = cfg.fov_z_min_m;
  EXPECT_NE(cfg.problem().find("fov_z_min_m"), std::string::npos);
}

}  // namespace
