#pragma once
/// \file
/// `InflatedOccupancy`: the mapping module's `OccupancyGrid` seen through the front end's
/// `OccupancyView`, with every occupied cell dilated by a ball of the inflation radius (and,
/// optionally, unknown cells treated as occupied). The dilation is computed once at
/// construction, so is_free() is one lookup.

#include <vector>

#include "earol/mapping/occupancy_grid.hpp"
#include "earol/traj/front_end.hpp"

namespace earol::traj {

class InflatedOccupancy : public OccupancyView {
 public:
  /// Snapshot of `grid`'s current window. inflation_m ≥ 0 [m].
  InflatedOccupancy(const mapping::OccupancyGrid& grid, double inflation_m,
                    bool unknown_is_occupied = false);

  Eigen::Vector3i dimensions() const override { return dim_; }
  double resolution_m() const override { return resolution_; }
  Eigen::Vector3d origin_world() const override { return origin_; }
  bool is_free(const Eigen::Vector3i& cell) const override;

 private:
  Eigen::Vector3i dim_;
  double resolution_;
  Eigen::Vector3d origin_;
  std::vector<char> blocked_;  // 1 where an occupied cell lies within the inflation radius
};

}  // namespace earol::traj
