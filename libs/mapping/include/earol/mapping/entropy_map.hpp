#pragma once
/// \file
/// Information entropy of the occupancy grid (EAROL section V-B, Eq. for H_i):
///
///   H_i = e^{−R_i} · [ −p_i log₂ p_i − (1 − p_i) log₂(1 − p_i) ]
///
/// with R_i the distance of cell i to the vehicle [m]. docs/paper-notes.md: the paper's "−e^{R_i}"
/// is read as the attenuation e^{−R_i}. The yaw planner sums H_i inside a sector of polar
/// angle (azimuth) around the vehicle over the 5 m local map centred on it; the sums are
/// precomputed per sector (`SectorEntropy`) so that one query is a few additions.
///
/// For the paper's Fig. 5 (global entropy over task steps) the same bits are summed without
/// attenuation over a fixed global grid (`global_entropy_bits`), and projected onto the
/// ground plane by summing over heights (`project_entropy_2d`, written by png.hpp).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "earol/mapping/occupancy_grid.hpp"

namespace earol::mapping {

/// Binary entropy of an occupancy probability [bit]: 1 at p = 0.5, 0 at p ∈ {0, 1}.
double binary_entropy_bits(double p);

/// EAROL Eq. (H_i): attenuated entropy of one cell at distance distance_m [bit].
double cell_entropy_bits(double p, double distance_m, double attenuation_per_m = 1.0);

/// Parameters of `EntropyMap`.
struct EntropyMapConfig {
  double local_side_m = 5.0;            ///< side of the local cube centred on the vehicle [m] (paper: 5 m)
  double local_height_m = 5.0;          ///< vertical side of the local box [m]
  int sector_count = 360;               ///< azimuth bins over 2π (1° each)
  double attenuation_per_m = 1.0;       ///< λ in e^{−λ R}; 1 is the paper's e^{−R}
  double default_half_fov_rad = 0.7854; ///< half width of a sector query without an explicit width (45°)
  double min_distance_m = 0.0;          ///< cells closer than this to the vehicle are skipped

  void validate() const;
};

/// Entropy summed per azimuth sector around one position: the precomputed table the yaw
/// planner queries. A value type, so a planner can hold one per trajectory layer.
class SectorEntropy {
 public:
  SectorEntropy() = default;
  SectorEntropy(const Eigen::Vector3d& center_world, std::vector<double> sector_bits);

  const Eigen::Vector3d& center_world() const { return center_world_; }
  int sector_count() const { return static_cast<int>(bits_.size()); }
  double sector_width_rad() const;
  /// Entropy of sector s [bit]; sector s spans azimuth [−π + s·w, −π + (s+1)·w).
  double sector(int s) const { return bits_.at(static_cast<std::size_t>(s)); }
  const std::vector<double>& sectors() const { return bits_; }
  double total_bits() const;

  /// Sum of H_i with azimuth in [yaw − half_width, yaw + half_width) [bit]. Exact when both
  /// ends fall on sector boundaries; a partial sector contributes in proportion to its
  /// overlap. Wraps around ±π; half_width ≥ π gives the total. O(1) via prefix sums.
  double sum(double yaw_rad, double half_width_rad) const;

 private:
  double prefix(double angle_from_minus_pi_rad) const;  ///< integral from −π, fractional bins

  Eigen::Vector3d center_world_ = Eigen::Vector3d::Zero();
  std::vector<double> bits_;
  std::vector<double> prefix_;  ///< prefix_[s] = Σ_{t<s} bits_[t]
};

/// The entropy map around the vehicle: caches the vehicle's `SectorEntropy` and recomputes it
/// only when the grid (its version) or the vehicle position changed.
class EntropyMap {
 public:
  explicit EntropyMap(const EntropyMapConfig& config = EntropyMapConfig());

  const EntropyMapConfig& config() const { return config_; }

  /// Compute the sector table around p_world from the grid (unknown cells count as p = 0.5,
  /// cells outside the grid's window as unknown). About one pass over the local box.
  SectorEntropy compute_sectors(const OccupancyGrid& grid, const Eigen::Vector3d& p_world) const;

  /// Refresh the cached table around the vehicle; returns true when it was recomputed.
  bool update(const OccupancyGrid& grid, const Eigen::Vector3d& p_vehicle_world);

  /// The cached table (empty before the first update).
  const SectorEntropy& vehicle_sectors() const { return cached_; }
  /// Entropy in the sector centred on yaw_rad with the given half width [bit] (cached table).
  double sector_entropy(double yaw_rad, double half_width_rad) const { return cached_.sum(yaw_rad, half_width_rad); }
  double sector_entropy(double yaw_rad) const { return cached_.sum(yaw_rad, config_.default_half_fov_rad); }
  /// Attenuated entropy of the whole local box around the vehicle [bit].
  double local_entropy_bits() const { return cached_.total_bits(); }

 private:
  EntropyMapConfig config_;
  SectorEntropy cached_;
  std::uint64_t cached_version_ = 0;
  bool has_cache_ = false;
};

/// Unattenuated entropy Σ H(p_i) over every cell of the grid's window [bit] (unknown = 1 bit):
/// the global map entropy of the paper's Fig. 5 when the grid is a fixed global grid.
double global_entropy_bits(const OccupancyGrid& grid);

/// 2-D entropy image: per (x, y) column the sum of the cells' entropy over all heights [bit].
struct EntropyImage {
  int width = 0;                                          ///< cells along x
  int height = 0;                                         ///< cells along y
  double resolution_m = 0.0;                              ///< pixel edge [m]
  Eigen::Vector2d min_corner_world = Eigen::Vector2d::Zero();  ///< world (x, y) of pixel (0, 0)'s corner
  double max_column_bits = 0.0;                           ///< upper bound: all cells unknown
  std::vector<double> bits;                               ///< row-major, index x + width·y

  double at(int x, int y) const { return bits.at(static_cast<std::size_t>(x + width * y)); }
  double total_bits() const;
};

/// Project the unattenuated entropy of the grid's window onto the ground plane (Fig. 5).
EntropyImage project_entropy_2d(const OccupancyGrid& grid);

}  // namespace earol::mapping
