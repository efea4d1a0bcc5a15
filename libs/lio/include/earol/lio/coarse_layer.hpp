#pragma once
/// \file
/// The coarse layer of the dual-layer map (EAROL section IV-B3, docs/paper-notes.md "Dual-layer
/// map"): coarse voxels hold summaries (count, Σp, Σppᵀ) of every point inserted into them,
/// from which a plane is fitted when the fine layer has no neighbours. Like the fine layer it
/// is dynamically activated: voxels far from the vehicle are evicted, so memory stays bounded.

#include <cstdint>
#include <vector>

#include "earol/lio/point_to_plane.hpp"
#include "earol/mapping/voxel_key.hpp"

namespace earol::lio {

class CoarseLayer {
 public:
  explicit CoarseLayer(double voxel_m = 1.2) : voxel_m_(voxel_m), inv_(1.0 / voxel_m) {}

  void insert(const Vec3& p_world);
  /// Plane of the coarse voxel containing p (false if absent or not planar).
  bool plane_at(const Vec3& p_world, double max_thickness_m, PlaneFit& out) const;
  std::size_t remove_far_from(const Vec3& center, double radius_m);
  std::size_t size() const { return cells_.size(); }
  void clear();

 private:
  struct Cell {
    mapping::VoxelKey key;
    double count = 0.0;
    Vec3 sum = Vec3::Zero();
    Mat3 sum_outer = Mat3::Zero();
  };
  double voxel_m_, inv_;
  std::vector<Cell> cells_;
  mapping::VoxelTable<std::uint32_t> index_;
};

}  // namespace earol::lio
