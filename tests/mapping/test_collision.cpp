// CollisionChecker (FCL) against exact brute-force geometry on random worlds and trajectories.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "earol/core/error.hpp"
#include "earol/core/trajectory.hpp"
#include "earol/mapping/collision.hpp"

namespace em = earol::mapping;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::Vector3i;

namespace {

struct Aabb {
  Vector3d lo, hi;
};

/// Exact distance between a vertical cylinder (centre p, radius r, height h) and an AABB: both
/// are products of a horizontal set and a vertical interval, so the distance splits into a
/// horizontal (disk–rectangle) and a vertical (interval–interval) part.
double cylinder_box_distance(const Vector3d& p, double r, double h, const Aabb& b) {
  const Vector2d q = p.head<2>().cwiseMax(b.lo.head<2>()).cwiseMin(b.hi.head<2>());
  const double horizontal = std::max(0.0, (p.head<2>() - q).norm() - r);
  const double vertical = std::max({0.0, b.lo.z() - (p.z() + 0.5 * h), (p.z() - 0.5 * h) - b.hi.z()});
  return std::hypot(horizontal, vertical);
}

/// Brute-force point-in-box check: is any point of a dense sampling of the cylinder inside a box?
bool sampled_cylinder_hits(const Vector3d& p, double r, double h, const std::vector<Aabb>& boxes) {
  for (int iz = 0; iz <= 4; ++iz)
    for (int ir = 0; ir <= 6; ++ir)
      for (int ia = 0; ia < 48; ++ia) {
        const double rr = r * ir / 6.0, a = 2.0 * M_PI * ia / 48.0;
        const Vector3d s = p + Vector3d(rr * std::cos(a), rr * std::sin(a), h * (iz / 4.0 - 0.5));
        for (const Aabb& b : boxes)
          if ((s.array() >= b.lo.array()).all() && (s.array() <= b.hi.array()).all()) return true;
      }
  return false;
}

std::vector<Aabb> occupied_boxes(const em::OccupancyGrid& grid) {
  std::vector<Aabb> out;
  const double h = 0.5 * grid.resolution();
  for (const Vector3d& c : grid.occupied_cells_world()) out.push_back({c - Vector3d::Constant(h), c + Vector3d::Constant(h)});
  return out;
}

earol::Trajectory random_trajectory(std::mt19937& rng, const Vector3d& lo, const Vector3d& hi) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  earol::Trajectory traj;
  Vector3d a = lo + Vector3d(u01(rng), u01(rng), u01(rng)).cwiseProduct(hi - lo);
  for (int piece = 0; piece < 3; ++piece) {
    const Vector3d b = lo + Vector3d(u01(rng), u01(rng), u01(rng)).cwiseProduct(hi - lo);
    const earol::Trajectory seg = earol::Trajectory::rest_to_rest(a, b, 1.0 + u01(rng));
    traj.add_piece(seg.piece(0).duration_s, seg.piece(0).coeffs);
    a = b;
  }
  return traj;
}

}  // namespace

TEST(Collision, PosesAgreeWithExactGeometryOnOccupiedCells) {
  std::mt19937 rng(21);
  em::OccupancyGridConfig gcfg;
  gcfg.resolution_m = 0.1;
  gcfg.size_cells = Vector3i(60, 60, 20);
  em::OccupancyGrid grid(gcfg);
  grid.recenter(Vector3d::Zero());
  std::uniform_real_distribution<double> u(-2.5, 2.5), uz(-0.8, 0.8), us(0.05, 0.4);
  for (int b = 0; b < 12; ++b) {
    const Vector3d c(u(rng), u(rng), uz(rng)), h(us(rng), us(rng), us(rng));
    grid.set_box(c - h, c + h, em::CellState::kOccupied);
  }
  em::CollisionConfig cfg;
  em::CollisionChecker checker(cfg);
  checker.set_occupancy(grid);
  ASSERT_GT(checker.obstacle_count(), 10u);
  const std::vector<Aabb> boxes = occupied_boxes(grid);
  const double r = cfg.radius_m(), h = cfg.height_m;
  int collisions = 0, free_poses = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vector3d p(u(rng), u(rng), uz(rng));
    double ref = std::numeric_limits<double>::infinity();
    for (const Aabb& b : boxes) ref = std::min(ref, cylinder_box_distance(p, r, h, b));
    const em::PoseCheck pc = checker.check_pose(p);
    if (ref > 0.0 && ref < 1e-6) continue;  // touching: either answer is right
    EXPECT_EQ(pc.collides, ref == 0.0) << p.transpose();
    EXPECT_EQ(checker.collides(p), pc.collides);
    if (ref == 0.0) {
      ++collisions;
      EXPECT_EQ(pc.clearance_m, 0.0);
    } else {
      ++free_poses;
      EXPECT_NEAR(pc.clearance_m, std::min(ref, cfg.max_clearance_m), 2e-3) << p.transpose();
    }
  }
  EXPECT_GT(collisions, 20);
  EXPECT_GT(free_poses, 20);
}

TEST(Collision, TrajectoriesAgreeWithBruteForcePointInBox) {
  std::mt19937 rng(5);
  em::CollisionConfig cfg;
  cfg.sample_dt_s = 0.05;
  em::CollisionChecker checker(cfg);
  std::uniform_real_distribution<double> u(-4.0, 4.0), us(0.1, 0.6);
  std::vector<em::ObstacleBox> world;
  std::vector<Aabb> boxes;
  for (int b = 0; b < 15; ++b) {
    em::ObstacleBox box;
    box.center_world = Vector3d(u(rng), u(rng), 0.25 * u(rng));
    box.half_extents_m = Vector3d(us(rng), us(rng), us(rng));
    world.push_back(box);
    boxes.push_back({box.center_world - box.half_extents_m, box.center_world + box.half_extents_m});
  }
  checker.set_obstacles(world);
  const double r = cfg.radius_m(), h = cfg.height_m;
  int colliding_trajectories = 0, checked_samples = 0, colliding_samples = 0, sampled_colliding = 0;
  for (int t = 0; t < 25; ++t) {
    const earol::Trajectory traj = random_trajectory(rng, Vector3d(-4, -4, -1), Vector3d(4, 4, 1));
    const em::TrajectoryCheck tc = checker.check_trajectory(traj);
    // Brute force over the same samples.
    double first = -1.0, min_clear = cfg.max_clearance_m;
    const int steps = static_cast<int>(std::ceil(traj.duration() / cfg.sample_dt_s - 1e-9));
    bool ambiguous = false;
    for (int s = 0; s <= steps; ++s) {
      const double time = std::min(traj.duration(), s * cfg.sample_dt_s);
      const Vector3d p = traj.position(time);
      double d = std::numeric_limits<double>::infinity();
      for (const Aabb& b : boxes) d = std::min(d, cylinder_box_distance(p, r, h, b));
      if (d > 0.0 && d < 1e-3) ambiguous = true;
      // The sampled point-in-box check agrees with the exact distance away from contact.
      if (d > 0.02 || d == 0.0) {
        const bool sampled = sampled_cylinder_hits(p, r, h, boxes);
        if (d > 0.02) {
          EXPECT_FALSE(sampled);
        } else {
          ++colliding_samples;
          sampled_colliding += sampled;  // a thin overlap can slip between the samples
        }
        ++checked_samples;
      }
      if (d == 0.0 && first < 0.0) first = time;
      min_clear = std::min(min_clear, d);
    }
    EXPECT_EQ(tc.samples, steps + 1);
    if (ambiguous) continue;
    EXPECT_EQ(tc.collides(), first >= 0.0);
    EXPECT_NEAR(tc.first_collision_time_s, first, 1e-9);
    EXPECT_NEAR(tc.min_clearance_m, min_clear, 2e-3);
    colliding_trajectories += tc.collides();
  }
  EXPECT_GT(colliding_trajectories, 3);
  EXPECT_GT(checked_samples, 100);
  EXPECT_GE(sampled_colliding, 0.8 * colliding_samples);
}

TEST(Collision, YawedBoxAirframeAndCylinderObstacles) {
  em::CollisionConfig cfg;
  cfg.shape = em::CollisionConfig::Shape::kBox;
  cfg.margin_m = 0.0;
  cfg.propeller_radius_m = 0.0;
  cfg.wheelbase_m = 0.4;  // box 0.4 × 0.4
  em::CollisionChecker checker(cfg);
  em::ObstacleCylinder pole;
  pole.center_world = Vector3d(0.0, 0.0, 0.0);
  pole.radius_m = 0.1;
  pole.height_m = 2.0;
  checker.set_obstacles({}, {pole});
  // Along the diagonal the axis-aligned box's corner reaches 0.2·√2 = 0.283 (+ 0.1 pole radius
  // = 0.383 > 0.35: contact); yawed by 45° a face looks at the pole, 0.2 + 0.1 < 0.35: free.
  const Vector3d p(0.35 / std::sqrt(2.0), 0.35 / std::sqrt(2.0), 0.0);
  EXPECT_TRUE(checker.collides(p, 0.0));
  EXPECT_FALSE(checker.collides(p, M_PI / 4));
  EXPECT_NEAR(checker.check_pose(p, M_PI / 4).clearance_m, 0.35 - 0.2 - 0.1, 2e-3);
  // Cylinder–cylinder clearance: closed form.
  em::CollisionChecker cyl(em::CollisionConfig{});
  cyl.set_obstacles({}, {pole});
  const double r = em::CollisionConfig{}.radius_m();
  EXPECT_NEAR(cyl.check_pose(Vector3d(1.0, 0.0, 0.0)).clearance_m, 1.0 - r - 0.1, 2e-3);
}

TEST(Collision, EdgeCasesAndValidation) {
  em::CollisionChecker checker;
  EXPECT_FALSE(checker.collides(Vector3d::Zero()));
  EXPECT_EQ(checker.check_trajectory(earol::Trajectory()).status, em::TrajectoryCheck::Status::kEmptyTrajectory);
  EXPECT_EQ(checker.check_trajectory(earol::Trajectory::hold(Vector3d::Zero(), 1.0)).status,
            em::TrajectoryCheck::Status::kNoObstacles);
  em::ObstacleBox bad;
  bad.half_extents_m = Vector3d(0.0, 1.0, 1.0);
  EXPECT_THROW(checker.set_obstacles({bad}), earol::Error);
  EXPECT_THROW(checker.collides(Vector3d(std::nan(""), 0, 0)), earol::Error);
  em::CollisionConfig cfg;
  cfg.sample_dt_s = 0.0;
  EXPECT_THROW(em::CollisionChecker{cfg}, earol::Error);
  // The platform's collision radius is honoured when it is larger.
  earol::PlatformParams platform;
  platform.collision_radius_m = 0.6;
  EXPECT_NEAR(em::CollisionConfig::from_platform(platform).radius_m(), 0.6, 1e-12);
}
