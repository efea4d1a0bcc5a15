#include "earol/io/vehicle_config.hpp"

namespace earol::io {

namespace {

void read_platform(YamlReader r, PlatformParams& p) {
  r.read("mass_kg", p.mass_kg);
  r.read("max_thrust_n", p.max_thrust_n);
  r.read("inertia_kgm2", p.inertia_kgm2);
  r.read("wheelbase_m", p.wheelbase_m);
  r.read("motor_time_constant_s", p.motor_time_constant_s);
  r.read("torque_coefficient_m", p.torque_coefficient_m);
  r.read("linear_drag_nspm", p.linear_drag_nspm);
  r.read("max_body_rate_rads", p.max_body_rate_rads);
  r.read("body_rate_time_constant_s", p.body_rate_time_constant_s);
  r.read("collision_radius_m", p.collision_radius_m);
}

void read_imu(YamlReader r, ImuParams& p) {
  r.read("rate_hz", p.rate_hz);
  r.read("gyro_noise_density", p.gyro_noise_density);
  r.read("acc_noise_density", p.acc_noise_density);
  r.read("gyro_bias_random_walk", p.gyro_bias_random_walk);
  r.read("acc_bias_random_walk", p.acc_bias_random_walk);
  r.read("acc_in_g", p.acc_in_g);
}

void read_lidar(YamlReader r, LidarParams& p) {
  r.read("points_per_second", p.points_per_second);
  r.read("frame_rate_hz", p.frame_rate_hz);
  r.read("min_elevation_deg", p.min_elevation_deg);
  r.read("max_elevation_deg", p.max_elevation_deg);
  r.read("min_range_m", p.min_range_m);
  r.read("max_range_m", p.max_range_m);
  r.read("range_noise_std_m", p.range_noise_std_m);
  r.read("blind_radius_m", p.blind_radius_m);
  if (r.has("mount")) {
    std::string mount;
    r.read("mount", mount);
    if (mount != "tilted" && mount != "upright") {
      r.fail("mount", "expected tilted or upright, got '" + mount + "'");
    }
    p.mount = lidar_mount_from_string(mount);
  }
  r.read("t_body_lidar", p.t_body_lidar);
  r.read("t_lidar_imu", p.t_lidar_imu);
}

}  // namespace

void read_vehicle_config(YamlReader& reader, VehicleConfig& config) {
  if (reader.has("platform")) read_platform(reader.child("platform"), config.platform);
  if (reader.has("imu")) read_imu(reader.child("imu"), config.imu);
  if (reader.has("lidar")) read_lidar(reader.child("lidar"), config.lidar);
  reader.read("control_rate_hz", config.control_rate_hz);
}

VehicleConfig load_vehicle_config(const std::string& path) {
  YamlReader reader = YamlReader::from_file(path);
  VehicleConfig config;
  read_vehicle_config(reader, config);
  reader.finish_all();
  reader.validate([&] { config.validate(); });
  return config;
}

}  // namespace earol::io
