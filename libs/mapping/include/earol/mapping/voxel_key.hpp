#pragma once
/// \file
/// Integer voxel coordinates, a spatial hash, and the open-addressing table that every voxel
/// structure of the LIO (downsampling, the fine and coarse map layers) is built on.
///
/// The table is our own rather than std::unordered_map: linear probing over one flat array
/// (no node allocations, no pointer chasing), power-of-two capacity, load ≤ 1/2, O(1)
/// `clear()` through a generation stamp (the downsampling filter clears it once per scan) and
/// backward-shift deletion (no tombstones, so eviction over a long run does not degrade it).

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace earol::mapping {

/// Integer coordinates of a cubic voxel: the voxel of edge `s` with key k covers
/// [k·s, (k+1)·s) on every axis (the grid is anchored at the world origin).
struct VoxelKey {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;

  friend bool operator==(const VoxelKey& a, const VoxelKey& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend bool operator!=(const VoxelKey& a, const VoxelKey& b) { return !(a == b); }
};

/// floor(v) as an integer, for |v| < 2^31 (callers check the range). Without SSE4.1
/// std::floor is a library call; this is two instructions and gives the same result.
inline std::int32_t floor_to_int(double v) {
  const auto i = static_cast<std::int32_t>(v);  // truncates toward zero
  return i - static_cast<std::int32_t>(v < static_cast<double>(i));
}

/// The voxel containing `p` for a grid with 1 / edge = `inv_voxel_size`. Precondition:
/// |p|·inv_voxel_size < 2^31 on every axis (VoxelHashMap and the filters check it).
inline VoxelKey voxel_key(const Eigen::Vector3d& p, double inv_voxel_size) {
  return VoxelKey{floor_to_int(p.x() * inv_voxel_size), floor_to_int(p.y() * inv_voxel_size),
                  floor_to_int(p.z() * inv_voxel_size)};
}

/// Largest |coordinate| / voxel edge a key may come from: far from int32 overflow (the hash's
/// 21-bit packing only loses quality, not correctness, beyond ±2^20 voxels).
inline constexpr double kMaxVoxelCoordinate = 1073741824.0;  // 2^30

/// True if `p` is finite and its key is representable: |p_i| < `max_abs_m` on every axis,
/// with max_abs_m = kMaxVoxelCoordinate · edge. NaN and ±inf fail the comparisons.
inline bool voxel_key_in_range(const Eigen::Vector3d& p, double max_abs_m) {
  return std::abs(p.x()) < max_abs_m && std::abs(p.y()) < max_abs_m && std::abs(p.z()) < max_abs_m;
}

/// The corner of the voxel with the smallest coordinates [m].
inline Eigen::Vector3d voxel_origin(const VoxelKey& key, double voxel_size) {
  return Eigen::Vector3d(key.x, key.y, key.z) * voxel_size;
}

/// The centre of the voxel [m].
inline Eigen::Vector3d voxel_center(const VoxelKey& key, double voxel_size) {
  return (Eigen::Vector3d(key.x, key.y, key.z) + Eigen::Vector3d::Constant(0.5)) * voxel_size;
}

/// Spatial hash: the three coordinates packed into 64 bits (21 bits each) and mixed with the
/// MurmurHash3 64-bit finaliser, so that the low bits the table indexes with depend on all
/// three axes (with an odd-multiplier XOR hash, the low bits depend only on the low bits of
/// the coordinates). test_voxel_key checks the spread of a dense block over the low bits.
struct VoxelKeyHash {
  std::uint64_t operator()(const VoxelKey& k) const noexcept {
    constexpr std::uint64_t kMask21 = (std::uint64_t{1} << 21) - 1;
    std::uint64_t h =
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.x)) & kMask21) |
        ((static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.y)) & kMask21) << 21) |
        ((static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.z)) & kMask21) << 42);
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    h ^= h >> 33;
    return h;
  }
};

/// Open-addressing hash table VoxelKey → Value (linear probing, backward-shift deletion).
/// Pointers returned by find()/try_emplace() stay valid until the next insertion or erase.
template <class Value>
class VoxelTable {
 public:
  VoxelTable() { rehash(16); }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::size_t capacity() const { return slots_.size(); }

  /// Makes room for `n` entries without rehashing.
  void reserve(std::size_t n) {
    if (2 * n > slots_.size()) rehash(2 * n);
  }

  /// Removes every entry in O(1) (the slots are kept).
  void clear() {
    size_ = 0;
    if (++generation_ == 0) {  // wrapped after 2^32 clears: reset the stamps once
      for (Slot& s : slots_) s.generation = 0;
      generation_ = 1;
    }
  }

  Value* find(const VoxelKey& key) {
    for (std::size_t i = home(key);; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.generation != generation_) return nullptr;
      if (s.key == key) return &s.value;
    }
  }
  const Value* find(const VoxelKey& key) const { return const_cast<VoxelTable*>(this)->find(key); }

  /// The entry of `key`, created with `init` if absent; `second` is true if it was created.
  std::pair<Value*, bool> try_emplace(const VoxelKey& key, const Value& init) {
    if (2 * (size_ + 1) > slots_.size()) rehash(2 * slots_.size());
    for (std::size_t i = home(key);; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.generation != generation_) {
        s.key = key;
        s.value = init;
        s.generation = generation_;
        ++size_;
        return {&s.value, true};
      }
      if (s.key == key) return {&s.value, false};
    }
  }

  /// Removes `key`; returns false if it was absent.
  bool erase(const VoxelKey& key) {
    std::size_t i = home(key);
    for (;; i = (i + 1) & mask_) {
      const Slot& s = slots_[i];
      if (s.generation != generation_) return false;
      if (s.key == key) break;
    }
    // Backward shift: pull later members of the probe run into the hole.
    for (std::size_t j = (i + 1) & mask_;; j = (j + 1) & mask_) {
      Slot& s = slots_[j];
      if (s.generation != generation_) break;
      const std::size_t k = home(s.key);
      const bool movable = (i <= j) ? (k <= i || k > j) : (k <= i && k > j);
      if (movable) {
        slots_[i] = s;
        i = j;
      }
    }
    slots_[i].generation = 0;
    --size_;
    return true;
  }

  /// Calls f(const VoxelKey&, Value&) for every entry, in table order.
  template <class F>
  void for_each(F&& f) {
    for (Slot& s : slots_)
      if (s.generation == generation_) f(s.key, s.value);
  }
  template <class F>
  void for_each(F&& f) const {
    for (const Slot& s : slots_)
      if (s.generation == generation_) f(s.key, s.value);
  }

 private:
  struct Slot {
    VoxelKey key;
    std::uint32_t generation = 0;  ///< occupied iff equal to the table's generation_
    Value value{};
  };

  std::size_t home(const VoxelKey& key) const {
    return static_cast<std::size_t>(VoxelKeyHash{}(key)) & mask_;
  }

  void rehash(std::size_t min_capacity) {
    std::size_t capacity = 16;
    while (capacity < min_capacity) capacity *= 2;
    std::vector<Slot> old;
    old.swap(slots_);
    const std::uint32_t old_generation = generation_;
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
    generation_ = 1;
    size_ = 0;
    for (const Slot& s : old)
      if (s.generation == old_generation) try_emplace(s.key, s.value);
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
  std::uint32_t generation_ = 1;
};

}  // namespace earol::mapping
