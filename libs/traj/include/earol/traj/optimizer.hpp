#pragma once
/// \file
/// `TrajectoryOptimizer`: the facade of earol::traj. `plan()` reads like EAROL §V-A:
/// front-end search → initial Q, T → min_{Q,T} Σ λ_i J_i by L-BFGS over MINCO → trajectory.
/// `replan()` restarts from the vehicle's current state mid-trajectory, warm-started from the
/// previous solution. Failures are data: every method returns a PlanResult with a Status and
/// a message and never throws on bad requests.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "earol/core/distance_field.hpp"
#include "earol/core/trajectory.hpp"
#include "earol/traj/config.hpp"
#include "earol/traj/cost.hpp"
#include "earol/traj/front_end.hpp"
#include "earol/traj/lbfgs.hpp"

namespace earol::traj {

/// Position and its derivatives in the world frame (jerk is used only when s = 4).
struct KinematicState {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d j_world = Eigen::Vector3d::Zero();
};

enum class Status {
  kSuccess,            ///< collision-free trajectory (solver converged, stalled or hit its cap)
  kInvalidInput,       ///< bad config, non-finite states/waypoints, zero pieces, …
  kStartInCollision,   ///< the start lies inside an obstacle (dis ≤ 0)
  kGoalInCollision,    ///< the goal lies inside an obstacle (dis ≤ 0)
  kNoPath,             ///< the front end found no path on the inflated grid
  kCollision,          ///< the optimised trajectory still touches an obstacle
  kSolverFailed,       ///< the optimizer could not evaluate the cost at the initial guess
};
std::string to_string(Status s);

struct PlanResult {
  Trajectory trajectory;
  Status status = Status::kInvalidInput;
  int iterations = 0;          ///< L-BFGS iterations (NLopt: evaluations)
  int evaluations = 0;         ///< cost evaluations
  double cost = 0.0;           ///< final Σ λ_i J_i
  std::string message;
  LbfgsStatus solver_status = LbfgsStatus::kInvalidStart;
  CostBreakdown breakdown;     ///< terms at the solution
  Eigen::Matrix3Xd inner_waypoints;  ///< solution Q (the warm start of replan())
  Eigen::VectorXd durations_s;       ///< solution T
  KinematicState goal;               ///< end state the solution reaches
  std::vector<Eigen::Vector3d> front_end_path;  ///< shortened search path (plan() only)
  double front_end_ms = 0.0;
  double optimize_ms = 0.0;      ///< wall time of the back end [ms]
  double optimize_cpu_ms = 0.0;  ///< process CPU time of the back end (std::clock) [ms]
  bool ok() const { return status == Status::kSuccess; }
};

class TrajectoryOptimizer {
 public:
  explicit TrajectoryOptimizer(const Config& cfg = Config{}) : cfg_(cfg) {}
  const Config& config() const { return cfg_; }

  /// Start (any p, v, a) to goal at rest, around the obstacles of `field`, searching on
  /// `occupancy` for the initial guess.
  PlanResult plan(const KinematicState& start, const Eigen::Vector3d& goal,
                  const DistanceField& field, const OccupancyView& occupancy) const;

  /// Same, with the occupancy derived from `field` on [bounds_min, bounds_max]
  /// (cells free where dis > search_inflation_m, at grid_resolution_m).
  PlanResult plan(const KinematicState& start, const Eigen::Vector3d& goal,
                  const DistanceField& field, const Eigen::Vector3d& bounds_min,
                  const Eigen::Vector3d& bounds_max) const;

  /// The back end alone: optimise from a given initial guess (M = durations.size() pieces).
  /// With optimize_waypoints = false the waypoints are kept and only the durations move (a
  /// pure waypoint problem). `field` may be null (no obstacle term).
  PlanResult optimize(const KinematicState& start, const KinematicState& goal,
                      const Eigen::Matrix3Xd& initial_waypoints,
                      const Eigen::VectorXd& initial_durations_s, const DistanceField* field,
                      bool optimize_waypoints = true) const;

  /// Replan from `current` (the vehicle's state, t_s seconds into previous.trajectory)
  /// to `goal`: the remaining pieces of `previous` are the warm start. Falls back to a full
  /// plan() when the previous solution is unusable, the goal moved by more than one piece
  /// length, or the warm-started solution collides.
  PlanResult replan(const KinematicState& current, double t_s, const PlanResult& previous,
                    const Eigen::Vector3d& goal, const DistanceField& field,
                    const OccupancyView& occupancy) const;

 private:
  Eigen::Matrix3Xd boundary(const KinematicState& x) const;
  Config cfg_;
};

/// Sampled properties of a trajectory (the figures of `earol bench traj`).
struct TrajectoryReport {
  double max_vel_mps = 0.0;
  double max_acc_mps2 = 0.0;
  double max_jerk_mps3 = 0.0;
  double min_distance_m = 0.0;  ///< min dis(p) over the samples (+∞ without a field)
  int samples = 0;
};

/// Sample every dt_s (and at the end) and record the maxima of ‖v‖, ‖a‖, ‖j‖ and the
/// smallest distance on `field` (may be null).
TrajectoryReport inspect_trajectory(const Trajectory& traj, double dt_s,
                                    const DistanceField* field);

}  // namespace earol::traj
