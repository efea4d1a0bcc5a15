#include "earol/mapping/voxel_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "earol/core/error.hpp"

namespace earol::mapping {

namespace {

// Squared distance from coordinate q to the interval [lo, lo + size].
inline double gap2(double q, double lo, double size) {
  const double below = lo - q;
  const double above = q - (lo + size);
  const double g = std::max(0.0, std::max(below, above));
  return g * g;
}

}  // namespace

void VoxelMapConfig::validate() const {
  EAROL_CHECK(std::isfinite(voxel_size_m) && voxel_size_m > 0.0,
              "VoxelMapConfig.voxel_size_m must be positive and finite, got " << voxel_size_m);
  EAROL_CHECK(
      max_points_per_voxel >= 1 && max_points_per_voxel <= 100000,
      "VoxelMapConfig.max_points_per_voxel must be in [1, 100000], got " << max_points_per_voxel);
  EAROL_CHECK(std::isfinite(min_point_spacing_m) && min_point_spacing_m >= 0.0 &&
                  min_point_spacing_m < voxel_size_m,
              "VoxelMapConfig.min_point_spacing_m must be in [0, voxel_size_m = "
                  << voxel_size_m << "), got " << min_point_spacing_m);
}

VoxelHashMap::VoxelHashMap(const VoxelMapConfig& config) : config_(config) {
  config_.validate();
  inv_voxel_size_ = 1.0 / config_.voxel_size_m;
  max_abs_m_ = kMaxVoxelCoordinate * config_.voxel_size_m;
  capacity_ = static_cast<std::size_t>(config_.max_points_per_voxel);
  min_spacing2_ = static_cast<float>(config_.min_point_spacing_m * config_.min_point_spacing_m);
}

std::size_t VoxelHashMap::insert(const std::vector<Eigen::Vector3d>& points_world) {
  return insert_impl(points_world, nullptr);
}

std::size_t VoxelHashMap::insert(const std::vector<Eigen::Vector3d>& points_world,
                                 const std::vector<Eigen::Vector3d>& views_world) {
  EAROL_CHECK(views_world.size() == points_world.size(),
              "VoxelHashMap::insert: " << views_world.size() << " view directions for "
                                       << points_world.size() << " points");
  return insert_impl(points_world, &views_world);
}

std::size_t VoxelHashMap::insert_impl(const std::vector<Eigen::Vector3d>& points_world,
                                      const std::vector<Eigen::Vector3d>* views_world) {
  const bool use_views = config_.view_directions;
  std::size_t stored = 0;
  std::size_t i_point = 0;
  const double s = config_.voxel_size_m;
  for (const Eigen::Vector3d& p : points_world) {
    const std::size_t i = i_point++;
    if (!voxel_key_in_range(p, max_abs_m_)) continue;
    // The view, quantised to int8 (×127); a non-finite or null one is neutral.
    std::int8_t v8[3] = {0, 0, 0};
    if (use_views && views_world) {
      const Eigen::Vector3d& v = (*views_world)[i];
      const double norm = v.norm();
      if (std::isfinite(norm) && norm > 0.0) {
        for (int a = 0; a < 3; ++a)
          v8[a] = static_cast<std::int8_t>(std::lround(127.0 * std::clamp(v(a) / norm, -1.0, 1.0)));
      }
    }
    const VoxelKey key = voxel_key(p, inv_voxel_size_);
    const auto [index_ptr, created] =
        index_.try_emplace(key, static_cast<std::uint32_t>(voxels_.size()));
    if (created) {
      voxels_.push_back(Voxel{key, 0});
      pool_.resize(pool_.size() + 3 * capacity_);
      if (use_views) views_.resize(views_.size() + 3 * capacity_);
    }
    const std::size_t index = *index_ptr;
    Voxel& voxel = voxels_[index];
    const std::size_t count = static_cast<std::size_t>(voxel.count);
    if (count >= capacity_) continue;
    const Eigen::Vector3f offset = (p - voxel_origin(key, s)).cast<float>();
    float* xs = pool_.data() + index * 3 * capacity_;
    float* ys = xs + capacity_;
    float* zs = ys + capacity_;
    std::int8_t* vxs = use_views ? views_.data() + index * 3 * capacity_ : nullptr;
    if (min_spacing2_ > 0.0f) {
      int close = 0;  // branch-free count: the loop vectorises
      if (vxs) {
        // Only points seen from a compatible direction (view dot product ≥ 0) are close.
        const std::int8_t* vys = vxs + capacity_;
        const std::int8_t* vzs = vys + capacity_;
        for (std::size_t j = 0; j < count; ++j) {
          const float dx = xs[j] - offset.x(), dy = ys[j] - offset.y(), dz = zs[j] - offset.z();
          const int dot = vxs[j] * v8[0] + vys[j] * v8[1] + vzs[j] * v8[2];
          close += (dx * dx + dy * dy + dz * dz < min_spacing2_ && dot >= 0) ? 1 : 0;
        }
      } else {
        for (std::size_t j = 0; j < count; ++j) {
          const float dx = xs[j] - offset.x(), dy = ys[j] - offset.y(), dz = zs[j] - offset.z();
          close += (dx * dx + dy * dy + dz * dz < min_spacing2_) ? 1 : 0;
        }
      }
      if (close > 0) continue;
    }
    xs[count] = offset.x();
    ys[count] = offset.y();
    zs[count] = offset.z();
    if (vxs) {
      vxs[count] = v8[0];
      vxs[capacity_ + count] = v8[1];
      vxs[2 * capacity_ + count] = v8[2];
    }
    ++voxel.count;
    ++num_points_;
    ++stored;
  }
  return stored;
}

std::size_t VoxelHashMap::knn(const Eigen::Vector3d& query, int k, double max_dist_m,
                              NeighborBuffer& out) const {
  return knn_impl(query, nullptr, k, max_dist_m, out);
}

std::size_t VoxelHashMap::knn(const Eigen::Vector3d& query, const Eigen::Vector3d& view, int k,
                              double max_dist_m, NeighborBuffer& out) const {
  return knn_impl(query, config_.view_directions && view.allFinite() ? &view : nullptr, k,
                  max_dist_m, out);
}

std::size_t VoxelHashMap::knn_impl(const Eigen::Vector3d& query, const Eigen::Vector3d* view,
                                   int k, double max_dist_m, NeighborBuffer& out) const {
  EAROL_ASSERT(k >= 1 && k <= kMaxNeighbors);
  EAROL_ASSERT(max_dist_m > 0.0);
  out.size = 0;
  k = std::clamp(k, 1, kMaxNeighbors);
  if (voxels_.empty() || !(max_dist_m > 0.0) ||
      !voxel_key_in_range(query.cwiseAbs() + Eigen::Vector3d::Constant(max_dist_m), max_abs_m_))
    return 0;

  const double s = config_.voxel_size_m;
  const double max_d2 = max_dist_m * max_dist_m;
  const VoxelKey lo = voxel_key(query - Eigen::Vector3d::Constant(max_dist_m), inv_voxel_size_);
  const VoxelKey hi = voxel_key(query + Eigen::Vector3d::Constant(max_dist_m), inv_voxel_size_);
  const VoxelKey home = voxel_key(query, inv_voxel_size_);

  double worst = max_d2;  // admission bound: max_d2 until k found, then the k-th distance
  int n = 0;
  constexpr int kChunk = 16;
  std::array<float, kChunk> d2s;
  const Eigen::Vector3f vq = view ? Eigen::Vector3f(view->cast<float>()) : Eigen::Vector3f::Zero();
  auto scan_voxel = [&](const VoxelKey& key) {
    const std::uint32_t* index = index_.find(key);
    if (index == nullptr) return;
    const std::int32_t count = voxels_[*index].count;
    const Eigen::Vector3d origin = voxel_origin(key, s);
    const Eigen::Vector3f q = (query - origin).cast<float>();
    const float* xs = pool_.data() + static_cast<std::size_t>(*index) * 3 * capacity_;
    const float* ys = xs + capacity_;
    const float* zs = ys + capacity_;
    const std::int8_t* vxs =
        views_.empty() ? nullptr : views_.data() + static_cast<std::size_t>(*index) * 3 * capacity_;
    for (std::int32_t j0 = 0; j0 < count; j0 += kChunk) {
      // Distances of a chunk in one (vectorised) pass, then admission into the sorted top-k.
      const std::int32_t m = std::min<std::int32_t>(kChunk, count - j0);
      for (std::int32_t j = 0; j < m; ++j) {
        const float dx = xs[j0 + j] - q.x(), dy = ys[j0 + j] - q.y(), dz = zs[j0 + j] - q.z();
        d2s[j] = dx * dx + dy * dy + dz * dz;
      }
      if (view) {
        // Points seen from the other side (views more than 90° apart) are not neighbours.
        const std::int8_t* vys = vxs + capacity_;
        const std::int8_t* vzs = vys + capacity_;
        for (std::int32_t j = 0; j < m; ++j) {
          const float dot = vxs[j0 + j] * vq.x() + vys[j0 + j] * vq.y() + vzs[j0 + j] * vq.z();
          if (dot < 0.0f) d2s[j] = std::numeric_limits<float>::infinity();
        }
      }
      for (std::int32_t j = 0; j < m; ++j) {
        const double d2 = static_cast<double>(d2s[j]);
        if (d2 > worst) continue;
        int pos = (n < k) ? n++ : k - 1;
        while (pos > 0 && out.sq_dists_m2[pos - 1] > d2) {
          out.sq_dists_m2[pos] = out.sq_dists_m2[pos - 1];
          out.points[pos] = out.points[pos - 1];
          if (vxs) out.views[pos] = out.views[pos - 1];
          --pos;
        }
        out.sq_dists_m2[pos] = d2;
        out.points[pos] = origin + Eigen::Vector3d(xs[j0 + j], ys[j0 + j], zs[j0 + j]);
        if (vxs) {
          constexpr float kScale = 1.0f / 127.0f;
          out.views[pos] = Eigen::Vector3f(vxs[j0 + j], vxs[capacity_ + j0 + j],
                                           vxs[2 * capacity_ + j0 + j]) * kScale;
        }
        if (n == k) worst = out.sq_dists_m2[k - 1];
      }
    }
  };

  // Rings of voxels at Chebyshev distance ρ = 0, 1, 2, ... around the query's voxel, each
  // clipped to the ball's bounding box. Every voxel of ring ρ lies outside the block of
  // rings < ρ, so once the k-th distance is below the query's distance to that block's
  // boundary no later ring can improve the result (exactness is kept). Within a ring, voxels
  // are skipped by their box distance.
  const int max_ring = std::max(
      {home.x - lo.x, hi.x - home.x, home.y - lo.y, hi.y - home.y, home.z - lo.z, hi.z - home.z});
  for (int ring = 0; ring <= max_ring; ++ring) {
    if (ring > 0) {
      // Distance from the query to the boundary of the (2ρ−1)³ block already searched.
      double inner = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        const std::int32_t h = a == 0 ? home.x : (a == 1 ? home.y : home.z);
        const double qa = query(a);
        inner = std::min({inner, qa - (h - (ring - 1)) * s, (h + ring) * s - qa});
      }
      if (worst < inner * inner) break;
    }
    const std::int32_t x0 = std::max(lo.x, home.x - ring), x1 = std::min(hi.x, home.x + ring);
    const std::int32_t y0 = std::max(lo.y, home.y - ring), y1 = std::min(hi.y, home.y + ring);
    const std::int32_t z0 = std::max(lo.z, home.z - ring), z1 = std::min(hi.z, home.z + ring);
    for (std::int32_t x = x0; x <= x1; ++x) {
      const double gx = gap2(query.x(), x * s, s);
      if (gx > worst) continue;
      const bool x_on_shell = std::abs(x - home.x) == ring;
      for (std::int32_t y = y0; y <= y1; ++y) {
        const double gxy = gx + gap2(query.y(), y * s, s);
        if (gxy > worst) continue;
        const bool xy_on_shell = x_on_shell || std::abs(y - home.y) == ring;
        // Off the x/y shell only the two z caps belong to this ring.
        const std::int32_t z_step = xy_on_shell ? 1 : std::max(1, 2 * ring);
        for (std::int32_t z = xy_on_shell ? z0 : home.z - ring; z <= z1; z += z_step) {
          if (z < z0) continue;
          if (gxy + gap2(query.z(), z * s, s) > worst) continue;
          scan_voxel(VoxelKey{x, y, z});
        }
      }
    }
  }
  out.size = n;
  return static_cast<std::size_t>(n);
}

std::size_t VoxelHashMap::remove_far_from(const Eigen::Vector3d& center, double radius_m) {
  EAROL_CHECK(center.allFinite() && std::isfinite(radius_m) && radius_m >= 0.0,
              "VoxelHashMap::remove_far_from needs a finite centre and radius >= 0, got radius "
                  << radius_m);
  const double r2 = radius_m * radius_m;
  std::size_t removed = 0;
  for (std::size_t i = 0; i < voxels_.size();) {
    if ((voxel_center(voxels_[i].key, config_.voxel_size_m) - center).squaredNorm() > r2) {
      remove_voxel_at(i);  // the last voxel moves to i: look at i again
      ++removed;
    } else {
      ++i;
    }
  }
  return removed;
}

void VoxelHashMap::remove_voxel_at(std::size_t index) {
  const std::size_t last = voxels_.size() - 1;
  num_points_ -= static_cast<std::size_t>(voxels_[index].count);
  index_.erase(voxels_[index].key);
  if (index != last) {
    voxels_[index] = voxels_[last];
    std::copy_n(pool_.begin() + static_cast<std::ptrdiff_t>(3 * last * capacity_), 3 * capacity_,
                pool_.begin() + static_cast<std::ptrdiff_t>(3 * index * capacity_));
    if (!views_.empty()) {
      std::copy_n(views_.begin() + static_cast<std::ptrdiff_t>(3 * last * capacity_),
                  3 * capacity_, views_.begin() + static_cast<std::ptrdiff_t>(3 * index * capacity_));
    }
    *index_.find(voxels_[index].key) = static_cast<std::uint32_t>(index);
  }
  voxels_.pop_back();
  pool_.resize(voxels_.size() * 3 * capacity_);
  if (!views_.empty()) views_.resize(voxels_.size() * 3 * capacity_);
}

void VoxelHashMap::clear() {
  voxels_.clear();
  pool_.clear();
  views_.clear();
  index_.clear();
  num_points_ = 0;
}

std::size_t VoxelHashMap::memory_bytes() const {
  return voxels_.capacity() * sizeof(Voxel) + pool_.capacity() * sizeof(float) +
         views_.capacity() * sizeof(std::int8_t) +
         index_.capacity() * (sizeof(VoxelKey) + 2 * sizeof(std::uint32_t));
}

std::vector<Eigen::Vector3d> VoxelHashMap::points() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(num_points_);
  for (const Voxel& voxel : voxels_) voxel_points(voxel.key, out);
  return out;
}

std::vector<VoxelKey> VoxelHashMap::voxel_keys() const {
  std::vector<VoxelKey> keys;
  keys.reserve(voxels_.size());
  for (const Voxel& voxel : voxels_) keys.push_back(voxel.key);
  return keys;
}

std::size_t VoxelHashMap::voxel_points(const VoxelKey& key,
                                       std::vector<Eigen::Vector3d>& out) const {
  const std::uint32_t* index = index_.find(key);
  if (index == nullptr) return 0;
  const Voxel& voxel = voxels_[*index];
  const Eigen::Vector3d origin = voxel_origin(key, config_.voxel_size_m);
  const float* xs = pool_.data() + static_cast<std::size_t>(*index) * 3 * capacity_;
  const float* ys = xs + capacity_;
  const float* zs = ys + capacity_;
  for (std::int32_t j = 0; j < voxel.count; ++j)
    out.push_back(origin + Eigen::Vector3d(xs[j], ys[j], zs[j]));
  return static_cast<std::size_t>(voxel.count);
}

}  // namespace earol::mapping
