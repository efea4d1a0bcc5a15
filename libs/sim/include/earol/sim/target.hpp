#pragma once
/// \file
/// `GroundTarget`: the paper's dynamic obstacle — a ground vehicle carrying a ring of 1 m
/// diameter with a 5–10 cm band — driving a closed path at constant speed (≤ 1.5 m/s) with
/// smooth start. It becomes visible to the LiDAR by adding it to a World's dynamic objects.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "earol/sim/world.hpp"

namespace earol::sim {

struct TargetConfig {
  double speed_mps = 1.0;          ///< cruise speed, at most 1.5 m/s [m/s]
  double accel_time_s = 2.0;       ///< time to reach cruise speed from rest [s]
  double ring_diameter_m = 1.0;    ///< outer diameter [m]
  double ring_band_m = 0.08;       ///< band width along the ring axis, 0.05–0.10 m [m]
  double ring_thickness_m = 0.03;  ///< radial thickness of the band [m]
  double ring_center_height_m = 1.3;  ///< ring centre above the ground [m]
  Eigen::Vector3d body_size_m{0.6, 0.45, 0.3};  ///< vehicle chassis [m]
  double ring_reflectivity = 0.9;
  double body_reflectivity = 0.4;
  double ground_height_m = 0.0;    ///< [m]
  double start_delay_s = 0.0;      ///< parked at the path's start until this time, then sets off [s]
  /// Rotation of the ring's axis about the vertical, from the vehicle's lateral axis (0: the
  /// ring's plane contains the heading, seen edge-on from behind; π/4: an ellipse) [rad].
  double ring_yaw_rad = 0.0;

  void validate() const;
};

/// World object ids of a target added to a World (RayHit::object_id / ScanTruth labels).
struct TargetObjectIds {
  std::vector<int> ring_ids;  ///< the ring
  std::vector<int> body_ids;  ///< chassis and mast
};

class GroundTarget {
 public:
  /// A closed path through `waypoints_xy` (at least 3), smoothed by a centripetal
  /// Catmull–Rom spline and driven at constant speed.
  GroundTarget(const std::vector<Eigen::Vector2d>& waypoints_xy, const TargetConfig& config = {});

  /// A seeded random loop of about `radius_m` around center_xy (for `--seed`).
  static GroundTarget random_loop(const Eigen::Vector2d& center_xy, double radius_m,
                                  std::uint64_t seed, const TargetConfig& config = {});

  /// Vehicle frame: origin on the ground under the chassis centre, x along the heading.
  Eigen::Isometry3d T_world_vehicle(double t_s) const;
  Eigen::Vector3d ring_center_world(double t_s) const;
  Eigen::Vector3d velocity_world(double t_s) const;
  double path_length_m() const { return arc_.back(); }

  /// Add the chassis, the mast and the ring (its axis across the heading) as dynamic
  /// objects; returns their ids so that a caller can tell ring returns from others.
  TargetObjectIds add_to(World& world) const;

  const TargetConfig& config() const { return config_; }

 private:
  double arc_at(double t_s) const;
  Eigen::Vector2d point_at_arc(double s, Eigen::Vector2d* tangent) const;

  TargetConfig config_;
  std::vector<Eigen::Vector2d> samples_;  ///< dense polyline of the closed path
  std::vector<double> arc_;               ///< cumulative arc length at each sample
};

}  // namespace earol::sim
