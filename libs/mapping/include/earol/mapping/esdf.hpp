#pragma once
/// \file
/// `Esdf`: signed Euclidean distance field over the occupancy grid's window, what the
/// trajectory optimizer's obstacle penalty J_o reads (EAROL section V-A) through core's
/// `DistanceField`.
///
/// Distances are exact Euclidean distances between cell centres, computed with the separable
/// 1-D lower-envelope transform of Felzenszwalb and Huttenlocher (2012) along x, y and z:
///   φ(c) = +min_{o occupied} ‖c − o‖        for a non-occupied cell c,
///   φ(c) = −min_{f not occupied} ‖c − f‖    for an occupied cell c,
/// truncated at ±max_distance_m. Queries between centres interpolate φ trilinearly; the
/// gradient is the exact derivative of that interpolant.
///
/// Incremental strategy: `update()` compares the grid's occupancy with the snapshot used for
/// the last update. If the window moved, everything is recomputed. Otherwise only the box B of
/// changed cells matters: truncated distances can change only within max_distance of B, and
/// those depend only on obstacles within max_distance of that region, so the transform is run
/// on B dilated twice by max_distance and written back on B dilated once — exact, not an
/// approximation.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "earol/core/distance_field.hpp"
#include "earol/mapping/occupancy_grid.hpp"

namespace earol::mapping {

/// Parameters of `Esdf`.
struct EsdfConfig {
  double max_distance_m = 2.0;      ///< distances are truncated at ±this [m]
  bool unknown_is_occupied = false; ///< treat unknown cells as obstacles (conservative) or free
  void validate() const;
};

/// Outcome of one `Esdf::update()`.
struct EsdfUpdateResult {
  enum class Status { kUnchanged, kIncremental, kFull };
  Status status = Status::kUnchanged;
  int cells_changed = 0;                              ///< occupancy flips since the last update
  std::int64_t cells_recomputed = 0;                  ///< cells written by the transform
  Eigen::Vector3i region_min_local = Eigen::Vector3i::Zero();  ///< recomputed box (local, inclusive)
  Eigen::Vector3i region_max_local = Eigen::Vector3i::Constant(-1);
};

class Esdf : public DistanceField {
 public:
  explicit Esdf(const EsdfConfig& config = EsdfConfig());

  const EsdfConfig& config() const { return config_; }

  /// Bring the field up to date with the grid (full or incremental, see the file comment).
  EsdfUpdateResult update(const OccupancyGrid& grid);
  /// Force a full recomputation.
  EsdfUpdateResult rebuild(const OccupancyGrid& grid);

  /// DistanceField: φ at p_world by trilinear interpolation of the cell-centre values [m];
  /// outside the window (or before the first update) +max_distance_m with zero gradient.
  double distance(const Eigen::Vector3d& p_world,
                  Eigen::Vector3d* gradient_world = nullptr) const override;
  /// DistanceField: whether p_world is inside the window of the last update.
  bool contains(const Eigen::Vector3d& p_world) const override;

  /// φ at a cell centre by global index (+max_distance_m outside the window) [m].
  double distance_at_index(const Eigen::Vector3i& global_index) const;

  double resolution() const { return resolution_m_; }
  const Eigen::Vector3i& window_min_index() const { return window_min_; }
  const Eigen::Vector3i& size_cells() const { return size_; }
  bool empty() const { return phi_.empty(); }

 private:
  std::size_t linear(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(size_.x()) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(size_.y()) * static_cast<std::size_t>(k));
  }
  void snapshot(const OccupancyGrid& grid, std::vector<std::uint8_t>& occ) const;
  void compute_region(const Eigen::Vector3i& src_min, const Eigen::Vector3i& src_max,
                      const Eigen::Vector3i& dst_min, const Eigen::Vector3i& dst_max);

  EsdfConfig config_;
  double resolution_m_ = 0.0;
  Eigen::Vector3i window_min_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i size_ = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> occupied_;   ///< snapshot of the occupancy used (local, dense)
  std::vector<std::uint8_t> scratch_occ_;
  std::vector<float> phi_;               ///< signed distance per cell (local, dense) [m]
  std::vector<double> buf_in_, buf_out_, sq_pos_, sq_neg_;  ///< per-update work buffers
  std::vector<double> fh_z_;
  std::vector<int> fh_v_;
};

/// The 1-D squared distance transform (Felzenszwalb–Huttenlocher): out[q] = min_p (q−p)² + f[p],
/// f[p] = +inf (use a large value) where there is no site. Work buffers v (n) and z (n+1).
void distance_transform_1d(const double* f, int n, double* out, int* v, double* z);

}  // namespace earol::mapping
