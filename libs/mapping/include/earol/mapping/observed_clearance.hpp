#pragma once
/// \file
/// `ObservedClearance`: a `DistanceField` that answers "how far is this point from the nearest
/// surface the maps have seen, and have they looked at all?", for tests that must not pass on
/// ignorance, such as the ring detector's hole test (a ring's hollow centre lies about a radius
/// from any surface; a circle fitted to scan curves on a wall is centred on it).
///
///  - Inside the local planning window, the ESDF's distance where the point's cell was observed;
///    an unobserved cell gives 0 (no evidence of free space is no evidence of a hole).
///  - Beyond the local window but inside the global grid, the distance to the nearest occupied
///    global cell within `reach_m` (its near face: centre distance minus half a cell, ≥ 0), and
///    reach_m when there is none; an unobserved global cell gives 0.
///  - Outside both: not contained.
///
/// Holds non-owning references: the maps must outlive it.

#include <Eigen/Core>

#include "earol/core/distance_field.hpp"
#include "earol/mapping/esdf.hpp"
#include "earol/mapping/occupancy_grid.hpp"

namespace earol::mapping {

class ObservedClearance final : public DistanceField {
 public:
  /// `local_esdf` is the ESDF of `local_grid`; `reach_m` > 0 bounds the search in the global grid.
  ObservedClearance(const Esdf& local_esdf, const OccupancyGrid& local_grid, const OccupancyGrid& global_grid,
                    double reach_m);

  bool contains(const Eigen::Vector3d& p_world) const override;
  /// The clearance described in the file comment [m]; the gradient (if asked) is zero.
  double distance(const Eigen::Vector3d& p_world, Eigen::Vector3d* gradient_world = nullptr) const override;

  double reach_m() const { return reach_m_; }

 private:
  const Esdf& esdf_;
  const OccupancyGrid& local_;
  const OccupancyGrid& global_;
  double reach_m_;
};

}  // namespace earol::mapping
