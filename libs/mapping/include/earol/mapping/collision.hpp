#pragma once
/// \file
/// Collision checking of the airframe with FCL (double precision; FCL stays inside
/// src/collision.cpp). The world is a set of obstacles: occupied cells of an `OccupancyGrid`
/// (merged into boxes along x runs) and/or true obstacle boxes and vertical cylinders (what the
/// benchmarks use to ask "collision-free against the true world"). The airframe is a vertical
/// cylinder (yaw-invariant; default) or a yawed box; roll and pitch are ignored, the usual
/// planning approximation for a hovering-class multirotor (add tilt to margin_m if needed).

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "earol/core/platform.hpp"
#include "earol/core/trajectory.hpp"
#include "earol/mapping/occupancy_grid.hpp"

namespace earol::mapping {

/// An obstacle box: centre, half extents and yaw about the world z axis.
struct ObstacleBox {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Constant(0.5);
  double yaw_rad = 0.0;
};

/// A vertical obstacle cylinder (trees, poles, ring posts).
struct ObstacleCylinder {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();  ///< centre of the cylinder's axis
  double radius_m = 0.5;
  double height_m = 1.0;
};

/// Parameters of `CollisionChecker`.
struct CollisionConfig {
  enum class Shape { kCylinder, kBox };
  Shape shape = Shape::kCylinder;  ///< airframe model
  double wheelbase_m = 0.35;       ///< motor-to-motor diagonal (EAROL Table I) [m]
  double propeller_radius_m = 0.108;  ///< 8.5-inch propellers [m]
  double margin_m = 0.05;          ///< safety margin added on every side [m]
  double height_m = 0.20;          ///< airframe height incl. the LiDAR [m]
  double sample_dt_s = 0.02;       ///< trajectory sampling step [s]
  double max_clearance_m = 5.0;    ///< clearances are reported up to this distance [m]

  /// Cylinder radius (or box half width) of the airframe [m].
  double radius_m() const { return 0.5 * wheelbase_m + propeller_radius_m + margin_m; }
  /// Defaults from the platform: wheelbase, and collision_radius_m as the radius when it is larger.
  static CollisionConfig from_platform(const PlatformParams& platform);
  void validate() const;
};

/// Collision and clearance of the airframe at one pose.
struct PoseCheck {
  bool collides = false;
  double clearance_m = 0.0;  ///< distance to the nearest obstacle (0 when colliding, ≤ max_clearance_m)
  Eigen::Vector3d nearest_obstacle_point_world = Eigen::Vector3d::Zero();  ///< valid when clearance < max
};

/// Outcome of checking a sampled trajectory.
struct TrajectoryCheck {
  enum class Status { kCollisionFree, kCollision, kEmptyTrajectory, kNoObstacles };
  Status status = Status::kCollisionFree;
  int samples = 0;
  double first_collision_time_s = -1.0;  ///< relative to the trajectory start; −1 when free
  Eigen::Vector3d first_collision_p_world = Eigen::Vector3d::Zero();
  double min_clearance_m = 0.0;          ///< smallest clearance over the samples [m]
  double min_clearance_time_s = 0.0;
  bool collides() const { return status == Status::kCollision; }
};

/// FCL-backed collision checker. Build the obstacle set once, then query many poses.
class CollisionChecker {
 public:
  explicit CollisionChecker(const CollisionConfig& config = CollisionConfig());
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  const CollisionConfig& config() const { return config_; }

  /// Replace the obstacle set by the occupied cells of the grid (unknown cells are not
  /// obstacles unless unknown_is_occupied).
  void set_occupancy(const OccupancyGrid& grid, bool unknown_is_occupied = false);
  /// Replace the obstacle set by true geometry.
  void set_obstacles(const std::vector<ObstacleBox>& boxes,
                     const std::vector<ObstacleCylinder>& cylinders = {});
  /// Add to the current obstacle set.
  void add_boxes(const std::vector<ObstacleBox>& boxes);
  void add_cylinders(const std::vector<ObstacleCylinder>& cylinders);
  void clear();
  std::size_t obstacle_count() const;

  /// Airframe at p_world with heading yaw_rad (only matters for the box shape).
  PoseCheck check_pose(const Eigen::Vector3d& p_world, double yaw_rad = 0.0) const;
  /// Whether the airframe collides at p_world (no distance computation, faster).
  bool collides(const Eigen::Vector3d& p_world, double yaw_rad = 0.0) const;

  /// Sample the trajectory every sample_dt_s (and at its end) and report the first colliding
  /// time and the smallest clearance. yaw_rad_at(t) gives the heading (default: 0).
  TrajectoryCheck check_trajectory(const Trajectory& trajectory,
                                   const std::function<double(double)>& yaw_rad_at = {}) const;

 private:
  struct Impl;
  CollisionConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace earol::mapping
