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


/// floor() for |x| < 2^31, without a libm call.
inline int fast_floor(double x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<double>(i) ? 1 : 0);
}

/// Sets in `bits` the storage slot of every window cell that the segment qo → qe crosses
/// (continuous local cell coordinates; qo inside the window [0, n), co = floor(qo),
/// ce = floor(qe)): the start cell, and for every cell-boundary plane x_a = p that the segment
/// crosses, the cell it enters there. That is exactly the set of cells the Amanatides–Woo DDA
/// visits, but the three axes are walked independently, so no step depends on the previous
/// one (the DDA's choice of the nearest boundary is a serial chain of compares). Cells outside
/// the window are skipped; slot_of[a][l] is the ring-buffer slot contribution of local index l.
void mark_crossed_cells(const Eigen::Vector3d& qo, const Eigen::Vector3d& qe, const Eigen::Vector3i& co,
                        const Eigen::Vector3i& ce, const Eigen::Vector3i& n, const std::uint32_t* const slot_of[3],
                        std::uint64_t* bits) {
  auto set = [bits](std::uint32_t s) { bits[s >> 6] |= std::uint64_t{1} << (s & 63u); };
  set(slot_of[0][co.x()] + slot_of[1][co.y()] + slot_of[2][co.z()]);
  const Eigen::Vector3d qd = qe - qo;
  // Where the segment leaves the window (t ≤ 1): limits each axis's plane range (plus one plane
  // of margin; the per-cell window test below is what is exact).
  double t_exit = 1.0;
  for (int a = 0; a < 3; ++a) {
    if (qd[a] > 0.0) t_exit = std::min(t_exit, (n[a] - qo[a]) / qd[a]);
    if (qd[a] < 0.0) t_exit = std::min(t_exit, -qo[a] / qd[a]);
  }
  for (int a = 0; a < 3; ++a) {
    if (qd[a] == 0.0) continue;
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const double rb = qd[b] / qd[a], rc = qd[c] / qd[a];
    // Other coordinates on the plane x_a = p: q_b(p) = base_b + p · rb.
    const double base_b = qo[b] - qo[a] * rb, base_c = qo[c] - qo[a] * rc;
    const unsigned nb = static_cast<unsigned>(n[b]), nc = static_cast<unsigned>(n[c]);
    const std::uint32_t* const sa = slot_of[a];
    const std::uint32_t* const sb = slot_of[b];
    const std::uint32_t* const sc = slot_of[c];
    const int exit_cell = fast_floor(qo[a] + t_exit * qd[a]);
    if (qd[a] > 0.0) {
      // Entering cell e through plane p = e, for e = co+1 … ce.
      const int last = std::min({ce[a], n[a] - 1, exit_cell + 1});
      for (int e = co[a] + 1; e <= last; ++e) {
        const double pl = static_cast<double>(e);
        const int ib = fast_floor(base_b + pl * rb), ic = fast_floor(base_c + pl * rc);
        if (static_cast<unsigned>(ib) < nb && static_cast<unsigned>(ic) < nc) set(sa[e] + sb[ib] + sc[ic]);
      }
    } else {
      // Entering cell e through plane p = e + 1, for e = co−1 … ce.
      const int last = std::max({ce[a], 0, exit_cell - 1});
      for (int e = co[a] - 1; e >= last; --e) {
        const double pl = static_cast<double>(e + 1);
        const int ib = fast_floor(base_b + pl * rb), ic = fast_floor(base_c + pl * rc);
        if (static_cast<unsigned>(ib) < nb && static_cast<unsigned>(ic) < nc) set(sa[e] + sb[ib] + sc[ic]);
      }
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
  EAROL_CHECK(max_range_m / resolution_m < 1.0e8,
              "occupancy.max_range_m / resolution_m must be below 1e8 cells, got " << max_range_m / resolution_m);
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

bool OccupancyGrid::recenter(const Eigen::Vector3d& p_world, const Eigen::Vector3i& tolerance_cells) {
  EAROL_CHECK(finite3(p_world), "OccupancyGrid::recenter: position is not finite");
  EAROL_CHECK((tolerance_cells.array() >= 0).all(),
              "OccupancyGrid::recenter: tolerance must be non-negative, got " << tolerance_cells.transpose());
  const Eigen::Vector3i off_centre = global_index(p_world) - (window_min_ + config_.size_cells / 2);
  if ((off_centre.array().abs() <= tolerance_cells.array()).all()) return false;
  return recenter(p_world);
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

void OccupancyGrid::occupancy_mask_storage(bool unknown_is_occupied, std::vector<std::uint8_t>& mask) const {
  const std::size_t count = log_odds_.size();
  mask.resize(count);
  const float* const lo = log_odds_.data();
  const std::uint8_t* const obs = observed_.data();
  std::uint8_t* const out = mask.data();
  const float l_occ = l_occ_;
  const std::uint8_t unknown = unknown_is_occupied ? 1 : 0;
  for (std::size_t s = 0; s < count; ++s) out[s] = obs[s] ? static_cast<std::uint8_t>(lo[s] > l_occ) : unknown;
}

void OccupancyGrid::refresh_occupancy_mask_storage(bool unknown_is_occupied, std::vector<std::uint8_t>& mask,
                                                   std::vector<std::uint32_t>& changed_slots) const {
  EAROL_CHECK(mask.size() == log_odds_.size(), "OccupancyGrid::refresh_occupancy_mask_storage: mask has "
                                                   << mask.size() << " entries, the grid " << log_odds_.size());
  const std::size_t count = log_odds_.size();
  const float* const lo = log_odds_.data();
  const std::uint8_t* const obs = observed_.data();
  std::uint8_t* const out = mask.data();
  const float l_occ = l_occ_;
  const std::uint8_t unknown = unknown_is_occupied ? 1 : 0;
  // Blocks of 64 slots: a branch-free compare, then a scan of the rare blocks that differ.
  constexpr std::size_t kBlock = 64;
  for (std::size_t begin = 0; begin < count; begin += kBlock) {
    const std::size_t end = std::min(count, begin + kBlock);
    std::uint8_t differs = 0;
    for (std::size_t s = begin; s < end; ++s) {
      const std::uint8_t v = obs[s] ? static_cast<std::uint8_t>(lo[s] > l_occ) : unknown;
      differs |= static_cast<std::uint8_t>(v ^ out[s]);
    }
    if (!differs) continue;
    for (std::size_t s = begin; s < end; ++s) {
      const std::uint8_t v = obs[s] ? static_cast<std::uint8_t>(lo[s] > l_occ) : unknown;
      if (v != out[s]) {
        out[s] = v;
        changed_slots.push_back(static_cast<std::uint32_t>(s));
      }
    }
  }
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
  // Two passes over the rays mark per-scan bits only (one bit per storage slot, 1/32 of the
  // cell array, so the ray walks stay in cache); a third pass then applies the log-odds
  // updates in storage order. Each cell gets at most one update per scan and a hit wins over
  // a miss (OctoMap's discrete insert). Deferring the updates turns one cache miss per
  // traversed cell into a sequential sweep over the touched slots.
  const std::size_t words = (log_odds_.size() + 63) / 64;
  hit_bits_.assign(words, 0);
  ray_bits_.assign(words, 0);
  std::uint64_t* const hit_bits = hit_bits_.data();
  std::uint64_t* const ray_bits = ray_bits_.data();

  // Sensor origin in continuous local cell coordinates.
  const Eigen::Vector3d qo = to_local(origin_world);
  const Eigen::Vector3i co(floor_to_int(qo.x()), floor_to_int(qo.y()), floor_to_int(qo.z()));
  const double min_r2 = config_.min_range_m * config_.min_range_m;
  const double max_r = config_.max_range_m;
  const std::size_t nx = static_cast<std::size_t>(n.x());
  const std::size_t nxy = nx * static_cast<std::size_t>(n.y());

  // Pass 1: hits (they win over misses of the same scan).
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
    hit_bits[s >> 6] |= std::uint64_t{1} << (s & 63);
  }

  // Pass 2: cells crossed by every ray (the set the Amanatides–Woo DDA visits), as bits.
  for (int a = 0; a < 3; ++a) {
    slot_of_local_[a].resize(static_cast<std::size_t>(n[a]));
    const std::uint32_t stride = a == 0 ? 1u : a == 1 ? static_cast<std::uint32_t>(nx) : static_cast<std::uint32_t>(nxy);
    for (int l = 0; l < n[a]; ++l) {
      int w = l + offset_[a];
      if (w >= n[a]) w -= n[a];
      slot_of_local_[a][static_cast<std::size_t>(l)] = static_cast<std::uint32_t>(w) * stride;
    }
  }
  const std::uint32_t* const slot_of[3] = {slot_of_local_[0].data(), slot_of_local_[1].data(),
                                           slot_of_local_[2].data()};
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
    const Eigen::Vector3i ce(floor_to_int(qe.x()), floor_to_int(qe.y()), floor_to_int(qe.z()));
    const bool end_inside = (ce.array() >= 0).all() && (ce.array() < n.array()).all();
    if (!end_inside) ++result.points_clipped;
    // The end cell of an in-range return is marked too: its hit bit wins in pass 3.
    mark_crossed_cells(qo, qe, co, ce, n, slot_of, ray_bits);
  }

  // Pass 3: apply hits, then misses on crossed cells that were not hit, in storage order.
  changed_slots_.clear();
  float* const lo = log_odds_.data();
  std::uint8_t* const obs = observed_.data();
  const float l_min = l_min_, l_max = l_max_, l_occ = l_occ_;
  auto apply = [&](std::size_t slot, float delta) {
    const float before = lo[slot];
    const bool was_occ = obs[slot] && before > l_occ;
    const float after = std::clamp(before + delta, l_min, l_max);
    lo[slot] = after;
    obs[slot] = 1;
    if (was_occ != (after > l_occ)) changed_slots_.push_back(static_cast<std::uint32_t>(slot));
  };
  for (std::size_t w = 0; w < words; ++w) {
    std::uint64_t hits = hit_bits[w];
    std::uint64_t misses = ray_bits[w] & ~hits;
    if ((hits | misses) == 0) continue;
    result.cells_hit += __builtin_popcountll(hits);
    result.cells_missed += __builtin_popcountll(misses);
    std::uint64_t any = hits | misses;
    while (any) {
      const int b = __builtin_ctzll(any);
      any &= any - 1;
      const std::uint64_t bit = std::uint64_t{1} << b;
      apply(w * 64 + static_cast<std::size_t>(b), (hits & bit) ? l_hit_ : l_miss_);
    }
  }

  // Local box of the flipped cells (storage slot → local index: undo the ring offset).
  result.cells_changed_state = static_cast<int>(changed_slots_.size());
  Eigen::Vector3i changed_min = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i changed_max = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  for (const std::uint32_t slot : changed_slots_) {
    const Eigen::Vector3i l = local_of_storage(slot);
    changed_min = changed_min.cwiseMin(l);
    changed_max = changed_max.cwiseMax(l);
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
