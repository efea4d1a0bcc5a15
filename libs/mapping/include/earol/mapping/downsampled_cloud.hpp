#pragma once
/// \file
/// A global map for export (map.pcd) that stays small over a long run: one point per voxel of
/// a fixed grid, the first one seen, as a voxel-grid downsampling of everything the LiDAR saw;
/// optionally also no two points closer than a spacing, so that the noise of later passes over
/// the same surface does not keep filling the voxels next to it.
///
/// Layout, chosen for memory rather than queries (nothing matches against it): the grid is cut
/// into blocks of 8 × 8 × 8 voxels. A block holds a 512-bit occupancy mask and the positions of
/// its points as 16-bit offsets from the block's corner (6 bytes a point; resolution = block
/// edge / 65536, 12 µm for 0.1 m voxels), in voxel order, so the point of a voxel is found by
/// counting the mask bits before it. One hash entry per block instead of per voxel keeps
/// the table small, so it never rehashes in one large step as a per-voxel table does, and the
/// points of a block grow in their own array, a few hundred bytes at a time. A VoxelHashMap
/// keeping one point per voxel needed 4.3 times the memory on the real lidar_pair scans (85 vs
/// 19.6 bytes per point, bench_mapping `BM_ExportMap_Insert138k`); denser clouds gain more.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "earol/mapping/voxel_key.hpp"

namespace earol::mapping {

/// Parameters of a DownsampledCloud.
struct DownsampledCloudConfig {
  double voxel_size_m = 0.1;  ///< edge of the downsampling voxel [m]; one point kept per voxel
  /// A point landing in an empty voxel is still dropped if a stored point of a neighbouring
  /// voxel lies closer than this [m]; 0 = voxel occupancy only. At most voxel_size_m.
  double min_spacing_m = 0.0;

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// Voxel-grid downsampled point cloud that keeps the first point of every voxel.
class DownsampledCloud {
 public:
  /// Voxels per block edge (a block holds kBlockEdge³ voxels).
  static constexpr int kBlockEdge = 8;

  explicit DownsampledCloud(const DownsampledCloudConfig& config = DownsampledCloudConfig{});

  /// Adds world points in order; a point whose voxel already holds one is dropped, as is one
  /// within min_spacing_m of a stored point, and one that is not finite or absurdly far
  /// (beyond ±2^30 voxels). Returns the number of points stored.
  std::size_t insert(const std::vector<Eigen::Vector3d>& points_world);

  /// Every stored point, world frame [m], block by block, in voxel order within a block. Each is within
  /// position_resolution_m() / 2 per axis of the point inserted (and in the same voxel).
  std::vector<Eigen::Vector3d> points() const;

  /// The stored points of one voxel (0 or 1), appended to `out`; returns how many.
  std::size_t voxel_points(const VoxelKey& voxel, std::vector<Eigen::Vector3d>& out) const;

  std::size_t size() const { return num_points_; }
  bool empty() const { return num_points_ == 0; }
  std::size_t num_blocks() const { return blocks_.size(); }
  const DownsampledCloudConfig& config() const { return config_; }
  /// Quantisation step of the stored positions [m] (block edge / 65536).
  double position_resolution_m() const { return quantum_m_; }

  /// Bytes held (capacities, not sizes): blocks, their point arrays and the block table.
  std::size_t memory_bytes() const;

  /// Removes everything.
  void clear();

 private:
  using Offset = std::array<std::uint16_t, 3>;  ///< position in quanta from the block corner
  struct Block {
    VoxelKey key;                          ///< block coordinates (voxel key / kBlockEdge)
    std::array<std::uint64_t, 8> occupied{};  ///< bit (x + 8y + 64z) set = voxel holds a point
    std::vector<Offset> points;
  };

  Eigen::Vector3d point_of(const Block& block, const Offset& q) const;
  /// The stored point of `voxel`, if any.
  bool find_point(const VoxelKey& voxel, Eigen::Vector3d& p) const;
  /// True if a stored point of a voxel next to `voxel` lies within min_spacing_m of `p`.
  bool near_neighbor(const VoxelKey& voxel, const Eigen::Vector3d& p) const;

  DownsampledCloudConfig config_;
  double inv_voxel_size_ = 0.0;
  double max_abs_m_ = 0.0;
  double block_edge_m_ = 0.0;
  double quantum_m_ = 0.0;
  double min_spacing2_ = 0.0;
  std::vector<Block> blocks_;
  VoxelTable<std::uint32_t> index_;  ///< block key → index into blocks_
  std::size_t num_points_ = 0;
};

}  // namespace earol::mapping
