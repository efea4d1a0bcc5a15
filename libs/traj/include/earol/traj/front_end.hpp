#pragma once
/// \file
/// The planner's front end (EAROL §V-A needs initial Q and T): A* on an inflated occupancy
/// grid from start to goal, line-of-sight shortening, and the initial MINCO waypoints and
/// time allocation from v_max and a_max.
///
/// The grid is read through the small `OccupancyView` interface, so any occupancy map (the
/// mapping module's grid, or a distance field thresholded at the inflation radius through
/// `DistanceFieldOccupancy`) can drive the search.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "earol/core/distance_field.hpp"

namespace earol::traj {

/// A read-only 3-D occupancy grid, already inflated by the vehicle's safety radius.
class OccupancyView {
 public:
  virtual ~OccupancyView() = default;
  virtual Eigen::Vector3i dimensions() const = 0;       ///< cells along x, y, z
  virtual double resolution_m() const = 0;              ///< cell edge [m]
  virtual Eigen::Vector3d origin_world() const = 0;     ///< min corner of cell (0, 0, 0) [m]
  virtual bool is_free(const Eigen::Vector3i& cell) const = 0;  ///< false outside the grid
  /// Cost factor ≥ 1 of a step into a free cell (1: plain Euclidean length). A view can make
  /// some free cells dearer than others, e.g. cells never observed: the search then takes a
  /// route through unknown space only when the known one is that much longer.
  virtual double traversal_cost(const Eigen::Vector3i& /*cell*/) const { return 1.0; }

  bool in_bounds(const Eigen::Vector3i& cell) const {
    const Eigen::Vector3i dim = dimensions();
    return (cell.array() >= 0).all() && (cell.array() < dim.array()).all();
  }
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p_world) const {
    return ((p_world - origin_world()) / resolution_m()).array().floor().cast<int>();
  }
  Eigen::Vector3d center_of(const Eigen::Vector3i& cell) const {
    return origin_world() + (cell.cast<double>().array() + 0.5).matrix() * resolution_m();
  }
  /// Whether the straight segment a–b stays in free cells (sampled every half cell).
  bool segment_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
};

/// Occupancy from a distance field: a cell is free when dis(centre) > inflation_m. Cells are
/// evaluated lazily and cached, so a search touches only the cells it expands.
class DistanceFieldOccupancy : public OccupancyView {
 public:
  DistanceFieldOccupancy(const DistanceField& field, const Eigen::Vector3d& bounds_min,
                         const Eigen::Vector3d& bounds_max, double resolution_m,
                         double inflation_m);
  Eigen::Vector3i dimensions() const override { return dim_; }
  double resolution_m() const override { return resolution_; }
  Eigen::Vector3d origin_world() const override { return origin_; }
  bool is_free(const Eigen::Vector3i& cell) const override;

 private:
  const DistanceField& field_;
  Eigen::Vector3d origin_;
  Eigen::Vector3i dim_;
  double resolution_;
  double inflation_;
  mutable std::vector<signed char> cache_;  // −1 unknown, 0 occupied, 1 free
};

enum class SearchStatus { kFound, kStartBlocked, kGoalBlocked, kNoPath, kExpansionLimit };
std::string to_string(SearchStatus s);

struct SearchResult {
  SearchStatus status = SearchStatus::kNoPath;
  std::vector<Eigen::Vector3d> path;  ///< start, cell centres …, goal [m]
  int expansions = 0;
  double length_m = 0.0;
  std::string message;
};

/// A* with 26-connectivity, step costs Euclidean length × the view's traversal_cost (≥ 1) of
/// the entered cell, and the (consistent) Euclidean heuristic
/// scaled by heuristic_weight ≥ 1 (1: optimal paths; w > 1: weighted A*, paths at most w
/// times longer than optimal, far fewer expansions — the shortening step removes most of the
/// difference). A start or goal in an occupied cell is snapped to the nearest free cell
/// within `snap_radius_cells`; beyond that the search reports kStartBlocked / kGoalBlocked.
SearchResult astar_search(const OccupancyView& grid, const Eigen::Vector3d& start,
                          const Eigen::Vector3d& goal, int max_expansions,
                          int snap_radius_cells = 4, double heuristic_weight = 1.0);

/// Greedy line-of-sight shortening: from each kept vertex jump to the farthest later vertex
/// visible along a free segment. Keeps the first and last points.
std::vector<Eigen::Vector3d> shorten_path(const OccupancyView& grid,
                                          const std::vector<Eigen::Vector3d>& path);

/// Initial MINCO parameters from a polyline.
struct InitialGuess {
  Eigen::Matrix3Xd inner_waypoints;  ///< 3 × (M − 1)
  Eigen::VectorXd durations_s;       ///< M
};

/// Time to travel `distance_m` from rest to rest with a trapezoidal speed profile [s].
double trapezoid_time(double distance_m, double v_max, double a_max);

/// Waypoints along the polyline (every vertex kept, long segments split so no piece is longer
/// than piece_length_m; or exactly `pieces` pieces equally spaced in arc length when > 0) and
/// durations from one rest-to-rest trapezoidal profile over the whole arc length, so the
/// guess accelerates and brakes once instead of at every waypoint.
InitialGuess make_initial_guess(const std::vector<Eigen::Vector3d>& path, int pieces,
                                double piece_length_m, double v_max, double a_max);

}  // namespace earol::traj
