#include "world_loading.hpp"

#include <cmath>
#include <cstdio>

#include "earol/core/error.hpp"
#include "earol/io/tum.hpp"

namespace earol::app {

void add_world_file_options(CLI::App* cmd, WorldOptions& o) {
  cmd->add_option("--world-voxel-m", o.voxel_m, "voxel edge of a FILE.pcd world's surface [m]")
      ->capture_default_str();
  cmd->add_option("--world-outliers", o.outliers,
                  "FILE.pcd worlds: on removes statistical outliers (PCL, 20 neighbours, 3 sigma) "
                  "before voxelising; off keeps every point")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--ground-z", o.ground_z,
                  "FILE.pcd worlds: add a flat ground at this height [m] (default: none, the "
                  "cloud's own)");
}

io::LoadedWorld load_user_world(const WorldOptions& o) {
  io::PointCloudWorldOptions pcd;
  pcd.voxel_m = o.voxel_m;
  pcd.remove_outliers = o.outliers != "off";
  pcd.ground_z = o.ground_z;
  return io::load_world(o.world, pcd);
}

namespace {

std::string format_point(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
  return buf;
}

}  // namespace

sim::FlightPath load_tum_flight_path(const std::string& file, const std::string& anchor,
                                     const io::LoadedWorld& loaded, const VehicleConfig& vehicle) {
  EAROL_CHECK(anchor == "none" || anchor == "start",
              "--path-anchor must be none or start, got '" << anchor << "'");
  const sim::World& world = loaded.world;
  const std::vector<io::TumPose> tum = io::read_tum(file);
  EAROL_CHECK(tum.size() >= 2, file << ": a flight path needs at least 2 poses, got " << tum.size());
  std::vector<sim::StampedPose> poses;
  poses.reserve(tum.size());
  for (const io::TumPose& p : tum) poses.push_back(sim::StampedPose{p.stamp_s, p.T});

  sim::FlightPathConfig cfg;
  const Eigen::Vector3d start = world.info().start_p_world;
  Eigen::Vector3d start_world = start;
  if (anchor == "start") {
    cfg.ground_height_m =
        world.ground().enabled ? world.ground().height_at(start.x(), start.y()) : start.z();
    start_world.z() = cfg.ground_height_m;
  } else {
    cfg.keep_poses_in_place = true;
    const Eigen::Vector3d p0 = tum.front().T.translation();
    const Eigen::AlignedBox3d& box = world.info().bounds;
    const double outside = box.exteriorDistance(p0);
    if (outside > 5.0) {
      throw Error(file + ": the path starts at " + format_point(p0) + ", " +
                  std::to_string(static_cast<int>(std::round(outside))) +
                  " m outside the world '" + world.info().name + "' (bounds " +
                  format_point(box.min()) + " to " + format_point(box.max()) +
                  "): fly it in the world's frame, or pass --path-anchor start to move its start "
                  "to the world's start " + format_point(start));
    }
    double ground = std::numeric_limits<double>::quiet_NaN();
    if (world.ground().enabled) {
      ground = world.ground().height_at(p0.x(), p0.y());
    } else {
      sim::RayHit hit;
      if (world.raycast(p0, -Eigen::Vector3d::UnitZ(), 200.0, 0.0, &hit)) ground = p0.z() - hit.range_m;
    }
    if (std::isnan(ground)) {
      throw Error(file + ": nothing below the path's first pose " + format_point(p0) +
                  " to take off from: give the world a ground (--ground-z) or pass "
                  "--path-anchor start");
    }
    EAROL_CHECK(p0.z() > ground + cfg.gear_height_m,
                file << ": the path's first pose " << format_point(p0)
                     << " is not above the ground there (z = " << ground << " m)");
    cfg.ground_height_m = ground;
  }
  sim::FlightPath path;
  try {
    path = sim::FlightPath::from_poses(poses, start_world, cfg);
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
  sim::FlightLimits limits;
  limits.max_body_rate_rads = vehicle.platform.max_body_rate_rads;
  limits.max_specific_force_mps2 = vehicle.platform.max_thrust_n / vehicle.platform.mass_kg;
  try {
    sim::check_flight_feasible(path, limits);
  } catch (const Error& e) {
    char first[96];
    std::snprintf(first, sizeof first, " (the file's first pose, stamp %.3f s, is flown at t = %.1f s)",
                  tum.front().stamp_s, cfg.takeoff_s);
    throw Error(file + ": " + e.what() + first);
  }
  return path;
}

sim::FlightPath flight_path_for(const io::LoadedWorld& loaded, const std::string& world_name,
                                const std::string& path, const std::string& anchor,
                                std::uint64_t seed, const VehicleConfig& vehicle) {
  const sim::World& world = loaded.world;
  sim::FlightPathConfig cfg;
  const Eigen::Vector3d start = world.info().start_p_world;
  cfg.ground_height_m =
      world.ground().enabled ? world.ground().height_at(start.x(), start.y()) : start.z();
  if (path.empty()) {
    if (loaded.builtin) return sim::FlightPath::builtin(world.info().name, seed, cfg);
    if (!loaded.path_waypoints.empty()) {
      cfg.cruise_speed_mps = loaded.path_speed_mps;
      return sim::FlightPath::from_waypoints(loaded.path_waypoints, cfg);
    }
    throw Error("world '" + world_name + "' has no built-in flight path: pass --path "
                "NAME|FILE.tum or add `path: {waypoints: [...]}` to the world file");
  }
  const auto ends_with = [&path](const char* suffix) {
    const std::string s(suffix);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  if (ends_with(".tum") || ends_with(".txt")) return load_tum_flight_path(path, anchor, loaded, vehicle);
  return sim::FlightPath::builtin(path, seed, cfg);
}

}  // namespace earol::app
