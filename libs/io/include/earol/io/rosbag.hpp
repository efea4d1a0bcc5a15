#pragma once
/// \file
/// ROS 1 bags without ROS: writing simulated recordings and reading real ones (MID360 CustomMsg
/// of livox_ros_driver / livox_ros_driver2, sensor_msgs/PointCloud2 of Livox, Ouster and
/// Velodyne drivers, sensor_msgs/Imu, geometry_msgs/PoseStamped). Debian's librosbag does the
/// storage inside io's sources; no ROS, rosbag or boost type appears in this header.

#include <Eigen/Geometry>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "earol/core/sensor_data.hpp"
#include "earol/io/tum.hpp"

namespace earol::io {

/// Whether this build of earol can read and write bags (Debian's librosbag was found).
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

/// Where and how to read sensor data from a recorded bag (FAST-LIO's common/lid_topic,
/// common/imu_topic, common/time_offset_lidar_to_imu mean the same).
struct BagSourceConfig {
  std::string lidar_topic = "/livox/lidar";  ///< CustomMsg or PointCloud2 topic
  std::string imu_topic = "/livox/imu";      ///< sensor_msgs/Imu topic
  enum class AccUnit { kAuto, kG, kMetersPerSecond2 };
  /// Unit of linear_acceleration; kAuto: g when the first samples' mean norm is below 4.9
  /// (half of 1 g in m/s²), m/s² otherwise.
  AccUnit acc_unit = AccUnit::kAuto;
  double lidar_time_offset_s = 0.0;  ///< added to LiDAR stamps to put them on the IMU clock [s]
  /// A PointCloud2 without a per-point time field is an error unless false (then all offsets 0).
  bool require_point_time = true;
  void validate() const;
};

/// What read_bag() went through.
struct BagReadReport {
  std::size_t imu_messages = 0;      ///< delivered IMU samples
  std::size_t lidar_messages = 0;    ///< delivered scans
  std::size_t skipped_messages = 0;  ///< messages on the topics that could not be decoded
  bool truncated = false;            ///< the file ended early or was not indexed
  std::string stop_reason;  ///< where and why reading stopped early (empty: read to the end)
  std::vector<std::string> available_topics;  ///< every topic of the bag, "name (type)"
  bool acc_in_g = false;                      ///< the acceleration unit used
  std::string lidar_type;                     ///< ROS type of the LiDAR topic
  double first_stamp_s = 0.0;                 ///< bag time of the first delivered message [s]
  double last_stamp_s = 0.0;                  ///< bag time of the last delivered message [s]
};

/// Stream IMU samples and LiDAR scans of a bag to the callbacks in bag time order. Scans come
/// with `stamp_s` = time of their earliest point (+ lidar_time_offset_s) and offsets ≥ 0.
/// Throws earol::Error for a missing or unreadable file, a bag without the configured topics
/// (the message lists those it has), a topic of an unsupported type, or a cloud without
/// per-point time when it is required. A truncated or unindexed bag is read as far as it goes.
BagReadReport read_bag(const std::string& path, const BagSourceConfig& config,
                       const std::function<void(const ImuSample&)>& on_imu,
                       const std::function<void(const LidarScan&)>& on_scan);

/// geometry_msgs/PoseStamped messages of `topic` as poses (time = header stamp), sorted.
std::vector<TumPose> read_bag_poses(const std::string& path, const std::string& topic);

/// (topic, type) of every connection of the bag, sorted by topic.
std::vector<std::pair<std::string, std::string>> bag_topics(const std::string& path);

}  // namespace earol::io
