#pragma once
/// \file
/// MCAP recordings out, in rosbag2's conventions (profile "ros2", CDR messages, "ros2msg"
/// schemas), so that `ros2 bag`, Foxglove and the mcap tools open them. Reading every format,
/// MCAP included, is in bag_reader.hpp. No zstd or lz4 type appears here.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "earol/core/sensor_data.hpp"

namespace earol::io {

struct McapWriterOptions {
  std::string compression;  ///< of the chunks: "" (none), "zstd" or "lz4" (frame format)
  std::size_t chunk_size = std::size_t{4} << 20;  ///< uncompressed bytes per chunk (≥ 1 kB)
  void validate() const;
};

/// Writes an MCAP file: messages in chunks (with message indexes), then a summary (schemas,
/// channels, statistics, chunk indexes) and the footer. Message log time = publish time =
/// header stamp; the same calls give the same bytes.
class McapWriter {
 public:
  /// Create (overwrite) `path`. Throws earol::Error when it cannot be created or the options
  /// are invalid.
  explicit McapWriter(const std::string& path, const McapWriterOptions& options = {});
  ~McapWriter();
  McapWriter(McapWriter&&) noexcept;
  McapWriter& operator=(McapWriter&&) noexcept;
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// sensor_msgs/msg/Imu; `acc_in_g` writes acceleration in g as the MID360 driver does.
  void write_imu(const std::string& topic, const ImuSample& s, bool acc_in_g,
                 const std::string& frame_id = "livox_frame");
  /// livox_ros_driver2/msg/CustomMsg: header stamp = timebase = scan start, per-point
  /// offset_time [ns], x, y, z, reflectivity (intensity clamped to 0–255), tag, line.
  void write_livox(const std::string& topic, const LidarScan& scan,
                   const std::string& frame_id = "livox_frame");
  /// geometry_msgs/msg/PoseStamped of T_world_body.
  void write_pose(const std::string& topic, double stamp_s, const Eigen::Isometry3d& T_world_body,
                  const std::string& frame_id = "world");

  /// A channel of already-encoded messages: `schema_name` such as "nav_msgs/msg/Odometry",
  /// `schema_text` its definition in `schema_encoding`. Returns the id for write(). A topic
  /// that exists already must have the same schema.
  std::uint16_t add_channel(const std::string& topic, const std::string& schema_name,
                            const std::string& schema_text,
                            const std::string& message_encoding = "cdr",
                            const std::string& schema_encoding = "ros2msg");
  /// One encoded message on a channel of add_channel().
  void write(std::uint16_t channel, std::int64_t log_time_ns, const std::uint8_t* data,
             std::size_t size);

  /// Write the last chunk, the summary and the footer, and close; also done by the
  /// destructor. Further writes throw.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace earol::io
