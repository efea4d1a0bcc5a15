#pragma once
/// \file
/// `OccupancyGrid`: the planner's 3-D log-odds occupancy grid (EAROL Fig. 1 (B), section V).
///
/// Each LiDAR return updates the cells its ray crosses (miss) and the cell it ends in (hit):
/// exactly the cells the 3-D DDA of Amanatides and Woo (1987) visits. Log-odds are clamped so a
/// cell left behind by a moving object is cleared by later rays within a few scans.
///
/// Speed (insert_scan): a ray's cells are found per axis, one per cell-boundary plane it
/// crosses (no serial "which boundary is next" chain as in the DDA walk), and only marked in
/// per-scan bit sets that stay in cache; the log-odds updates are then applied in one sweep in
/// storage order. Same cells, same updates, ≈ 2–3× faster than the DDA walk with a per-cell
/// update (benchmarks/RESULTS.md).
///
/// The grid is a rolling window of `size_cells` cells stored in a ring buffer: `recenter()`
/// moves the window with the vehicle and resets only the cells that leave it, so nothing is
/// copied. A grid that is never recentered is a fixed global grid (docs/design.md: the global
/// entropy figure), built by placing the window once with `place_window()`.
///
/// Cells are addressed by their *global* integer index `floor(p_world / resolution)`; the
/// "local" index is relative to the window's minimum corner (0 … size−1 per axis).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace earol::mapping {

/// What is known about a cell.
enum class CellState : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

/// Parameters of `OccupancyGrid`.
struct OccupancyGridConfig {
  double resolution_m = 0.1;                   ///< cell edge [m]
  Eigen::Vector3i size_cells{100, 100, 40};    ///< window size in cells (10 × 10 × 4 m default)
  double prob_hit = 0.7;                       ///< P(occupied | return in cell)
  double prob_miss = 0.4;                      ///< P(occupied | ray passed through)
  double prob_clamp_min = 0.12;                ///< lower clamp of the occupancy probability
  double prob_clamp_max = 0.97;                ///< upper clamp (bounds how long a moving object lingers)
  double prob_occupied = 0.5;                  ///< observed cells above this are occupied, the rest free
  double max_range_m = 30.0;                   ///< returns farther than this clear free space only
  double min_range_m = 0.15;                   ///< returns closer than this are self-hits, skipped

  void validate() const;
};

/// Outcome of one `insert_scan()`.
struct InsertResult {
  enum class Status {
    kOk,                   ///< at least one ray was integrated
    kEmptyScan,            ///< no points given
    kNoValidPoints,        ///< every point was NaN/inf or too close
    kOriginOutsideWindow,  ///< the sensor origin is not inside the window: nothing inserted
    kInvalidOrigin,        ///< the sensor origin is not finite: nothing inserted
  };
  Status status = Status::kOk;
  std::string message;           ///< empty when kOk, otherwise what was wrong
  int points_inserted = 0;       ///< rays integrated (including truncated ones)
  int points_non_finite = 0;     ///< NaN/inf points skipped
  int points_too_close = 0;      ///< closer than min_range_m, skipped
  int points_truncated = 0;      ///< beyond max_range_m: only free space up to max_range_m
  int points_clipped = 0;        ///< endpoint outside the window: ray cut at the window border
  int cells_hit = 0;             ///< distinct cells updated as hits
  int cells_missed = 0;          ///< distinct cells updated as misses
  int cells_changed_state = 0;   ///< cells whose occupied/not-occupied state flipped
  /// Bounding box (global cell indices, inclusive) of the cells whose state flipped;
  /// empty (min > max) when none did.
  Eigen::Vector3i changed_min_index{1, 1, 1};
  Eigen::Vector3i changed_max_index{0, 0, 0};

  bool ok() const { return status == Status::kOk; }
};

const char* to_string(InsertResult::Status status);

class OccupancyGrid {
 public:
  explicit OccupancyGrid(const OccupancyGridConfig& config = OccupancyGridConfig());

  const OccupancyGridConfig& config() const { return config_; }
  double resolution() const { return config_.resolution_m; }
  const Eigen::Vector3i& size_cells() const { return config_.size_cells; }
  std::size_t cell_count() const { return log_odds_.size(); }

  // --- Window -----------------------------------------------------------------------------
  /// Move the window so that p_world is (as close as possible to) its centre. Cells that
  /// leave the window are forgotten (unknown). Returns true when the window moved.
  bool recenter(const Eigen::Vector3d& p_world);
  /// Same, but only once p_world's cell is more than `tolerance_cells` (per axis) from the
  /// window's centre cell; the window then moves so that p_world is at the centre again.
  /// Fewer, larger moves: every move costs an incremental Esdf the lines along the moved axis,
  /// whatever its size, so a tolerance of a few cells divides that cost by about as much.
  bool recenter(const Eigen::Vector3d& p_world, const Eigen::Vector3i& tolerance_cells);
  /// Place the window's minimum corner at the cell containing min_corner_world, forgetting
  /// everything (use once for a fixed global grid).
  void place_window(const Eigen::Vector3d& min_corner_world);
  const Eigen::Vector3i& window_min_index() const { return window_min_; }
  Eigen::Vector3i window_max_index() const { return window_min_ + config_.size_cells - Eigen::Vector3i::Ones(); }
  Eigen::Vector3d window_min_world() const { return window_min_.cast<double>() * config_.resolution_m; }
  Eigen::Vector3d window_max_world() const {
    return (window_min_ + config_.size_cells).cast<double>() * config_.resolution_m;
  }
  Eigen::Vector3d window_center_world() const { return 0.5 * (window_min_world() + window_max_world()); }

  // --- Integration ------------------------------------------------------------------------
  /// EAROL Fig. 1 (B) "geometric occupancy grid map ... updated by raycast": integrate one
  /// scan given in world coordinates, sensor at origin_world. Each cell gets at most one update
  /// per scan (hits win over misses, as in OctoMap's discrete insert).
  InsertResult insert_scan(const Eigen::Vector3d& origin_world,
                           const std::vector<Eigen::Vector3d>& points_world);

  /// Forget everything (all cells unknown).
  void clear();

  /// Set one cell directly (for known maps in tests and benchmarks): kOccupied/kFree write the
  /// clamp limit, kUnknown forgets the cell. Returns false when the cell is outside the window.
  bool set_cell(const Eigen::Vector3i& global_index, CellState state);
  /// Mark every cell whose centre lies in the axis-aligned box [min_world, max_world].
  void set_box(const Eigen::Vector3d& min_world, const Eigen::Vector3d& max_world, CellState state);

  // --- Queries ----------------------------------------------------------------------------
  Eigen::Vector3i global_index(const Eigen::Vector3d& p_world) const;
  Eigen::Vector3d cell_center(const Eigen::Vector3i& global_index) const {
    return (global_index.cast<double>() + Eigen::Vector3d::Constant(0.5)) * config_.resolution_m;
  }
  bool contains(const Eigen::Vector3d& p_world) const { return contains_index(global_index(p_world)); }
  bool contains_index(const Eigen::Vector3i& global_index) const {
    const Eigen::Vector3i l = global_index - window_min_;
    return (l.array() >= 0).all() && (l.array() < config_.size_cells.array()).all();
  }

  /// State of the cell at p_world (kUnknown outside the window).
  CellState state(const Eigen::Vector3d& p_world) const;
  CellState state_at(const Eigen::Vector3i& global_index) const;
  /// Occupancy probability (0.5 when unknown or outside).
  double probability(const Eigen::Vector3d& p_world) const;
  double probability_at(const Eigen::Vector3i& global_index) const;
  /// Raw log-odds of a cell by local index (0 … size−1), no bounds check in Release.
  float log_odds_local(int i, int j, int k) const { return log_odds_[storage_index(i, j, k)]; }
  bool observed_local(int i, int j, int k) const { return observed_[storage_index(i, j, k)] != 0; }
  CellState state_local(int i, int j, int k) const;

  /// Centres of all occupied cells [m] (collision checks, visualisation).
  std::vector<Eigen::Vector3d> occupied_cells_world() const;
  /// Local indices of all occupied cells.
  std::vector<Eigen::Vector3i> occupied_cells_local() const;

  /// Monotonic counter, incremented whenever any cell or the window changes (consumers such
  /// as EntropyMap and Esdf cache against it).
  std::uint64_t version() const { return version_; }

  /// Log-odds constants derived from the config.
  float log_odds_hit() const { return l_hit_; }
  float log_odds_miss() const { return l_miss_; }
  float log_odds_min() const { return l_min_; }
  float log_odds_max() const { return l_max_; }
  float log_odds_occupied() const { return l_occ_; }

  /// Storage index of a local index (ring buffer wrap on every axis).
  std::size_t storage_index(int i, int j, int k) const {
    int si = i + offset_.x(), sj = j + offset_.y(), sk = k + offset_.z();
    if (si >= config_.size_cells.x()) si -= config_.size_cells.x();
    if (sj >= config_.size_cells.y()) sj -= config_.size_cells.y();
    if (sk >= config_.size_cells.z()) sk -= config_.size_cells.z();
    return static_cast<std::size_t>(si) +
           static_cast<std::size_t>(config_.size_cells.x()) *
               (static_cast<std::size_t>(sj) + static_cast<std::size_t>(config_.size_cells.y()) *
                                                   static_cast<std::size_t>(sk));
  }

  /// Local index of a storage slot (inverse of `storage_index`).
  Eigen::Vector3i local_of_storage(std::size_t slot) const {
    const std::size_t nx = static_cast<std::size_t>(config_.size_cells.x());
    const std::size_t ny = static_cast<std::size_t>(config_.size_cells.y());
    Eigen::Vector3i l(static_cast<int>(slot % nx), static_cast<int>((slot / nx) % ny),
                      static_cast<int>(slot / (nx * ny)));
    for (int a = 0; a < 3; ++a) {
      l[a] -= offset_[a];
      if (l[a] < 0) l[a] += config_.size_cells[a];
    }
    return l;
  }
  /// Per-axis ring-buffer offset: local index l is stored at slot (l + offset) mod size.
  /// recenter() advances it by the window shift (mod size); place_window() resets it.
  const Eigen::Vector3i& ring_offset() const { return offset_; }
  /// Fills `mask` (resized to cell_count()) in storage order with 1 where the cell is
  /// occupied, or unknown when unknown_is_occupied, else 0: for consumers that mirror the ring
  /// buffer slot for slot (Esdf).
  void occupancy_mask_storage(bool unknown_is_occupied, std::vector<std::uint8_t>& mask) const;
  /// Brings a mask filled by occupancy_mask_storage() up to date in place and appends the
  /// slots whose entry flipped to `changed_slots` (one pass; what incremental consumers use).
  void refresh_occupancy_mask_storage(bool unknown_is_occupied, std::vector<std::uint8_t>& mask,
                                      std::vector<std::uint32_t>& changed_slots) const;

 private:
  void reset_slab(int axis, int local_begin, int local_end);

  OccupancyGridConfig config_;
  float l_hit_ = 0.f, l_miss_ = 0.f, l_min_ = 0.f, l_max_ = 0.f, l_occ_ = 0.f;
  Eigen::Vector3i window_min_ = Eigen::Vector3i::Zero();  ///< global index of local (0,0,0)
  Eigen::Vector3i offset_ = Eigen::Vector3i::Zero();      ///< ring-buffer offset per axis
  std::vector<float> log_odds_;
  std::vector<std::uint8_t> observed_;
  std::vector<std::uint64_t> hit_bits_;       ///< per-scan bit per slot: a return ended here
  std::vector<std::uint64_t> ray_bits_;       ///< per-scan bit per slot: a ray crossed it
  std::vector<std::uint32_t> changed_slots_;  ///< per-scan buffer: slots whose state flipped
  std::vector<std::uint32_t> slot_of_local_[3];  ///< per axis: slot contribution of a local index
  std::uint64_t version_ = 0;
};

/// The cells a segment crosses, in order, as global indices (3-D DDA, Amanatides–Woo).
/// The first is the cell of `from`, the last the cell of `to`. Exposed for tests and tools.
std::vector<Eigen::Vector3i> traverse_cells(const Eigen::Vector3d& from_world,
                                            const Eigen::Vector3d& to_world, double resolution_m);

}  // namespace earol::mapping
