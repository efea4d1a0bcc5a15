#pragma once
/// \file
/// Worlds and flight paths a user brings to `earol record` (and the options for them): the
/// built-in names, world YAML and PCD files with their voxel, outlier removal and ground, and
/// TUM paths flown where they are (or anchored at the world's start), checked for feasibility.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <limits>
#include <string>

#include "earol/core/platform.hpp"
#include "earol/io/world_yaml.hpp"
#include "earol/sim/flight_path.hpp"

namespace earol::app {

struct WorldOptions {
  std::string world = "maze";
  double voxel_m = 0.1;
  std::string outliers = "on";  ///< on | off
  double ground_z = std::numeric_limits<double>::quiet_NaN();
};

/// Adds --world-voxel-m, --world-outliers and --ground-z (the --world option stays the
/// command's own, with its own help text).
void add_world_file_options(CLI::App* cmd, WorldOptions& o);

/// The world of `o`: a built-in name, FILE.yaml or FILE.pcd (with the PCD options).
io::LoadedWorld load_user_world(const WorldOptions& o);

/// A TUM file as a flight path through `world`. anchor "none": flown where it is, taking off
/// from the surface below its first pose (the world's ground, else the first surface a ray
/// straight down meets); refused when that pose lies outside the world's bounds by more than
/// 5 m or nothing is below it. anchor "start": moved so its first pose is above the world's
/// start and lifted clear of the ground. Either way refused (naming the time and the value)
/// when it needs body rates or thrust beyond `vehicle`'s platform.
sim::FlightPath load_tum_flight_path(const std::string& file, const std::string& anchor,
                                     const io::LoadedWorld& world, const VehicleConfig& vehicle);

/// The flight through `loaded` (named `world_name` on the command line): `path` empty flies
/// the world's own path (a built-in world's, seeded; a world file's `path: {waypoints}`),
/// else a built-in path name or a TUM file (load_tum_flight_path). Throws earol::Error naming
/// what is missing when the world has no path of its own.
sim::FlightPath flight_path_for(const io::LoadedWorld& loaded, const std::string& world_name,
                                const std::string& path, const std::string& anchor,
                                std::uint64_t seed, const VehicleConfig& vehicle);

}  // namespace earol::app
