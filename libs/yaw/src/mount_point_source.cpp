#include "earol/yaw/mount_point_source.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"
#include "earol/yaw/angles.hpp"

namespace earol::yaw {

MountPointSource::MountPointSource(const MountVisibility& visibility, PointSupplier supplier,
                                   double max_sum, const Config& config)
    : visibility_(visibility), supplier_(std::move(supplier)), max_sum_(max_sum) {
  const std::string problem = config.problem();
  EAROL_CHECK(problem.empty(), problem);
  EAROL_CHECK(static_cast<bool>(supplier_), "MountPointSource: the point supplier is empty");
  EAROL_CHECK(std::isfinite(max_sum) && max_sum > 0.0,
              "MountPointSource: max_sum must be finite and positive, got " << max_sum);
  azimuth_bins_ = config.fov_azimuth_bins;
  azimuth_bin_rad_ = 2.0 * kPi / azimuth_bins_;
  elevation_bin_rad_ = deg_to_rad(config.fov_elevation_bin_deg);
  lidar_z_m_ = visibility.T_body_lidar().translation().z();

  band_ = make_fov_band(visibility, elevation_bin_rad_, "MountPointSource");
  elevation_min_rad_ = band_.elevation_min_rad;
  elevation_bins_ = band_.elevation_bins;
  histogram_.assign(static_cast<std::size_t>(azimuth_bins_) * elevation_bins_, 0.0);
  prefix_.assign(static_cast<std::size_t>(azimuth_bins_) * (elevation_bins_ + 1), 0.0);
}

void MountPointSource::build_histogram(const Eigen::Vector3d& p_world) const {
  const int E = elevation_bins_;
  std::fill(histogram_.begin(), histogram_.end(), 0.0);
  points_.clear();
  supplier_(p_world, points_);
  const Eigen::Vector3d c = p_world + Eigen::Vector3d(0.0, 0.0, lidar_z_m_);
  const double r_min2 = square(visibility_.min_range_m()),
               r_max2 = square(visibility_.max_range_m());
  for (const WeightedPoint& q : points_) {
    const Eigen::Vector3d d = q.p_world - c;
    const double r2 = d.squaredNorm();
    if (!(r2 >= r_min2 && r2 <= r_max2) || !std::isfinite(q.weight)) continue;
    const double rh = std::hypot(d.x(), d.y());
    if (rh < 1e-9) continue;  // straight above/below: outside every band of the mount
    const int a = std::clamp(
        static_cast<int>(std::floor((std::atan2(d.y(), d.x()) + kPi) / azimuth_bin_rad_)), 0,
        azimuth_bins_ - 1);
    const double b = (std::atan2(d.z(), rh) - elevation_min_rad_) / elevation_bin_rad_;
    if (!(b >= 0.0 && b < E)) continue;
    histogram_[static_cast<std::size_t>(a) * E + static_cast<int>(b)] += q.weight;
  }
  for (int a = 0; a < azimuth_bins_; ++a) {
    const double* hist = histogram_.data() + static_cast<std::size_t>(a) * E;
    double* pre = prefix_.data() + static_cast<std::size_t>(a) * (E + 1);
    pre[0] = 0.0;
    for (int b = 0; b < E; ++b) pre[b + 1] = pre[b] + hist[b];
  }
  histogram_p_ = p_world;
  histogram_valid_ = true;
}

double MountPointSource::sum_in_band(double yaw_rad) const {
  return yaw::sum_in_band(band_, prefix_, azimuth_bins_, azimuth_bin_rad_, yaw_rad);
}

double MountPointSource::sector_entropy(const Eigen::Vector3d& p_world, double yaw_rad) const {
  double out = 0.0;
  sector_entropies(p_world, yaw_rad, 0.0, 1, &out);
  return out;
}

void MountPointSource::sector_entropies(const Eigen::Vector3d& p_world, double yaw0_rad,
                                        double dyaw_rad, int count, double* out) const {
  if (!p_world.allFinite()) {
    for (int k = 0; k < count; ++k) out[k] = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  if (!histogram_valid_ || histogram_p_ != p_world) build_histogram(p_world);
  for (int k = 0; k < count; ++k) out[k] = sum_in_band(yaw0_rad + k * dyaw_rad);
}

}  // namespace earol::yaw
