#pragma once
/// \file
/// Private to earol::io: the ROS 2 wire format (CDR, little-endian XCDR1 after a 4-byte
/// encapsulation header) of the messages earol reads and writes. Unlike ROS 1 every primitive
/// is aligned to its size, counted from the end of the encapsulation header, strings carry
/// their terminating NUL and std_msgs/Header has no seq. The point layouts of the drivers are
/// decoded by the same code as for ROS 1 (rosbag_messages.hpp).

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "earol/core/sensor_data.hpp"
#include "earol/io/tum.hpp"
#include "rosbag_messages.hpp"

namespace earol::io::detail {

inline constexpr const char* kImuType2 = "sensor_msgs/msg/Imu";
inline constexpr const char* kPointCloud2Type2 = "sensor_msgs/msg/PointCloud2";
inline constexpr const char* kPoseStampedType2 = "geometry_msgs/msg/PoseStamped";
inline constexpr const char* kLivoxCustomMsgType2 = "livox_ros_driver2/msg/CustomMsg";

/// ros2msg definition texts (the message, then each dependency after a "MSG:" separator), as
/// MCAP schemas hold them.
extern const char* const kImuDefinition2;
extern const char* const kLivoxCustomMsgDefinition2;
extern const char* const kPoseStampedDefinition2;

/// Reads CDR with alignment; throws earol::Error when the bytes end early and FormatError for
/// an encapsulation earol does not read (big-endian, XCDR2).
class CdrReader {
 public:
  CdrReader(const std::uint8_t* data, std::size_t size, const char* what);
  template <typename T>
  T get() {
    align(sizeof(T));
    need(sizeof(T));
    T value;
    std::memcpy(&value, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string get_string();
  /// builtin_interfaces/Time + frame_id.
  RosHeader get_header();
  const std::uint8_t* take(std::size_t n);
  void align(std::size_t n);

 private:
  void need(std::size_t n) const;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 4;  // after the encapsulation header
  const char* what_;
};

/// Writes little-endian XCDR1 with the encapsulation header {0, 1, 0, 0}.
class CdrWriter {
 public:
  CdrWriter();
  template <typename T>
  void put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    align(sizeof(T));
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void put_string(const std::string& s);
  void put_header(const RosHeader& h);
  void align(std::size_t n);
  /// Append `n` zero bytes and return where they start (for bulk data written in place).
  std::size_t grow(std::size_t n);
  std::vector<std::uint8_t>& bytes() { return bytes_; }
  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

std::vector<std::uint8_t> encode_imu_cdr(const RosHeader& header, const ImuSample& sample,
                                         bool acc_in_g);
std::vector<std::uint8_t> encode_livox_cdr(const RosHeader& header, const LidarScan& scan);
std::vector<std::uint8_t> encode_pose_cdr(const RosHeader& header, const Eigen::Isometry3d& T);

/// The same results as the ROS 1 decoders of rosbag_messages.hpp, from CDR bytes.
DecodedImu decode_imu_cdr(const std::uint8_t* data, std::size_t size);
LidarScan decode_livox_cdr(const std::uint8_t* data, std::size_t size);
LidarScan decode_pointcloud2_cdr(const std::uint8_t* data, std::size_t size,
                                 bool require_point_time);
TumPose decode_pose_cdr(const std::uint8_t* data, std::size_t size);

}  // namespace earol::io::detail
