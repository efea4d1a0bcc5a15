#include "earol/lio/coarse_layer.hpp"

namespace earol::lio {

void CoarseLayer::insert(const Vec3& p_world) {
  const mapping::VoxelKey key = mapping::voxel_key(p_world, inv_);
  auto [idx, created] = index_.try_emplace(key, static_cast<std::uint32_t>(cells_.size()));
  if (created) {
    cells_.push_back(Cell{});
    cells_.back().key = key;
  }
  Cell& c = cells_[*idx];
  // Moments relative to the voxel corner keep the sums well conditioned far from the origin.
  const Vec3 q = p_world - mapping::voxel_origin(key, voxel_m_);
  c.count += 1.0;
  c.sum += q;
  c.sum_outer.noalias() += q * q.transpose();
}

bool CoarseLayer::plane_at(const Vec3& p_world, double max_thickness_m, PlaneFit& out) const {
  const mapping::VoxelKey key = mapping::voxel_key(p_world, inv_);
  const std::uint32_t* idx = index_.find(key);
  if (!idx) return false;
  const Cell& c = cells_[*idx];
  if (!fit_plane_from_moments(c.count, c.sum, c.sum_outer, max_thickness_m, out)) return false;
  out.centroid += mapping::voxel_origin(key, voxel_m_);
  return true;
}

std::size_t CoarseLayer::remove_far_from(const Vec3& center, double radius_m) {
  std::size_t removed = 0;
  const double r2 = radius_m * radius_m;
  for (std::size_t i = 0; i < cells_.size();) {
    if ((mapping::voxel_center(cells_[i].key, voxel_m_) - center).squaredNorm() <= r2) {
      ++i;
      continue;
    }
    index_.erase(cells_[i].key);
    if (i + 1 != cells_.size()) {
      cells_[i] = cells_.back();
      *index_.find(cells_[i].key) = static_cast<std::uint32_t>(i);
    }
    cells_.pop_back();
    ++removed;
  }
  return removed;
}

void CoarseLayer::clear() {
  cells_.clear();
  index_.clear();
}

}  // namespace earol::lio
