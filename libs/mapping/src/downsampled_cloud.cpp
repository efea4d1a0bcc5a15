#include "earol/mapping/downsampled_cloud.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"

namespace earol::mapping {

namespace {

constexpr int kEdge = DownsampledCloud::kBlockEdge;
constexpr std::int32_t kQuantaPerBlock = 65536;
constexpr std::int32_t kQuantaPerVoxel = kQuantaPerBlock / kEdge;

// floor(v / kEdge) for any int32 (C++ division truncates toward zero).
inline std::int32_t block_of(std::int32_t v) {
  return v >= 0 ? v / kEdge : -((-(v + 1)) / kEdge) - 1;
}

}  // namespace

void DownsampledCloudConfig::validate() const {
  EAROL_CHECK(std::isfinite(voxel_size_m) && voxel_size_m > 0.0,
              "DownsampledCloudConfig.voxel_size_m must be positive and finite, got "
                  << voxel_size_m);
}

DownsampledCloud::DownsampledCloud(const DownsampledCloudConfig& config) : config_(config) {
  config_.validate();
  inv_voxel_size_ = 1.0 / config_.voxel_size_m;
  max_abs_m_ = kMaxVoxelCoordinate * config_.voxel_size_m;
  block_edge_m_ = kEdge * config_.voxel_size_m;
  quantum_m_ = block_edge_m_ / kQuantaPerBlock;
}

std::size_t DownsampledCloud::insert(const std::vector<Eigen::Vector3d>& points_world) {
  std::size_t stored = 0;
  for (const Eigen::Vector3d& p : points_world) {
    if (!voxel_key_in_range(p, max_abs_m_)) continue;  // NaN, ±inf and absurd coordinates
    const VoxelKey voxel = voxel_key(p, inv_voxel_size_);
    const VoxelKey bkey{block_of(voxel.x), block_of(voxel.y), block_of(voxel.z)};
    const std::array<std::int32_t, 3> local{voxel.x - kEdge * bkey.x, voxel.y - kEdge * bkey.y,
                                            voxel.z - kEdge * bkey.z};
    const auto [slot, created] =
        index_.try_emplace(bkey, static_cast<std::uint32_t>(blocks_.size()));
    if (created) {
      blocks_.emplace_back();
      blocks_.back().key = bkey;
    }
    Block& block = blocks_[*slot];
    const int bit = local[0] + kEdge * local[1] + kEdge * kEdge * local[2];
    std::uint64_t& word = block.occupied[static_cast<std::size_t>(bit >> 6)];
    const std::uint64_t mask = std::uint64_t{1} << (bit & 63);
    if (word & mask) continue;
    word |= mask;
    // Quantise the offset from the block corner, clamped into the voxel the key names, so that
    // rounding at a voxel face never moves a point into a neighbour.
    const Eigen::Vector3d corner = voxel_origin(bkey, block_edge_m_);
    Offset q{};
    for (int a = 0; a < 3; ++a) {
      const double u = std::floor((p[a] - corner[a]) / quantum_m_);
      const double lo = static_cast<double>(local[static_cast<std::size_t>(a)] * kQuantaPerVoxel);
      const double hi = lo + (kQuantaPerVoxel - 1);
      q[static_cast<std::size_t>(a)] = static_cast<std::uint16_t>(std::clamp(u, lo, hi));
    }
    block.points.push_back(q);
    ++num_points_;
    ++stored;
  }
  return stored;
}

Eigen::Vector3d DownsampledCloud::point_of(const Block& block, const Offset& q) const {
  return voxel_origin(block.key, block_edge_m_) +
         (Eigen::Vector3d(q[0], q[1], q[2]) + Eigen::Vector3d::Constant(0.5)) * quantum_m_;
}

std::vector<Eigen::Vector3d> DownsampledCloud::points() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(num_points_);
  for (const Block& b : blocks_)
    for (const Offset& q : b.points) out.push_back(point_of(b, q));
  return out;
}

std::size_t DownsampledCloud::voxel_points(const VoxelKey& voxel,
                                           std::vector<Eigen::Vector3d>& out) const {
  const VoxelKey bkey{block_of(voxel.x), block_of(voxel.y), block_of(voxel.z)};
  const std::uint32_t* index = index_.find(bkey);
  if (index == nullptr) return 0;
  const Block& b = blocks_[*index];
  const std::array<std::int32_t, 3> local{voxel.x - kEdge * bkey.x, voxel.y - kEdge * bkey.y,
                                          voxel.z - kEdge * bkey.z};
  for (const Offset& q : b.points) {
    bool same = true;
    for (std::size_t a = 0; a < 3; ++a) same = same && q[a] / kQuantaPerVoxel == local[a];
    if (same) {
      out.push_back(point_of(b, q));
      return 1;
    }
  }
  return 0;
}

std::size_t DownsampledCloud::memory_bytes() const {
  std::size_t bytes = blocks_.capacity() * sizeof(Block);
  for (const Block& b : blocks_) bytes += b.points.capacity() * sizeof(Offset);
  // The table's slots: key, generation stamp and value.
  bytes += index_.capacity() * (sizeof(VoxelKey) + 2 * sizeof(std::uint32_t));
  return bytes;
}

void DownsampledCloud::clear() {
  blocks_.clear();
  index_.clear();
  num_points_ = 0;
}

}  // namespace earol::mapping
