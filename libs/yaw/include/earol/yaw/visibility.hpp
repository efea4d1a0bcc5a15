#pragma once
/// \file
/// Visibility model of the MID360 mount (docs/paper-notes.md "Geometry of the mount"): for a
/// vehicle flying level (roll = pitch = 0, the planner's assumption) at yaw ψ, is a point at a
/// given position relative to the vehicle inside the sensor's elevation band and range? Used by the
/// tracking metrics and the tests; it answers the question the yaw planner exists for: the
/// tilted mount sees ahead at the target's height and behind only the ground.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "earol/core/platform.hpp"

namespace earol::yaw {

class MountVisibility {
 public:
  explicit MountVisibility(const LidarParams& lidar);

  /// Elevation of the point in the sensor frame [rad] (the MID360's FOV is a band in it).
  double sensor_elevation_rad(const Eigen::Vector3d& p_rel_world, double yaw_rad) const;

  /// True when the point (world-frame offset from the body origin, level flight at yaw_rad)
  /// lies inside the elevation band and within [max(min_range, blind_radius), max_range].
  bool is_visible(const Eigen::Vector3d& p_rel_world, double yaw_rad) const;

  /// Angle of the point off the FOV centre (= the body forward axis, docs/paper-notes.md), signed,
  /// in [−π, π): the tracking error of EAROL Eq. (T) before the dead zone [rad].
  static double fov_offset_rad(const Eigen::Vector3d& p_rel_world, double yaw_rad);

  /// The yaws (sampled every `resolution_rad` over [−π, π)) that see the point.
  std::vector<double> visible_yaws(const Eigen::Vector3d& p_rel_world, double resolution_rad) const;

  /// Body-frame elevation band [lo, hi] [rad] the sensor covers at a body azimuth (far field,
  /// i.e. ignoring the sensor's offset from the body origin). Forward (0) is about
  /// −32°…+27° for the tilted mount, backward (π) about −72°…−13°. Returns false when no
  /// elevation is covered at that azimuth.
  bool body_elevation_band(double azimuth_body_rad, double& lo_rad, double& hi_rad) const;

  const Eigen::Isometry3d& T_body_lidar() const { return T_body_lidar_; }
  /// Nearest range seen, max(min_range, blind_radius), from the sensor origin [m].
  double min_range_m() const { return min_range_m_; }
  double max_range_m() const { return max_range_m_; }  ///< [m]

 private:
  Eigen::Vector3d p_lidar(const Eigen::Vector3d& p_rel_world, double yaw_rad) const;

  LidarParams lidar_;
  Eigen::Isometry3d T_body_lidar_;
  double min_el_rad_, max_el_rad_, min_range_m_, max_range_m_;
};

}  // namespace earol::yaw
