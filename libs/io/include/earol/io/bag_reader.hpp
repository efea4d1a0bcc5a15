#pragma once
/// \file
/// Recorded sensor data in, whatever recorded it: ROS 1 bags, rosbag2 folders (metadata.yaml and
/// their storage files), SQLite `.db3` and MCAP `.mcap` files (chunks uncompressed, zstd or lz4).
/// The format is told by content (magic bytes, a folder's metadata.yaml), not by the file name.
/// One `BagReader` interface streams raw messages of every format; read_bag() turns those of
/// sensor_msgs/Imu, sensor_msgs/PointCloud2 and livox_ros_driver(2)/CustomMsg into earol samples,
/// in ROS 1 or CDR encoding alike. No ROS, SQLite or compression type appears here.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "earol/core/sensor_data.hpp"
#include "earol/io/tum.hpp"

namespace earol::io {

enum class BagFormat {
  kRos1,        ///< ROS 1 bag, format 2.0
  kRos2Sqlite,  ///< rosbag2 SQLite storage (.db3)
  kMcap,        ///< MCAP (rosbag2's default storage since Iron)
};
const char* to_string(BagFormat format);

/// The format of `path` from its first bytes; a folder is read as a rosbag2 bag (its
/// metadata.yaml, or else its only .db3/.mcap file) and reports its storage format. Throws
/// earol::Error naming the path when it is missing or none of these.
BagFormat detect_bag_format(const std::string& path);

/// A topic (ROS 1 connection, MCAP channel, rosbag2 topic) as the recording declares it.
struct BagTopic {
  std::string topic;     ///< e.g. "/livox/imu"
  std::string type;      ///< as the recording names it: "sensor_msgs/Imu", "sensor_msgs/msg/Imu"
  std::string encoding;  ///< "ros1" or "cdr"; other encodings are listed but not decoded
  std::string md5sum;    ///< ROS 1 only
};

/// One raw message; `data` is valid only during the callback.
struct BagMessage {
  const BagTopic* topic = nullptr;
  std::int64_t time_ns = 0;  ///< bag time (ROS 1 message time, MCAP log_time, rosbag2 timestamp)
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/// How a read() ended.
struct BagReadOutcome {
  bool truncated = false;   ///< the file ended early, was damaged or not indexed
  std::string stop_reason;  ///< where and why reading stopped early (empty: read to the end)
};

/// Raw messages of one recording. Open with open_bag().
class BagReader {
 public:
  virtual ~BagReader() = default;
  virtual BagFormat format() const = 0;
  /// Every topic of the recording (a ROS 1 bag without index: found by a pass over the file).
  virtual const std::vector<BagTopic>& topics() = 0;
  /// Messages on `topics` to `on_message` in bag time order (equal times: recording order):
  /// fully for an indexed ROS 1 bag and a .db3, within each chunk for a sequentially read ROS 1
  /// bag and for MCAP (recorders write chunks in time order). A truncated or damaged file is
  /// read as far as it goes and the outcome says where it stopped; what was delivered stays
  /// delivered. Exceptions of `on_message` propagate.
  virtual BagReadOutcome read(const std::set<std::string>& topics,
                              const std::function<void(const BagMessage&)>& on_message) = 0;
  /// How many messages read() would deliver on `topics`, when the file says so without being
  /// read (ROS 1 index, MCAP summary statistics, SQLite count); nullopt otherwise.
  virtual std::optional<std::size_t> message_count(const std::set<std::string>& topics) {
    (void)topics;
    return std::nullopt;
  }
};

/// Open a recording of any supported format (see detect_bag_format). Throws earol::Error for a
/// missing or unreadable path, an unknown format, or a ROS 1 bag in a build without librosbag.
std::unique_ptr<BagReader> open_bag(const std::string& path);

/// Where and how to read sensor data from a recorded bag (FAST-LIO's common/lid_topic,
/// common/imu_topic, common/time_offset_lidar_to_imu mean the same).
struct BagSourceConfig {
  std::string lidar_topic = "/livox/lidar";  ///< CustomMsg or PointCloud2 topic
  std::string imu_topic = "/livox/imu";      ///< sensor_msgs/Imu topic
  enum class AccUnit { kAuto, kG, kMetersPerSecond2 };
  /// Unit of linear_acceleration; kAuto: g when the first samples' mean norm is below 4.9
  /// (half of 1 g in m/s²), m/s² otherwise.
  AccUnit acc_unit = AccUnit::kAuto;
  /// IMU clock − LiDAR clock [s], added to LiDAR stamps to put them on the IMU clock: FAST-LIO's
  /// common/time_offset_lidar_to_imu (which subtracts it from the IMU stamps instead), and
  /// lio::Config::lidar_time_offset_s means the same.
  double lidar_time_offset_s = 0.0;
  /// Drop livox CustomMsg points whose tag bits 4–5 (return number / noise flag) are 10 or 11
  /// and keep 00 and 01, as FAST-LIO does (default on; YAML preprocess/livox_tag_filter).
  /// PointCloud2 and the older CustomMsg without tag are never filtered.
  bool livox_tag_filter = true;
  /// A PointCloud2 without a per-point time field is an error unless false (then all offsets 0).
  bool require_point_time = true;
  void validate() const;
};

/// What read_bag() went through.
struct BagReadReport {
  std::size_t imu_messages = 0;      ///< delivered IMU samples
  std::size_t lidar_messages = 0;    ///< delivered scans
  std::size_t skipped_messages = 0;  ///< messages on the topics that could not be decoded
  std::size_t tag_filtered_points = 0;  ///< CustomMsg points dropped by livox_tag_filter
  bool truncated = false;            ///< the file ended early or was not indexed
  std::string stop_reason;  ///< where and why reading stopped early (empty: read to the end)
  std::vector<std::string> available_topics;  ///< every topic of the bag, "name (type)"
  bool acc_in_g = false;                      ///< the acceleration unit used
  std::string lidar_type;                     ///< ROS type of the LiDAR topic
  double first_stamp_s = 0.0;                 ///< bag time of the first delivered message [s]
  double last_stamp_s = 0.0;                  ///< bag time of the last delivered message [s]
  std::string format;                         ///< to_string() of the recording's BagFormat
};

/// Stream IMU samples and LiDAR scans of a recording (any format above) to the callbacks in bag
/// time order. Scans come with `stamp_s` = time of their earliest point (+ lidar_time_offset_s)
/// and offsets ≥ 0. Throws earol::Error for a missing or unreadable file, a bag without the
/// configured topics (the message lists those it has), a topic of an unsupported type or
/// encoding, or a cloud without per-point time when it is required. A truncated, damaged or
/// unindexed recording is read as far as it goes.
BagReadReport read_bag(const std::string& path, const BagSourceConfig& config,
                       const std::function<void(const ImuSample&)>& on_imu,
                       const std::function<void(const LidarScan&)>& on_scan);

/// geometry_msgs/PoseStamped messages of `topic` as poses (time = header stamp), sorted.
std::vector<TumPose> read_bag_poses(const std::string& path, const std::string& topic);

/// (topic, type) of every topic of the recording, sorted by topic.
std::vector<std::pair<std::string, std::string>> bag_topics(const std::string& path);

}  // namespace earol::io
