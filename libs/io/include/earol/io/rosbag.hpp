#pragma once
/// \file
/// ROS 1 bags without ROS: writing simulated recordings and reading real ones (MID360 CustomMsg
/// of livox_ros_driver / livox_ros_driver2, sensor_msgs/PointCloud2 of Livox, Ouster and
/// Velodyne drivers, sensor_msgs/Imu, geometry_msgs/PoseStamped). Debian's librosbag does the
/// storage inside io's sources; no ROS, rosbag or boost type appears in this header. Reading
/// (read_bag() and the BagReader of every format) is declared in bag_reader.hpp.

#include <Eigen/Geometry>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "earol/core/sensor_data.hpp"
#include "earol/io/bag_reader.hpp"
#include "earol/io/tum.hpp"

namespace earol::io {

/// Whether this build of earol can read and write ROS 1 bags (Debian's librosbag was found).
bool bag_support_available();

/// Writes a ROS 1 bag (format 2.0, uncompressed chunks) that `rosbag info`, python3-rosbag
/// and FAST-LIO read. Message time = header stamp; the same calls give the same bytes.
class BagWriter {
 public:
  /// Create (overwrite) `path`. Throws earol::Error when it cannot be created.
  explicit BagWriter(const std::string& path);
  ~BagWriter();
  BagWriter(BagWriter&&) noexcept;
  BagWriter& operator=(BagWriter&&) noexcept;
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// sensor_msgs/Imu; `acc_in_g` writes acceleration in g as the MID360 driver does.
  void write_imu(const std::string& topic, const ImuSample& s, bool acc_in_g,
                 const std::string& frame_id = "livox_frame");
  /// livox_ros_driver2/CustomMsg: header stamp = timebase = scan start, per-point
  /// offset_time [ns], x, y, z, reflectivity (intensity clamped to 0–255), tag, line.
  void write_livox(const std::string& topic, const LidarScan& scan,
                   const std::string& frame_id = "livox_frame");
  /// geometry_msgs/PoseStamped of T_world_body.
  void write_pose(const std::string& topic, double stamp_s, const Eigen::Isometry3d& T_world_body,
                  const std::string& frame_id = "world");
  /// Write the index and close; also done by the destructor. Further writes throw.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace earol::io
