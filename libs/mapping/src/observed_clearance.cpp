// ObservedClearance: ESDF where the local map observed, the global grid beyond it.
#include "earol/mapping/observed_clearance.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"

namespace earol::mapping {

ObservedClearance::ObservedClearance(const Esdf& local_esdf, const OccupancyGrid& local_grid,
                                     const OccupancyGrid& global_grid, double reach_m)
    : esdf_(local_esdf), local_(local_grid), global_(global_grid), reach_m_(reach_m) {
  EAROL_CHECK(reach_m > 0.0 && std::isfinite(reach_m), "ObservedClearance: reach_m must be positive, got " << reach_m);
}

bool ObservedClearance::contains(const Eigen::Vector3d& p) const { return esdf_.contains(p) || global_.contains(p); }

double ObservedClearance::distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  if (gradient) gradient->setZero();
  if (esdf_.contains(p) && local_.contains(p)) {
    return local_.state(p) == CellState::kUnknown ? 0.0 : esdf_.distance(p);
  }
  if (!global_.contains(p) || global_.state(p) == CellState::kUnknown) return 0.0;
  const double res = global_.resolution();
  const int k = static_cast<int>(std::ceil(reach_m_ / res));
  const Eigen::Vector3i c = global_.global_index(p);
  double best = reach_m_;
  for (int dz = -k; dz <= k; ++dz) {
    for (int dy = -k; dy <= k; ++dy) {
      for (int dx = -k; dx <= k; ++dx) {
        const Eigen::Vector3i g = c + Eigen::Vector3i(dx, dy, dz);
        if (global_.state_at(g) != CellState::kOccupied) continue;
        best = std::min(best, std::max(0.0, (global_.cell_center(g) - p).norm() - 0.5 * res));
      }
    }
  }
  return best;
}

}  // namespace earol::mapping
