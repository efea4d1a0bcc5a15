// Esdf: exact signed Euclidean distance transform (Felzenszwalb & Huttenlocher, Theory of
// Computing 2012) over the occupancy grid's window, updated pass by pass on the lines whose
// input changed (see esdf.hpp).
#include "earol/mapping/esdf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"

namespace earol::mapping {

namespace {
/// Axis of each pass. The last pass has the most dirty lines (changes spread with every pass),
/// so it runs along z, the shortest axis of a local window, whose lines cross the fewest cells;
/// the first, a cheap binary sweep, along x, the axis a window shift forces entirely.
constexpr int kPassAxis[3] = {0, 1, 2};
/// Line flag: recompute only the partial ranges of this update (bits 0, 1: whole line, per sign).
constexpr std::uint8_t kPartial = 4;
}  // namespace

void EsdfConfig::validate() const {
  EAROL_CHECK(std::isfinite(max_distance_m) && max_distance_m > 0.0,
              "esdf.max_distance_m must be positive, got " << max_distance_m);
}

void distance_transform_1d(const double* f, int n, double* out, int* v, double* z) {
  // The uncapped transform is the capped one with no cap.
  distance_transform_1d_capped(f, n, std::numeric_limits<double>::infinity(), out, v, z);
}

void distance_transform_1d_capped(const double* f, int n, double cap, double* out, int* v,
                                  double* z) {
  // Lower envelope of the parabolas (q − p)² + f[p] over the entries below the cap only: the
  // others can never bring a value below the cap.
  auto intersect = [&](int q, int p) {
    return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
  };
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!(f[q] < cap)) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -std::numeric_limits<double>::infinity();
      z[1] = std::numeric_limits<double>::infinity();
      continue;
    }
    double s = intersect(q, v[k]);
    while (s <= z[k]) s = intersect(q, v[--k]);  // z[0] = −∞ stops at k = 0
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) out[q] = cap;
    return;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double d = q - v[k];
    out[q] = std::min(cap, d * d + f[v[k]]);
  }
}

Esdf::Esdf(const EsdfConfig& config) : config_(config) { config_.validate(); }

void Esdf::build_slot_tables() {
  const std::uint32_t stride[3] = {
      1u, static_cast<std::uint32_t>(size_.x()),
      static_cast<std::uint32_t>(size_.x()) * static_cast<std::uint32_t>(size_.y())};
  for (int a = 0; a < 3; ++a) {
    slot_of_[a].resize(static_cast<std::size_t>(size_[a]));
    for (int l = 0; l < size_[a]; ++l) {
      int w = l + offset_[a];
      if (w >= size_[a]) w -= size_[a];
      slot_of_[a][static_cast<std::size_t>(l)] = static_cast<std::uint32_t>(w) * stride[a];
    }
  }
}

void Esdf::set_geometry(const OccupancyGrid& grid) {
  resolution_m_ = grid.resolution();
  window_min_ = grid.window_min_index();
  size_ = grid.size_cells();
  offset_ = grid.ring_offset();
  const double d_cells = config_.max_distance_m / resolution_m_;
  EAROL_CHECK(d_cells < 4000.0, "Esdf: max_distance_m / resolution = "
                                    << d_cells << " cells is too large (at most 4000)");
  // T: every squared distance below (max_distance/resolution)² stays exact, everything above
  // is clamped to max_distance anyway. Integers below 2^24 are exact in float.
  cap_sq_ = static_cast<float>(std::ceil(d_cells * d_cells));
  reach_ = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(cap_sq_))));
  build_slot_tables();
  const std::size_t count = static_cast<std::size_t>(size_.x()) * size_.y() * size_.z();
  for (int f = 0; f < 2; ++f) {
    g1_[f].assign(count, cap_sq_);
    g2_[f].assign(count, cap_sq_);
  }
  phi_.assign(count, std::numeric_limits<float>::quiet_NaN());  // every cell counts as changed
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    dirty_[a].assign(static_cast<std::size_t>(size_[b]) * static_cast<std::size_t>(size_[c]), 0);
  }
  const int longest = size_.maxCoeff();
  buf_in_.resize(static_cast<std::size_t>(longest));
  buf_out_.resize(static_cast<std::size_t>(longest));
  fh_v_.resize(static_cast<std::size_t>(longest));
  fh_z_.resize(static_cast<std::size_t>(longest) + 1);
  line_slots_.resize(static_cast<std::size_t>(longest));
}

void Esdf::run_pass(int stage, EsdfUpdateResult& result) {
  const int a = kPassAxis[stage];
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  const int na = size_[a], nb = size_[b], nc = size_[c];
  const double cap = cap_sq_;
  const double dmax = config_.max_distance_m;
  std::vector<std::uint8_t>& flags = dirty_[a];
  // The next pass runs along axis a2; its line through local cell (…) has the id
  // cell[b2] + n[b2] · cell[c2], i.e. next_base + l · next_step along this line.
  const int a2 = stage < 2 ? kPassAxis[stage + 1] : 0;
  const int b2 = (a2 + 1) % 3, c2 = (a2 + 2) % 3;
  std::uint8_t* const next = stage < 2 ? dirty_[a2].data() : nullptr;
  const std::uint32_t* const sa = slot_of_[a].data();
  std::uint32_t* const slots = line_slots_.data();
  double* const in = buf_in_.data();
  double* const out = buf_out_.data();
  Eigen::Vector3i cell;
  for (int lc = 0; lc < nc; ++lc)
    for (int lb = 0; lb < nb; ++lb) {
      const std::size_t id = static_cast<std::size_t>(lb) +
                             static_cast<std::size_t>(nb) * static_cast<std::size_t>(lc);
      const std::uint8_t fl = flags[id];
      if (fl == 0) continue;
      flags[id] = 0;
      const std::uint32_t base =
          slot_of_[b][static_cast<std::size_t>(lb)] + slot_of_[c][static_cast<std::size_t>(lc)];
      for (int l = 0; l < na; ++l) slots[l] = base + sa[l];
      cell[a] = 0;
      cell[b] = lb;
      cell[c] = lc;
      const std::size_t next_base =
          static_cast<std::size_t>(cell[b2]) + static_cast<std::size_t>(size_[b2]) * cell[c2];
      const std::size_t next_step = b2 == a ? 1 : static_cast<std::size_t>(size_[b2]);
      for (int f = 0; f < 2; ++f) {
        // A line whose input changed is recomputed whole; a line that is dirty only because
        // the window moved along it only near its ends (partial ranges, see update()).
        int range_count = 0;
        int range[2][2];
        if (fl & (1 << f)) {
          range[0][0] = 0;
          range[0][1] = na;
          range_count = 1;
        } else if (fl & kPartial) {
          range_count = partial_count_[static_cast<std::size_t>(a)];
          for (int r = 0; r < range_count; ++r) {
            range[r][0] = partial_[static_cast<std::size_t>(a)][static_cast<std::size_t>(r)][0];
            range[r][1] = partial_[static_cast<std::size_t>(a)][static_cast<std::size_t>(r)][1];
          }
          if (stage == 0) range_count = narrow_first_pass_ranges(slots, na, f, range_count, range);
        }
        if (range_count == 0) continue;
        ++result.lines_recomputed[static_cast<std::size_t>(a)];
        // Sites: occupied cells for the positive field (f = 0), the others for the negative.
        const std::uint8_t site = f == 0 ? 1 : 0;
        for (int r = 0; r < range_count; ++r) {
          // Outputs on [p0, p1) depend only on inputs within reach_ cells (the truncation).
          const int p0 = range[r][0], p1 = range[r][1];
          const int e0 = std::max(0, p0 - reach_), e1 = std::min(na, p1 + reach_);
          if (stage == 0) {
            // First pass on the binary sites: distance to the nearest site on the line, both ways.
            int last = -1;
            for (int l = e0; l < e1; ++l) {
              if (occupied_[slots[l]] == site) last = l;
              out[l] = last < 0 ? cap : std::min(cap, double(l - last) * double(l - last));
            }
            last = -1;
            for (int l = e1 - 1; l >= e0; --l) {
              if (occupied_[slots[l]] == site) last = l;
              if (last >= 0) out[l] = std::min(out[l], double(last - l) * double(last - l));
            }
          } else {
            const float* const g = stage == 1 ? g1_[f].data() : g2_[f].data();
            for (int l = e0; l < e1; ++l) in[l] = g[slots[l]];
            distance_transform_1d_capped(in + e0, e1 - e0, cap, out + e0, fh_v_.data(),
                                         fh_z_.data());
          }
          if (stage < 2) {
            // Keep the output; the next pass needs the lines through the positions that changed.
            float* const g = stage == 0 ? g1_[f].data() : g2_[f].data();
            for (int l = p0; l < p1; ++l) {
              const float value = static_cast<float>(out[l]);
              float& stored = g[slots[l]];
              if (value != stored) {
                stored = value;
                next[next_base + next_step * static_cast<std::size_t>(l)] |=
                    static_cast<std::uint8_t>(1 << f);
              }
            }
          } else {
            // Last pass: φ of the cells this sign describes.
            result.cells_recomputed += p1 - p0;
            for (int l = p0; l < p1; ++l) {
              const std::uint32_t s = slots[l];
              if (occupied_[s] == site) continue;  // the cell's φ comes from the other sign
              const double d = std::sqrt(out[l]) * resolution_m_;
              const float value =
                  static_cast<float>(f == 0 ? std::min(d, dmax) : -std::min(d, dmax));
              if (!(value == phi_[s])) {
                phi_[s] = value;
                ++result.cells_distance_changed;
                cell[a] = l;
                cell[b] = lb;
                cell[c] = lc;
                result.region_min_local = result.region_min_local.cwiseMin(cell);
                result.region_max_local = result.region_max_local.cwiseMax(cell);
              }
            }
          }
        }
      }
    }
}

int Esdf::narrow_first_pass_ranges(const std::uint32_t* slots, int na, int f, int range_count,
                                   int range[2][2]) const {
  // On a line dirty only because the window moved along it, every slot kept its occupancy
  // (flips make the line whole-dirty), so an entering cell has the state of the cell that left
  // through its slot. Sites of this sign neither left nor entered ⇒ the staying cells keep
  // their nearest site and only the entering cells need values. No non-site in the ranges ⇒
  // every output there is 0, as stored.
  const std::uint8_t site = f == 0 ? 1 : 0;
  const int a = kPassAxis[0];
  const int lo = enter_lo_[static_cast<std::size_t>(a)],
            hi = enter_hi_[static_cast<std::size_t>(a)];
  bool non_site = false;
  for (int r = 0; r < range_count && !non_site; ++r) {
    const int e0 = std::max(0, range[r][0] - reach_), e1 = std::min(na, range[r][1] + reach_);
    for (int l = e0; l < e1; ++l)
      if (occupied_[slots[l]] != site) {
        non_site = true;
        break;
      }
  }
  if (!non_site) return 0;
  for (int l = lo; l < hi; ++l)
    if (occupied_[slots[l]] == site) return range_count;
  range[0][0] = lo;
  range[0][1] = hi;
  return 1;
}

EsdfUpdateResult& Esdf::finish(EsdfUpdateResult& result) {
  if (result.cells_distance_changed == 0) {
    result.region_min_local.setZero();
    result.region_max_local.setConstant(-1);
  }
  return result;
}

EsdfUpdateResult Esdf::rebuild(const OccupancyGrid& grid) {
  set_geometry(grid);
  grid.occupancy_mask_storage(config_.unknown_is_occupied, occupied_);
  for (int a = 0; a < 3; ++a) std::fill(dirty_[a].begin(), dirty_[a].end(), std::uint8_t{3});
  EsdfUpdateResult result;
  result.status = EsdfUpdateResult::Status::kFull;
  result.cells_changed = static_cast<int>(occupied_.size());
  result.region_min_local = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  result.region_max_local = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  for (int stage = 0; stage < 3; ++stage) run_pass(stage, result);
  return finish(result);
}

EsdfUpdateResult Esdf::update(const OccupancyGrid& grid) {
  if (phi_.empty() || grid.resolution() != resolution_m_ || grid.size_cells() != size_)
    return rebuild(grid);
  // Did the window move? The grid's ring offset advances by the shift (mod size), so cells
  // that stay keep their slot; anything else (a jump, place_window) is a full rebuild.
  const Eigen::Vector3i shift = grid.window_min_index() - window_min_;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(shift[a]) >= size_[a]) return rebuild(grid);
    const int expected = ((offset_[a] + shift[a]) % size_[a] + size_[a]) % size_[a];
    if (grid.ring_offset()[a] != expected) return rebuild(grid);
  }
  EsdfUpdateResult result;
  result.region_min_local = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  result.region_max_local = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  // Local index ranges [lo, hi) of the cells new to the window, per axis.
  int* const enter_lo = enter_lo_.data();
  int* const enter_hi = enter_hi_.data();
  enter_lo_.fill(0);
  enter_hi_.fill(0);
  const bool moved = !shift.isZero();
  if (moved) {
    for (int a = 0; a < 3; ++a) {
      if (shift[a] > 0) {
        enter_lo[a] = size_[a] - shift[a];
        enter_hi[a] = size_[a];
      }
      if (shift[a] < 0) {
        enter_lo[a] = 0;
        enter_hi[a] = -shift[a];
      }
    }
    window_min_ = grid.window_min_index();
    offset_ = grid.ring_offset();
    build_slot_tables();
    const Eigen::Vector3i stay = size_ - shift.cwiseAbs();
    result.cells_entered = static_cast<int>(size_.prod() - stay.prod());
  }

  // 1. Occupancy flips since the last update: their first-pass (x) lines are dirty for both signs.
  changed_slots_.clear();
  grid.refresh_occupancy_mask_storage(config_.unknown_is_occupied, occupied_, changed_slots_);
  result.cells_changed = static_cast<int>(changed_slots_.size());
  if (result.cells_changed == 0 && !moved) return finish(result);
  const std::size_t nx = static_cast<std::size_t>(size_.x()),
                    ny = static_cast<std::size_t>(size_.y());
  std::uint8_t* const first_lines = dirty_[kPassAxis[0]].data();
  for (const std::uint32_t s : changed_slots_) {
    // Storage slot → local (j, k): undo the ring offset; the x line (j, k) has id j + ny · k.
    int j = static_cast<int>((s / nx) % ny) - offset_.y();
    int k = static_cast<int>(s / (nx * ny)) - offset_.z();
    if (j < 0) j += size_.y();
    if (k < 0) k += size_.z();
    first_lines[static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k)] = 3;
  }

  // 2. Cells that entered the window hold stale values in every pass: every line through
  //    them is recomputed whole. A line along a shifted axis holds entering cells at one end
  //    and lost the leaving ones at the other; where its input did not change otherwise, only
  //    the outputs within reach of those two ends can differ, so only they are recomputed.
  for (int a = 0; a < 3; ++a) partial_count_[static_cast<std::size_t>(a)] = 0;
  if (moved) {
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      const int n = size_[a], sh = shift[a];
      auto& pr = partial_[static_cast<std::size_t>(a)];
      int& ranges = partial_count_[static_cast<std::size_t>(a)];
      if (sh != 0) {
        // New local positions influenced by the leaving cells (beyond one end) and by the
        // entering ones (at the other end), one cell of margin each.
        const int lo_end = sh > 0 ? std::min(n, reach_ + 1) : std::min(n, -sh + reach_ + 1);
        const int hi_begin =
            sh > 0 ? std::max(0, n - sh - reach_ - 1) : std::max(0, n - reach_ - 1);
        if (hi_begin <= lo_end) {
          pr[0] = {0, n};
          ranges = 1;
        } else {
          pr[0] = {0, lo_end};
          pr[1] = {hi_begin, n};
          ranges = 2;
        }
      }
      for (int lc = 0; lc < size_[c]; ++lc)
        for (int lb = 0; lb < size_[b]; ++lb) {
          const bool through_entering =
              (lb >= enter_lo[b] && lb < enter_hi[b]) || (lc >= enter_lo[c] && lc < enter_hi[c]);
          std::uint8_t& flag =
              dirty_[a][static_cast<std::size_t>(lb) + static_cast<std::size_t>(size_[b]) * lc];
          if (through_entering)
            flag |= 3;
          else if (sh != 0)
            flag |= kPartial;
        }
    }
  }

  // 3. The separable passes, each only on the lines whose input changed.
  for (int stage = 0; stage < 3; ++stage) run_pass(stage, result);
  result.status = EsdfUpdateResult::Status::kIncremental;
  return finish(result);
}

bool Esdf::contains(const Eigen::Vector3d& p_world) const {
  if (phi_.empty() || !p_world.allFinite()) return false;
  const Eigen::Vector3d q = p_world / resolution_m_ - window_min_.cast<double>();
  return (q.array() >= 0.0).all() && (q.array() < size_.cast<double>().array()).all();
}

double Esdf::distance_at_index(const Eigen::Vector3i& g) const {
  if (phi_.empty()) return config_.max_distance_m;
  const Eigen::Vector3i l = g - window_min_;
  if ((l.array() < 0).any() || (l.array() >= size_.array()).any()) return config_.max_distance_m;
  return phi_[slot(l.x(), l.y(), l.z())];
}

double Esdf::distance(const Eigen::Vector3d& p_world, Eigen::Vector3d* gradient_world) const {
  if (!contains(p_world)) {
    if (gradient_world) gradient_world->setZero();
    return config_.max_distance_m;
  }
  // Continuous coordinates of cell centres: u = p/res − ½ − window_min.
  const Eigen::Vector3d u =
      p_world / resolution_m_ - Eigen::Vector3d::Constant(0.5) - window_min_.cast<double>();
  int i0[3];
  double f[3];
  bool clamped[3];
  for (int a = 0; a < 3; ++a) {
    const int n = size_[a];
    if (n == 1) {
      i0[a] = 0;
      f[a] = 0.0;
      clamped[a] = true;
      continue;
    }
    const double fl = std::floor(u[a]);
    int i = static_cast<int>(fl);
    double t = u[a] - fl;
    clamped[a] = false;
    if (i < 0) {
      i = 0;
      t = 0.0;
      clamped[a] = true;
    }
    if (i > n - 2) {
      i = n - 2;
      t = 1.0;
      clamped[a] = true;
    }
    i0[a] = i;
    f[a] = t;
  }
  const int n1x = size_.x() > 1 ? 1 : 0, n1y = size_.y() > 1 ? 1 : 0, n1z = size_.z() > 1 ? 1 : 0;
  double c[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        c[dx][dy][dz] = phi_[slot(i0[0] + dx * n1x, i0[1] + dy * n1y, i0[2] + dz * n1z)];
  const double fx = f[0], fy = f[1], fz = f[2];
  // Trilinear interpolation and its exact derivative.
  const double c00 = c[0][0][0] * (1 - fx) + c[1][0][0] * fx;
  const double c10 = c[0][1][0] * (1 - fx) + c[1][1][0] * fx;
  const double c01 = c[0][0][1] * (1 - fx) + c[1][0][1] * fx;
  const double c11 = c[0][1][1] * (1 - fx) + c[1][1][1] * fx;
  const double c0 = c00 * (1 - fy) + c10 * fy;
  const double c1 = c01 * (1 - fy) + c11 * fy;
  const double value = c0 * (1 - fz) + c1 * fz;
  if (gradient_world) {
    const double dx00 = c[1][0][0] - c[0][0][0], dx10 = c[1][1][0] - c[0][1][0];
    const double dx01 = c[1][0][1] - c[0][0][1], dx11 = c[1][1][1] - c[0][1][1];
    const double gx =
        ((dx00 * (1 - fy) + dx10 * fy) * (1 - fz) + (dx01 * (1 - fy) + dx11 * fy) * fz);
    const double gy = ((c10 - c00) * (1 - fz) + (c11 - c01) * fz);
    const double gz = c1 - c0;
    *gradient_world =
        Eigen::Vector3d(clamped[0] ? 0.0 : gx, clamped[1] ? 0.0 : gy, clamped[2] ? 0.0 : gz) /
        resolution_m_;
  }
  return value;
}

}  // namespace earol::mapping
