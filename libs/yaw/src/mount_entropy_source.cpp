#include "earol/yaw/mount_entropy_source.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"
#include "earol/yaw/angles.hpp"

namespace earol::yaw {
namespace {
constexpr int kEntropyLutSize = 4096;  ///< linear interpolation: error < 1e-7 bit
constexpr int kWeightLutSize = 16384;  ///< linear interpolation: relative error < 1e-4
constexpr int kElevationLutSize = 16384;

/// Binary entropy of p = σ(l) [bit], numerically stable for large |l|.
double entropy_of_log_odds(double l) {
  const double a = std::abs(l);
  const double e = std::exp(-a);
  return (std::log1p(e) + a * e / (1.0 + e)) / std::log(2.0);
}
}  // namespace

double information_gain(double l, double l_hit, double l_miss, double l_min, double l_max) {
  const double p = 1.0 / (1.0 + std::exp(-l));
  return entropy_of_log_odds(l) - p * entropy_of_log_odds(std::clamp(l + l_hit, l_min, l_max)) -
         (1.0 - p) * entropy_of_log_odds(std::clamp(l + l_miss, l_min, l_max));
}

MountEntropySource::MountEntropySource(const mapping::OccupancyGrid& grid,
                                       const MountVisibility& visibility,
                                       const mapping::EntropyMapConfig& box, const Config& config)
    : grid_(grid), visibility_(visibility), box_(box) {
  box_.validate();
  const std::string problem = config.problem();
  EAROL_CHECK(problem.empty(), problem);
  azimuth_bins_ = config.fov_azimuth_bins;
  azimuth_bin_rad_ = 2.0 * kPi / azimuth_bins_;
  elevation_bin_rad_ = deg_to_rad(config.fov_elevation_bin_deg);
  occlusion_ = config.fov_occlusion;
  lidar_z_m_ = visibility.T_body_lidar().translation().z();
  min_range2_m2_ = square(visibility.min_range_m());
  max_range2_m2_ = square(visibility.max_range_m());

  // The band of the mount per body azimuth (far field), and the elevation span it covers.
  band_ = make_fov_band(visibility, elevation_bin_rad_, "MountEntropySource");
  elevation_min_rad_ = band_.elevation_min_rad;
  elevation_bins_ = band_.elevation_bins;

  // tan(elevation) → histogram bin (the cells' elevations without an atan per cell).
  tan_lo_ = std::tan(elevation_min_rad_);
  tan_hi_ = std::tan(std::min(elevation_min_rad_ + elevation_bins_ * elevation_bin_rad_,
                              deg_to_rad(89.5)));
  tan_scale_ = kElevationLutSize / (tan_hi_ - tan_lo_);
  elevation_lut_.resize(kElevationLutSize);
  for (int m = 0; m < kElevationLutSize; ++m) {
    const double el = std::atan(tan_lo_ + (m + 0.5) / tan_scale_);
    const int b = static_cast<int>(std::floor((el - elevation_min_rad_) / elevation_bin_rad_));
    elevation_lut_[m] = static_cast<std::int16_t>(std::clamp(b, 0, elevation_bins_ - 1));
  }

  // e^{−λ√s} over s = R² up to the box's corner.
  const double half_side = 0.5 * box_.local_side_m, half_height = 0.5 * box_.local_height_m;
  const double res = grid.resolution();
  const double s_max = 2.0 * square(half_side + res) + square(half_height + res);
  weight_lut_scale_ = (kWeightLutSize - 1) / s_max;
  weight_lut_.resize(kWeightLutSize + 1);
  for (int m = 0; m <= kWeightLutSize; ++m)
    weight_lut_[m] =
        static_cast<float>(std::exp(-box_.attenuation_per_m * std::sqrt(m / weight_lut_scale_)));

  // Binary entropy over |log-odds| up to the grid's clamps.
  const double l_max = std::max(std::abs(grid.log_odds_min()), std::abs(grid.log_odds_max())) + 1.0;
  entropy_lut_scale_ = (kEntropyLutSize - 1) / l_max;
  entropy_lut_.resize(kEntropyLutSize + 1);
  for (int m = 0; m <= kEntropyLutSize; ++m)
    entropy_lut_[m] = static_cast<float>(entropy_of_log_odds(m / entropy_lut_scale_));
  // Expected information gain of one more observation over signed log-odds (hit and miss
  // updates differ, so it is not symmetric), with the grid's clamps.
  gain_ = config.fov_information_gain;
  if (gain_) {
    const double l_lo = grid.log_odds_min(), l_hi = grid.log_odds_max();
    gain_lut_lo_ = l_lo - 1.0;
    gain_lut_scale_ = (kEntropyLutSize - 1) / (l_hi - l_lo + 2.0);
    gain_lut_.resize(kEntropyLutSize + 1);
    for (int m = 0; m <= kEntropyLutSize; ++m)
      gain_lut_[m] = static_cast<float>(
          information_gain(gain_lut_lo_ + m / gain_lut_scale_, grid.log_odds_hit(),
                           grid.log_odds_miss(), l_lo, l_hi));
    unknown_value_ = information_gain(0.0, grid.log_odds_hit(), grid.log_odds_miss(), l_lo, l_hi);
  }

  histogram_.assign(static_cast<std::size_t>(azimuth_bins_) * elevation_bins_, 0.0);
  prefix_.assign(static_cast<std::size_t>(azimuth_bins_) * (elevation_bins_ + 1), 0.0);

  // Normaliser: a fully unknown box, the best yaw (at a generic sub-cell offset: at a cell
  // centre the box's faces would pass through cell centres).
  // Without the height limits: they cut the box differently at every altitude.
  build_histogram(Eigen::Vector3d(0.31, 0.42, 0.13) * res, true);
  max_bits_ = 0.0;
  for (int k = 0; k < 2 * kBandSamples; ++k)
    max_bits_ = std::max(max_bits_, sum_in_band(-kPi + k * (kPi / kBandSamples)));
  histogram_valid_ = false;
  z_min_m_ = config.fov_z_min_m;
  z_max_m_ = config.fov_z_max_m;
}

double MountEntropySource::cell_entropy_from_log_odds(float l) const {
  if (gain_) {
    const double x = std::clamp((static_cast<double>(l) - gain_lut_lo_) * gain_lut_scale_, 0.0,
                                static_cast<double>(kEntropyLutSize - 1));
    const int m = static_cast<int>(x);
    return gain_lut_[m] + (x - m) * (gain_lut_[m + 1] - gain_lut_[m]);
  }
  const double x = std::min(std::abs(static_cast<double>(l)) * entropy_lut_scale_,
                            static_cast<double>(kEntropyLutSize - 1));
  const int m = static_cast<int>(x);
  const double f = x - m;
  return entropy_lut_[m] + f * (entropy_lut_[m + 1] - entropy_lut_[m]);
}

void MountEntropySource::refresh_cell_entropy() const {
  if (cached_version_valid_ && cached_version_ == grid_.version() &&
      cached_window_min_ == grid_.window_min_index())
    return;
  const Eigen::Vector3i n = grid_.size_cells();
  cell_entropy_.resize(static_cast<std::size_t>(n.x()) * n.y() * n.z());
  for (int lz = 0; lz < n.z(); ++lz) {
    for (int ly = 0; ly < n.y(); ++ly) {
      for (int lx = 0; lx < n.x(); ++lx) {
        const float h = grid_.observed_local(lx, ly, lz)
                            ? static_cast<float>(cell_entropy_from_log_odds(
                                  grid_.log_odds_local(lx, ly, lz)))
                            : static_cast<float>(unknown_value_);  // unknown: p = 0.5
        cell_entropy_[(static_cast<std::size_t>(ly) * n.x() + lx) * n.z() + lz] = h;
      }
    }
  }
  cached_version_ = grid_.version();
  cached_window_min_ = grid_.window_min_index();
  cached_version_valid_ = true;
  histogram_valid_ = false;
}

void MountEntropySource::build_histogram(const Eigen::Vector3d& p_world, bool all_unknown) const {
  const int E = elevation_bins_;
  std::fill(histogram_.begin(), histogram_.end(), 0.0);
  const double res = grid_.resolution();
  const double c_z = p_world.z() + lidar_z_m_;  // directions are taken from the sensor's height
  const Eigen::Vector3d half(0.5 * box_.local_side_m, 0.5 * box_.local_side_m,
                             0.5 * box_.local_height_m);
  Eigen::Vector3i lo, hi;  // cells whose centre lies in the local box (as EntropyMap)
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::ceil((p_world[a] - half[a]) / res - 0.5));
    hi[a] = static_cast<int>(std::floor((p_world[a] + half[a]) / res - 0.5));
  }
  const int nz_box = hi.z() - lo.z() + 1;
  if (nz_box <= 0) return;
  dz_weight2_.resize(static_cast<std::size_t>(nz_box));
  dz_view_.resize(static_cast<std::size_t>(nz_box));
  for (int k = 0; k < nz_box; ++k) {
    const double z = (lo.z() + k + 0.5) * res;
    dz_weight2_[k] = square(z - p_world.z());
    dz_view_[k] = z - c_z;
  }
  const Eigen::Vector3i wmin = grid_.window_min_index();
  const Eigen::Vector3i n = grid_.size_cells();
  const double min_d2 = square(box_.min_distance_m);
  // Config::fov_z_min_m / fov_z_max_m: the box's heights whose cell centres count.
  const int k_count_lo = static_cast<int>(std::max(-1e8, std::ceil(z_min_m_ / res - 0.5))) - lo.z();
  const int k_count_hi = static_cast<int>(std::min(1e8, std::floor(z_max_m_ / res - 0.5))) - lo.z();
  const double s_limit = static_cast<double>(kWeightLutSize - 1);

  // Occlusion: the depth buffer of the occupied cells (their angular footprints), first.
  const bool occlude = occlusion_ && !all_unknown;
  if (occlude) {
    depth_.assign(static_cast<std::size_t>(azimuth_bins_) * E, std::numeric_limits<float>::infinity());
    for (int j = lo.y(); j <= hi.y(); ++j) {
      const double dy = (j + 0.5) * res - p_world.y();
      for (int i = lo.x(); i <= hi.x(); ++i) {
        const int lx = i - wmin.x(), ly = j - wmin.y();
        if (lx < 0 || lx >= n.x() || ly < 0 || ly >= n.y()) continue;
        const double dx = (i + 0.5) * res - p_world.x();
        const double rh2 = dx * dx + dy * dy;
        if (rh2 < 1e-12) continue;
        const double rh = std::sqrt(rh2);
        const double az = std::atan2(dy, dx) + kPi;
        for (int k = 0; k < nz_box; ++k) {
          const int lz = lo.z() + k - wmin.z();
          if (lz < 0 || lz >= n.z() || !grid_.observed_local(lx, ly, lz) || grid_.log_odds_local(lx, ly, lz) <= 0.0f)
            continue;
          const double dz = dz_view_[k];
          const double r_view = std::sqrt(rh2 + dz * dz);
          const double el = std::atan2(dz, rh);
          const double half_az = 0.5 * res / rh, half_el = 0.5 * res / r_view;
          const int a0 = static_cast<int>(std::floor((az - half_az) / azimuth_bin_rad_));
          const int a1 = static_cast<int>(std::floor((az + half_az) / azimuth_bin_rad_));
          const int b0 = std::max(0, static_cast<int>(std::floor((el - half_el - elevation_min_rad_) / elevation_bin_rad_)));
          const int b1 = std::min(E - 1, static_cast<int>(std::floor((el + half_el - elevation_min_rad_) / elevation_bin_rad_)));
          const float d = static_cast<float>(r_view + 0.5 * res);
          for (int aa = a0; aa <= a1; ++aa) {
            const int wrapped = ((aa % azimuth_bins_) + azimuth_bins_) % azimuth_bins_;
            float* col = depth_.data() + static_cast<std::size_t>(wrapped) * E;
            for (int b = b0; b <= b1; ++b) col[b] = std::min(col[b], d);
          }
        }
      }
    }
  }

  for (int j = lo.y(); j <= hi.y(); ++j) {
    const double dy = (j + 0.5) * res - p_world.y();
    for (int i = lo.x(); i <= hi.x(); ++i) {
      const double dx = (i + 0.5) * res - p_world.x();
      const double rh2 = dx * dx + dy * dy;
      if (rh2 < 1e-12) continue;  // straight above/below: outside every band of the mount
      const double inv_rh = 1.0 / std::sqrt(rh2);
      int a = static_cast<int>(std::floor((std::atan2(dy, dx) + kPi) / azimuth_bin_rad_));
      a = std::clamp(a, 0, azimuth_bins_ - 1);
      double* column_hist = histogram_.data() + static_cast<std::size_t>(a) * E;
      const int lx = i - wmin.x(), ly = j - wmin.y();
      const float* column_h =
          !all_unknown && lx >= 0 && lx < n.x() && ly >= 0 && ly < n.y()
              ? cell_entropy_.data() + (static_cast<std::size_t>(ly) * n.x() + lx) * n.z()
              : nullptr;
      // Only the heights whose elevation can fall in the histogram.
      const double rh = rh2 * inv_rh;
      const int k0 = std::max(
          {0, k_count_lo, static_cast<int>(std::ceil((c_z + tan_lo_ * rh) / res - 0.5)) - lo.z()});
      const int k1 = std::min(
          {nz_box - 1, k_count_hi, static_cast<int>(std::floor((c_z + tan_hi_ * rh) / res - 0.5)) - lo.z()});
      for (int k = k0; k <= k1; ++k) {
        const double dz = dz_view_[k];
        const double r2_view = rh2 + dz * dz;
        if (r2_view < min_range2_m2_ || r2_view > max_range2_m2_) continue;
        const double r2 = rh2 + dz_weight2_[k];
        if (r2 < min_d2) continue;
        const double ti = (dz * inv_rh - tan_lo_) * tan_scale_;
        if (!(ti >= 0.0 && ti < kElevationLutSize)) continue;
        const int b = elevation_lut_[static_cast<int>(ti)];
        if (occlude && r2_view > square(static_cast<double>(depth_[static_cast<std::size_t>(a) * E + b])))
          continue;  // behind the nearest occupied cell in this direction
        const double x = std::min(r2 * weight_lut_scale_, s_limit);
        const int m = static_cast<int>(x);
        const double w = weight_lut_[m] + (x - m) * (weight_lut_[m + 1] - weight_lut_[m]);
        const int lz = lo.z() + k - wmin.z();
        const double h = column_h != nullptr && lz >= 0 && lz < n.z() ? column_h[lz] : unknown_value_;
        column_hist[b] += w * h;  // EAROL Eq. (H_i)
      }
    }
  }
  for (int a = 0; a < azimuth_bins_; ++a) {
    const double* hist = histogram_.data() + static_cast<std::size_t>(a) * E;
    double* pre = prefix_.data() + static_cast<std::size_t>(a) * (E + 1);
    pre[0] = 0.0;
    for (int b = 0; b < E; ++b) pre[b + 1] = pre[b] + hist[b];
  }
  histogram_p_ = p_world;
  histogram_valid_ = !all_unknown;
}

double MountEntropySource::sum_in_band(double yaw_rad) const {
  return yaw::sum_in_band(band_, prefix_, azimuth_bins_, azimuth_bin_rad_, yaw_rad);
}

double MountEntropySource::sector_entropy(const Eigen::Vector3d& p_world, double yaw_rad) const {
  double out = 0.0;
  sector_entropies(p_world, yaw_rad, 0.0, 1, &out);
  return out;
}

void MountEntropySource::sector_entropies(const Eigen::Vector3d& p_world, double yaw0_rad,
                                          double dyaw_rad, int count, double* out) const {
  if (!p_world.allFinite()) {
    for (int k = 0; k < count; ++k) out[k] = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  refresh_cell_entropy();
  if (!histogram_valid_ || histogram_p_ != p_world) build_histogram(p_world, false);
  for (int k = 0; k < count; ++k) out[k] = sum_in_band(yaw0_rad + k * dyaw_rad);
}

}  // namespace earol::yaw
