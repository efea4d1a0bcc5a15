// ROS 2 (CDR) wire format of sensor_msgs/msg/Imu, sensor_msgs/msg/PointCloud2,
// geometry_msgs/msg/PoseStamped and livox_ros_driver2/msg/CustomMsg (see cdr_messages.hpp).
#include "cdr_messages.hpp"

#include <cmath>
#include <sstream>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"

namespace earol::io::detail {

#define EAROL_SEP                                                                        \
  "\n================================================================================\n" \
  "MSG: "
#define EAROL_HEADER_DEPS               \
  EAROL_SEP                             \
      "std_msgs/Header\n"               \
      "builtin_interfaces/Time stamp\n" \
      "string frame_id\n" EAROL_SEP     \
      "builtin_interfaces/Time\n"       \
      "int32 sec\n"                     \
      "uint32 nanosec\n"

const char* const kImuDefinition2 =
    "std_msgs/Header header\n"
    "geometry_msgs/Quaternion orientation\n"
    "float64[9] orientation_covariance\n"
    "geometry_msgs/Vector3 angular_velocity\n"
    "float64[9] angular_velocity_covariance\n"
    "geometry_msgs/Vector3 linear_acceleration\n"
    "float64[9] linear_acceleration_covariance\n" EAROL_HEADER_DEPS EAROL_SEP
    "geometry_msgs/Quaternion\n"
    "float64 x 0\n"
    "float64 y 0\n"
    "float64 z 0\n"
    "float64 w 1\n" EAROL_SEP
    "geometry_msgs/Vector3\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n";

const char* const kLivoxCustomMsgDefinition2 =
    "std_msgs/Header header    # ROS standard message header\n"
    "uint64 timebase          # The time of first point\n"
    "uint32 point_num         # Total number of pointclouds\n"
    "uint8  lidar_id          # Lidar device id number\n"
    "uint8[3]  rsvd           # Reserved use\n"
    "CustomPoint[] points    # Pointcloud data\n" EAROL_HEADER_DEPS EAROL_SEP
    "livox_ros_driver2/CustomPoint\n"
    "uint32 offset_time      # offset time relative to the base time\n"
    "float32 x               # X axis, unit:m\n"
    "float32 y               # Y axis, unit:m\n"
    "float32 z               # Z axis, unit:m\n"
    "uint8 reflectivity      # reflectivity, 0~255\n"
    "uint8 tag               # livox tag\n"
    "uint8 line              # laser number in lidar\n";

const char* const kPoseStampedDefinition2 =
    "std_msgs/Header header\n"
    "geometry_msgs/Pose pose\n" EAROL_HEADER_DEPS EAROL_SEP
    "geometry_msgs/Pose\n"
    "geometry_msgs/Point position\n"
    "geometry_msgs/Quaternion orientation\n" EAROL_SEP
    "geometry_msgs/Point\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n" EAROL_SEP
    "geometry_msgs/Quaternion\n"
    "float64 x 0\n"
    "float64 y 0\n"
    "float64 z 0\n"
    "float64 w 1\n";

#undef EAROL_HEADER_DEPS
#undef EAROL_SEP

// ---- reader ---------------------------------------------------------------------------------

CdrReader::CdrReader(const std::uint8_t* data, std::size_t size, const char* what)
    : data_(data), size_(size), what_(what) {
  EAROL_CHECK(size >= 4,
              what << " CDR message of " << size << " bytes has no encapsulation header");
  // Representation identifier: {0, 1} = CDR little-endian (XCDR1), {0, 0} big-endian.
  if (data[0] != 0 || data[1] != 1) {
    std::ostringstream msg;
    msg << what << ": CDR encapsulation " << int(data[0]) << "," << int(data[1])
        << " is not supported (only little-endian XCDR1, 0,1)";
    throw FormatError(msg.str());
  }
}

void CdrReader::align(std::size_t n) {
  const std::size_t offset = pos_ - 4;
  const std::size_t padded = (offset + n - 1) / n * n;
  pos_ = 4 + padded;
}

void CdrReader::need(std::size_t n) const {
  EAROL_CHECK(pos_ <= size_ && n <= size_ - pos_, what_ << " CDR message too short: needs " << n
                                                        << " more bytes at " << pos_ << " of "
                                                        << size_);
}

std::string CdrReader::get_string() {
  const auto n = get<std::uint32_t>();
  need(n);
  // The length counts the terminating NUL.
  std::size_t len = n;
  if (len > 0 && data_[pos_ + len - 1] == 0) --len;
  std::string s(reinterpret_cast<const char*>(data_ + pos_), len);
  pos_ += n;
  return s;
}

RosHeader CdrReader::get_header() {
  RosHeader h;
  const auto sec = get<std::int32_t>();
  const auto nsec = get<std::uint32_t>();
  h.stamp_ns = static_cast<std::int64_t>(sec) * 1000000000LL + nsec;
  h.frame_id = get_string();
  return h;
}

const std::uint8_t* CdrReader::take(std::size_t n) {
  need(n);
  const std::uint8_t* p = data_ + pos_;
  pos_ += n;
  return p;
}

// ---- writer ---------------------------------------------------------------------------------

CdrWriter::CdrWriter() : bytes_{0, 1, 0, 0} {}

void CdrWriter::align(std::size_t n) {
  const std::size_t offset = bytes_.size() - 4;
  const std::size_t padded = (offset + n - 1) / n * n;
  bytes_.resize(4 + padded, 0);
}

void CdrWriter::put_string(const std::string& s) {
  put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
  bytes_.insert(bytes_.end(), s.begin(), s.end());
  bytes_.push_back(0);
}

void CdrWriter::put_header(const RosHeader& h) {
  EAROL_CHECK(h.stamp_ns >= 0, "ROS time cannot be negative, got " << h.stamp_ns << " ns");
  put<std::int32_t>(static_cast<std::int32_t>(h.stamp_ns / 1000000000LL));
  put<std::uint32_t>(static_cast<std::uint32_t>(h.stamp_ns % 1000000000LL));
  put_string(h.frame_id);
}

std::size_t CdrWriter::grow(std::size_t n) {
  const std::size_t at = bytes_.size();
  bytes_.resize(at + n, 0);
  return at;
}

// ---- messages -------------------------------------------------------------------------------

namespace {
Eigen::Vector3d get_vec3(CdrReader& r) {
  const double x = r.get<double>();
  const double y = r.get<double>();
  const double z = r.get<double>();
  return {x, y, z};
}
void skip_doubles(CdrReader& r, int n) {
  for (int i = 0; i < n; ++i) r.get<double>();
}
}  // namespace

std::vector<std::uint8_t> encode_imu_cdr(const RosHeader& header, const ImuSample& s,
                                         bool acc_in_g) {
  CdrWriter w;
  w.put_header(header);
  put_imu_fields(w, s, acc_in_g);
  return w.take();
}

std::vector<std::uint8_t> encode_livox_cdr(const RosHeader& header, const LidarScan& scan) {
  CdrWriter w;
  w.put_header(header);
  w.put<std::uint64_t>(static_cast<std::uint64_t>(header.stamp_ns));  // timebase = scan start
  w.put<std::uint32_t>(static_cast<std::uint32_t>(scan.points.size()));
  w.put<std::uint8_t>(0);                              // lidar_id
  for (int i = 0; i < 3; ++i) w.put<std::uint8_t>(0);  // rsvd
  w.put<std::uint32_t>(static_cast<std::uint32_t>(scan.points.size()));
  // Each CustomPoint starts 4-aligned: 19 bytes of fields + 1 of padding, except that the last
  // one has no padding after it (CDR aligns before an element, never after the last).
  const std::size_t at = w.grow(20 * scan.points.size());
  write_livox_points(scan, 20, w.bytes().data() + at);
  if (!scan.points.empty()) w.bytes().pop_back();
  return w.take();
}

std::vector<std::uint8_t> encode_pose_cdr(const RosHeader& header, const Eigen::Isometry3d& T) {
  CdrWriter w;
  w.put_header(header);
  put_vec3(w, T.translation());
  const Eigen::Quaterniond q(T.rotation());
  w.put(q.x());
  w.put(q.y());
  w.put(q.z());
  w.put(q.w());
  return w.take();
}

DecodedImu decode_imu_cdr(const std::uint8_t* data, std::size_t size) {
  CdrReader r(data, size, kImuType2);
  DecodedImu out;
  out.header = r.get_header();
  skip_doubles(r, 4 + 9);  // orientation + covariance
  out.gyro = get_vec3(r);
  skip_doubles(r, 9);
  out.acc = get_vec3(r);
  skip_doubles(r, 9);
  return out;
}

LidarScan decode_livox_cdr(const std::uint8_t* data, std::size_t size) {
  CdrReader r(data, size, "livox CustomMsg");
  const RosHeader header = r.get_header();
  const auto timebase_ns = r.get<std::uint64_t>();
  r.get<std::uint32_t>();  // point_num (the sequence length is authoritative)
  for (int i = 0; i < 4; ++i) r.get<std::uint8_t>();  // lidar_id, rsvd
  const auto n = r.get<std::uint32_t>();
  // n points of stride 20, except that the last one may end after its 19 bytes.
  const std::size_t bytes = n == 0 ? 0 : 20 * static_cast<std::size_t>(n) - 1;
  const std::uint8_t* p = r.take(bytes);
  return scan_from_livox(header.stamp_ns, timebase_ns, p, n, 20, true);
}

LidarScan decode_pointcloud2_cdr(const std::uint8_t* data, std::size_t size,
                                 bool require_point_time) {
  CdrReader r(data, size, kPointCloud2Type2);
  PointCloudView view;
  view.stamp_ns = r.get_header().stamp_ns;
  view.height = r.get<std::uint32_t>();
  view.width = r.get<std::uint32_t>();
  const auto field_count = r.get<std::uint32_t>();
  if (field_count >= 1000) {
    throw FormatError("PointCloud2 with " + std::to_string(field_count) + " fields is malformed");
  }
  view.fields.resize(field_count);
  for (CloudField& f : view.fields) {
    f.name = r.get_string();
    f.offset = r.get<std::uint32_t>();
    f.datatype = r.get<std::uint8_t>();
    f.count = r.get<std::uint32_t>();
  }
  view.is_bigendian = r.get<std::uint8_t>() != 0;
  view.point_step = r.get<std::uint32_t>();
  r.get<std::uint32_t>();  // row_step
  view.data_size = r.get<std::uint32_t>();
  view.data = r.take(view.data_size);
  return scan_from_cloud(view, require_point_time);
}

TumPose decode_pose_cdr(const std::uint8_t* data, std::size_t size) {
  CdrReader r(data, size, kPoseStampedType2);
  const RosHeader header = r.get_header();
  const Eigen::Vector3d p = get_vec3(r);
  const double qx = r.get<double>();
  const double qy = r.get<double>();
  const double qz = r.get<double>();
  const double qw = r.get<double>();
  return pose_from_fields(header.stamp_ns, p, qx, qy, qz, qw);
}

}  // namespace earol::io::detail
