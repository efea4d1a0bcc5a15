// The facade end to end: forests, pure waypoint problems, infeasible requests, replanning.
#include <gtest/gtest.h>

#include <limits>

#include "earol/traj/optimizer.hpp"
#include "earol/traj/primitive_field.hpp"

namespace earol::traj {
namespace {

PrimitiveField forest(unsigned seed) {
  PrimitiveField::ForestSpec spec;
  spec.count = 22;
  spec.centers_min = {1.5, -4.0};
  spec.centers_max = {14.5, 4.0};
  spec.keep_free = {{0, 0, 1}, {16, 0, 1}};
  return PrimitiveField::random_forest(seed, spec);
}

void expect_feasible(const Config& cfg, const PlanResult& r, const DistanceField* field) {
  const TrajectoryReport rep = inspect_trajectory(r.trajectory, 0.001, field);
  EXPECT_LE(rep.max_vel_mps, 1.01 * cfg.max_vel_mps);
  EXPECT_LE(rep.max_acc_mps2, 1.01 * cfg.max_acc_mps2);
  EXPECT_LE(rep.max_jerk_mps3, 1.01 * cfg.max_jerk_mps3);
  if (field != nullptr) {
    EXPECT_GE(rep.min_distance_m, cfg.clearance_m - 0.02);
  }
}

TEST(TrajectoryOptimizer, PlansThroughSeededForests) {
  Config cfg;
  const TrajectoryOptimizer opt(cfg);
  for (unsigned seed : {1u, 2u, 3u}) {
    const PrimitiveField field = forest(seed);
    KinematicState start;
    start.p_world = {0, 0, 1};
    const Eigen::Vector3d goal(16, 0, 1);
    const PlanResult r = opt.plan(start, goal, field, {-1, -5, 0.5}, {17, 5, 1.5});
    ASSERT_EQ(r.status, Status::kSuccess) << "seed " << seed << ": " << r.message;
    EXPECT_GT(r.iterations, 0);
    EXPECT_LT((r.trajectory.position(0) - start.p_world).norm(), 1e-9);
    EXPECT_LT((r.trajectory.position(r.trajectory.duration()) - goal).norm(), 1e-6);
    EXPECT_LT(r.trajectory.velocity(r.trajectory.duration()).norm(), 1e-6);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + r.message);
    expect_feasible(cfg, r, &field);
  }
}

TEST(TrajectoryOptimizer, NloptBackendAlsoPlans) {
  Config cfg;
  cfg.backend = SolverBackend::kNlopt;
  const TrajectoryOptimizer opt(cfg);
  const PrimitiveField field = forest(4);
  KinematicState start;
  start.p_world = {0, 0, 1};
  const PlanResult r = opt.plan(start, {16, 0, 1}, field, {-1, -5, 0.5}, {17, 5, 1.5});
  ASSERT_EQ(r.status, Status::kSuccess) << r.message;
  const TrajectoryReport rep = inspect_trajectory(r.trajectory, 0.001, &field);
  EXPECT_GT(rep.min_distance_m, 0.0);
}

TEST(TrajectoryOptimizer, PureWaypointProblemPassesThroughWaypoints) {
  Config cfg;
  const TrajectoryOptimizer opt(cfg);
  Eigen::Matrix3Xd Q(3, 2);
  Q << 2, 4,  //
      1, -1,    //
      1, 1;
  Eigen::VectorXd T = Eigen::VectorXd::Constant(3, 2.0);
  KinematicState start, goal;
  start.p_world = {0, 0, 1};
  goal.p_world = {6, 0, 1};
  const PlanResult r = opt.optimize(start, goal, Q, T, nullptr, false);
  ASSERT_EQ(r.status, Status::kSuccess) << r.message;
  double t = 0.0;
  for (int i = 0; i < 2; ++i) {
    t += r.durations_s(i);
    EXPECT_LT((r.trajectory.position(t) - Q.col(i)).norm(), 1e-9);
  }
  expect_feasible(cfg, r, nullptr);
  // Time-optimal-ish: no faster than the path at v_max, and not much slower.
  const double length = (Q.col(0) - start.p_world).norm() + (Q.col(1) - Q.col(0)).norm() +
                        (goal.p_world - Q.col(1)).norm();
  EXPECT_GT(r.trajectory.duration(), length / cfg.max_vel_mps);
  EXPECT_LT(r.trajectory.duration(), 2.0 * length / cfg.max_vel_mps);
}

TEST(TrajectoryOptimizer, InfeasibleRequestsReturnAStatus) {
  PrimitiveField field({-1, -5, 0}, {17, 5, 2});
  Cylinder c;
  c.center_xy = {8.0, 0.0};
  c.radius_m = 1.0;
  field.add(c);
  KinematicState start;
  start.p_world = {0, 0, 1};
  const TrajectoryOptimizer opt;

  PlanResult r = opt.plan(start, {8, 0, 1}, field, {-1, -5, 0.5}, {17, 5, 1.5});
  EXPECT_EQ(r.status, Status::kGoalInCollision);
  EXPECT_FALSE(r.message.empty());

  KinematicState inside;
  inside.p_world = {8.2, 0.1, 1};
  r = opt.plan(inside, {16, 0, 1}, field, {-1, -5, 0.5}, {17, 5, 1.5});
  EXPECT_EQ(r.status, Status::kStartInCollision);

  KinematicState goal;
  goal.p_world = {6, 0, 1};
  r = opt.optimize(start, goal, Eigen::Matrix3Xd(3, 0), Eigen::VectorXd(0), &field);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("piece"), std::string::npos) << r.message;

  Eigen::Matrix3Xd Q = Eigen::Matrix3Xd::Zero(3, 1);
  Q(1, 0) = std::numeric_limits<double>::quiet_NaN();
  r = opt.optimize(start, goal, Q, Eigen::VectorXd::Ones(2), &field);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("NaN"), std::string::npos) << r.message;

  Config bad;
  bad.max_vel_mps = 0.0;
  r = TrajectoryOptimizer(bad).plan(start, {16, 0, 1}, field, {-1, -5, 0.5}, {17, 5, 1.5});
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("max_vel_mps"), std::string::npos) << r.message;
  bad.max_vel_mps = -1.0;
  r = TrajectoryOptimizer(bad).optimize(start, goal, Eigen::Matrix3Xd::Zero(3, 1),
                                        Eigen::VectorXd::Ones(2), nullptr);
  EXPECT_EQ(r.status, Status::kInvalidInput);

  KinematicState nan_start = start;
  nan_start.v_world.x() = std::numeric_limits<double>::quiet_NaN();
  r = opt.plan(nan_start, {16, 0, 1}, field, {-1, -5, 0.5}, {17, 5, 1.5});
  EXPECT_EQ(r.status, Status::kInvalidInput);

  // A goal walled in: the front end finds no path.
  PrimitiveField walled({-1, -5, 0}, {17, 5, 2});
  walled.add(Box{{10.0, -6.0, -1.0}, {10.5, 6.0, 3.0}});
  r = opt.plan(start, {16, 0, 1}, walled, {-1, -5, 0.5}, {17, 5, 1.5});
  EXPECT_EQ(r.status, Status::kNoPath);
  EXPECT_FALSE(r.message.empty());
}

// J_o is soft: a solution may pass closer than D. collision_distance_m turns a pass closer than
// the airframe radius into kCollision. A straight path (collinear, fixed waypoints) runs
// parallel to a box face 0.15 m away, so its closest approach is 0.15 m in closed form.
TEST(TrajectoryOptimizer, RejectsSolutionsCloserThanTheCollisionDistance) {
  PrimitiveField field({-1, -3, 0}, {7, 3, 2});
  field.add(Box{{1.0, 0.15, 0.0}, {5.0, 1.0, 2.0}});
  Eigen::Matrix3Xd Q(3, 2);
  Q << 2, 4,  //
      0, 0,   //
      1, 1;
  const Eigen::VectorXd T = Eigen::VectorXd::Constant(3, 2.0);
  KinematicState start, goal;
  start.p_world = {0, 0, 1};
  goal.p_world = {6, 0, 1};
  const auto solve = [&](double collision_distance_m) {
    Config cfg;
    cfg.collision_distance_m = collision_distance_m;
    return TrajectoryOptimizer(cfg).optimize(start, goal, Q, T, &field, false);
  };
  const PlanResult lenient = solve(0.0);
  ASSERT_EQ(lenient.status, Status::kSuccess) << lenient.message;
  EXPECT_NEAR(inspect_trajectory(lenient.trajectory, 0.001, &field).min_distance_m, 0.15, 1e-3);
  EXPECT_EQ(solve(0.10).status, Status::kSuccess);
  const PlanResult strict = solve(0.25);
  EXPECT_EQ(strict.status, Status::kCollision);
  EXPECT_NE(strict.message.find("limit 0.25"), std::string::npos) << strict.message;

  // A start already 0.10 m from a wall may leave it: the path runs straight away from the face.
  PrimitiveField wall({-1, -3, 0}, {7, 3, 2});
  wall.add(Box{{-1.0, -3.0, 0.0}, {-0.1, 3.0, 2.0}});
  Config cfg;
  cfg.collision_distance_m = 0.25;
  const PlanResult away = TrajectoryOptimizer(cfg).optimize(start, goal, Q, T, &wall, false);
  EXPECT_EQ(away.status, Status::kSuccess) << away.message;
  // … but not come closer than it started: from 0.10 m off one wall to 0.05 m off another.
  PrimitiveField walls({-1, -3, 0}, {7, 3, 2});
  walls.add(Box{{-1.0, -3.0, 0.0}, {-0.05, 3.0, 2.0}});
  walls.add(Box{{6.1, -3.0, 0.0}, {7.0, 3.0, 2.0}});
  KinematicState near = start, nearer = goal;
  near.p_world = {6.0, 0.0, 1.0};
  nearer.p_world = {0.0, 0.0, 1.0};
  Eigen::Matrix3Xd Q_back(3, 2);
  Q_back << 4, 2,  //
      0, 0,        //
      1, 1;
  const PlanResult back = TrajectoryOptimizer(cfg).optimize(near, nearer, Q_back, T, &walls, false);
  EXPECT_EQ(back.status, Status::kCollision) << back.message;

  Config bad;
  bad.collision_distance_m = -0.1;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(TrajectoryOptimizer, ReplansFromMidTrajectoryStateWithWarmStart) {
  Config cfg;
  const TrajectoryOptimizer opt(cfg);
  const PrimitiveField field = forest(5);
  const DistanceFieldOccupancy grid(field, {-1, -5, 0.5}, {17, 5, 1.5}, cfg.grid_resolution_m,
                                    cfg.search_inflation_m);
  KinematicState start;
  start.p_world = {0, 0, 1};
  const Eigen::Vector3d goal(16, 0, 1);
  const PlanResult first = opt.plan(start, goal, field, grid);
  ASSERT_EQ(first.status, Status::kSuccess) << first.message;

  const double t_now = 0.4 * first.trajectory.duration();
  KinematicState now;
  now.p_world = first.trajectory.position(t_now);
  now.v_world = first.trajectory.velocity(t_now);
  now.a_world = first.trajectory.acceleration(t_now);
  const PlanResult second = opt.replan(now, t_now, first, goal + Eigen::Vector3d(0, 0.3, 0),
                                       field, grid);
  ASSERT_EQ(second.status, Status::kSuccess) << second.message;
  EXPECT_NE(second.message.find("warm-started"), std::string::npos) << second.message;
  EXPECT_LT((second.trajectory.position(0) - now.p_world).norm(), 1e-9);
  EXPECT_LT((second.trajectory.velocity(0) - now.v_world).norm(), 1e-9);
  EXPECT_LT((second.trajectory.acceleration(0) - now.a_world).norm(), 1e-9);
  EXPECT_LT((second.trajectory.position(second.trajectory.duration()) -
             (goal + Eigen::Vector3d(0, 0.3, 0))).norm(), 1e-6);
  expect_feasible(cfg, second, &field);
  // Fewer pieces than the full plan: only what is left.
  EXPECT_LT(second.durations_s.size(), first.durations_s.size());

  // A goal far away falls back to a fresh plan.
  const PlanResult third = opt.replan(now, t_now, first, {15, 3, 1}, field, grid);
  EXPECT_EQ(third.status, Status::kSuccess) << third.message;
  EXPECT_NE(third.message.find("scratch"), std::string::npos) << third.message;
}

}  // namespace
}  // namespace earol::traj
