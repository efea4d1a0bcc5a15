// Esdf: exact signed Euclidean distance transform (Felzenszwalb & Huttenlocher, Theory of
// Computing 2012) over the occupancy grid's window, updated on the changed region only.
#include "earol/mapping/esdf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"

namespace earol::mapping {

namespace {
constexpr double kFar = 1e20;  ///< "no site" in the squared transform (finite: no inf − inf)
}

void EsdfConfig::validate() const {
  EAROL_CHECK(std::isfinite(max_distance_m) && max_distance_m > 0.0,
              "esdf.max_distance_m must be positive, got " << max_distance_m);
}

void distance_transform_1d(const double* f, int n, double* out, int* v, double* z) {
  // Lower envelope of the parabolas (q − p)² + f[p].
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  auto intersect = [&](int q, int p) {
    return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
  };
  for (int q = 1; q < n; ++q) {
    double s = intersect(q, v[k]);
    while (s <= z[k]) s = intersect(q, v[--k]);  // z[0] = −∞ stops at k = 0
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double d = q - v[k];
    out[q] = d * d + f[v[k]];
  }
}

Esdf::Esdf(const EsdfConfig& config) : config_(config) { config_.validate(); }

void Esdf::snapshot(const OccupancyGrid& grid, std::vector<std::uint8_t>& occ) const {
  const Eigen::Vector3i& n = grid.size_cells();
  occ.resize(static_cast<std::size_t>(n.x()) * n.y() * n.z());
  std::size_t idx = 0;
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i, ++idx) {
        const CellState s = grid.state_local(i, j, k);
        occ[idx] = (s == CellState::kOccupied || (config_.unknown_is_occupied && s == CellState::kUnknown)) ? 1 : 0;
      }
}

void Esdf::compute_region(const Eigen::Vector3i& src_min, const Eigen::Vector3i& src_max,
                          const Eigen::Vector3i& dst_min, const Eigen::Vector3i& dst_max) {
  const Eigen::Vector3i m = src_max - src_min + Eigen::Vector3i::Ones();
  const std::size_t count = static_cast<std::size_t>(m.x()) * m.y() * m.z();
  sq_pos_.resize(count);
  sq_neg_.resize(count);
  const int longest = m.maxCoeff();
  buf_in_.resize(static_cast<std::size_t>(longest));
  buf_out_.resize(static_cast<std::size_t>(longest));
  fh_v_.resize(static_cast<std::size_t>(longest));
  fh_z_.resize(static_cast<std::size_t>(longest) + 1);
  auto at = [&](int i, int j, int k) {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(m.x()) *
                                             (static_cast<std::size_t>(j) + static_cast<std::size_t>(m.y()) * k);
  };
  // Sites: occupied cells for the positive field, non-occupied cells for the negative one.
  for (int k = 0; k < m.z(); ++k)
    for (int j = 0; j < m.y(); ++j)
      for (int i = 0; i < m.x(); ++i) {
        const bool occ = occupied_[linear(src_min.x() + i, src_min.y() + j, src_min.z() + k)] != 0;
        sq_pos_[at(i, j, k)] = occ ? 0.0 : kFar;
        sq_neg_[at(i, j, k)] = occ ? kFar : 0.0;
      }
  // Separable passes along x, y, z (each exact: D² = Δx² + Δy² + Δz²).
  auto pass = [&](std::vector<double>& g, int axis) {
    const int len = m[axis];
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    Eigen::Vector3i c;
    for (int u = 0; u < m[a1]; ++u)
      for (int w = 0; w < m[a2]; ++w) {
        c[a1] = u;
        c[a2] = w;
        for (int t = 0; t < len; ++t) {
          c[axis] = t;
          buf_in_[static_cast<std::size_t>(t)] = g[at(c.x(), c.y(), c.z())];
        }
        distance_transform_1d(buf_in_.data(), len, buf_out_.data(), fh_v_.data(), fh_z_.data());
        for (int t = 0; t < len; ++t) {
          c[axis] = t;
          g[at(c.x(), c.y(), c.z())] = buf_out_[static_cast<std::size_t>(t)];
        }
      }
  };
  for (int axis = 0; axis < 3; ++axis) {
    pass(sq_pos_, axis);
    pass(sq_neg_, axis);
  }
  const double dmax = config_.max_distance_m;
  for (int k = dst_min.z(); k <= dst_max.z(); ++k)
    for (int j = dst_min.y(); j <= dst_max.y(); ++j)
      for (int i = dst_min.x(); i <= dst_max.x(); ++i) {
        const std::size_t r = at(i - src_min.x(), j - src_min.y(), k - src_min.z());
        const std::size_t l = linear(i, j, k);
        const double d = occupied_[l] ? -std::sqrt(sq_neg_[r]) * resolution_m_
                                      : std::sqrt(sq_pos_[r]) * resolution_m_;
        phi_[l] = static_cast<float>(std::clamp(d, -dmax, dmax));
      }
}

EsdfUpdateResult Esdf::rebuild(const OccupancyGrid& grid) {
  resolution_m_ = grid.resolution();
  window_min_ = grid.window_min_index();
  size_ = grid.size_cells();
  snapshot(grid, occupied_);
  phi_.assign(occupied_.size(), static_cast<float>(config_.max_distance_m));
  const Eigen::Vector3i hi = size_ - Eigen::Vector3i::Ones();
  compute_region(Eigen::Vector3i::Zero(), hi, Eigen::Vector3i::Zero(), hi);
  EsdfUpdateResult result;
  result.status = EsdfUpdateResult::Status::kFull;
  result.cells_recomputed = static_cast<std::int64_t>(phi_.size());
  result.region_min_local.setZero();
  result.region_max_local = hi;
  return result;
}

EsdfUpdateResult Esdf::update(const OccupancyGrid& grid) {
  if (phi_.empty() || grid.resolution() != resolution_m_ || grid.size_cells() != size_ ||
      grid.window_min_index() != window_min_) {
    return rebuild(grid);  // first update or the window moved
  }
  snapshot(grid, scratch_occ_);
  Eigen::Vector3i cmin = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i cmax = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  int changed = 0;
  std::size_t idx = 0;
  for (int k = 0; k < size_.z(); ++k)
    for (int j = 0; j < size_.y(); ++j)
      for (int i = 0; i < size_.x(); ++i, ++idx)
        if (scratch_occ_[idx] != occupied_[idx]) {
          ++changed;
          const Eigen::Vector3i c(i, j, k);
          cmin = cmin.cwiseMin(c);
          cmax = cmax.cwiseMax(c);
        }
  EsdfUpdateResult result;
  result.cells_changed = changed;
  if (changed == 0) return result;
  occupied_.swap(scratch_occ_);
  // Truncated distances change only within max_distance of the changed box, and depend only on
  // sites within max_distance of that (file comment). +1 cell covers the rounding.
  const int D = static_cast<int>(std::ceil(config_.max_distance_m / resolution_m_)) + 1;
  const Eigen::Vector3i zero = Eigen::Vector3i::Zero(), hi = size_ - Eigen::Vector3i::Ones();
  const Eigen::Vector3i dst_min = (cmin - Eigen::Vector3i::Constant(D)).cwiseMax(zero);
  const Eigen::Vector3i dst_max = (cmax + Eigen::Vector3i::Constant(D)).cwiseMin(hi);
  const Eigen::Vector3i src_min = (dst_min - Eigen::Vector3i::Constant(D)).cwiseMax(zero);
  const Eigen::Vector3i src_max = (dst_max + Eigen::Vector3i::Constant(D)).cwiseMin(hi);
  compute_region(src_min, src_max, dst_min, dst_max);
  result.status = EsdfUpdateResult::Status::kIncremental;
  result.region_min_local = dst_min;
  result.region_max_local = dst_max;
  result.cells_recomputed = static_cast<std::int64_t>((dst_max - dst_min + Eigen::Vector3i::Ones()).prod());
  return result;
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
  return phi_[linear(l.x(), l.y(), l.z())];
}

double Esdf::distance(const Eigen::Vector3d& p_world, Eigen::Vector3d* gradient_world) const {
  if (!contains(p_world)) {
    if (gradient_world) gradient_world->setZero();
    return config_.max_distance_m;
  }
  // Continuous coordinates of cell centres: u = p/res − ½ − window_min.
  const Eigen::Vector3d u = p_world / resolution_m_ - Eigen::Vector3d::Constant(0.5) - window_min_.cast<double>();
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
    if (i < 0) { i = 0; t = 0.0; clamped[a] = true; }
    if (i > n - 2) { i = n - 2; t = 1.0; clamped[a] = true; }
    i0[a] = i;
    f[a] = t;
  }
  const int n1x = size_.x() > 1 ? 1 : 0, n1y = size_.y() > 1 ? 1 : 0, n1z = size_.z() > 1 ? 1 : 0;
  double c[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        c[dx][dy][dz] = phi_[linear(i0[0] + dx * n1x, i0[1] + dy * n1y, i0[2] + dz * n1z)];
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
    const double gx = ((dx00 * (1 - fy) + dx10 * fy) * (1 - fz) + (dx01 * (1 - fy) + dx11 * fy) * fz);
    const double gy = ((c10 - c00) * (1 - fz) + (c11 - c01) * fz);
    const double gz = c1 - c0;
    *gradient_world = Eigen::Vector3d(clamped[0] ? 0.0 : gx, clamped[1] ? 0.0 : gy, clamped[2] ? 0.0 : gz) / resolution_m_;
  }
  return value;
}

}  // namespace earol::mapping
