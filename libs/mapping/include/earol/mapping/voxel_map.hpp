#pragma once
/// \file
/// The LIO's matching map (issue 4 part 4): a voxel hash map holding a capped number of
/// points per voxel, with incremental insertion, exact k-nearest-neighbour queries within a
/// radius, and eviction of far voxels.
///
/// Layout, chosen for the LIO's hot loop (one k-NN per scan point, several per scan):
/// voxels live in one dense array; the points of voxel i occupy block i of one flat float
/// pool, laid out x[cap], y[cap], z[cap] (structure of arrays: the distance pass of a query
/// vectorises), stored as offsets from the voxel's corner (float halves the memory traffic;
/// offsets keep sub-micrometre precision however far from the origin the map is); a
/// VoxelTable maps keys to dense indices. Removing a voxel moves the last one into its place,
/// so the arrays stay dense. knn() is const and touches no shared state: concurrent queries
/// from several threads are safe while no thread inserts or removes.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "earol/mapping/voxel_key.hpp"

namespace earol::mapping {

/// Parameters of a VoxelHashMap.
struct VoxelMapConfig {
  double voxel_size_m = 0.5;  ///< voxel edge [m]; a k-NN radius ≤ half of it visits ≤ 8 voxels
  int max_points_per_voxel = 20;      ///< points kept per voxel; later ones are dropped
  double min_point_spacing_m = 0.05;  ///< a new point closer than this to one already in its
                                      ///< voxel is dropped [m] (0 keeps duplicates)
  /// Keep, with every point, the direction it was seen from (unit vector towards the sensor),
  /// so that the two faces of a thin wall stay apart: a point seen from one side neither
  /// blocks the insertion of, nor answers a query from, a point seen from the other side
  /// (view directions more than 90° apart). Without it a map spaced coarser than a wall's
  /// thickness holds only the face seen first, and the other face registers onto it.
  bool view_directions = false;

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// Largest k a k-NN query supports (the buffer is fixed-size: no allocation per query).
inline constexpr int kMaxNeighbors = 32;

/// Result of VoxelHashMap::knn: the `size` nearest points, nearest first. Reused across
/// queries; holds no heap memory.
struct NeighborBuffer {
  std::array<Eigen::Vector3d, kMaxNeighbors> points;  ///< world frame [m]
  std::array<double, kMaxNeighbors> sq_dists_m2{};    ///< squared distances to the query [m²]
  /// With VoxelMapConfig::view_directions: the direction each point was seen from (unit, or
  /// zero when unknown); untouched otherwise.
  std::array<Eigen::Vector3f, kMaxNeighbors> views;
  int size = 0;                                       ///< number of valid entries

  bool empty() const { return size == 0; }
};

/// Voxel hash map of points for k-NN and plane fits (single layer).
class VoxelHashMap {
 public:
  explicit VoxelHashMap(const VoxelMapConfig& config = VoxelMapConfig{});

  /// Adds world points incrementally. A point is dropped if its voxel already holds
  /// max_points_per_voxel points, if it lies within min_point_spacing_m of a point of its
  /// voxel, or if it is not finite (or absurdly far, beyond ±2^30 voxels). Returns the number
  /// of points stored.
  std::size_t insert(const std::vector<Eigen::Vector3d>& points_world);
  /// The same with the view direction of every point (unit vector from the point towards the
  /// sensor, world frame; same size as `points_world`). With `view_directions` on, the spacing
  /// test only counts points of its voxel seen from a compatible direction (within 90°), and
  /// the view is stored; without it the views are ignored. `insert(points)` with
  /// `view_directions` on stores the neutral view (compatible with every query).
  std::size_t insert(const std::vector<Eigen::Vector3d>& points_world,
                     const std::vector<Eigen::Vector3d>& views_world);

  /// The min(k, n) nearest stored points within `max_dist_m` of `query`, nearest first, in
  /// `out`; returns their number. Exact: every voxel the ball of radius max_dist_m touches is
  /// visited (pruned by its box distance), so the result equals a brute-force search over
  /// all stored points within max_dist_m. Requires 1 ≤ k ≤ kMaxNeighbors, max_dist_m > 0; a
  /// non-finite query returns 0. Cost: ≤ 8 voxels when max_dist_m ≤ voxel_size_m / 2.
  std::size_t knn(const Eigen::Vector3d& query, int k, double max_dist_m,
                  NeighborBuffer& out) const;
  /// k-NN among the points seen from a direction within 90° of `view` (unit vector from the
  /// query towards the sensor); the plain knn() when `view_directions` is off.
  std::size_t knn(const Eigen::Vector3d& query, const Eigen::Vector3d& view, int k,
                  double max_dist_m, NeighborBuffer& out) const;

  /// Removes every voxel whose centre is farther than `radius_m` from `center` (the LIO's
  /// local map: keeps memory bounded over a long run). Returns the number of voxels removed.
  std::size_t remove_far_from(const Eigen::Vector3d& center, double radius_m);

  /// Removes everything (keeps the allocated memory for reuse).
  void clear();

  std::size_t num_voxels() const { return voxels_.size(); }
  std::size_t num_points() const { return num_points_; }
  bool empty() const { return num_points_ == 0; }
  const VoxelMapConfig& config() const { return config_; }

  /// Bytes held by the map's arrays (capacity, not just size).
  std::size_t memory_bytes() const;

  /// Every stored point, world frame [m], voxel by voxel.
  std::vector<Eigen::Vector3d> points() const;

  /// Keys of all voxels (dense order).
  std::vector<VoxelKey> voxel_keys() const;

  /// Stored points of one voxel, world frame, appended to `out`; returns how many.
  std::size_t voxel_points(const VoxelKey& key, std::vector<Eigen::Vector3d>& out) const;

 private:
  struct Voxel {
    VoxelKey key;
    std::int32_t count = 0;
  };

  void remove_voxel_at(std::size_t index);
  std::size_t insert_impl(const std::vector<Eigen::Vector3d>& points_world,
                          const std::vector<Eigen::Vector3d>* views_world);
  std::size_t knn_impl(const Eigen::Vector3d& query, const Eigen::Vector3d* view, int k,
                       double max_dist_m, NeighborBuffer& out) const;

  VoxelMapConfig config_;
  double inv_voxel_size_ = 0.0;
  double max_abs_m_ = 0.0;    ///< coordinates beyond this have no key [m]
  std::size_t capacity_ = 0;  ///< max_points_per_voxel
  float min_spacing2_ = 0.0f;
  std::vector<Voxel> voxels_;
  std::vector<float> pool_;  ///< offsets from the voxel corner: 3·capacity_ floats per voxel
  /// View directions (with view_directions): 3·capacity_ per voxel, x[cap], y[cap], z[cap],
  /// each component ×127 (0, 0, 0 = neutral: compatible with every view).
  std::vector<std::int8_t> views_;
  VoxelTable<std::uint32_t> index_;  ///< key → index into voxels_
  std::size_t num_points_ = 0;
};

}  // namespace earol::mapping
