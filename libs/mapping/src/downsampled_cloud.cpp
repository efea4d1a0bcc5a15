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

inline VoxelKey block_key(const VoxelKey& voxel) {
  return VoxelKey{block_of(voxel.x), block_of(voxel.y), block_of(voxel.z)};
}

// Coordinates of a voxel inside its block, each in [0, kEdge).
inline std::array<std::int32_t, 3> local_of(const VoxelKey& voxel, const VoxelKey& block) {
  return {voxel.x - kEdge * block.x, voxel.y - kEdge * block.y, voxel.z - kEdge * block.z};
}

// Bit of a voxel in its block's mask: x + 8y + 64z of the local coordinates.
inline int voxel_bit(const std::array<std::int32_t, 3>& local) {
  return local[0] + kEdge * local[1] + kEdge * kEdge * local[2];
}

inline bool bit_set(const std::array<std::uint64_t, 8>& mask, int bit) {
  return (mask[static_cast<std::size_t>(bit >> 6)] >> (bit & 63)) & 1u;
}

// Number of set bits before `bit`: the index of that voxel's point in its block.
inline std::size_t rank(const std::array<std::uint64_t, 8>& mask, int bit) {
  std::size_t n = 0;
  const int word = bit >> 6;
  for (int w = 0; w < word; ++w) n += static_cast<std::size_t>(__builtin_popcountll(mask[static_cast<std::size_t>(w)]));
  const std::uint64_t below = (std::uint64_t{1} << (bit & 63)) - 1;
  return n + static_cast<std::size_t>(__builtin_popcountll(mask[static_cast<std::size_t>(word)] & below));
}

}  // namespace

void DownsampledCloudConfig::validate() const {
  EAROL_CHECK(std::isfinite(voxel_size_m) && voxel_size_m > 0.0,
              "DownsampledCloudConfig.voxel_size_m must be positive and finite, got "
                  << voxel_size_m);
  EAROL_CHECK(std::isfinite(min_spacing_m) && min_spacing_m >= 0.0 && min_spacing_m <= voxel_size_m,
              "DownsampledCloudConfig.min_spacing_m must be in [0, voxel_size_m = "
                  << voxel_size_m << "], got " << min_spacing_m);
}

DownsampledCloud::DownsampledCloud(const DownsampledCloudConfig& config) : config_(config) {
  config_.validate();
  inv_voxel_size_ = 1.0 / config_.voxel_size_m;
  max_abs_m_ = kMaxVoxelCoordinate * config_.voxel_size_m;
  block_edge_m_ = kEdge * config_.voxel_size_m;
  quantum_m_ = block_edge_m_ / kQuantaPerBlock;
  min_spacing2_ = config_.min_spacing_m * config_.min_spacing_m;
}

std::size_t DownsampledCloud::insert(const std::vector<Eigen::Vector3d>& points_world) {
  std::size_t stored = 0;
  for (const Eigen::Vector3d& p : points_world) {
    if (!voxel_key_in_range(p, max_abs_m_)) continue;  // NaN, ±inf and absurd coordinates
    const VoxelKey voxel = voxel_key(p, inv_voxel_size_);
    const VoxelKey bkey = block_key(voxel);
    const std::array<std::int32_t, 3> local = local_of(voxel, bkey);
    const int bit = voxel_bit(local);
    if (const std::uint32_t* existing = index_.find(bkey)) {
      if (bit_set(blocks_[*existing].occupied, bit)) continue;
    }
    // Only a point that would open a voxel pays for the neighbour test.
    if (min_spacing2_ > 0.0 && near_neighbor(voxel, p)) continue;
    const auto [slot, created] =
        index_.try_emplace(bkey, static_cast<std::uint32_t>(blocks_.size()));
    if (created) {
      blocks_.emplace_back();
      blocks_.back().key = bkey;
    }
    Block& block = blocks_[*slot];
    block.occupied[static_cast<std::size_t>(bit >> 6)] |= std::uint64_t{1} << (bit & 63);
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
    block.points.insert(block.points.begin() + static_cast<std::ptrdiff_t>(rank(block.occupied, bit)), q);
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

bool DownsampledCloud::find_point(const VoxelKey& voxel, Eigen::Vector3d& p) const {
  const VoxelKey bkey = block_key(voxel);
  const std::uint32_t* index = index_.find(bkey);
  if (index == nullptr) return false;
  const Block& b = blocks_[*index];
  const int bit = voxel_bit(local_of(voxel, bkey));
  if (!bit_set(b.occupied, bit)) return false;
  p = point_of(b, b.points[rank(b.occupied, bit)]);
  return true;
}

bool DownsampledCloud::near_neighbor(const VoxelKey& voxel, const Eigen::Vector3d& p) const {
  // min_spacing_m ≤ voxel_size_m: only the 26 voxels around can hold a point that close.
  Eigen::Vector3d q;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        if (find_point(VoxelKey{voxel.x + dx, voxel.y + dy, voxel.z + dz}, q) &&
            (q - p).squaredNorm() < min_spacing2_) {
          return true;
        }
      }
  return false;
}

std::size_t DownsampledCloud::voxel_points(const VoxelKey& voxel,
                                           std::vector<Eigen::Vector3d>& out) const {
  Eigen::Vector3d p;
  if (!find_point(voxel, p)) return 0;
  out.push_back(p);
  return 1;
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
