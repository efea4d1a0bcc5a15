// ROS 1 wire format of sensor_msgs/Imu, sensor_msgs/PointCloud2, geometry_msgs/PoseStamped and
// livox_ros_driver(2)/CustomMsg, without ROS headers (see rosbag_messages.hpp).
#include "rosbag_messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"

namespace earol::io::detail {

const char* const kLivoxCustomMsgDefinition =
    "# Livox publish pointcloud msg format.\n"
    "\n"
    "std_msgs/Header header    # ROS standard message header\n"
    "uint64 timebase          # The time of first point\n"
    "uint32 point_num         # Total number of pointclouds\n"
    "uint8  lidar_id          # Lidar device id number\n"
    "uint8[3]  rsvd           # Reserved use\n"
    "CustomPoint[] points    # Pointcloud data\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "# Standard metadata for higher-level stamped data types.\n"
    "# This is generally used to communicate timestamped data \n"
    "# in a particular coordinate frame.\n"
    "# \n"
    "# sequence ID: consecutively increasing ID \n"
    "uint32 seq\n"
    "#Two-integer timestamp that is expressed as:\n"
    "# * stamp.sec: seconds (stamp_secs) since epoch (in Python the variable is called 'secs')\n"
    "# * stamp.nsec: nanoseconds since stamp_secs (in Python the variable is called 'nsecs')\n"
    "# time-handling sugar is provided by the client library\n"
    "time stamp\n"
    "#Frame this data is associated with\n"
    "string frame_id\n"
    "\n"
    "================================================================================\n"
    "MSG: livox_ros_driver2/CustomPoint\n"
    "# Livox costom pointcloud format.\n"
    "\n"
    "uint32 offset_time      # offset time relative to the base time\n"
    "float32 x               # X axis, unit:m\n"
    "float32 y               # Y axis, unit:m\n"
    "float32 z               # Z axis, unit:m\n"
    "uint8 reflectivity      # reflectivity, 0~255\n"
    "uint8 tag               # livox tag\n"
    "uint8 line              # laser number in lidar\n";

namespace {

using ByteWriter = Ros1Writer;

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size, const char* what)
      : data_(data), size_(size), what_(what) {}
  template <typename T>
  T get() {
    need(sizeof(T));
    T value;
    std::memcpy(&value, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string get_string() {
    const auto n = get<std::uint32_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  RosHeader get_header() {
    RosHeader h;
    h.seq = get<std::uint32_t>();
    const auto sec = get<std::uint32_t>();
    const auto nsec = get<std::uint32_t>();
    h.stamp_ns = static_cast<std::int64_t>(sec) * 1000000000LL + nsec;
    h.frame_id = get_string();
    return h;
  }
  const std::uint8_t* take(std::size_t n) {
    need(n);
    const std::uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  void skip(std::size_t n) { take(n); }
  std::size_t remaining() const { return size_ - pos_; }

 private:
  void need(std::size_t n) const {
    EAROL_CHECK(n <= size_ - pos_, what_ << " message too short: needs " << n << " more bytes at "
                                         << pos_ << " of " << size_);
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  const char* what_;
};


Eigen::Vector3d get_vec3(ByteReader& r) {
  const double x = r.get<double>();
  const double y = r.get<double>();
  const double z = r.get<double>();
  return {x, y, z};
}

// sensor_msgs/PointField datatypes.
enum PointFieldType : std::uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8
};

std::size_t field_size(std::uint8_t datatype) {
  switch (datatype) {
    case kInt8:
    case kUint8:
      return 1;
    case kInt16:
    case kUint16:
      return 2;
    case kInt32:
    case kUint32:
    case kFloat32:
      return 4;
    case kFloat64:
      return 8;
    default:
      return 0;
  }
}

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

double read_field(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case kInt8:
      return load<std::int8_t>(p);
    case kUint8:
      return load<std::uint8_t>(p);
    case kInt16:
      return load<std::int16_t>(p);
    case kUint16:
      return load<std::uint16_t>(p);
    case kInt32:
      return load<std::int32_t>(p);
    case kUint32:
      return load<std::uint32_t>(p);
    case kFloat32:
      return load<float>(p);
    case kFloat64:
      return load<double>(p);
    default:
      return 0.0;
  }
}

bool is_integer(std::uint8_t datatype) { return datatype != kFloat32 && datatype != kFloat64; }

const CloudField* find_field(const std::vector<CloudField>& fields,
                             std::initializer_list<const char*> names) {
  for (const char* name : names) {
    for (const CloudField& f : fields) {
      if (f.name == name) return &f;
    }
  }
  return nullptr;
}

#define EAROL_FORMAT_CHECK(condition, message) \
  do {                                         \
    if (!(condition)) {                        \
      std::ostringstream format_stream_;       \
      format_stream_ << message;               \
      throw FormatError(format_stream_.str()); \
    }                                          \
  } while (false)

}  // namespace

std::vector<std::uint8_t> encode_imu(const RosHeader& header, const ImuSample& s, bool acc_in_g) {
  ByteWriter w;
  w.reserve(350 + header.frame_id.size());
  w.put_header(header);
  put_imu_fields(w, s, acc_in_g);
  return w.take();
}

std::vector<std::uint8_t> encode_livox(const RosHeader& header, const LidarScan& scan) {
  ByteWriter w;
  w.put_header(header);
  w.put<std::uint64_t>(static_cast<std::uint64_t>(header.stamp_ns));  // timebase = scan start
  w.put<std::uint32_t>(static_cast<std::uint32_t>(scan.points.size()));
  w.put<std::uint8_t>(0);  // lidar_id
  w.put_zeros(3);          // rsvd
  w.put<std::uint32_t>(static_cast<std::uint32_t>(scan.points.size()));
  // The points are the bulk of a recording: packed 19-byte records written in place.
  std::vector<std::uint8_t> bytes = w.take();
  const std::size_t head = bytes.size();
  bytes.resize(head + 19 * scan.points.size());
  write_livox_points(scan, 19, bytes.data() + head);
  return bytes;
}

void write_livox_points(const LidarScan& scan, std::size_t stride, std::uint8_t* out) {
  for (const LidarPoint& p : scan.points) {
    EAROL_CHECK(std::isfinite(p.time_offset_s) && p.time_offset_s >= 0.0f && p.time_offset_s < 4.0f,
                "livox point time offset must be in [0, 4) s, got " << p.time_offset_s);
    const auto offset_ns =
        static_cast<std::uint32_t>(std::llround(static_cast<double>(p.time_offset_s) * 1e9));
    const float refl = std::isfinite(p.intensity) ? std::clamp(p.intensity, 0.0f, 255.0f) : 0.0f;
    std::memcpy(out, &offset_ns, 4);
    std::memcpy(out + 4, &p.x, 4);
    std::memcpy(out + 8, &p.y, 4);
    std::memcpy(out + 12, &p.z, 4);
    out[16] = static_cast<std::uint8_t>(std::lround(refl));
    out[17] = p.tag;
    out[18] = p.line;
    std::fill(out + 19, out + stride, std::uint8_t{0});  // CDR alignment padding
    out += stride;
  }
}

std::vector<std::uint8_t> encode_pose(const RosHeader& header, const Eigen::Isometry3d& T) {
  ByteWriter w;
  w.put_header(header);
  put_vec3(w, T.translation());
  const Eigen::Quaterniond q(T.rotation());
  w.put(q.x());
  w.put(q.y());
  w.put(q.z());
  w.put(q.w());
  return w.take();
}

DecodedImu decode_imu(const std::uint8_t* data, std::size_t size) {
  ByteReader r(data, size, kImuType);
  DecodedImu out;
  out.header = r.get_header();
  r.skip(4 * 8 + 9 * 8);  // orientation + covariance
  out.gyro = get_vec3(r);
  r.skip(9 * 8);
  out.acc = get_vec3(r);
  r.skip(9 * 8);
  return out;
}

LidarScan decode_livox(const std::uint8_t* data, std::size_t size, bool with_tag) {
  ByteReader r(data, size, "livox CustomMsg");
  const RosHeader header = r.get_header();
  const auto timebase_ns = r.get<std::uint64_t>();
  r.get<std::uint32_t>();  // point_num (the array length is authoritative)
  r.skip(1 + 3);           // lidar_id, rsvd
  const auto n = r.get<std::uint32_t>();
  const std::size_t point_size = with_tag ? 19 : 18;
  const std::uint8_t* p = r.take(static_cast<std::size_t>(n) * point_size);
  return scan_from_livox(header.stamp_ns, timebase_ns, p, n, point_size, with_tag);
}

LidarScan scan_from_livox(std::int64_t header_stamp_ns, std::uint64_t timebase_ns,
                          const std::uint8_t* p, std::uint32_t n, std::size_t stride,
                          bool with_tag) {
  LidarScan scan;
  // FAST-LIO takes the header stamp as the scan start; both drivers set it to timebase.
  const std::int64_t base_ns =
      header_stamp_ns != 0 ? header_stamp_ns : static_cast<std::int64_t>(timebase_ns);
  scan.stamp_s = seconds_from_ns(base_ns);
  scan.points.resize(n);
  float max_offset = 0.0f;
  for (std::uint32_t i = 0; i < n; ++i, p += stride) {
    LidarPoint& q = scan.points[i];
    q.time_offset_s = static_cast<float>(load<std::uint32_t>(p) * 1e-9);
    q.x = load<float>(p + 4);
    q.y = load<float>(p + 8);
    q.z = load<float>(p + 12);
    q.intensity = static_cast<float>(p[16]);
    q.tag = with_tag ? p[17] : 0;
    q.line = with_tag ? p[18] : p[17];
    max_offset = std::max(max_offset, q.time_offset_s);
  }
  scan.duration_s = max_offset;
  return scan;
}

LidarScan decode_pointcloud2(const std::uint8_t* data, std::size_t size, bool require_point_time) {
  ByteReader r(data, size, kPointCloud2Type);
  PointCloudView view;
  view.stamp_ns = r.get_header().stamp_ns;
  view.height = r.get<std::uint32_t>();
  view.width = r.get<std::uint32_t>();
  const auto field_count = r.get<std::uint32_t>();
  EAROL_FORMAT_CHECK(field_count < 1000,
                     "PointCloud2 with " << field_count << " fields is malformed");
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

LidarScan scan_from_cloud(const PointCloudView& view, bool require_point_time) {
  const std::vector<CloudField>& fields = view.fields;
  const std::uint32_t point_step = view.point_step;
  const std::size_t data_size = view.data_size;
  const std::uint8_t* cloud = view.data;
  EAROL_FORMAT_CHECK(!view.is_bigendian, "big-endian PointCloud2 is not supported");
  const std::size_t n = static_cast<std::size_t>(view.height) * view.width;
  EAROL_CHECK(point_step > 0 && n * point_step <= data_size,
              "PointCloud2 data holds " << data_size << " bytes, fewer than " << n << " points of "
                                        << point_step << " bytes");
  auto check_field = [&](const CloudField* f) {
    EAROL_FORMAT_CHECK(
        field_size(f->datatype) > 0 && f->offset + field_size(f->datatype) <= point_step,
        "PointCloud2 field '" << f->name << "' has an invalid datatype or offset");
  };
  const CloudField* fx = find_field(fields, {"x"});
  const CloudField* fy = find_field(fields, {"y"});
  const CloudField* fz = find_field(fields, {"z"});
  EAROL_FORMAT_CHECK(fx && fy && fz, "PointCloud2 without x, y, z fields");
  for (const CloudField* f : {fx, fy, fz}) check_field(f);
  const CloudField* fi = find_field(fields, {"intensity", "reflectivity"});
  const CloudField* fl = find_field(fields, {"ring", "line"});
  const CloudField* ft = find_field(fields, {"tag"});
  const CloudField* ftime =
      find_field(fields, {"t", "time", "offset_time", "timestamp", "time_stamp"});
  for (const CloudField* f : {fi, fl, ft, ftime}) {
    if (f) check_field(f);
  }
  if (!ftime) {
    std::string names;
    for (const CloudField& f : fields) names += (names.empty() ? "" : ", ") + f.name;
    EAROL_FORMAT_CHECK(
        !require_point_time,
        "PointCloud2 has no per-point time field (t, time, offset_time or timestamp; it "
        "has: "
            << names << "): deskewing needs one, or switch point time off explicitly");
  }
  const double header_s = seconds_from_ns(view.stamp_ns);
  LidarScan scan;
  scan.points.resize(n);
  std::vector<double> rel_s(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = cloud + i * point_step;
    LidarPoint& q = scan.points[i];
    q.x = static_cast<float>(read_field(p + fx->offset, fx->datatype));
    q.y = static_cast<float>(read_field(p + fy->offset, fy->datatype));
    q.z = static_cast<float>(read_field(p + fz->offset, fz->datatype));
    if (fi) q.intensity = static_cast<float>(read_field(p + fi->offset, fi->datatype));
    if (fl) q.line = static_cast<std::uint8_t>(read_field(p + fl->offset, fl->datatype));
    if (ft) q.tag = static_cast<std::uint8_t>(read_field(p + ft->offset, ft->datatype));
    if (ftime) {
      const double v = read_field(p + ftime->offset, ftime->datatype);
      double t;
      if (is_integer(ftime->datatype) && ftime->datatype != kFloat64) {
        t = v * 1e-9;  // Ouster `t`, Livox `offset_time`: ns after the header stamp
      } else if (std::abs(v) > 1e14) {
        t = v * 1e-9 - header_s;  // Livox driver2 `timestamp`: absolute ns
      } else if (std::abs(v) > 1e8) {
        t = v - header_s;  // absolute seconds (e.g. Hesai)
      } else {
        t = v;  // Velodyne `time`: seconds relative to the header stamp
      }
      rel_s[i] = t;
    }
  }
  // Re-base on the earliest point so that offsets are ≥ 0 (Velodyne's can be negative).
  double t0 = 0.0, t1 = 0.0;
  if (n > 0 && ftime) {
    t0 = std::numeric_limits<double>::infinity();
    t1 = -t0;
    for (double t : rel_s) {
      if (!std::isfinite(t)) continue;
      t0 = std::min(t0, t);
      t1 = std::max(t1, t);
    }
    if (!std::isfinite(t0)) t0 = t1 = 0.0;
  }
  EAROL_FORMAT_CHECK(t1 - t0 <= 2.0, "PointCloud2 time field '"
                                         << ftime->name << "' spans " << (t1 - t0)
                                         << " s in one cloud: unit not understood");
  for (std::size_t i = 0; i < n; ++i) {
    const double t = std::isfinite(rel_s[i]) ? rel_s[i] - t0 : 0.0;
    scan.points[i].time_offset_s = static_cast<float>(t);
  }
  scan.stamp_s = header_s + t0;
  scan.duration_s = t1 - t0;
  return scan;
}

TumPose decode_pose(const std::uint8_t* data, std::size_t size) {
  ByteReader r(data, size, kPoseStampedType);
  const RosHeader header = r.get_header();
  const Eigen::Vector3d p = get_vec3(r);
  const double qx = r.get<double>();
  const double qy = r.get<double>();
  const double qz = r.get<double>();
  const double qw = r.get<double>();
  return pose_from_fields(header.stamp_ns, p, qx, qy, qz, qw);
}

TumPose pose_from_fields(std::int64_t stamp_ns, const Eigen::Vector3d& p, double qx, double qy,
                         double qz, double qw) {
  Eigen::Quaterniond q(qw, qx, qy, qz);
  EAROL_CHECK(std::abs(q.norm() - 1.0) < 1e-3,
              "PoseStamped at " << stamp_ns << " ns has a non-unit quaternion");
  q.normalize();
  TumPose pose;
  pose.stamp_s = seconds_from_ns(stamp_ns);
  pose.T.setIdentity();
  pose.T.linear() = q.toRotationMatrix();
  pose.T.translation() = p;
  return pose;
}

}  // namespace earol::io::detail
