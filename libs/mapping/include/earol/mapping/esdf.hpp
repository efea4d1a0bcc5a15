#pragma once
/// \file
/// `Esdf`: signed Euclidean distance field over the occupancy grid's window, what the
/// trajectory optimizer's obstacle penalty J_o reads (EAROL section V-A) through core's
/// `DistanceField`.
///
/// Distances are exact Euclidean distances between cell centres, computed with the separable
/// transform of Felzenszwalb and Huttenlocher (2012): a 1-D pass along x, then y, then z,
///   φ(c) = +min_{o occupied} ‖c − o‖        for a non-occupied cell c,
///   φ(c) = −min_{f not occupied} ‖c − f‖    for an occupied cell c,
/// truncated at ±max_distance_m. Queries between centres interpolate φ trilinearly; the
/// gradient is the exact derivative of that interpolant.
///
/// Incremental update (exact, not an approximation). The field keeps the squared distances
/// of every stage of the separable transform (G1 after the x pass, G2 after the y pass), all
/// truncated at T = ⌈(max_distance/resolution)²⌉ cells², which changes no value below T. An
/// update
///   1. finds the cells whose occupancy flipped since the last update (one pass over the
///      grid's storage) and, when the grid's window moved, the cells that entered it,
///   2. recomputes only the x lines through those cells and keeps the positions where G1
///      actually changed,
///   3. recomputes only the y lines through those positions, keeping where G2 changed,
///   4. recomputes only the z lines through those, writing φ.
/// A stage's output on a line depends only on its input on that line, so lines whose input did
/// not change keep their output, and the result equals a full recomputation bit for bit. The
/// work follows the cells whose distances change, not a bounding box of the changes (which
/// for a LiDAR scan spans the whole window).
///
/// A moved window. The arrays mirror the grid's ring buffer slot for slot (`recenter()` keeps
/// the cells that stay in their slots), so nothing is copied. Every line through an entering
/// cell is recomputed. A line along the moved axis gained entering cells at one end and lost
/// cells at the other; if none of its cells flipped, only its outputs within √T cells of the
/// two ends can change, and only those are recomputed (in the first pass only the entering
/// cells, when no site of that sign entered or left). A jump farther than the window, a new
/// window placement or a grid of another geometry is a full recomputation.
///
/// Cost, measured in `benchmarks/RESULTS.md` (planning maps): ≈ 6–10× less than the box update
/// it replaced on hovering scans, ≈ 5–6× less with the window following the vehicle.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "earol/core/distance_field.hpp"
#include "earol/mapping/occupancy_grid.hpp"

namespace earol::mapping {

/// Parameters of `Esdf`.
struct EsdfConfig {
  double max_distance_m = 2.0;       ///< distances are truncated at ±this [m]
  bool unknown_is_occupied = false;  ///< treat unknown cells as obstacles (conservative) or free
  void validate() const;
};

/// Outcome of one `Esdf::update()`.
struct EsdfUpdateResult {
  enum class Status {
    kUnchanged,    ///< nothing changed since the last update
    kIncremental,  ///< only the lines affected by the changes were recomputed
    kFull,         ///< everything was recomputed (first update, new grid geometry, window jump)
  };
  Status status = Status::kUnchanged;
  int cells_changed = 0;  ///< occupancy flips since the last update (incl. entering cells)
  int cells_entered = 0;  ///< cells that entered the window since the last update
  std::int64_t cells_recomputed = 0;  ///< cells written by the last (z) pass
  std::array<int, 3> lines_recomputed{
      {0, 0, 0}};                  ///< 1-D transforms run per pass (x, y, z), both signs
  int cells_distance_changed = 0;  ///< cells whose φ changed
  /// Bounding box (local indices, inclusive) of the cells whose φ changed; empty (min > max)
  /// when none did. A consumer caching anything derived from φ needs to refresh only this box.
  Eigen::Vector3i region_min_local = Eigen::Vector3i::Zero();
  Eigen::Vector3i region_max_local = Eigen::Vector3i::Constant(-1);
};

class Esdf : public DistanceField {
 public:
  explicit Esdf(const EsdfConfig& config = EsdfConfig());

  const EsdfConfig& config() const { return config_; }

  /// Bring the field up to date with the grid (incremental when possible, see the file comment).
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
  /// Storage slot of a local index (the grid's ring-buffer layout).
  std::size_t slot(int i, int j, int k) const {
    return static_cast<std::size_t>(slot_of_[0][static_cast<std::size_t>(i)]) +
           slot_of_[1][static_cast<std::size_t>(j)] + slot_of_[2][static_cast<std::size_t>(k)];
  }
  void set_geometry(const OccupancyGrid& grid);
  void build_slot_tables();
  /// Pass `stage` (0, 1, 2) of the separable transform over the lines flagged in the dirty_
  /// entry of its axis (bit f = sign field f); flags the next pass's lines wherever the
  /// output changed.
  void run_pass(int stage, EsdfUpdateResult& result);
  static EsdfUpdateResult& finish(EsdfUpdateResult& result);
  /// First pass, a line dirty only through a window shift: the ranges that can change.
  int narrow_first_pass_ranges(const std::uint32_t* slots, int na, int f, int range_count,
                               int range[2][2]) const;

  EsdfConfig config_;
  double resolution_m_ = 0.0;
  float cap_sq_ = 0.0f;  ///< T: squared-distance truncation [cells²]
  int reach_ = 0;        ///< ⌈√T⌉: a 1-D output depends on inputs this close [cells]
  std::array<std::array<std::array<int, 2>, 2>, 3>
      partial_{};  ///< per axis: ranges [lo, hi) of partial lines
  std::array<int, 3> partial_count_{{0, 0, 0}};
  std::array<int, 3> enter_lo_{{0, 0, 0}},
      enter_hi_{{0, 0, 0}};  ///< per axis: local range [lo, hi) of entering cells
  Eigen::Vector3i window_min_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i size_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i offset_ = Eigen::Vector3i::Zero();  ///< the grid's ring offset at the last update
  std::array<std::vector<std::uint32_t>, 3>
      slot_of_;                               ///< per axis: slot contribution of a local index
  std::vector<std::uint8_t> occupied_;        ///< sites of the positive field, per slot
  std::vector<std::uint32_t> changed_slots_;  ///< per-update buffer: slots whose occupancy flipped
  std::array<std::vector<float>, 2> g1_,
      g2_;                  ///< per sign: squared distance after pass 1, 2 [cells²]
  std::vector<float> phi_;  ///< signed distance per slot [m]
  std::array<std::vector<std::uint8_t>, 3>
      dirty_;  ///< per axis: line flags (bit 0 positive, bit 1 negative)
  std::vector<double> buf_in_, buf_out_, fh_z_;  ///< per-line work buffers
  std::vector<int> fh_v_;
  std::vector<std::uint32_t> line_slots_;
};

/// The 1-D squared distance transform (Felzenszwalb–Huttenlocher): out[q] = min_p (q−p)² + f[p],
/// f[p] = +inf (use a large value) where there is no site. Work buffers v (n) and z (n+1).
void distance_transform_1d(const double* f, int n, double* out, int* v, double* z);

/// The same transform truncated at `cap`: out[q] = min(cap, min_{p: f[p] < cap} (q−p)² + f[p]).
/// Only the entries below the cap take part, so sparse inputs are cheap. Buffers as above.
void distance_transform_1d_capped(const double* f, int n, double cap, double* out, int* v,
                                  double* z);

}  // namespace earol::mapping
