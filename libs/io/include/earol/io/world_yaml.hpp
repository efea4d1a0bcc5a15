#pragma once
/// \file
/// World files → earol::sim::World. A world is a built-in name (`maze`, `outdoor`,
/// `open_field`), a YAML file of primitives (layout in config/worlds/README.md and
/// config/worlds/*.yaml), or a PCD point cloud ray cast as a voxelised surface.
/// Errors name the file, the key and the line (through io::YamlReader).

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "earol/sim/world.hpp"

namespace earol::io {

/// A loaded world and what its file says about flying it.
struct LoadedWorld {
  sim::World world;
  /// The file's own flight path (`path: {waypoints: [...], speed_mps}`); empty if none.
  std::vector<Eigen::Vector3d> path_waypoints;
  double path_speed_mps = 1.0;  ///< [m/s]
  bool builtin = false;         ///< a built-in name (has a built-in flight path)
  std::size_t outliers_removed = 0;  ///< point-cloud worlds: points dropped as outliers
};

/// How a PCD file becomes a world (`earol record --world F.pcd` options).
struct PointCloudWorldOptions {
  double voxel_m = 0.1;  ///< voxel edge of the surface [m] (--world-voxel-m)
  /// Statistical outlier removal (PCL) before voxelising: a point goes when its mean distance
  /// to its `outlier_neighbours` nearest neighbours exceeds the mean of that figure over the
  /// cloud by more than `outlier_std_ratio` standard deviations. On by default (20, 3.0).
  bool remove_outliers = true;
  int outlier_neighbours = 20;
  double outlier_std_ratio = 3.0;
  /// A flat ground at this height [m] for a cloud without one; NaN: none (the cloud's own).
  double ground_z = std::numeric_limits<double>::quiet_NaN();
  /// Throws earol::Error naming the bad field.
  void validate() const;
};

/// Load a world YAML file. Throws io::ConfigError naming file, key and line.
LoadedWorld load_world_yaml(const std::string& path);
/// Parse world YAML text; `origin` names it in messages; relative PCD paths resolve against
/// `base_dir`.
LoadedWorld parse_world_yaml(const std::string& text, const std::string& origin,
                             const std::string& base_dir = ".");
/// A point cloud file as a world. Throws for an empty cloud (also after outlier removal) and
/// for a cloud too large for the voxel (naming --world-voxel-m). The take-off point is on the
/// ground (`ground_z`) or the lowest point within 2 m of the centroid.
LoadedWorld load_world_pcd(const std::string& path, const PointCloudWorldOptions& options = {});
inline LoadedWorld load_world_pcd(const std::string& path, double voxel_m) {
  PointCloudWorldOptions o;
  o.voxel_m = voxel_m;
  return load_world_pcd(path, o);
}
/// Built-in name, .yaml/.yml file or .pcd file (`pcd` applies to .pcd files). Throws
/// earol::Error listing the built-in names for anything else.
LoadedWorld load_world(const std::string& name_or_file, const PointCloudWorldOptions& pcd = {});

/// Statistical outlier removal (PCL's StatisticalOutlierRemoval, see PointCloudWorldOptions).
/// Returns the kept points in their order; `removed` (if given) gets the count dropped.
std::vector<Eigen::Vector3f> remove_statistical_outliers(const std::vector<Eigen::Vector3f>& points,
                                                         int neighbours, double std_ratio,
                                                         std::size_t* removed = nullptr);

}  // namespace earol::io
