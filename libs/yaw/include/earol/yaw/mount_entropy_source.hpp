#pragma once
/// \file
/// `MountEntropySource`: the exploration term of EAROL Eq. (cost), ΣH_i with H_i of the
/// entropy Eq., summed over the cells the *tilted MID360* actually sees at a yaw, instead of
/// a fixed azimuth wedge over all heights (`EntropyMapSource`). Evaluated at each layer's own
/// planned position p(t), so the horizon's later layers score what they will see from there.
///
/// What is summed (the reference the tests check by brute force): for a vehicle flying level
/// at p with yaw ψ, over the cells whose centre lies in the entropy map's local box around p
/// (`mapping::EntropyMapConfig::local_side_m` × `local_height_m`, the paper's 5 m), skipping
/// cells closer than `min_distance_m`:
///
///     S(p, ψ) = Σ_{i visible} e^{−λ R_i} · H(p_i)
///
/// (EAROL entropy Eq., e^{−R}: docs/paper-notes.md "Yaw cost")
///
/// R_i = |x_i − p|, H the binary entropy of the cell's occupancy probability (unknown cells and
/// cells outside the grid's window: 1 bit), "visible" = `MountVisibility::is_visible(x_i − p, ψ)`
/// (elevation band of the mount, blind radius, max range). Occlusion is ignored unless
/// Config::fov_occlusion: a cell behind a wall then counts as seen, and the map's unknown
/// cells behind walls keep attracting the yaw. With fov_occlusion, a cell counts only when its
/// range from the sensor is at most the depth of its direction bin: the nearest occupied cell
/// (observed, log-odds > 0) whose angular footprint (half a cell over its range, in azimuth and
/// elevation) covers the bin, plus half a cell (the occluder's own surface is seen).
///
/// How it is fast (one histogram per position, then O(azimuth bins) per yaw):
///  1. Per grid version, every cell's entropy into a z-fastest float array (a look-up table
///     on |log-odds|, exact to < 1e-6 bit).
///  2. Per position, each cell of the box goes into a 2-D histogram over world azimuth ×
///     elevation seen from c = p + (0, 0, z_lidar) (the sensor's height; the sensor's 0.1 m
///     *horizontal* offset rotates with ψ and is ignored), weighted e^{−λR_i} (table on R²).
///  3. Per yaw, each azimuth bin a adds the part of its elevation column inside the band at
///     body azimuth (θ_a − ψ) (`MountVisibility::body_elevation_band`, tabulated at
///     construction), with a linear share of the bins cut by the band's edges.
///
/// Differences to the brute-force sum therefore come from the bin widths (the default 1° in
/// azimuth, 0.5° in elevation), the far-field band (the 0.1 m horizontal sensor offset shifts
/// directions by up to 0.1 m / R) and the blind radius taken around c. They are a few percent
/// of S on a random grid (tests/yaw/test_mount_entropy_source.cpp states the bound).
///
/// The source keeps non-owning references to the grid and the visibility model (both must
/// outlive it) and reuses mutable buffers across calls: queries are const but **not
/// thread-safe**; use one source per planning thread.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/occupancy_grid.hpp"
#include "earol/yaw/fov_band.hpp"
#include "earol/yaw/entropy_source.hpp"
#include "earol/yaw/visibility.hpp"
#include "earol/yaw/yaw_planner.hpp"

namespace earol::yaw {

/// Expected entropy reduction [bit] of one more observation of a cell with log-odds l, hit
/// with probability p = σ(l): H(l) − p·H(l + l_hit) − (1 − p)·H(l + l_miss), the updated
/// log-odds clamped to [l_min, l_max] (Config::fov_information_gain).
double information_gain(double l, double l_hit, double l_miss, double l_min, double l_max);

class MountEntropySource final : public SectorEntropySource {
 public:
  /// `box` gives the local box, λ (attenuation_per_m) and min_distance_m (as the entropy map
  /// uses them); `config` the histogram bins (Config::fov_azimuth_bins,
  /// Config::fov_elevation_bin_deg). Throws earol::Error on invalid values.
  MountEntropySource(const mapping::OccupancyGrid& grid, const MountVisibility& visibility,
                     const mapping::EntropyMapConfig& box = mapping::EntropyMapConfig(),
                     const Config& config = Config());

  double sector_entropy(const Eigen::Vector3d& p_world, double yaw_rad) const override;
  void sector_entropies(const Eigen::Vector3d& p_world, double yaw0_rad, double dyaw_rad, int count,
                        double* out) const override;
  /// The largest S of a fully unknown box over all yaws [bit] (H̄ = S / this).
  double max_sector_entropy() const override { return max_bits_; }

  /// Forget the cached cell entropies (they are otherwise refreshed when grid.version()
  /// changes).
  void invalidate() const { cached_version_valid_ = false; }

  int azimuth_bins() const { return azimuth_bins_; }
  int elevation_bins() const { return elevation_bins_; }

 private:
  void refresh_cell_entropy() const;
  void build_histogram(const Eigen::Vector3d& p_world, bool all_unknown) const;
  double sum_in_band(double yaw_rad) const;
  double cell_entropy_from_log_odds(float l) const;

  const mapping::OccupancyGrid& grid_;
  const MountVisibility& visibility_;
  mapping::EntropyMapConfig box_;
  int azimuth_bins_ = 0;
  double azimuth_bin_rad_ = 0.0;
  double elevation_bin_rad_ = 0.0;
  double elevation_min_rad_ = 0.0;  ///< lower edge of the histogram's first elevation bin
  int elevation_bins_ = 0;
  double lidar_z_m_ = 0.0;      ///< sensor height over the body origin [m]
  double min_range2_m2_ = 0.0;  ///< (blind radius)² around c [m²]
  double max_range2_m2_ = 0.0;
  double max_bits_ = 0.0;
  bool occlusion_ = false;
  bool gain_ = false;            ///< Config::fov_information_gain
  double unknown_value_ = 1.0;   ///< value of an unknown cell: H = 1 bit, or its expected gain
  double z_min_m_ = -1e9, z_max_m_ = 1e9;  ///< Config::fov_z_min_m / fov_z_max_m
  std::vector<float> gain_lut_;  ///< expected gain over signed log-odds
  double gain_lut_lo_ = 0.0, gain_lut_scale_ = 0.0;

  // Tables built at construction.
  FovBand band_;  ///< the mount's band per body azimuth, in elevation bins
  std::vector<float> entropy_lut_;    ///< H over |log-odds| ∈ [0, lut_max]
  double entropy_lut_scale_ = 0.0;    ///< samples per unit log-odds
  std::vector<float> weight_lut_;     ///< e^{−λ√s} over s = R² ∈ [0, weight_lut_max]
  double weight_lut_scale_ = 0.0;     ///< samples per m²
  std::vector<std::int16_t> elevation_lut_;  ///< histogram bin of tan(elevation)
  double tan_lo_ = 0.0, tan_hi_ = 0.0, tan_scale_ = 0.0;

  // Reused per-call buffers (docs/design.md, code style 10).
  mutable std::vector<float> cell_entropy_;  ///< window cells, index (ly·nx + lx)·nz + lz
  mutable std::uint64_t cached_version_ = 0;
  mutable bool cached_version_valid_ = false;
  mutable Eigen::Vector3i cached_window_min_ = Eigen::Vector3i::Zero();
  mutable std::vector<double> histogram_;  ///< azimuth-major, elevation_bins_ per azimuth
  mutable std::vector<float> depth_;       ///< fov_occlusion: per bin, the range seen up to [m]
  mutable std::vector<double> prefix_;     ///< per azimuth: elevation_bins_ + 1 prefix sums
  mutable std::vector<double> dz_weight2_, dz_view_;
  mutable Eigen::Vector3d histogram_p_ = Eigen::Vector3d::Constant(1e300);
  mutable bool histogram_valid_ = false;
};

}  // namespace earol::yaw
