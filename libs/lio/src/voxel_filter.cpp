#include "earol/lio/voxel_filter.hpp"

#include <algorithm>
#include <cmath>

namespace earol::lio {

const std::vector<std::uint32_t>& VoxelFilter::filter(const std::vector<Vec3>& points,
                                                      double voxel_m) {
  table_.clear();
  table_.reserve(points.size());
  kept_.clear();
  const double inv = 1.0 / voxel_m;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3& p = points[i];
    if (!p.allFinite()) continue;
    if (table_.try_emplace(mapping::voxel_key(p, inv), 1).second) {
      kept_.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return kept_;
}

double adapt_voxel_size(double d_old, double density, double target_density, double eta,
                        double d_min, double d_max) {
  const double d_new = d_old * std::exp(-eta * (density - target_density) / target_density);
  return std::clamp(d_new, d_min, d_max);
}

}  // namespace earol::lio
