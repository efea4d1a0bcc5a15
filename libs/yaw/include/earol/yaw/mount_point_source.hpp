#pragma once
/// \file
/// `MountPointSource`: the exploration term of EAROL Eq. (cost) through the tilted MID360's field
/// of view, over weighted points that a caller supplies per position, instead of the cells of an
/// occupancy grid's local box (`MountEntropySource`). Whatever decides which points count and how
/// much (a list of cells with their expected information gain, cells known to be in the line of
/// sight) lives in the supplier; this class only answers "how much of it does yaw ψ see from p":
///
///     S(p, ψ) = Σ_{i : MountVisibility::is_visible(x_i − p, ψ)} w_i
///
/// The flight stack's exploration upper bound (`earol sim --yaw-oracle`) uses it with the true
/// world's line of sight; the tests check it against that brute-force sum.
///
/// How it is fast: per position one world-azimuth × elevation histogram of the points seen from
/// c = p + (0, 0, z_lidar) within the mount's range, then per yaw one pass over the azimuth bins,
/// each adding the part of its elevation column inside the band at body azimuth (θ − ψ)
/// (`MountVisibility::body_elevation_band`, tabulated at 1°, interpolated). Differences to the
/// brute-force sum come from the bin widths and from the far-field band (the sensor's 0.1 m
/// horizontal offset is ignored): a few percent (tests/yaw/test_mount_point_source.cpp).
///
/// Queries are const but reuse mutable buffers: **not thread-safe**, one source per thread.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "earol/yaw/fov_band.hpp"
#include "earol/yaw/entropy_source.hpp"
#include "earol/yaw/visibility.hpp"
#include "earol/yaw/yaw_planner.hpp"

namespace earol::yaw {

/// One point the exploration term may score, with its value (e.g. expected gain [bit]).
struct WeightedPoint {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  double weight = 0.0;
};

/// Fills `out` (cleared by the caller's source first) with the points that count from the body
/// position `p_body_world`.
using PointSupplier =
    std::function<void(const Eigen::Vector3d& p_body_world, std::vector<WeightedPoint>& out)>;

class MountPointSource final : public SectorEntropySource {
 public:
  /// `max_sum` is the normaliser the planner divides by (H̄ = S / max_sum), > 0; `config` gives
  /// the histogram bins (Config::fov_azimuth_bins, Config::fov_elevation_bin_deg). Keeps a
  /// reference to `visibility` (must outlive the source). Throws earol::Error on invalid values.
  MountPointSource(const MountVisibility& visibility, PointSupplier supplier, double max_sum,
                   const Config& config = Config());

  double sector_entropy(const Eigen::Vector3d& p_world, double yaw_rad) const override;
  void sector_entropies(const Eigen::Vector3d& p_world, double yaw0_rad, double dyaw_rad, int count,
                        double* out) const override;
  double max_sector_entropy() const override { return max_sum_; }

  /// Forget the histogram of the last position (call when the supplier's points changed).
  void invalidate() const { histogram_valid_ = false; }

 private:
  void build_histogram(const Eigen::Vector3d& p_world) const;
  double sum_in_band(double yaw_rad) const;

  const MountVisibility& visibility_;
  PointSupplier supplier_;
  double max_sum_ = 0.0;
  int azimuth_bins_ = 0;
  double azimuth_bin_rad_ = 0.0;
  double elevation_bin_rad_ = 0.0;
  double elevation_min_rad_ = 0.0;
  int elevation_bins_ = 0;
  double lidar_z_m_ = 0.0;
  FovBand band_;  ///< the mount's band per body azimuth, in elevation bins

  mutable std::vector<WeightedPoint> points_;
  mutable std::vector<double> histogram_;  ///< azimuth-major, elevation_bins_ per azimuth
  mutable std::vector<double> prefix_;     ///< per azimuth: elevation_bins_ + 1 prefix sums
  mutable Eigen::Vector3d histogram_p_ = Eigen::Vector3d::Constant(1e300);
  mutable bool histogram_valid_ = false;
};

}  // namespace earol::yaw
