// The odometry result as a ROS 1 bag (see ros1_results.hpp): ROS 1 serializers of
// nav_msgs/Odometry, nav_msgs/Path, tf2_msgs/TFMessage and an x, y, z sensor_msgs/PointCloud2,
// with the message definitions and MD5 sums readers check (Debian packages no nav_msgs or
// tf2_msgs headers, so their definitions are spelled out here).
#include "earol/io/ros1_results.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <type_traits>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "rosbag_messages.hpp"

#ifdef EAROL_HAVE_ROSBAG
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#endif

namespace earol::io {

namespace {

void check_result(const std::string& path, const std::vector<TumPose>& poses,
                  const Eigen::Isometry3d& T_body_lidar,
                  const std::vector<Eigen::Vector3f>& map_points) {
  for (std::size_t i = 0; i < map_points.size(); ++i) {
    EAROL_CHECK(map_points[i].allFinite(), "result '" << path << "': map point " << i
                                                      << " is not finite");
  }
  EAROL_CHECK(!poses.empty(), "result '" << path << "': no poses to write");
  EAROL_CHECK(T_body_lidar.matrix().allFinite(),
              "result '" << path << "': T_body_lidar is not finite");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EAROL_CHECK(poses[i].T.matrix().allFinite() && std::isfinite(poses[i].stamp_s),
                "result '" << path << "': pose " << i << " is not finite");
    EAROL_CHECK(poses[i].stamp_s >= 0.0 && poses[i].stamp_s < 4.0e9,
                "result '" << path << "': pose " << i << " stamp " << poses[i].stamp_s
                           << " s does not fit a ROS 1 time (0 to 4e9 s)");
    EAROL_CHECK(i == 0 || poses[i].stamp_s >= poses[i - 1].stamp_s,
                "result '" << path << "': pose " << i << " is earlier than the one before");
  }
}

}  // namespace

#ifndef EAROL_HAVE_ROSBAG

void write_lio_result_bag(const std::string& path, const std::vector<TumPose>& T_map_body,
                          const Eigen::Isometry3d& T_body_lidar,
                          const std::vector<Eigen::Vector3f>& map_points,
                          const LioResultFrames&) {
  check_result(path, T_map_body, T_body_lidar, map_points);
  throw Error("cannot write '" + path + "': earol was built without ROS bag support");
}

}  // namespace earol::io

#else

namespace ros1_result {

// ---- definitions (gencpp layout: the message, then each type it uses after a separator) ------

constexpr const char* kSeparator =
    "\n================================================================================\n";

const char* body_of(const std::string& type) {
  if (type == "std_msgs/Header") return "uint32 seq\ntime stamp\nstring frame_id\n";
  if (type == "geometry_msgs/Point" || type == "geometry_msgs/Vector3")
    return "float64 x\nfloat64 y\nfloat64 z\n";
  if (type == "geometry_msgs/Quaternion") return "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
  if (type == "geometry_msgs/Pose")
    return "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n";
  if (type == "geometry_msgs/PoseStamped") return "std_msgs/Header header\ngeometry_msgs/Pose pose\n";
  if (type == "geometry_msgs/PoseWithCovariance")
    return "geometry_msgs/Pose pose\nfloat64[36] covariance\n";
  if (type == "geometry_msgs/Twist")
    return "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n";
  if (type == "geometry_msgs/TwistWithCovariance")
    return "geometry_msgs/Twist twist\nfloat64[36] covariance\n";
  if (type == "geometry_msgs/Transform")
    return "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n";
  if (type == "geometry_msgs/TransformStamped")
    return "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n";
  return "";
}

std::string definition(const std::string& main, std::initializer_list<const char*> deps) {
  std::string out = main;
  for (const char* d : deps) out += std::string(kSeparator) + "MSG: " + d + "\n" + body_of(d);
  return out;
}

struct MessageType {
  const char* name;
  const char* md5;  ///< genmsg's MD5 of the definition (checked by the tests from the text)
  std::string text;
};

const MessageType& odometry_type() {
  static const MessageType t{
      "nav_msgs/Odometry", "cd5e73d190d741a2f92e81eda573aca7",
      definition("std_msgs/Header header\nstring child_frame_id\n"
                 "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
                 {"std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose",
                  "geometry_msgs/Point", "geometry_msgs/Quaternion",
                  "geometry_msgs/TwistWithCovariance", "geometry_msgs/Twist",
                  "geometry_msgs/Vector3"})};
  return t;
}
const MessageType& tf_type() {
  static const MessageType t{
      "tf2_msgs/TFMessage", "94810edda583a504dfda3829e70d7eec",
      definition("geometry_msgs/TransformStamped[] transforms\n",
                 {"geometry_msgs/TransformStamped", "std_msgs/Header", "geometry_msgs/Transform",
                  "geometry_msgs/Vector3", "geometry_msgs/Quaternion"})};
  return t;
}
const MessageType& path_type() {
  static const MessageType t{
      "nav_msgs/Path", "6227e2b7e9cce15051f669a5e197bbf7",
      definition("std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
                 {"std_msgs/Header", "geometry_msgs/PoseStamped", "geometry_msgs/Pose",
                  "geometry_msgs/Point", "geometry_msgs/Quaternion"})};
  return t;
}
const MessageType& cloud_type() {
  using sensor_msgs::PointCloud2;
  static const MessageType t{ros::message_traits::DataType<PointCloud2>::value(),
                             ros::message_traits::MD5Sum<PointCloud2>::value(),
                             ros::message_traits::Definition<PointCloud2>::value()};
  return t;
}

// ---- ROS 1 serialization: little-endian, packed, u32 length before strings and arrays --------

using Writer = detail::Ros1Writer;

/// geometry_msgs/Pose (and Transform: translation, then rotation).
void put_pose(Writer& w, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.rotation());
  for (double v : {T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w()})
    w.put(v);
}

struct Serialized {
  const MessageType* type = nullptr;
  const std::vector<std::uint8_t>* bytes = nullptr;
};

}  // namespace ros1_result
}  // namespace earol::io

namespace ros {
namespace message_traits {
template <>
struct MD5Sum<earol::io::ros1_result::Serialized> {
  static const char* value(const earol::io::ros1_result::Serialized& m) { return m.type->md5; }
};
template <>
struct DataType<earol::io::ros1_result::Serialized> {
  static const char* value(const earol::io::ros1_result::Serialized& m) { return m.type->name; }
};
template <>
struct Definition<earol::io::ros1_result::Serialized> {
  static const char* value(const earol::io::ros1_result::Serialized& m) {
    return m.type->text.c_str();
  }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<earol::io::ros1_result::Serialized> {
  template <typename Stream>
  static void write(Stream& stream, const earol::io::ros1_result::Serialized& m) {
    const auto n = static_cast<std::uint32_t>(m.bytes->size());
    if (n > 0) std::memcpy(stream.advance(n), m.bytes->data(), n);
  }
  static std::uint32_t serializedLength(const earol::io::ros1_result::Serialized& m) {
    return static_cast<std::uint32_t>(m.bytes->size());
  }
};
}  // namespace serialization
}  // namespace ros

namespace earol::io {

void write_lio_result_bag(const std::string& path, const std::vector<TumPose>& T_map_body,
                          const Eigen::Isometry3d& T_body_lidar,
                          const std::vector<Eigen::Vector3f>& map_points,
                          const LioResultFrames& frames) {
  using namespace ros1_result;
  check_result(path, T_map_body, T_body_lidar, map_points);
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    throw Error("cannot create bag '" + path + "': " + e.what());
  }
  auto write = [&](const std::string& topic, std::int64_t stamp_ns, const MessageType& type,
                   const Writer& w) {
    ros::Time t;
    t.fromNSec(static_cast<std::uint64_t>(std::max<std::int64_t>(stamp_ns, 1)));
    try {
      bag.write(topic, t, Serialized{&type, &w.bytes()});
    } catch (const std::exception& e) {
      throw Error("writing '" + path + "' failed: " + e.what());
    }
  };
  const std::int64_t t0 = ns_from_seconds(T_map_body.front().stamp_s);
  const std::int64_t t1 = ns_from_seconds(T_map_body.back().stamp_s);
  {
    Writer w;
    w.put<std::uint32_t>(2);
    w.put_header({0, t0, frames.map});
    w.put_string(frames.odom);
    put_pose(w, Eigen::Isometry3d::Identity());
    w.put_header({0, t0, frames.base_link});
    w.put_string(frames.lidar);
    put_pose(w, T_body_lidar);
    write("/tf_static", t0, tf_type(), w);
  }
  std::uint32_t seq = 0;
  for (const TumPose& p : T_map_body) {
    const std::int64_t t = ns_from_seconds(p.stamp_s);
    Writer tf;  // odom coincides with map: the odometry's map frame is never corrected
    tf.put<std::uint32_t>(1);
    tf.put_header({seq, t, frames.odom});
    tf.put_string(frames.base_link);
    put_pose(tf, p.T);
    write("/tf", t, tf_type(), tf);
    Writer odom;
    odom.put_header({seq, t, frames.odom});
    odom.put_string(frames.base_link);
    put_pose(odom, p.T);
    for (int i = 0; i < 36 + 6 + 36; ++i) odom.put(0.0);  // covariance, twist: not given
    write("/odometry", t, odometry_type(), odom);
    ++seq;
  }
  {
    Writer w;
    w.put_header({0, t1, frames.map});
    w.put<std::uint32_t>(static_cast<std::uint32_t>(T_map_body.size()));
    std::uint32_t k = 0;
    for (const TumPose& p : T_map_body) {
      w.put_header({k++, ns_from_seconds(p.stamp_s), frames.map});
      put_pose(w, p.T);
    }
    write("/path", t1, path_type(), w);
  }
  {
    Writer w;
    w.put_header({0, t1, frames.map});
    w.put<std::uint32_t>(1);  // height: unordered
    w.put<std::uint32_t>(static_cast<std::uint32_t>(map_points.size()));
    w.put<std::uint32_t>(3);
    const char* names[3] = {"x", "y", "z"};
    for (std::uint32_t i = 0; i < 3; ++i) {
      w.put_string(names[i]);
      w.put<std::uint32_t>(4 * i);
      w.put<std::uint8_t>(7);  // FLOAT32
      w.put<std::uint32_t>(1);
    }
    w.put<std::uint8_t>(0);  // is_bigendian
    w.put<std::uint32_t>(12);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(12 * map_points.size()));
    w.put<std::uint32_t>(static_cast<std::uint32_t>(12 * map_points.size()));
    for (const Eigen::Vector3f& p : map_points) w.put_bytes(p.data(), 12);
    w.put<std::uint8_t>(1);  // is_dense
    write("/map", t1, cloud_type(), w);
  }
  try {
    bag.close();
  } catch (const std::exception& e) {
    throw Error("closing bag '" + path + "' failed: " + e.what());
  }
}

}  // namespace earol::io

#endif  // EAROL_HAVE_ROSBAG
