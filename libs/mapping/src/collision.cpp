// CollisionChecker: the only translation unit that includes FCL (double precision only, see
// DEBIAN-NOTES: the float instantiations cost minutes of compile time).
#include "earol/mapping/collision.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"

namespace earol::mapping {

void CollisionConfig::validate() const {
  EAROL_CHECK(wheelbase_m > 0.0, "collision.wheelbase_m must be positive, got " << wheelbase_m);
  EAROL_CHECK(propeller_radius_m >= 0.0, "collision.propeller_radius_m must be >= 0, got " << propeller_radius_m);
  EAROL_CHECK(margin_m >= 0.0, "collision.margin_m must be >= 0, got " << margin_m);
  EAROL_CHECK(height_m > 0.0, "collision.height_m must be positive, got " << height_m);
  EAROL_CHECK(sample_dt_s > 0.0 && std::isfinite(sample_dt_s),
              "collision.sample_dt_s must be positive, got " << sample_dt_s);
  EAROL_CHECK(max_clearance_m > 0.0, "collision.max_clearance_m must be positive, got " << max_clearance_m);
}

CollisionConfig CollisionConfig::from_platform(const PlatformParams& platform) {
  CollisionConfig c;
  c.wheelbase_m = platform.wheelbase_m;
  // platform.collision_radius_m already includes a margin: honour it when it is the larger one.
  const double r = c.radius_m();
  if (platform.collision_radius_m > r) c.margin_m += platform.collision_radius_m - r;
  return c;
}

struct CollisionChecker::Impl {
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  std::unique_ptr<fcl::CollisionObjectd> airframe;
  bool dirty = false;

  void add(std::shared_ptr<fcl::CollisionGeometryd> geometry, const Eigen::Vector3d& center, double yaw) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    tf.translation() = center;
    obstacles.push_back(std::make_unique<fcl::CollisionObjectd>(std::move(geometry), tf));
    obstacles.back()->computeAABB();
    manager.registerObject(obstacles.back().get());
    dirty = true;
  }
  void setup() {
    if (dirty) manager.setup();
    dirty = false;
  }
  void place(const Eigen::Vector3d& p, double yaw) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    tf.translation() = p;
    airframe->setTransform(tf);
    airframe->computeAABB();
  }
};

CollisionChecker::CollisionChecker(const CollisionConfig& config)
    : config_(config), impl_(std::make_unique<Impl>()) {
  config_.validate();
  const double r = config_.radius_m();
  std::shared_ptr<fcl::CollisionGeometryd> shape;
  if (config_.shape == CollisionConfig::Shape::kCylinder) {
    shape = std::make_shared<fcl::Cylinderd>(r, config_.height_m);  // axis along body z
  } else {
    shape = std::make_shared<fcl::Boxd>(2.0 * r, 2.0 * r, config_.height_m);
  }
  impl_->airframe = std::make_unique<fcl::CollisionObjectd>(shape, fcl::Transform3d::Identity());
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

void CollisionChecker::clear() {
  impl_->manager.clear();
  impl_->obstacles.clear();
  impl_->dirty = true;
}

std::size_t CollisionChecker::obstacle_count() const { return impl_->obstacles.size(); }

void CollisionChecker::add_boxes(const std::vector<ObstacleBox>& boxes) {
  for (const ObstacleBox& b : boxes) {
    EAROL_CHECK(b.center_world.allFinite() && b.half_extents_m.allFinite() && (b.half_extents_m.array() > 0.0).all(),
                "CollisionChecker: obstacle box needs a finite centre and positive half extents, got centre "
                    << b.center_world.transpose() << ", half extents " << b.half_extents_m.transpose());
    impl_->add(std::make_shared<fcl::Boxd>(2.0 * b.half_extents_m), b.center_world, b.yaw_rad);
  }
}

void CollisionChecker::add_cylinders(const std::vector<ObstacleCylinder>& cylinders) {
  for (const ObstacleCylinder& c : cylinders) {
    EAROL_CHECK(c.center_world.allFinite() && c.radius_m > 0.0 && c.height_m > 0.0,
                "CollisionChecker: obstacle cylinder needs a finite centre and positive radius and height");
    impl_->add(std::make_shared<fcl::Cylinderd>(c.radius_m, c.height_m), c.center_world, 0.0);
  }
}

void CollisionChecker::set_obstacles(const std::vector<ObstacleBox>& boxes,
                                     const std::vector<ObstacleCylinder>& cylinders) {
  clear();
  add_boxes(boxes);
  add_cylinders(cylinders);
}

void CollisionChecker::set_occupancy(const OccupancyGrid& grid, bool unknown_is_occupied) {
  clear();
  // Runs of occupied cells along x become one box each: fewer FCL objects, same geometry.
  const Eigen::Vector3i& n = grid.size_cells();
  const double res = grid.resolution();
  const Eigen::Vector3i wmin = grid.window_min_index();
  std::vector<ObstacleBox> boxes;
  auto blocked = [&](int i, int j, int k) {
    const CellState s = grid.state_local(i, j, k);
    return s == CellState::kOccupied || (unknown_is_occupied && s == CellState::kUnknown);
  };
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j) {
      int i = 0;
      while (i < n.x()) {
        if (!blocked(i, j, k)) {
          ++i;
          continue;
        }
        const int begin = i;
        while (i < n.x() && blocked(i, j, k)) ++i;
        const Eigen::Vector3i g0 = wmin + Eigen::Vector3i(begin, j, k);
        const Eigen::Vector3d lo = g0.cast<double>() * res;
        ObstacleBox b;
        b.half_extents_m = Eigen::Vector3d(0.5 * (i - begin) * res, 0.5 * res, 0.5 * res);
        b.center_world = lo + b.half_extents_m;
        boxes.push_back(b);
      }
    }
  add_boxes(boxes);
}

bool CollisionChecker::collides(const Eigen::Vector3d& p_world, double yaw_rad) const {
  EAROL_CHECK(p_world.allFinite(), "CollisionChecker::collides: position is not finite");
  if (impl_->obstacles.empty()) return false;
  impl_->setup();
  impl_->place(p_world, yaw_rad);
  fcl::DefaultCollisionData<double> data;
  data.request.num_max_contacts = 1;
  impl_->manager.collide(impl_->airframe.get(), &data, fcl::DefaultCollisionFunction<double>);
  return data.result.isCollision();
}

PoseCheck CollisionChecker::check_pose(const Eigen::Vector3d& p_world, double yaw_rad) const {
  PoseCheck out;
  out.clearance_m = config_.max_clearance_m;
  if (impl_->obstacles.empty()) return out;
  if (collides(p_world, yaw_rad)) {
    out.collides = true;
    out.clearance_m = 0.0;
    out.nearest_obstacle_point_world = p_world;
    return out;
  }
  fcl::DefaultDistanceData<double> data;
  data.request.enable_nearest_points = true;
  data.request.enable_signed_distance = false;
  impl_->manager.distance(impl_->airframe.get(), &data, fcl::DefaultDistanceFunction<double>);
  const double d = data.result.min_distance;
  if (std::isfinite(d) && d < config_.max_clearance_m) {
    out.clearance_m = std::max(0.0, d);
    // The obstacle's nearest point: FCL reports nearest_points in the order of the pair it
    // evaluated; pick the one that belongs to an obstacle.
    const bool first_is_airframe = data.result.o1 == impl_->airframe->collisionGeometry().get();
    out.nearest_obstacle_point_world = data.result.nearest_points[first_is_airframe ? 1 : 0];
  }
  return out;
}

TrajectoryCheck CollisionChecker::check_trajectory(const Trajectory& trajectory,
                                                   const std::function<double(double)>& yaw_rad_at) const {
  TrajectoryCheck out;
  if (trajectory.empty()) {
    out.status = TrajectoryCheck::Status::kEmptyTrajectory;
    return out;
  }
  out.min_clearance_m = config_.max_clearance_m;
  if (impl_->obstacles.empty()) {
    out.status = TrajectoryCheck::Status::kNoObstacles;
    return out;
  }
  const double T = trajectory.duration();
  const int steps = std::max(1, static_cast<int>(std::ceil(T / config_.sample_dt_s - 1e-9)));
  out.status = TrajectoryCheck::Status::kCollisionFree;
  for (int s = 0; s <= steps; ++s) {
    const double t = std::min(T, s * config_.sample_dt_s);
    const Eigen::Vector3d p = trajectory.position(t);
    const double yaw = yaw_rad_at ? yaw_rad_at(t) : 0.0;
    const PoseCheck pc = check_pose(p, yaw);
    ++out.samples;
    if (pc.clearance_m < out.min_clearance_m) {
      out.min_clearance_m = pc.clearance_m;
      out.min_clearance_time_s = t;
    }
    if (pc.collides && out.status != TrajectoryCheck::Status::kCollision) {
      out.status = TrajectoryCheck::Status::kCollision;
      out.first_collision_time_s = t;
      out.first_collision_p_world = p;
    }
  }
  return out;
}

}  // namespace earol::mapping
