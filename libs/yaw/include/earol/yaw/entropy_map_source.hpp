#pragma once
/// \file
/// Adapter from earol::mapping's entropy map to the yaw planner's `SectorEntropySource`.
/// Header-only and the one place where earol::yaw sees earol::mapping (link earol::mapping).
///
/// The map precomputes ΣH_i per azimuth sector around a position (`mapping::SectorEntropy`,
/// one pass over the 5 m local box, done when the map changes); a query is then O(1). The
/// adapter holds one or more such tables and answers a query at p from the table whose centre
/// is nearest to p: with only the vehicle's table (the usual case, `EntropyMap::update` keeps
/// it fresh) every layer of the horizon sees the sectors around the vehicle; `add_table` adds
/// tables along the trajectory when the horizon is long compared with the 5 m local map.
/// The normaliser is the largest sector sum of a fully unknown local box at the same
/// resolution, so H̄ ≈ 1 means "everything in this sector is unknown". Known limitation: the
/// square 5 m box (paper) holds more cells along its diagonals than along its axes, so in an
/// unexplored map the diagonal sectors read a few percent higher (tested); dividing by the
/// unknown box per yaw would remove that bias only if recomputed at the table's exact sub-cell
/// position (the near cells' azimuths dominate the e^{−R} weights), which costs a map pass.

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <vector>

#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/occupancy_grid.hpp"
#include "earol/yaw/entropy_source.hpp"

namespace earol::yaw {

class EntropyMapSource final : public SectorEntropySource {
 public:
  /// `half_width_rad`: half the horizontal sector a yaw "sees" (the tilted MID360's useful
  /// forward band; the map's `default_half_fov_rad` when negative). `resolution_m` is the
  /// occupancy grid's cell size, needed for the normaliser.
  EntropyMapSource(const mapping::EntropyMapConfig& map_config, double resolution_m,
                   double half_width_rad = -1.0)
      : map_config_(map_config),
        half_width_rad_(half_width_rad > 0.0 ? half_width_rad : map_config.default_half_fov_rad) {
    EAROL_CHECK(resolution_m > 0.0, "EntropyMapSource: resolution_m must be positive");
    // A 1-cell grid placed far away: every cell of the local box counts as unknown.
    mapping::OccupancyGridConfig tiny;
    tiny.resolution_m = resolution_m;
    tiny.size_cells = Eigen::Vector3i(1, 1, 1);
    mapping::OccupancyGrid unknown_grid(tiny);
    unknown_grid.place_window(Eigen::Vector3d(1e6, 1e6, 1e6));
    const mapping::EntropyMap unknown_map(map_config_);
    const mapping::SectorEntropy unknown =
        unknown_map.compute_sectors(unknown_grid, Eigen::Vector3d(0.5, 0.5, 0.5) * resolution_m);
    max_bits_ = 0.0;
    const int samples = std::max(360, unknown.sector_count());
    for (int s = 0; s < samples; ++s)
      max_bits_ = std::max(max_bits_, unknown.sum(-kPi + 2.0 * kPi * s / samples, half_width_rad_));
  }

  /// Use the entropy map's cached vehicle table (after `EntropyMap::update`).
  EntropyMapSource(const mapping::EntropyMap& map, double resolution_m,
                   double half_width_rad = -1.0)
      : EntropyMapSource(map.config(), resolution_m, half_width_rad) {
    if (map.vehicle_sectors().sector_count() > 0) add_table(map.vehicle_sectors());
  }

  void clear_tables() { tables_.clear(); }
  void add_table(const mapping::SectorEntropy& table) {
    EAROL_CHECK(table.sector_count() > 0, "EntropyMapSource::add_table: empty sector table");
    tables_.push_back(table);
  }
  /// Compute and add the table around p_world from the grid (one pass over the local box).
  void add_table(const mapping::OccupancyGrid& grid, const Eigen::Vector3d& p_world) {
    add_table(mapping::EntropyMap(map_config_).compute_sectors(grid, p_world));
  }
  std::size_t table_count() const { return tables_.size(); }

  double sector_entropy(const Eigen::Vector3d& p_world, double yaw_rad) const override {
    return query(nearest(p_world), yaw_rad);
  }

  void sector_entropies(const Eigen::Vector3d& p_world, double yaw0_rad, double dyaw_rad, int count,
                        double* out) const override {
    const mapping::SectorEntropy* t = nearest(p_world);
    for (int k = 0; k < count; ++k) out[k] = query(t, yaw0_rad + k * dyaw_rad);
  }

  double max_sector_entropy() const override { return max_bits_; }
  double half_width_rad() const { return half_width_rad_; }

 private:
  double query(const mapping::SectorEntropy* t, double yaw_rad) const {
    return t == nullptr ? std::numeric_limits<double>::quiet_NaN()
                        : t->sum(yaw_rad, half_width_rad_);
  }

  const mapping::SectorEntropy* nearest(const Eigen::Vector3d& p_world) const {
    const mapping::SectorEntropy* best = nullptr;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (const mapping::SectorEntropy& t : tables_) {
      const double d2 = (t.center_world() - p_world).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = &t;
      }
    }
    return best;
  }

  mapping::EntropyMapConfig map_config_;
  double half_width_rad_;
  double max_bits_ = 0.0;
  std::vector<mapping::SectorEntropy> tables_;
};

}  // namespace earol::yaw
