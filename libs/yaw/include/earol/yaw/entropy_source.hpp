#pragma once
/// \file
/// What the yaw search asks of an entropy map: the (distance-attenuated) information entropy
/// ΣH_i inside the sensor's sector for a yaw at a position (EAROL Eq. (cost), first term,
/// with H_i of the entropy Eq.). The yaw planner depends only on this interface; the adapter
/// to earol::mapping's EntropyMap lives in entropy_map_source.hpp, and tests use the
/// brute-force `CellSectorEntropy` below.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/yaw/angles.hpp"

namespace earol::yaw {

class SectorEntropySource {
 public:
  virtual ~SectorEntropySource() = default;

  /// ΣH_i [bit] of the cells in the sector the sensor covers at `p_world` looking along
  /// `yaw_rad`. May return NaN for "unknown / not available", which the planner treats as an
  /// infeasible node.
  virtual double sector_entropy(const Eigen::Vector3d& p_world, double yaw_rad) const = 0;

  /// The largest value `sector_entropy` can return (a fully unknown sector) [bit]; the
  /// planner normalises ΣH_i by it into H̄ ∈ [0, 1]. Zero means "no information anywhere".
  virtual double max_sector_entropy() const = 0;

  /// `count` yaws yaw0_rad + k·dyaw_rad at one position into out[0..count). Sources with a
  /// per-sector table override this (one look-up per yaw); the default calls the scalar one.
  virtual void sector_entropies(const Eigen::Vector3d& p_world, double yaw0_rad, double dyaw_rad,
                                int count, double* out) const {
    for (int k = 0; k < count; ++k) out[k] = sector_entropy(p_world, yaw0_rad + k * dyaw_rad);
  }
};

/// A reference source over an explicit list of cells: ΣH_i over the cells whose horizontal
/// bearing from p lies within ±half_width of the yaw and whose distance is ≤ radius, each
/// weighted e^{−R_i} (EAROL entropy Eq., "−e^{R_i}" read as e^{−R_i}: docs/paper-notes.md). It is a
/// brute-force O(cells) sum, the reference an optimised map can be checked against.
class CellSectorEntropy final : public SectorEntropySource {
 public:
  struct Cell {
    Eigen::Vector3d p_world;
    double entropy_bit;  ///< unattenuated binary entropy of the cell, in [0, 1] [bit]
  };

  CellSectorEntropy(std::vector<Cell> cells, double half_width_rad, double radius_m)
      : cells_(std::move(cells)), half_width_rad_(half_width_rad), radius_m_(radius_m) {
    EAROL_CHECK(half_width_rad > 0.0 && half_width_rad <= kPi,
                "CellSectorEntropy half_width_rad must be in (0, π], got " << half_width_rad);
    EAROL_CHECK(radius_m > 0.0, "CellSectorEntropy radius_m must be positive, got " << radius_m);
    // Upper bound: every cell inside one sector, fully unknown, at zero distance.
    max_ = 0.0;
    for (const Cell& c : cells_) {
      EAROL_CHECK(c.p_world.allFinite() && std::isfinite(c.entropy_bit),
                  "CellSectorEntropy: cell with non-finite position or entropy");
      max_ += 1.0;
    }
  }

  double sector_entropy(const Eigen::Vector3d& p_world, double yaw_rad) const override {
    double sum = 0.0;
    for (const Cell& c : cells_) {
      const Eigen::Vector3d d = c.p_world - p_world;
      const double r = d.norm();
      if (r > radius_m_ || r < 1e-9) continue;
      if (std::abs(angle_diff(heading_of(d.x(), d.y()), yaw_rad)) > half_width_rad_) continue;
      sum += std::exp(-r) * c.entropy_bit;
    }
    return sum;
  }

  double max_sector_entropy() const override { return max_; }

  /// Override the normaliser (e.g. the largest sector sum actually present).
  void set_max_sector_entropy(double max_bit) { max_ = max_bit; }

 private:
  std::vector<Cell> cells_;
  double half_width_rad_;
  double radius_m_;
  double max_ = 0.0;
};

}  // namespace earol::yaw
