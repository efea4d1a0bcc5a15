#pragma once
/// \file
/// World files → earol::sim::World. A world is a built-in name (`maze`, `outdoor`,
/// `open_field`), a YAML file of primitives (layout in config/worlds/README.md and
/// config/worlds/*.yaml), or a PCD point cloud ray cast as a voxelised surface.
/// Errors name the file, the key and the line (through io::YamlReader).

#include <Eigen/Core>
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
};

/// Load a world YAML file. Throws io::ConfigError naming file, key and line.
LoadedWorld load_world_yaml(const std::string& path);
/// Parse world YAML text; `origin` names it in messages; relative PCD paths resolve against
/// `base_dir`.
LoadedWorld parse_world_yaml(const std::string& text, const std::string& origin,
                             const std::string& base_dir = ".");
/// A point cloud file as a world (voxel edge voxel_m). Throws for an empty cloud.
LoadedWorld load_world_pcd(const std::string& path, double voxel_m = 0.1);
/// Built-in name, .yaml/.yml file or .pcd file. Throws earol::Error listing the built-in
/// names for anything else.
LoadedWorld load_world(const std::string& name_or_file);

}  // namespace earol::io
