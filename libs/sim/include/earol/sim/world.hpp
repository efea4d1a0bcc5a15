#pragma once
/// \file
/// `World`: the true geometry the simulated sensors see and against which clearances and
/// collisions are measured. Primitives (ground with optional gentle undulation, boxes,
/// cylinders, spheres, rings, vegetation clusters) with a surface reflectivity, point-cloud
/// worlds as a voxelised surface, and dynamic shapes whose pose is a function of time.
/// Ray casts return the true first intersection; static primitives sit in a BVH, point-cloud
/// voxels are traversed with a 3-D DDA, the ground is analytic.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "earol/core/distance_field.hpp"

namespace earol::sim {

enum class ShapeType { kBox, kCylinder, kSphere, kRing };

/// One primitive in its own frame: box centred at the origin; cylinder and ring with their
/// axis along the frame's z and centred at the origin; sphere at the origin.
struct Shape {
  ShapeType type = ShapeType::kBox;
  Eigen::Isometry3d T_world_shape = Eigen::Isometry3d::Identity();
  /// box: half extents; cylinder: (radius, –, half height); sphere: (radius, –, –);
  /// ring: (outer radius, inner radius, half band width) [m]
  Eigen::Vector3d dims = Eigen::Vector3d::Ones();
  double reflectivity = 0.5;  ///< diffuse reflectivity in [0, 1]

  /// Axis-aligned box of size_m (full edges) centred at `center`, turned by yaw about z.
  static Shape box(const Eigen::Vector3d& center, const Eigen::Vector3d& size_m,
                   double reflectivity = 0.5, double yaw_rad = 0.0);
  /// Vertical cylinder standing on `base_center`.
  static Shape cylinder(const Eigen::Vector3d& base_center, double radius_m, double height_m,
                        double reflectivity = 0.5);
  static Shape sphere(const Eigen::Vector3d& center, double radius_m, double reflectivity = 0.5);
  /// Ring (the paper's 1 m hoop): a band of width band_m and radial thickness thickness_m,
  /// outer diameter diameter_m, its axis along `axis`.
  static Shape ring(const Eigen::Vector3d& center, const Eigen::Vector3d& axis,
                    double diameter_m = 1.0, double band_m = 0.08, double thickness_m = 0.03,
                    double reflectivity = 0.8);

  void validate() const;
};

/// The ground z = height_m + amplitude_m · sin(2πx/λ) · cos(2πy/(1.37λ)).
struct GroundConfig {
  bool enabled = true;
  double height_m = 0.0;       ///< mean ground height [m]
  double amplitude_m = 0.0;    ///< undulation amplitude (0 = flat) [m]
  double wavelength_m = 12.0;  ///< undulation wavelength λ [m]
  double reflectivity = 0.25;  ///< [0, 1]

  double height_at(double x, double y) const;
  void validate() const;
};

/// What a world says about itself besides its geometry.
struct WorldInfo {
  std::string name = "empty";
  Eigen::AlignedBox3d bounds{Eigen::Vector3d(-20, -20, -1), Eigen::Vector3d(20, 20, 10)};
  Eigen::Vector3d start_p_world = Eigen::Vector3d::Zero();  ///< take-off point on the ground [m]
  double start_yaw_rad = 0.0;                                ///< heading at take-off [rad]
  double flight_altitude_m = 1.0;  ///< nominal flight height above ground [m]
  double crop_above_m = 0.0;       ///< LiDAR returns above this world z are removed (0 = off)
};

struct RayHit {
  double range_m = 0.0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();  ///< facing the ray
  double reflectivity = 0.0;
  int object_id = -1;  ///< shape index; kGroundId, kPointCloudId or kDynamicIdBase + k
};

class World {
 public:
  static constexpr int kGroundId = -1;
  static constexpr int kPointCloudId = -2;
  static constexpr int kDynamicIdBase = 1000000;

  using PoseFunction = std::function<Eigen::Isometry3d(double t_s)>;

  World();
  ~World();
  World(const World&);
  World& operator=(const World&);
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  /// The built-in worlds of docs/design.md: maze, outdoor, open_field. Throws earol::Error listing
  /// the known names for any other name.
  /// A built-in world by name. `with_moving_target` = false leaves out the ground vehicle of
  /// the worlds that carry one (outdoor), e.g. to add it as the tracked target instead
  /// (`builtin_moving_target`, builtin_targets.hpp) or to fly the same site without it.
  static World builtin(const std::string& name, bool with_moving_target = true);
  static std::vector<std::string> builtin_names();

  WorldInfo& info() { return info_; }
  const WorldInfo& info() const { return info_; }
  GroundConfig& ground() { return ground_; }
  const GroundConfig& ground() const { return ground_; }
  void set_ground(const GroundConfig& ground);

  /// Add a static shape; returns its id.
  int add(const Shape& shape);
  /// Add many static shapes at once (one acceleration-structure rebuild).
  void add(const std::vector<Shape>& shapes);
  /// A cluster of `count` trees and bushes (trunk cylinders with spherical crowns) scattered
  /// in a disc, seeded.
  void add_vegetation(const Eigen::Vector2d& center_xy, double radius_m, int count,
                      std::uint64_t seed, double reflectivity = 0.35);
  /// A shape moving rigidly: `shape` is given in the object frame, T_world_object(t) places it.
  /// Returns its object id (kDynamicIdBase + k).
  int add_dynamic(const Shape& shape_in_object, PoseFunction T_world_object);
  /// A point cloud as a surface: the occupied voxels of edge voxel_m become solid cubes.
  /// Throws when the cloud is empty or holds non-finite points.
  void add_point_cloud(const std::vector<Eigen::Vector3f>& points_world, double voxel_m = 0.1,
                       double reflectivity = 0.4);

  /// True first intersection of the ray origin + s·dir_unit, 0 < s ≤ max_range_m, with the
  /// world as it is at time t_s. Returns false when nothing is hit.
  bool raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir_unit,
               double max_range_m, double t_s, RayHit* hit) const;

  /// The dynamic shapes placed at time t_s (for many ray casts at nearly the same time).
  void place_dynamics(double t_s, std::vector<Shape>* placed) const;
  /// Ray cast against the static world and dynamic shapes already placed by
  /// place_dynamics() (the MID360 places them once per 0.1 ms of a frame).
  bool raycast_placed(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir_unit,
                      double max_range_m, const std::vector<Shape>& placed_dynamics,
                      RayHit* hit) const;

  /// True when nothing (static or, placed at t_s, dynamic) lies on the segment from `from` to
  /// `to` short of its last `stop_short_m` metres: the line of sight of a sensor at `from` to an
  /// object whose near side is that far before `to` (a ring's centre: its radius).
  bool line_of_sight(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double stop_short_m = 0.0,
                     double t_s = 0.0) const;

  /// Distance from p_world to the nearest surface at time t_s [m] (negative inside a solid
  /// primitive). Exact for primitives and voxels; for an undulating ground the vertical gap
  /// scaled by the local slope (exact on flat ground).
  double distance(const Eigen::Vector3d& p_world, double t_s = 0.0) const;
  /// Central-difference gradient of distance() [–].
  Eigen::Vector3d distance_gradient(const Eigen::Vector3d& p_world, double t_s = 0.0) const;

  const std::vector<Shape>& shapes() const { return shapes_; }
  std::size_t dynamic_count() const;
  std::size_t voxel_count() const;
  /// Shape k of the dynamic objects, placed at time t_s.
  Shape dynamic_shape_at(std::size_t k, double t_s) const;

 private:
  struct Accel;
  void rebuild();

  WorldInfo info_;
  GroundConfig ground_;
  std::vector<Shape> shapes_;
  std::unique_ptr<Accel> accel_;
};

/// `World` seen through the planner's `earol::DistanceField` interface, at a fixed time.
class WorldDistanceField : public DistanceField {
 public:
  explicit WorldDistanceField(const World& world, double t_s = 0.0) : world_(&world), t_s_(t_s) {}
  double distance(const Eigen::Vector3d& p_world,
                  Eigen::Vector3d* gradient_world = nullptr) const override;
  bool contains(const Eigen::Vector3d& p_world) const override;
  void set_time(double t_s) { t_s_ = t_s; }

 private:
  const World* world_;
  double t_s_;
};

/// Ray–shape intersection in closed form (exposed for tests): the smallest s in (0, max_s]
/// with origin + s·dir on the surface; false when none. normal faces the ray.
bool intersect_shape(const Shape& shape, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& dir_unit, double max_s, double* s_out,
                     Eigen::Vector3d* normal_world);
/// Signed distance from p_world to a shape [m] (negative inside).
double shape_distance(const Shape& shape, const Eigen::Vector3d& p_world);

}  // namespace earol::sim
