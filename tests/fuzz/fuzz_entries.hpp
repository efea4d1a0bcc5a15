#pragma once
// What each fuzz target does with one input, shared by the libFuzzer targets (tests/fuzz/
// fuzz_*.cpp) and the unit test that replays the seed corpus and every input a fuzzer once
// crashed on (tests/io/test_fuzz_inputs.cpp). The contract under test: any bytes give either
// a result or an earol::Error; nothing else may escape, and nothing may crash.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "earol/core/error.hpp"
#include "earol/io/bag_reader.hpp"
#include "earol/io/lio_yaml.hpp"
#include "earol/io/pcd.hpp"
#include "earol/io/tum.hpp"
#include "earol/io/vehicle_config.hpp"
#include "earol/io/world_yaml.hpp"

namespace earol::fuzz {

/// The readers that take a path get the bytes through a per-process scratch file.
inline std::string scratch_file(const std::uint8_t* data, std::size_t size, const char* ext) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string path = (dir / ("earol_fuzz_" + std::to_string(::getpid()) + ext)).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// An empty folder, so that relative paths in a world file resolve to nothing.
inline std::string scratch_dir() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("earol_fuzz_dir_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// A recording (ROS 1 bag, MCAP or rosbag2 .db3, told by content): topics, message count and
/// the IMU and LiDAR decoders of read_bag.
inline void bag(const std::uint8_t* data, std::size_t size) {
  const std::string path = scratch_file(data, size, ".bag");
  try {
    const auto reader = io::open_bag(path);
    reader->topics();
    reader->message_count({"/livox/imu", "/livox/lidar"});
  } catch (const Error&) {
  }
  try {
    io::BagSourceConfig config;
    config.require_point_time = false;
    std::size_t points = 0;
    io::read_bag(
        path, config, [](const ImuSample&) {},
        [&points](const LidarScan& scan) { points += scan.points.size(); });
  } catch (const Error&) {
  }
}

inline void pcd(const std::uint8_t* data, std::size_t size) {
  const std::string path = scratch_file(data, size, ".pcd");
  try {
    io::read_pcd_points(path);
  } catch (const Error&) {
  }
}

inline void world_yaml(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    io::parse_world_yaml(text, "fuzz.yaml", scratch_dir());
  } catch (const Error&) {
  }
}

/// The platform file and the LiDAR-inertial odometry file (the two config readers).
inline void config_yaml(const std::uint8_t* data, std::size_t size) {
  const std::string path = scratch_file(data, size, ".yaml");
  try {
    io::load_vehicle_config(path);
  } catch (const Error&) {
  }
  try {
    io::load_lio_config(path, io::LioRunConfig{});
  } catch (const Error&) {
  }
}

inline void tum(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    io::parse_tum(text, "fuzz.tum");
  } catch (const Error&) {
  }
}

}  // namespace earol::fuzz
