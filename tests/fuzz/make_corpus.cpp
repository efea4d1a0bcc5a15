// Writes the binary seed inputs of the fuzz targets with earol's own writers:
//   make_corpus <corpus dir>  ->  bag/*.bag, pcd/*.pcd, tum/*.tum
// (tests/fuzz/make_corpus.sh adds the YAML seeds from config/ and commits nothing itself).
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/core/sensor_data.hpp"
#include "earol/io/pcd.hpp"
#include "earol/io/rosbag.hpp"
#include "earol/io/tum.hpp"

namespace {

namespace fs = std::filesystem;

earol::LidarScan small_scan(double stamp_s) {
  earol::LidarScan scan;
  scan.stamp_s = stamp_s;
  scan.duration_s = 0.1;
  for (int i = 0; i < 8; ++i) {
    earol::LidarPoint p;
    p.x = 2.0f + 0.1f * static_cast<float>(i);
    p.y = -0.5f + 0.125f * static_cast<float>(i);
    p.z = 0.3f;
    p.intensity = 40.0f + static_cast<float>(i);
    p.time_offset_s = 0.0125f * static_cast<float>(i);
    p.line = static_cast<std::uint8_t>(i % 4);
    scan.points.push_back(p);
  }
  return scan;
}

// A short indexed bag: 20 IMU samples at 200 Hz, two 8-point Livox scans and two poses.
void write_bag(const std::string& path) {
  earol::io::BagWriter bag(path);
  for (int i = 0; i < 20; ++i) {
    earol::ImuSample s;
    s.stamp_s = 100.0 + 0.005 * i;
    s.gyro_imu = Eigen::Vector3d(0.01, -0.02, 0.03 * std::sin(i));
    s.acc_imu = Eigen::Vector3d(0.1, 0.0, 9.81);
    bag.write_imu("/livox/imu", s, true);
    if (i % 10 == 0) {
      bag.write_livox("/livox/lidar", small_scan(s.stamp_s));
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(0.1 * i, 0.0, 1.0);
      bag.write_pose("/ground_truth", s.stamp_s, T);
    }
  }
  bag.close();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_corpus <corpus dir>\n");
    return 2;
  }
  const fs::path out = argv[1];
  try {
    for (const char* d : {"bag", "pcd", "tum"}) fs::create_directories(out / d);
    const std::string bag = (out / "bag" / "imu_livox_pose.bag").string();
    write_bag(bag);
    // The same recording cut before its index (the reader's sequential fallback).
    std::ifstream in(bag, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    std::ofstream cut((out / "bag" / "cut_before_index.bag").string(), std::ios::binary);
    cut.write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 2 / 3));

    const std::vector<Eigen::Vector3f> points = {
        {0.0f, 0.0f, 0.0f}, {1.0f, 0.5f, 0.25f}, {-2.0f, 3.0f, 1.5f}, {0.5f, -0.5f, 2.0f}};
    earol::io::write_pcd((out / "pcd" / "ascii.pcd").string(), points, false);
    earol::io::write_pcd((out / "pcd" / "binary.pcd").string(), points, true);

    std::vector<earol::io::TumPose> poses;
    for (int i = 0; i < 5; ++i) {
      earol::io::TumPose p;
      p.stamp_s = 1000.0 + 0.1 * i;
      p.T.linear() = Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      p.T.translation() = Eigen::Vector3d(0.2 * i, -0.1 * i, 1.0);
      poses.push_back(p);
    }
    earol::io::write_tum((out / "tum" / "poses.tum").string(), poses);
  } catch (const earol::Error& e) {
    std::fprintf(stderr, "make_corpus: %s\n", e.what());
    return 1;
  }
  return 0;
}
