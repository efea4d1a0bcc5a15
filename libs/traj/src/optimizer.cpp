#include "earol/traj/optimizer.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>

#include "earol/core/error.hpp"
#include "earol/traj/nlopt_backend.hpp"

namespace earol::traj {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool finite_state(const KinematicState& x) {
  return x.p_world.allFinite() && x.v_world.allFinite() && x.a_world.allFinite() &&
         x.j_world.allFinite();
}

PlanResult failure(Status status, std::string message) {
  PlanResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

// Step used for the post-solve collision check [s].
constexpr double kCheckDt = 0.01;

}  // namespace

std::string to_string(Status s) {
  switch (s) {
    case Status::kSuccess: return "success";
    case Status::kInvalidInput: return "invalid_input";
    case Status::kStartInCollision: return "start_in_collision";
    case Status::kGoalInCollision: return "goal_in_collision";
    case Status::kNoPath: return "no_path";
    case Status::kCollision: return "collision";
    case Status::kSolverFailed: return "solver_failed";
  }
  return "unknown";
}

Eigen::Matrix3Xd TrajectoryOptimizer::boundary(const KinematicState& x) const {
  Eigen::Matrix3Xd m(3, cfg_.s);
  const Eigen::Vector3d cols[4] = {x.p_world, x.v_world, x.a_world, x.j_world};
  for (int d = 0; d < cfg_.s; ++d) m.col(d) = cols[d];
  return m;
}

PlanResult TrajectoryOptimizer::plan(const KinematicState& start, const Eigen::Vector3d& goal,
                                     const DistanceField& field,
                                     const OccupancyView& occupancy) const {
  const auto t0 = Clock::now();
  try {
    cfg_.validate();
  } catch (const Error& e) {
    return failure(Status::kInvalidInput, e.what());
  }
  if (!finite_state(start) || !goal.allFinite()) {
    return failure(Status::kInvalidInput, "start state or goal is not finite");
  }
  if (field.contains(start.p_world) && field.distance(start.p_world) <= 0.0) {
    return failure(Status::kStartInCollision, "the start lies inside an obstacle");
  }
  if (!field.contains(goal) || field.distance(goal) <= 0.0) {
    return failure(Status::kGoalInCollision, field.contains(goal)
                                                 ? "the goal lies inside an obstacle"
                                                 : "the goal lies outside the distance field");
  }

  // Front end: A* on the inflated occupancy, then line-of-sight shortening.
  const SearchResult search =
      astar_search(occupancy, start.p_world, goal, cfg_.max_expansions, 4,
                   cfg_.search_heuristic_weight);
  if (search.status != SearchStatus::kFound) {
    PlanResult r = failure(Status::kNoPath, "front end: " + search.message);
    r.front_end_ms = ms_since(t0);
    return r;
  }
  const std::vector<Eigen::Vector3d> path = shorten_path(occupancy, search.path);

  // Initial Q and T from v_max, a_max (slightly conservative so the guess starts feasible).
  const InitialGuess guess = make_initial_guess(
      path, cfg_.pieces, cfg_.piece_length_m, cfg_.allocation_speed_ratio * cfg_.max_vel_mps,
      cfg_.allocation_speed_ratio * cfg_.max_acc_mps2);
  const double front_end_ms = ms_since(t0);

  // Back end: min Σ λ_i J_i over (Q, T) (EAROL §V-A).
  KinematicState goal_state;
  goal_state.p_world = goal;
  PlanResult r =
      optimize(start, goal_state, guess.inner_waypoints, guess.durations_s, &field, true);
  r.front_end_path = path;
  r.front_end_ms = front_end_ms;
  return r;
}

PlanResult TrajectoryOptimizer::plan(const KinematicState& start, const Eigen::Vector3d& goal,
                                     const DistanceField& field,
                                     const Eigen::Vector3d& bounds_min,
                                     const Eigen::Vector3d& bounds_max) const {
  try {
    cfg_.validate();
    const DistanceFieldOccupancy occupancy(field, bounds_min, bounds_max,
                                           cfg_.grid_resolution_m, cfg_.search_inflation_m);
    return plan(start, goal, field, occupancy);
  } catch (const Error& e) {
    return failure(Status::kInvalidInput, e.what());
  }
}

PlanResult TrajectoryOptimizer::optimize(const KinematicState& start, const KinematicState& goal,
                                         const Eigen::Matrix3Xd& initial_waypoints,
                                         const Eigen::VectorXd& initial_durations_s,
                                         const DistanceField* field,
                                         bool optimize_waypoints) const {
  const auto t0 = Clock::now();
  const std::clock_t c0 = std::clock();
  try {
    cfg_.validate();
  } catch (const Error& e) {
    return failure(Status::kInvalidInput, e.what());
  }
  const int M = static_cast<int>(initial_durations_s.size());
  if (M < 1) return failure(Status::kInvalidInput, "need at least one piece (got 0 durations)");
  if (initial_waypoints.cols() != M - 1) {
    return failure(Status::kInvalidInput,
                   "expected " + std::to_string(M - 1) + " inner waypoints for " +
                       std::to_string(M) + " pieces, got " +
                       std::to_string(initial_waypoints.cols()));
  }
  if (!initial_waypoints.allFinite()) {
    return failure(Status::kInvalidInput, "initial waypoints contain NaN or infinity");
  }
  if (!initial_durations_s.allFinite() || initial_durations_s.minCoeff() <= 0.0) {
    return failure(Status::kInvalidInput, "initial durations must be positive and finite");
  }
  if (!finite_state(start) || !finite_state(goal)) {
    return failure(Status::kInvalidInput, "start or goal state is not finite");
  }

  PlanResult r;
  try {
    TrajectoryCost cost(cfg_, boundary(start), boundary(goal), M, field, optimize_waypoints,
                        initial_waypoints);
    Eigen::VectorXd x = cost.pack(initial_waypoints, initial_durations_s);
    const Objective objective = [&cost](const Eigen::VectorXd& xx, Eigen::VectorXd& g) {
      return cost.evaluate(xx, g);
    };
    const LbfgsResult solved = cfg_.backend == SolverBackend::kNlopt
                                   ? minimize_nlopt_lbfgs(objective, x, cfg_.lbfgs)
                                   : minimize_lbfgs(objective, x, cfg_.lbfgs);
    r.solver_status = solved.status;
    r.message = solved.message;
    r.iterations = solved.iterations;
    r.evaluations = solved.evaluations;
    if (!solved.usable()) {
      r.status = Status::kSolverFailed;
      r.message = "solver: " + solved.message;
      r.optimize_ms = ms_since(t0);
      return r;
    }
    // Re-evaluate at the returned point so the MINCO state and breakdown belong to it.
    Eigen::VectorXd g;
    r.cost = cost.evaluate(x, g);
    r.breakdown = cost.last_breakdown();
    cost.unpack(x, r.inner_waypoints, r.durations_s);
    r.trajectory = cost.minco().trajectory();
    r.goal = goal;
  } catch (const Error& e) {
    r.status = Status::kSolverFailed;
    r.message = e.what();
    r.optimize_ms = ms_since(t0);
    return r;
  }

  // Collision check on the same field at kCheckDt.
  r.status = Status::kSuccess;
  r.message = "solver " + to_string(r.solver_status) + " after " +
              std::to_string(r.iterations) + " iterations (" + r.message + ")";
  if (field != nullptr) {
    // A start already inside the collision distance (the vehicle is there) may only move away.
    double limit = cfg_.collision_distance_m;
    if (field->contains(start.p_world)) limit = std::min(limit, field->distance(start.p_world));
    const int n = static_cast<int>(std::ceil(r.trajectory.duration() / kCheckDt));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector3d p = r.trajectory.position(std::min(k * kCheckDt, r.trajectory.duration()));
      const double d = field->contains(p) ? field->distance(p) : std::numeric_limits<double>::infinity();
      if (d <= 0.0 || d < limit) {
        r.status = Status::kCollision;
        r.message += "; the trajectory comes within " + std::to_string(d) +
                     " m of an obstacle (limit " + std::to_string(limit) + " m) at t = " +
                     std::to_string(k * kCheckDt) + " s";
        break;
      }
    }
  }
  r.optimize_ms = ms_since(t0);
  r.optimize_cpu_ms = 1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  return r;
}

PlanResult TrajectoryOptimizer::replan(const KinematicState& current, double t_s,
                                       const PlanResult& previous, const Eigen::Vector3d& goal,
                                       const DistanceField& field,
                                       const OccupancyView& occupancy) const {
  if (!finite_state(current) || !goal.allFinite() || !std::isfinite(t_s)) {
    return failure(Status::kInvalidInput, "replan: current state, time or goal is not finite");
  }
  const bool usable = !previous.trajectory.empty() && previous.durations_s.size() >= 1 &&
                      previous.inner_waypoints.cols() == previous.durations_s.size() - 1;
  const bool goal_kept = usable && (goal - previous.goal.p_world).norm() <= cfg_.piece_length_m;
  if (!usable || !goal_kept || t_s >= previous.trajectory.duration()) {
    PlanResult r = plan(current, goal, field, occupancy);
    r.message = "replan from scratch: " + r.message;
    return r;
  }
  if (!field.contains(goal) || field.distance(goal) <= 0.0) {
    return failure(Status::kGoalInCollision, "replan: the goal lies inside an obstacle");
  }
  // Warm start: the pieces still ahead of t_s; the current piece keeps its remaining time.
  const auto [piece, tau] = previous.trajectory.locate(std::max(t_s, 0.0));
  const int M_prev = static_cast<int>(previous.durations_s.size());
  int first = static_cast<int>(piece);
  double first_duration = previous.durations_s(first) - tau;
  if (first_duration < 0.2 * previous.durations_s(first) && first + 1 < M_prev) {
    // A sliver of the current piece merges into the next one (its end waypoint is dropped).
    ++first;
    first_duration += previous.durations_s(first);
  }
  const int M = M_prev - first;
  Eigen::VectorXd T0 = previous.durations_s.tail(M);
  T0(0) = std::max(first_duration, 0.05);
  const Eigen::Matrix3Xd Q0 = previous.inner_waypoints.rightCols(M - 1);
  KinematicState goal_state;
  goal_state.p_world = goal;
  PlanResult r = optimize(current, goal_state, Q0, T0, &field, true);
  if (r.status == Status::kCollision || r.status == Status::kSolverFailed) {
    PlanResult fresh = plan(current, goal, field, occupancy);
    fresh.message = "warm start failed (" + r.message + "), replanned from scratch: " +
                    fresh.message;
    return fresh;
  }
  r.message = "warm-started from " + std::to_string(M) + " remaining pieces; " + r.message;
  return r;
}

TrajectoryReport inspect_trajectory(const Trajectory& traj, double dt_s,
                                    const DistanceField* field) {
  EAROL_CHECK(dt_s > 0.0, "inspect_trajectory: dt_s must be positive");
  TrajectoryReport rep;
  rep.min_distance_m = std::numeric_limits<double>::infinity();
  if (traj.empty()) return rep;
  const int n = static_cast<int>(std::ceil(traj.duration() / dt_s));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(k * dt_s, traj.duration());
    rep.max_vel_mps = std::max(rep.max_vel_mps, traj.velocity(t).norm());
    rep.max_acc_mps2 = std::max(rep.max_acc_mps2, traj.acceleration(t).norm());
    rep.max_jerk_mps3 = std::max(rep.max_jerk_mps3, traj.jerk(t).norm());
    if (field != nullptr) {
      const Eigen::Vector3d p = traj.position(t);
      if (field->contains(p)) rep.min_distance_m = std::min(rep.min_distance_m, field->distance(p));
    }
    ++rep.samples;
  }
  return rep;
}

}  // namespace earol::traj
