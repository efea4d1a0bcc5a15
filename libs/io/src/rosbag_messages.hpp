#pragma once
/// \file
/// Private to earol::io: ROS 1 serialization of the few messages earol reads and writes,
/// written against the wire format (little-endian, u32 length prefixes) so that decoding needs
/// no ROS headers. rosbag.cpp does the storage; these functions only turn bytes into earol
/// types and back.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/sensor_data.hpp"
#include "earol/io/tum.hpp"

namespace earol::io::detail {

// livox_ros_driver(2)/CustomMsg: both drivers share this MD5 (DEBIAN-NOTES).
inline constexpr const char* kLivoxCustomMsgMd5 = "e4d6829bdfe657cb6c21a746c86b21a6";
// The older CustomPoint without `tag` (18-byte points).
inline constexpr const char* kLivoxCustomMsgNoTagMd5 = "aa196d9cdf97226174bd64be4d696f75";
inline constexpr const char* kLivoxCustomMsgType = "livox_ros_driver2/CustomMsg";
/// Full definition text (gencpp layout) so that python3-rosbag and rqt can decode the bag.
extern const char* const kLivoxCustomMsgDefinition;

inline constexpr const char* kImuType = "sensor_msgs/Imu";
inline constexpr const char* kPointCloud2Type = "sensor_msgs/PointCloud2";
inline constexpr const char* kPoseStampedType = "geometry_msgs/PoseStamped";

/// A message layout earol cannot use (as opposed to one damaged message): every message of the
/// topic would fail the same way, so readers stop instead of skipping.
class FormatError : public Error {
 public:
  using Error::Error;
};

/// std_msgs/Header.
struct RosHeader {
  std::uint32_t seq = 0;
  std::int64_t stamp_ns = 0;
  std::string frame_id;
};

/// geometry_msgs/Vector3 through either serializer (Ros1Writer or the CDR writer, whose put()
/// aligns).
template <class Writer>
void put_vec3(Writer& w, const Eigen::Vector3d& v) {
  w.put(v.x());
  w.put(v.y());
  w.put(v.z());
}

/// The fields of sensor_msgs/Imu after its header, the same in ROS 1 and ROS 2: orientation
/// unknown (identity quaternion with covariance[0] = −1, as the message's comment asks), the
/// angular velocity and the linear acceleration (in g when acc_in_g, as the MID360 driver
/// publishes it), zero covariances.
template <class Writer>
void put_imu_fields(Writer& w, const ImuSample& s, bool acc_in_g) {
  w.put(0.0);
  w.put(0.0);
  w.put(0.0);
  w.put(1.0);
  w.put(-1.0);
  for (int i = 1; i < 9; ++i) w.put(0.0);
  put_vec3(w, s.gyro_imu);
  for (int i = 0; i < 9; ++i) w.put(0.0);
  put_vec3(w, acc_in_g ? Eigen::Vector3d(s.acc_imu / kGravity) : s.acc_imu);
  for (int i = 0; i < 9; ++i) w.put(0.0);
}

/// ROS 1 serialization: little-endian, packed, a u32 length before strings and arrays.
class Ros1Writer {
 public:
  template <typename T>
  void put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  void put_header(const RosHeader& h) {
    EAROL_CHECK(h.stamp_ns >= 0, "ROS 1 time cannot be negative, got " << h.stamp_ns << " ns");
    put<std::uint32_t>(h.seq);
    put<std::uint32_t>(static_cast<std::uint32_t>(h.stamp_ns / 1000000000LL));
    put<std::uint32_t>(static_cast<std::uint32_t>(h.stamp_ns % 1000000000LL));
    put_string(h.frame_id);
  }
  void put_bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + n);
  }
  void put_zeros(std::size_t n) { bytes_.insert(bytes_.end(), n, 0); }
  void reserve(std::size_t n) { bytes_.reserve(n); }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }
  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

std::vector<std::uint8_t> encode_imu(const RosHeader& header, const ImuSample& sample,
                                     bool acc_in_g);
std::vector<std::uint8_t> encode_livox(const RosHeader& header, const LidarScan& scan);
std::vector<std::uint8_t> encode_pose(const RosHeader& header, const Eigen::Isometry3d& T);
/// The CustomPoint records of `scan` (offset_time, x, y, z, reflectivity, tag, line), `stride`
/// bytes apart (19 packed for ROS 1, 20 for CDR; padding zeroed) into `out`.
void write_livox_points(const LidarScan& scan, std::size_t stride, std::uint8_t* out);

/// Decoded sensor_msgs/Imu with acceleration as stored (unit decided by the caller).
struct DecodedImu {
  RosHeader header;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
};

/// sensor_msgs/PointField as decoded from either wire format.
struct CloudField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 0;
};

/// A sensor_msgs/PointCloud2 with its header and fields decoded; `data` points into the
/// message bytes. ROS 1 and CDR differ only in how these are laid out on the wire.
struct PointCloudView {
  std::int64_t stamp_ns = 0;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::vector<CloudField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;
  const std::uint8_t* data = nullptr;
  std::size_t data_size = 0;
};

/// The point layouts of real drivers (see decode_pointcloud2) turned into a scan.
LidarScan scan_from_cloud(const PointCloudView& cloud, bool require_point_time);

/// CustomMsg points, `stride` bytes apart: 19 (packed, ROS 1), 20 (CDR aligns each point to
/// 4 bytes) or 18 (ROS 1, older CustomPoint without tag). Scan stamp = header stamp (timebase
/// when the header is 0); duration = the largest offset.
LidarScan scan_from_livox(std::int64_t header_stamp_ns, std::uint64_t timebase_ns,
                          const std::uint8_t* points, std::uint32_t n, std::size_t stride,
                          bool with_tag);

/// geometry_msgs/Pose fields as a pose; throws for a non-unit quaternion.
TumPose pose_from_fields(std::int64_t stamp_ns, const Eigen::Vector3d& p, double qx, double qy,
                         double qz, double qw);

/// Each decoder throws earol::Error when the bytes do not hold a complete message.
DecodedImu decode_imu(const std::uint8_t* data, std::size_t size);
/// `with_tag`: the current CustomPoint (19 bytes) or the older one without tag (18 bytes).
/// Scan stamp = header stamp; offsets = offset_time; duration = the largest offset.
LidarScan decode_livox(const std::uint8_t* data, std::size_t size, bool with_tag);
/// sensor_msgs/PointCloud2 with x, y, z and a per-point time field: `t` (Ouster, ns),
/// `time` (Velodyne, s relative), `offset_time` (ns), `timestamp` (Livox: absolute ns; also
/// absolute or relative s). Scan stamp = earliest point. Without a time field: an error when
/// `require_point_time`, else all offsets 0 at the header stamp.
LidarScan decode_pointcloud2(const std::uint8_t* data, std::size_t size, bool require_point_time);
TumPose decode_pose(const std::uint8_t* data, std::size_t size);

}  // namespace earol::io::detail
