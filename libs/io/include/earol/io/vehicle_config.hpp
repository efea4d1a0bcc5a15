#pragma once
/// \file
/// YAML ⇄ core's VehicleConfig (platform, IMU, LiDAR). The file layout is `config/platform.yaml`.

#include <string>

#include "earol/core/platform.hpp"
#include "earol/io/yaml_reader.hpp"

namespace earol::io {

/// Read the `platform`, `imu`, `lidar` and `control_rate_hz` keys of `reader` onto `config`
/// (keys absent keep their defaults). Does not call finish(): the caller owns the mapping.
void read_vehicle_config(YamlReader& reader, VehicleConfig& config);

/// Load a platform file: unknown keys, wrong types and out-of-range values throw ConfigError
/// naming the file and key.
VehicleConfig load_vehicle_config(const std::string& path);

}  // namespace earol::io
