// World YAML and PCD files → sim::World.
#include "earol/io/world_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/io/pcd.hpp"
#include "earol/io/yaml_reader.hpp"
#include "earol/sim/target.hpp"

namespace earol::io {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  std::string tail = s.substr(s.size() - suffix.size());
  std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return std::tolower(c); });
  return tail == suffix;
}

// Run a core constructor that validates, re-throwing its message with the file and key.
template <typename F>
auto checked(YamlReader& r, const std::string& key, F&& make) -> decltype(make()) {
  try {
    return make();
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    r.fail(key, e.what());
  }
}

sim::Shape read_object(YamlReader& o, sim::World& world, const std::string& base_key) {
  std::string type;
  o.require("type", type);
  double reflectivity = 0.5;
  o.read("reflectivity", reflectivity);
  if (type == "box") {
    Eigen::Vector3d center, size;
    double yaw_deg = 0.0;
    o.require("center", center);
    o.require("size", size);
    o.read("yaw_deg", yaw_deg);
    return checked(o, "size", [&] { return sim::Shape::box(center, size, reflectivity, deg_to_rad(yaw_deg)); });
  }
  if (type == "wall") {
    // A vertical wall from `from` to `to` (xy), standing on the ground.
    Eigen::Vector2d from, to;
    double height_m = 2.5, thickness_m = 0.2, base_z = 0.0;
    o.require("from", from);
    o.require("to", to);
    o.read("height_m", height_m);
    o.read("thickness_m", thickness_m);
    o.read("base_z_m", base_z);
    const Eigen::Vector2d d = to - from;
    if (!(d.norm() > 0.0)) o.fail("to", "wall 'from' and 'to' coincide");
    const Eigen::Vector2d c = 0.5 * (from + to);
    return checked(o, "height_m", [&] {
      return sim::Shape::box(Eigen::Vector3d(c.x(), c.y(), base_z + 0.5 * height_m),
                             Eigen::Vector3d(d.norm() + thickness_m, thickness_m, height_m),
                             reflectivity, std::atan2(d.y(), d.x()));
    });
  }
  if (type == "cylinder") {
    Eigen::Vector3d base;
    double radius_m = 0.0, height_m = 0.0;
    o.require("base", base);
    o.require("radius_m", radius_m);
    o.require("height_m", height_m);
    return checked(o, "radius_m", [&] { return sim::Shape::cylinder(base, radius_m, height_m, reflectivity); });
  }
  if (type == "sphere") {
    Eigen::Vector3d center;
    double radius_m = 0.0;
    o.require("center", center);
    o.require("radius_m", radius_m);
    return checked(o, "radius_m", [&] { return sim::Shape::sphere(center, radius_m, reflectivity); });
  }
  if (type == "ring") {
    Eigen::Vector3d center, axis(1, 0, 0);
    double diameter_m = 1.0, band_m = 0.08, thickness_m = 0.03;
    o.require("center", center);
    o.read("axis", axis);
    o.read("diameter_m", diameter_m);
    o.read("band_m", band_m);
    o.read("thickness_m", thickness_m);
    return checked(o, "diameter_m", [&] {
      return sim::Shape::ring(center, axis, diameter_m, band_m, thickness_m, reflectivity);
    });
  }
  (void)world;
  o.fail("type", "unknown object type '" + type + "' in " + base_key +
                     " (expected box, wall, cylinder, sphere, ring or vegetation)");
}

}  // namespace

LoadedWorld parse_world_yaml(const std::string& text, const std::string& origin,
                             const std::string& base_dir) {
  YamlReader r = YamlReader::from_string(text, origin);
  LoadedWorld out;
  sim::World& w = out.world;
  sim::WorldInfo& info = w.info();
  info.name = std::filesystem::path(origin).stem().string();
  r.read("name", info.name);
  if (r.has("bounds")) {
    YamlReader b = r.child("bounds");
    Eigen::Vector3d lo, hi;
    b.require("min", lo);
    b.require("max", hi);
    if (!((hi - lo).array() > 0.0).all()) b.fail("max", "bounds.max must exceed bounds.min in x, y and z");
    info.bounds = Eigen::AlignedBox3d(lo, hi);
  }
  r.read("start", info.start_p_world);
  double start_yaw_deg = 0.0;
  r.read("start_yaw_deg", start_yaw_deg);
  info.start_yaw_rad = deg_to_rad(start_yaw_deg);
  r.read("flight_altitude_m", info.flight_altitude_m);
  r.read("crop_above_m", info.crop_above_m);
  if (!(info.crop_above_m >= 0.0)) r.fail("crop_above_m", "must be >= 0 (0 = off)");
  if (!(info.flight_altitude_m > 0.0)) r.fail("flight_altitude_m", "must be positive");

  sim::GroundConfig ground;
  if (r.has("ground")) {
    YamlReader g = r.child("ground");
    g.read("enabled", ground.enabled);
    g.read("height_m", ground.height_m);
    g.read("amplitude_m", ground.amplitude_m);
    g.read("wavelength_m", ground.wavelength_m);
    g.read("reflectivity", ground.reflectivity);
    checked(g, "amplitude_m", [&] { w.set_ground(ground); return 0; });
  } else {
    w.set_ground(ground);
  }

  std::vector<sim::Shape> shapes;
  std::vector<YamlReader> objects = r.children("objects");
  for (std::size_t i = 0; i < objects.size(); ++i) {
    YamlReader& o = objects[i];
    const std::string key = "objects[" + std::to_string(i) + "]";
    std::string type;
    o.require("type", type);
    if (type == "vegetation") {
      Eigen::Vector2d center;
      double radius_m = 0.0, reflectivity = 0.35;
      int count = 10;
      unsigned seed = static_cast<unsigned>(i + 1);
      o.require("center", center);
      o.require("radius_m", radius_m);
      o.read("count", count);
      o.read("seed", seed);
      o.read("reflectivity", reflectivity);
      checked(o, "radius_m", [&] {
        w.add_vegetation(center, radius_m, count, seed, reflectivity);
        return 0;
      });
      continue;
    }
    shapes.push_back(read_object(o, w, key));
  }
  w.add(shapes);

  if (r.has("point_cloud")) {
    YamlReader pc = r.child("point_cloud");
    std::string file;
    double voxel_m = 0.1, reflectivity = 0.4;
    pc.require("file", file);
    pc.read("voxel_m", voxel_m);
    pc.read("reflectivity", reflectivity);
    std::filesystem::path p(file);
    if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
    std::vector<Eigen::Vector3f> points;
    try {
      points = read_pcd_points(p.string());
    } catch (const Error& e) {
      pc.fail("file", e.what());
    }
    checked(pc, "file", [&] { w.add_point_cloud(points, voxel_m, reflectivity); return 0; });
  }

  std::vector<YamlReader> targets = r.children("targets");
  for (YamlReader& t : targets) {
    std::vector<double> xy;
    sim::TargetConfig tc;
    t.require("waypoints_xy", xy);
    t.read("speed_mps", tc.speed_mps);
    t.read("ring_band_m", tc.ring_band_m);
    t.read("ring_center_height_m", tc.ring_center_height_m);
    if (xy.size() < 6 || xy.size() % 2 != 0) {
      t.fail("waypoints_xy", "expected at least 3 (x, y) pairs as a flat list [x0, y0, x1, y1, ...]");
    }
    std::vector<Eigen::Vector2d> wps;
    for (std::size_t k = 0; k + 1 < xy.size(); k += 2) wps.emplace_back(xy[k], xy[k + 1]);
    tc.ground_height_m = ground.height_m;
    checked(t, "waypoints_xy", [&] {
      sim::GroundTarget(wps, tc).add_to(w);
      return 0;
    });
  }

  if (r.has("path")) {
    YamlReader p = r.child("path");
    std::vector<double> xyz;
    p.require("waypoints", xyz);
    p.read("speed_mps", out.path_speed_mps);
    if (xyz.empty() || xyz.size() % 3 != 0) {
      p.fail("waypoints", "expected (x, y, z) triples as a flat list [x0, y0, z0, x1, ...]");
    }
    if (!(out.path_speed_mps > 0.0)) p.fail("speed_mps", "must be positive");
    for (std::size_t k = 0; k + 2 < xyz.size(); k += 3) out.path_waypoints.emplace_back(xyz[k], xyz[k + 1], xyz[k + 2]);
  }
  r.finish_all();
  return out;
}

LoadedWorld load_world_yaml(const std::string& path) {
  std::ifstream probe(path);
  if (!probe) throw ConfigError(path + ": cannot open world file");
  std::stringstream text;
  text << probe.rdbuf();
  const std::string base = std::filesystem::path(path).parent_path().string();
  return parse_world_yaml(text.str(), path, base.empty() ? "." : base);
}

void PointCloudWorldOptions::validate() const {
  EAROL_CHECK(std::isfinite(voxel_m) && voxel_m > 0.0,
              "point-cloud world: voxel_m (--world-voxel-m) must be > 0, got " << voxel_m);
  EAROL_CHECK(outlier_neighbours >= 1,
              "point-cloud world: outlier_neighbours must be >= 1, got " << outlier_neighbours);
  EAROL_CHECK(std::isfinite(outlier_std_ratio) && outlier_std_ratio > 0.0,
              "point-cloud world: outlier_std_ratio must be > 0, got " << outlier_std_ratio);
  EAROL_CHECK(std::isnan(ground_z) || std::abs(ground_z) < 1e5,
              "point-cloud world: ground_z (--ground-z) must be a height below 1e5 m, got "
                  << ground_z);
}

LoadedWorld load_world_pcd(const std::string& path, const PointCloudWorldOptions& options) {
  options.validate();
  std::vector<Eigen::Vector3f> points = read_pcd_points(path);
  EAROL_CHECK(!points.empty(), path << ": point-cloud world has no points");
  LoadedWorld out;
  if (options.remove_outliers && points.size() > static_cast<std::size_t>(options.outlier_neighbours)) {
    points = remove_statistical_outliers(points, options.outlier_neighbours,
                                         options.outlier_std_ratio, &out.outliers_removed);
    EAROL_CHECK(!points.empty(), path << ": no points left after outlier removal");
  }
  sim::World& w = out.world;
  sim::GroundConfig ground;
  ground.enabled = !std::isnan(options.ground_z);  // else the cloud holds its own ground
  if (ground.enabled) ground.height_m = options.ground_z;
  w.set_ground(ground);
  try {
    w.add_point_cloud(points, options.voxel_m);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what() + " (--world-voxel-m sets the voxel" +
                (options.remove_outliers ? ")" : "; far outliers: leave outlier removal on)"));
  }
  Eigen::AlignedBox3d box;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : points) {
    box.extend(p.cast<double>());
    mean += p.cast<double>();
  }
  mean /= static_cast<double>(points.size());
  sim::WorldInfo& info = w.info();
  info.name = std::filesystem::path(path).stem().string();
  info.bounds = box;
  // Start above the lowest point near the centroid (the cloud's ground there).
  double z_low = box.max().z();
  for (const Eigen::Vector3f& p : points) {
    if ((p.head<2>().cast<double>() - mean.head<2>()).norm() < 2.0) z_low = std::min(z_low, static_cast<double>(p.z()));
  }
  if (z_low == box.max().z()) z_low = box.min().z();
  if (ground.enabled) {
    z_low = options.ground_z;
    info.bounds.extend(Eigen::Vector3d(box.min().x(), box.min().y(), options.ground_z));
  }
  info.start_p_world = Eigen::Vector3d(mean.x(), mean.y(), z_low);
  return out;
}

LoadedWorld load_world(const std::string& name_or_file, const PointCloudWorldOptions& pcd) {
  if (ends_with(name_or_file, ".yaml") || ends_with(name_or_file, ".yml")) return load_world_yaml(name_or_file);
  if (ends_with(name_or_file, ".pcd")) return load_world_pcd(name_or_file, pcd);
  LoadedWorld out;
  out.world = sim::World::builtin(name_or_file);  // lists the known names otherwise
  out.builtin = true;
  return out;
}

}  // namespace earol::io
