// OccupancyGrid: log-odds ray casting with the Amanatides–Woo 3-D DDA over a ring-buffered
// rolling window.
#include "earol/mapping/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "earol/core/error.hpp"

namespace earol::mapping {

namespace {

/// Amanatides–Woo set-up of a 3-D DDA from qo (cell units) along qd (t ∈ [0, 1] spans the
/// segment), starting in cell c: per axis the step sign, the t of the first cell boundary and
/// the t between boundaries.
void dda_setup(const Eigen::Vector3d& qo, const Eigen::Vector3d& qd, const Eigen::Vector3i& c,
               int step[3], double t_max[3], double t_delta[3]) {
  for (int a = 0; a < 3; ++a) {
    if (qd[a] > 0.0) {
      step[a] = 1;
      t_delta[a] = 1.0 / qd[a];
      t_max[a] = (c[a] + 1 - qo[a]) * t_delta[a];
    } else if (qd[a] < 0.0) {
      step[a] = -1;
      t_delta[a] = -1.0 / qd[a];
      t_max[a] = (qo[a] - c[a]) * t_delta[a];
    } else {
      step[a] = 0;
      t_delta[a] = t_max[a] = std::numeric_limits<double>::infinity();
    }
  }
}


float logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

bool finite3(const Eigen::Vector3d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

int floor_to_int(double x) { return static_cast<int>(std::floor(x)); }

}  // namespace

void OccupancyGridConfig::validate() const {
  EAROL_CHECK(std::isfinite(resolution_m) && resolution_m > 0.0,
              "occupancy.resolution_m must be positive, got " << resolution_m);
  EAROL_CHECK((size_cells.array() > 0).all(),
              "occupancy.size_cells must be positive on every axis, got " << size_cells.transpose());
  EAROL_CHECK(static_cast<double>(size_cells.x()) * size_cells.y() * size_cells.z() < 4.0e8,
              "occupancy.size_cells " << size_cells.transpose() << " is too large (> 4e8 cells)");
  EAROL_CHECK(prob_hit > 0.5 && prob_hit < 1.0, "occupancy.prob_hit must be in (0.5, 1), got " << prob_hit);
  EAROL_CHECK(prob_miss > 0.0 && prob_miss < 0.5, "occupancy.prob_miss must be in (0, 0.5), got " << prob_miss);
  EAROL_CHECK(prob_clamp_min > 0.0 && prob_clamp_min < 0.5,
              "occupancy.prob_clamp_min must be in (0, 0.5), got " << prob_clamp_min);
  EAROL_CHECK(prob_clamp_max > 0.5 && prob_clamp_max < 1.0,
              "occupancy.prob_clamp_max must be in (0.5, 1), got " << prob_clamp_max);
  EAROL_CHECK(prob_occupied > prob_clamp_min && prob_occupied < prob_clamp_max,
              "occupancy.prob_occupied must lie between the clamp limits, got " << prob_occupied);
  EAROL_CHECK(std::isfinite(max_range_m) && max_range_m > 0.0,
              "occupancy.max_range_m must be positive, got " << max_range_m);
  EAROL_CHECK(min_range_m >= 0.0 && min_range_m < max_range_m,
              "occupancy.min_range_m must be in [0, max_range_m), got " << min_range_m);
}

const char* to_string(InsertResult::Status status) {
  switch (status) {
    case InsertResult::Status::kOk: return "ok";
    case InsertResult::Status::kEmptyScan: return "empty scan";
    case InsertResult::Status::kNoValidPoints: return "no valid points";
    case InsertResult::Status::kOriginOutsideWindow: return "sensor origin outside the window";
    case InsertResult::Status::kInvalidOrigin: return "sensor origin not finite";
  }
  return "unknown";
}

OccupancyGrid::OccupancyGrid(const OccupancyGridConfig& config) : config_(config) {
  config_.validate();
  l_hit_ = logit(config_.prob_hit);
  l_miss_ = logit(config_.prob_miss);
  l_min_ = logit(config_.prob_clamp_min);
  l_max_ = logit(config_.prob_clamp_max);
  l_occ_ = logit(config_.prob_occupied);
  const std::size_t n = static_cast<std::size_t>(config_.size_cells.x()) * config_.size_cells.y() *
                        config_.size_cells.z();
  log_odds_.assign(n, 0.0f);
  observed_.assign(n, 0);
  scan_mark_.assign(n, 0);
  // Centre the window on the world origin until told otherwise.
  window_min_ = -config_.size_cells / 2;
}

Eigen::Vector3i OccupancyGrid::global_index(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d q = p_world / config_.resolution_m;
  return Eigen::Vector3i(floor_to_int(q.x()), floor_to_int(q.y()), floor_to_int(q.z()));
}

void OccupancyGrid::clear() {
  std::fill(log_odds_.begin(), log_odds_.end(), 0.0f);
  std::fill(observed_.begin(), observed_.end(), 0);
  ++version_;
}

void OccupancyGrid::place_window(const Eigen::Vector3d& min_corner_world) {
  EAROL_CHECK(finite3(min_corner_world), "OccupancyGrid::place_window: corner is not finite");
  window_min_ = global_index(min_corner_world);
  offset_.setZero();
  clear();
}

void OccupancyGrid::reset_slab(int axis, int local_begin, int local_end) {
  const Eigen::Vector3i& n = config_.size_cells;
  Eigen::Vector3i lo = Eigen::Vector3i::Zero(), hi = n;
  lo[axis] = std::max(0, local_begin);
  hi[axis] = std::min(n[axis], local_end);
  for (int k = lo.z(); k < hi.z(); ++k)
    for (int j = lo.y(); j < hi.y(); ++j)
      for (int i = lo.x(); i < hi.x(); ++i) {
        const std::size_t s = storage_index(i, j, k);
        log_odds_[s] = 0.0f;
        observed_[s] = 0;
      }
}

bool OccupancyGrid::recenter(const Eigen::Vector3d& p_world) {
  EAROL_CHECK(finite3(p_world), "OccupancyGrid::recenter: position is not finite");
  const Eigen::Vector3i& n = config_.size_cells;
  const Eigen::Vector3i new_min = global_index(p_world) - n / 2;
  const Eigen::Vector3i shift = new_min - window_min_;
  if (shift.isZero()) return false;
  if ((shift.array().abs() >= n.array()).any()) {
    window_min_ = new_min;
    offset_.setZero();
    clear();
    return true;
  }
  // Keep (offset − window_min) fixed modulo n, so cells staying in the window keep their slot.
  window_min_ = new_min;
  for (int a = 0; a < 3; ++a) {
    offset_[a] = ((offset_[a] + shift[a]) % n[a] + n[a]) % n[a];
  }
  // Slots that now hold cells new to the window: forget what they held.
  for (int a = 0; a < 3; ++a) {
    if (shift[a] > 0) reset_slab(a, n[a] - shift[a], n[a]);
    if (shift[a] < 0) reset_slab(a, 0, -shift[a]);
  }
  ++version_;
  return true;
}

CellState OccupancyGrid::state_local(int i, int j, int k) const {
  const std::size_t s = storage_index(i, j, k);
  if (!observed_[s]) return CellState::kUnknown;
  return log_odds_[s] > l_occ_ ? CellState::kOccupied : CellState::kFree;
}

CellState OccupancyGrid::state_at(const Eigen::Vector3i& g) const {
  if (!contains_index(g)) return CellState::kUnknown;
  const Eigen::Vector3i l = g - window_min_;
  return state_local(l.x(), l.y(), l.z());
}

CellState OccupancyGrid::state(const Eigen::Vector3d& p_world) const {
  return state_at(global_index(p_world));
}

double OccupancyGrid::probability_at(const Eigen::Vector3i& g) const {
  if (!contains_index(g)) return 0.5;
  const Eigen::Vector3i l = g - window_min_;
  const double lo = log_odds_[storage_index(l.x(), l.y(), l.z())];
  return 1.0 / (1.0 + std::exp(-lo));
}

double OccupancyGrid::probability(const Eigen::Vector3d& p_world) const {
  return probability_at(global_index(p_world));
}

bool OccupancyGrid::set_cell(const Eigen::Vector3i& g, CellState state) {
  if (!contains_index(g)) return false;
  const Eigen::Vector3i l = g - window_min_;
  const std::size_t s = storage_index(l.x(), l.y(), l.z());
  switch (state) {
    case CellState::kUnknown: log_odds_[s] = 0.0f; observed_[s] = 0; break;
    case CellState::kFree: log_odds_[s] = l_min_; observed_[s] = 1; break;
    case CellState::kOccupied: log_odds_[s] = l_max_; observed_[s] = 1; break;
  }
  ++version_;
  return true;
}

void OccupancyGrid::set_box(const Eigen::Vector3d& min_world, const Eigen::Vector3d& max_world,
                            CellState state) {
  EAROL_CHECK(finite3(min_world) && finite3(max_world), "OccupancyGrid::set_box: corners not finite");
  const double r = config_.resolution_m;
  // Cells whose centre (g + ½)·r lies in [min, max].
  Eigen::Vector3i lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::ceil(min_world[a] / r - 0.5));
    hi[a] = static_cast<int>(std::floor(max_world[a] / r - 0.5));
    lo[a] = std::max(lo[a], window_min_[a]);
    hi[a] = std::min(hi[a], window_min_[a] + config_.size_cells[a] - 1);
  }
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i) set_cell(Eigen::Vector3i(i, j, k), state);
  ++version_;
}

std::vector<Eigen::Vector3i> OccupancyGrid::occupied_cells_local() const {
  std::vector<Eigen::Vector3i> out;
  const Eigen::Vector3i& n = config_.size_cells;
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        if (state_local(i, j, k) == CellState::kOccupied) out.emplace_back(i, j, k);
  return out;
}

std::vector<Eigen::Vector3d> OccupancyGrid::occupied_cells_world() const {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3i& l : occupied_cells_local()) out.push_back(cell_center(l + window_min_));
  return out;
}

InsertResult OccupancyGrid::insert_scan(const Eigen::Vector3d& origin_world,
                                        const std::vector<Eigen::Vector3d>& points_world) {
  InsertResult result;
  if (!finite3(origin_world)) {
    result.status = InsertResult::Status::kInvalidOrigin;
    result.message = "sensor origin is not finite";
    return result;
  }
  if (points_world.empty()) {
    result.status = InsertResult::Status::kEmptyScan;
    result.message = "scan has no points";
    return result;
  }
  if (!contains(origin_world)) {
    std::ostringstream msg;
    msg << "sensor origin (" << origin_world.transpose() << ") is outside the window ["
        << window_min_world().transpose() << "] .. [" << window_max_world().transpose()
        << "]: recenter the grid first";
    result.status = InsertResult::Status::kOriginOutsideWindow;
    result.message = msg.str();
    return result;
  }

  const Eigen::Vector3i& n = config_.size_cells;
  const double res = config_.resolution_m;
  // Continuous local cell coordinates q = p/res − window_min: floor(q) equals the global index
  // minus window_min exactly (subtracting an integer never crosses an integer boundary).
  const Eigen::Vector3d wmin = window_min_.cast<double>();
  auto to_local = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return p / res - wmin; };
  // Per-scan marks: even = missed in this scan, odd = hit in this scan.
  if (scan_counter_ >= std::numeric_limits<std::uint32_t>::max() - 4) {
    std::fill(scan_mark_.begin(), scan_mark_.end(), 0u);
    scan_counter_ = 0;
  }
  scan_counter_ += 2;
  const std::uint32_t miss_mark = scan_counter_;
  const std::uint32_t hit_mark = scan_counter_ + 1;

  Eigen::Vector3i changed_min = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i changed_max = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  auto apply = [&](std::size_t s, float delta, const Eigen::Vector3i& local) {
    const bool was_occ = observed_[s] && log_odds_[s] > l_occ_;
    log_odds_[s] = std::clamp(log_odds_[s] + delta, l_min_, l_max_);
    observed_[s] = 1;
    const bool is_occ = log_odds_[s] > l_occ_;
    if (was_occ != is_occ) {
      ++result.cells_changed_state;
      changed_min = changed_min.cwiseMin(local);
      changed_max = changed_max.cwiseMax(local);
    }
  };

  // Sensor origin in continuous local cell coordinates.
  const Eigen::Vector3d qo = to_local(origin_world);
  const Eigen::Vector3i co(floor_to_int(qo.x()), floor_to_int(qo.y()), floor_to_int(qo.z()));
  const double min_r2 = config_.min_range_m * config_.min_range_m;
  const double max_r = config_.max_range_m;

  // Pass 1: hits (they win over misses of the same scan).
  hit_cells_.clear();
  for (const Eigen::Vector3d& p : points_world) {
    if (!finite3(p)) {
      ++result.points_non_finite;
      continue;
    }
    const Eigen::Vector3d d = p - origin_world;
    const double r2 = d.squaredNorm();
    if (r2 < min_r2) {
      ++result.points_too_close;
      continue;
    }
    if (r2 > max_r * max_r) continue;  // truncated: no hit
    const Eigen::Vector3d q = to_local(p);
    const Eigen::Vector3i c(floor_to_int(q.x()), floor_to_int(q.y()), floor_to_int(q.z()));
    if ((c.array() < 0).any() || (c.array() >= n.array()).any()) continue;
    const std::size_t s = storage_index(c.x(), c.y(), c.z());
    if (scan_mark_[s] != hit_mark) {
      scan_mark_[s] = hit_mark;
      hit_cells_.push_back(static_cast<std::uint32_t>(s));
      apply(s, l_hit_, c);
      ++result.cells_hit;
    }
  }

  // Pass 2: misses along every ray (Amanatides & Woo 1987), at most once per cell.
  for (const Eigen::Vector3d& p : points_world) {
    if (!finite3(p)) continue;
    Eigen::Vector3d d = p - origin_world;
    const double r2 = d.squaredNorm();
    if (r2 < min_r2) continue;
    bool truncated = false;
    if (r2 > max_r * max_r) {
      d *= max_r / std::sqrt(r2);
      truncated = true;
      ++result.points_truncated;
    }
    ++result.points_inserted;
    const Eigen::Vector3d qe = to_local(truncated ? Eigen::Vector3d(origin_world + d) : p);
    const Eigen::Vector3d qd = qe - qo;  // direction in cell units, t ∈ [0, 1]
    const Eigen::Vector3i ce(floor_to_int(qe.x()), floor_to_int(qe.y()), floor_to_int(qe.z()));
    const bool end_inside = (ce.array() >= 0).all() && (ce.array() < n.array()).all();
    if (!end_inside) ++result.points_clipped;

    Eigen::Vector3i c = co;
    int step[3];
    double t_max[3], t_delta[3];
    dda_setup(qo, qd, c, step, t_max, t_delta);
    // Ring-buffer coordinates, stepped alongside c.
    int s3[3];
    for (int a = 0; a < 3; ++a) {
      s3[a] = c[a] + offset_[a];
      if (s3[a] >= n[a]) s3[a] -= n[a];
    }
    const std::size_t nx = static_cast<std::size_t>(n.x());
    const std::size_t nxy = nx * static_cast<std::size_t>(n.y());
    while (true) {
      const bool at_end = c == ce;
      if (at_end && !truncated) break;  // the end cell is the hit
      const std::size_t s = static_cast<std::size_t>(s3[0]) + nx * static_cast<std::size_t>(s3[1]) +
                            nxy * static_cast<std::size_t>(s3[2]);
      const std::uint32_t m = scan_mark_[s];
      if (m != miss_mark && m != hit_mark) {
        scan_mark_[s] = miss_mark;
        apply(s, l_miss_, c);
        ++result.cells_missed;
      }
      if (at_end) break;
      const int a = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
      if (t_max[a] > 1.0) break;  // numerical guard: the segment ends inside this cell
      c[a] += step[a];
      if (c[a] < 0 || c[a] >= n[a]) break;  // left the window
      t_max[a] += t_delta[a];
      s3[a] += step[a];
      if (s3[a] >= n[a]) s3[a] -= n[a];
      if (s3[a] < 0) s3[a] += n[a];
    }
  }

  if (result.cells_changed_state > 0) {
    result.changed_min_index = changed_min + window_min_;
    result.changed_max_index = changed_max + window_min_;
  }
  if (result.points_inserted == 0) {
    result.status = InsertResult::Status::kNoValidPoints;
    std::ostringstream msg;
    msg << "no valid point in a scan of " << points_world.size() << " ("
        << result.points_non_finite << " non-finite, " << result.points_too_close
        << " closer than " << config_.min_range_m << " m)";
    result.message = msg.str();
  } else {
    ++version_;
  }
  return result;
}

std::vector<Eigen::Vector3i> traverse_cells(const Eigen::Vector3d& from_world,
                                            const Eigen::Vector3d& to_world, double resolution_m) {
  EAROL_CHECK(resolution_m > 0.0, "traverse_cells: resolution must be positive");
  EAROL_CHECK(finite3(from_world) && finite3(to_world), "traverse_cells: points must be finite");
  const Eigen::Vector3d qo = from_world / resolution_m;
  const Eigen::Vector3d qd = (to_world - from_world) / resolution_m;
  const Eigen::Vector3d qe = to_world / resolution_m;
  Eigen::Vector3i c(floor_to_int(qo.x()), floor_to_int(qo.y()), floor_to_int(qo.z()));
  const Eigen::Vector3i ce(floor_to_int(qe.x()), floor_to_int(qe.y()), floor_to_int(qe.z()));
  int step[3];
  double t_max[3], t_delta[3];
  dda_setup(qo, qd, c, step, t_max, t_delta);
  std::vector<Eigen::Vector3i> out;
  out.push_back(c);
  while (c != ce) {
    const int a = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    if (t_max[a] > 1.0) break;
    c[a] += step[a];
    t_max[a] += t_delta[a];
    out.push_back(c);
  }
  return out;
}

}  // namespace earol::mapping
