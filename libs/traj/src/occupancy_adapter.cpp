#include "earol/traj/occupancy_adapter.hpp"

#include <cmath>

#include "earol/core/error.hpp"

namespace earol::traj {

InflatedOccupancy::InflatedOccupancy(const mapping::OccupancyGrid& grid, double inflation_m,
                                     bool unknown_is_occupied)
    : dim_(grid.size_cells()), resolution_(grid.resolution()), origin_(grid.window_min_world()) {
  EAROL_CHECK(inflation_m >= 0.0 && std::isfinite(inflation_m),
              "InflatedOccupancy: inflation must be >= 0, got " << inflation_m);
  const std::size_t n = static_cast<std::size_t>(dim_.x()) * dim_.y() * dim_.z();
  blocked_.assign(n, 0);
  const int r = static_cast<int>(std::ceil(inflation_m / resolution_));
  // Offsets of the dilation ball (cell centres within the inflation radius).
  std::vector<Eigen::Vector3i> ball;
  for (int dz = -r; dz <= r; ++dz)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        if (Eigen::Vector3d(dx, dy, dz).norm() * resolution_ <= inflation_m + 1e-9) {
          ball.emplace_back(dx, dy, dz);
        }
      }
  auto index = [&](const Eigen::Vector3i& c) {
    return static_cast<std::size_t>(c.x()) +
           static_cast<std::size_t>(dim_.x()) *
               (static_cast<std::size_t>(c.y()) + static_cast<std::size_t>(dim_.y()) * c.z());
  };
  for (int k = 0; k < dim_.z(); ++k)
    for (int j = 0; j < dim_.y(); ++j)
      for (int i = 0; i < dim_.x(); ++i) {
        const mapping::CellState s = grid.state_local(i, j, k);
        const bool obstacle = s == mapping::CellState::kOccupied ||
                              (unknown_is_occupied && s == mapping::CellState::kUnknown);
        if (!obstacle) continue;
        const Eigen::Vector3i c(i, j, k);
        for (const Eigen::Vector3i& d : ball) {
          const Eigen::Vector3i q = c + d;
          if (in_bounds(q)) blocked_[index(q)] = 1;
        }
      }
}

bool InflatedOccupancy::is_free(const Eigen::Vector3i& cell) const {
  if (!in_bounds(cell)) return false;
  return blocked_[static_cast<std::size_t>(cell.x()) +
                  static_cast<std::size_t>(dim_.x()) *
                      (static_cast<std::size_t>(cell.y()) +
                       static_cast<std::size_t>(dim_.y()) * cell.z())] == 0;
}

}  // namespace earol::traj
