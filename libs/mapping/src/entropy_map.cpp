// Entropy map: EAROL Eq. (H_i) per cell, sector sums around the vehicle, global entropy.
#include "earol/mapping/entropy_map.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"

namespace earol::mapping {

namespace {

/// Binary entropy of the probability whose log-odds is l [bit]; symmetric in l.
double entropy_from_log_odds(double l) {
  // p = σ(l): H = log₂(1 + e^{−|l|}) + |l|·e^{−|l|}/((1 + e^{−|l|}) ln 2), numerically stable.
  const double a = std::abs(l);
  const double e = std::exp(-a);
  return (std::log1p(e) + a * e / (1.0 + e)) / std::log(2.0);
}

}  // namespace

double binary_entropy_bits(double p) {
  EAROL_CHECK(p >= 0.0 && p <= 1.0, "binary_entropy_bits: p must be in [0, 1], got " << p);
  if (p <= 0.0 || p >= 1.0) return 0.0;
  return -(p * std::log2(p) + (1.0 - p) * std::log2(1.0 - p));
}

double cell_entropy_bits(double p, double distance_m, double attenuation_per_m) {
  EAROL_CHECK(distance_m >= 0.0, "cell_entropy_bits: distance must be >= 0, got " << distance_m);
  // EAROL Eq. (H_i), with the paper's "−e^{R_i}" read as e^{−R_i} (docs/paper-notes.md).
  return std::exp(-attenuation_per_m * distance_m) * binary_entropy_bits(p);
}

void EntropyMapConfig::validate() const {
  EAROL_CHECK(local_side_m > 0.0, "entropy.local_side_m must be positive, got " << local_side_m);
  EAROL_CHECK(local_height_m > 0.0, "entropy.local_height_m must be positive, got " << local_height_m);
  EAROL_CHECK(sector_count >= 1 && sector_count <= 36000,
              "entropy.sector_count must be in [1, 36000], got " << sector_count);
  EAROL_CHECK(attenuation_per_m >= 0.0 && std::isfinite(attenuation_per_m),
              "entropy.attenuation_per_m must be >= 0, got " << attenuation_per_m);
  EAROL_CHECK(default_half_fov_rad > 0.0, "entropy.default_half_fov_rad must be positive");
  EAROL_CHECK(min_distance_m >= 0.0, "entropy.min_distance_m must be >= 0");
}

// ---------------------------------------------------------------------------------------------
SectorEntropy::SectorEntropy(const Eigen::Vector3d& center_world, std::vector<double> sector_bits)
    : center_world_(center_world), bits_(std::move(sector_bits)) {
  EAROL_CHECK(!bits_.empty(), "SectorEntropy needs at least one sector");
  prefix_.resize(bits_.size() + 1);
  prefix_[0] = 0.0;
  for (std::size_t s = 0; s < bits_.size(); ++s) prefix_[s + 1] = prefix_[s] + bits_[s];
}

double SectorEntropy::sector_width_rad() const {
  return bits_.empty() ? 0.0 : 2.0 * kPi / static_cast<double>(bits_.size());
}

double SectorEntropy::total_bits() const { return prefix_.empty() ? 0.0 : prefix_.back(); }

double SectorEntropy::prefix(double u_rad) const {
  const double w = sector_width_rad();
  const double u = std::clamp(u_rad / w, 0.0, static_cast<double>(bits_.size()));
  const std::size_t s = std::min(static_cast<std::size_t>(u), bits_.size() - 1);
  return prefix_[s] + (u - static_cast<double>(s)) * bits_[s];
}

double SectorEntropy::sum(double yaw_rad, double half_width_rad) const {
  if (bits_.empty()) return 0.0;
  EAROL_ASSERT(std::isfinite(yaw_rad) && half_width_rad >= 0.0);
  if (half_width_rad >= kPi) return total_bits();
  const double two_pi = 2.0 * kPi;
  // Start of the interval measured from −π, wrapped into [0, 2π).
  double a = std::fmod(yaw_rad - half_width_rad + kPi, two_pi);
  if (a < 0.0) a += two_pi;
  const double b = a + 2.0 * half_width_rad;
  if (b <= two_pi) return prefix(b) - prefix(a);
  return (total_bits() - prefix(a)) + prefix(b - two_pi);
}

// ---------------------------------------------------------------------------------------------
EntropyMap::EntropyMap(const EntropyMapConfig& config) : config_(config) { config_.validate(); }

SectorEntropy EntropyMap::compute_sectors(const OccupancyGrid& grid, const Eigen::Vector3d& p_world) const {
  EAROL_CHECK(p_world.allFinite(), "EntropyMap::compute_sectors: position is not finite");
  const int S = config_.sector_count;
  const double w = 2.0 * kPi / S;
  const double res = grid.resolution();
  const double lambda = config_.attenuation_per_m;
  const double min_d2 = config_.min_distance_m * config_.min_distance_m;
  std::vector<double> bits(static_cast<std::size_t>(S), 0.0);

  // Cells whose centre lies in the local box around the vehicle (5 m side, paper).
  const Eigen::Vector3d half(0.5 * config_.local_side_m, 0.5 * config_.local_side_m, 0.5 * config_.local_height_m);
  Eigen::Vector3i lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::ceil((p_world[a] - half[a]) / res - 0.5));
    hi[a] = static_cast<int>(std::floor((p_world[a] + half[a]) / res - 0.5));
  }
  const Eigen::Vector3i wmin = grid.window_min_index();
  const Eigen::Vector3i wmax = grid.window_max_index();

  for (int j = lo.y(); j <= hi.y(); ++j) {
    const double dy = (j + 0.5) * res - p_world.y();
    for (int i = lo.x(); i <= hi.x(); ++i) {
      const double dx = (i + 0.5) * res - p_world.x();
      // Sector of the column: azimuth ∈ [−π, π) of the cell centre around the vehicle.
      int s = static_cast<int>(std::floor((std::atan2(dy, dx) + kPi) / w));
      s = std::clamp(s, 0, S - 1);
      const double dh2 = dx * dx + dy * dy;
      const bool column_in = i >= wmin.x() && i <= wmax.x() && j >= wmin.y() && j <= wmax.y();
      double column_bits = 0.0;
      for (int k = lo.z(); k <= hi.z(); ++k) {
        const double dz = (k + 0.5) * res - p_world.z();
        const double r2 = dh2 + dz * dz;
        if (r2 < min_d2) continue;
        double h = 1.0;  // unknown: p = 0.5
        if (column_in && k >= wmin.z() && k <= wmax.z()) {
          const int li = i - wmin.x(), lj = j - wmin.y(), lk = k - wmin.z();
          if (grid.observed_local(li, lj, lk)) h = entropy_from_log_odds(grid.log_odds_local(li, lj, lk));
        }
        // EAROL Eq. (H_i): e^{−R_i} attenuation.
        column_bits += std::exp(-lambda * std::sqrt(r2)) * h;
      }
      bits[static_cast<std::size_t>(s)] += column_bits;
    }
  }
  return SectorEntropy(p_world, std::move(bits));
}

bool EntropyMap::update(const OccupancyGrid& grid, const Eigen::Vector3d& p_vehicle_world) {
  if (has_cache_ && cached_version_ == grid.version() && cached_.center_world() == p_vehicle_world) return false;
  cached_ = compute_sectors(grid, p_vehicle_world);
  cached_version_ = grid.version();
  has_cache_ = true;
  return true;
}

// ---------------------------------------------------------------------------------------------
double global_entropy_bits(const OccupancyGrid& grid) {
  const Eigen::Vector3i& n = grid.size_cells();
  double total = 0.0;
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        total += grid.observed_local(i, j, k) ? entropy_from_log_odds(grid.log_odds_local(i, j, k)) : 1.0;
  return total;
}

double EntropyImage::total_bits() const { return std::accumulate(bits.begin(), bits.end(), 0.0); }

EntropyImage project_entropy_2d(const OccupancyGrid& grid) {
  const Eigen::Vector3i& n = grid.size_cells();
  EntropyImage image;
  image.width = n.x();
  image.height = n.y();
  image.resolution_m = grid.resolution();
  image.min_corner_world = grid.window_min_world().head<2>();
  image.max_column_bits = static_cast<double>(n.z());
  image.bits.assign(static_cast<std::size_t>(n.x()) * n.y(), 0.0);
  // Fig. 5: "adding the entropy values of grids at the same horizontal coordinates but
  // different heights".
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        image.bits[static_cast<std::size_t>(i + n.x() * j)] +=
            grid.observed_local(i, j, k) ? entropy_from_log_odds(grid.log_odds_local(i, j, k)) : 1.0;
  return image;
}

}  // namespace earol::mapping
