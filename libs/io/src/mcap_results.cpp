// The odometry result as MCAP (see mcap_results.hpp): CDR encoders and ros2msg schemas of
// nav_msgs/msg/Odometry, nav_msgs/msg/Path, tf2_msgs/msg/TFMessage and an x, y, z
// sensor_msgs/msg/PointCloud2, written through McapWriter.
#include "earol/io/mcap_results.hpp"

#include <cmath>
#include <cstring>
#include <initializer_list>
#include <utility>

#include "cdr_messages.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/io/mcap.hpp"

namespace earol::io {

namespace {

// ---- ros2msg schemas: the message, then each type it uses after a "MSG:" separator ----------

const char* body_of(const std::string& type) {
  if (type == "std_msgs/Header") return "builtin_interfaces/Time stamp\nstring frame_id\n";
  if (type == "builtin_interfaces/Time") return "int32 sec\nuint32 nanosec\n";
  if (type == "geometry_msgs/Point" || type == "geometry_msgs/Vector3")
    return "float64 x\nfloat64 y\nfloat64 z\n";
  if (type == "geometry_msgs/Quaternion")
    return "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
  if (type == "geometry_msgs/Pose") return "Point position\nQuaternion orientation\n";
  if (type == "geometry_msgs/PoseStamped") return "std_msgs/Header header\nPose pose\n";
  if (type == "geometry_msgs/PoseWithCovariance") return "Pose pose\nfloat64[36] covariance\n";
  if (type == "geometry_msgs/Twist") return "Vector3 linear\nVector3 angular\n";
  if (type == "geometry_msgs/TwistWithCovariance") return "Twist twist\nfloat64[36] covariance\n";
  if (type == "geometry_msgs/Transform") return "Vector3 translation\nQuaternion rotation\n";
  if (type == "geometry_msgs/TransformStamped")
    return "std_msgs/Header header\nstring child_frame_id\nTransform transform\n";
  if (type == "sensor_msgs/PointField")
    return "uint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\n"
           "uint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n"
           "string name\nuint32 offset\nuint8  datatype\nuint32 count\n";
  return "";
}

std::string definition(const std::string& main, std::initializer_list<const char*> deps) {
  std::string out = main;
  for (const char* d : deps) {
    out += "\n================================================================================\n";
    out += std::string("MSG: ") + d + "\n" + body_of(d);
  }
  return out;
}

std::string odometry_definition() {
  return definition(
      "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
      "geometry_msgs/TwistWithCovariance twist\n",
      {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/PoseWithCovariance",
       "geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion",
       "geometry_msgs/TwistWithCovariance", "geometry_msgs/Twist", "geometry_msgs/Vector3"});
}
std::string tf_definition() {
  return definition(
      "geometry_msgs/TransformStamped[] transforms\n",
      {"geometry_msgs/TransformStamped", "std_msgs/Header", "builtin_interfaces/Time",
       "geometry_msgs/Transform", "geometry_msgs/Vector3", "geometry_msgs/Quaternion"});
}
std::string path_definition() {
  return definition("std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
                    {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/PoseStamped",
                     "geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion"});
}
std::string cloud_definition() {
  return definition(
      "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\n"
      "bool    is_bigendian\nuint32  point_step\nuint32  row_step\nuint8[] data\nbool is_dense\n",
      {"std_msgs/Header", "builtin_interfaces/Time", "sensor_msgs/PointField"});
}

// ---- CDR bodies --------------------------------------------------------------------------------

void put_pose(detail::CdrWriter& w, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.rotation());
  w.put(T.translation().x());
  w.put(T.translation().y());
  w.put(T.translation().z());
  w.put(q.x());
  w.put(q.y());
  w.put(q.z());
  w.put(q.w());
}

struct Transform {
  std::string parent, child;
  Eigen::Isometry3d T_parent_child;
};

std::vector<std::uint8_t> encode_tf(std::int64_t stamp_ns, const std::vector<Transform>& tfs) {
  detail::CdrWriter w;
  w.put<std::uint32_t>(static_cast<std::uint32_t>(tfs.size()));
  for (const Transform& t : tfs) {
    w.put_header({0, stamp_ns, t.parent});
    w.put_string(t.child);
    put_pose(w, t.T_parent_child);  // Transform: translation, rotation (same layout as Pose)
  }
  return w.take();
}

std::vector<std::uint8_t> encode_odometry(std::int64_t stamp_ns, const LioResultFrames& f,
                                          const Eigen::Isometry3d& T_odom_body) {
  detail::CdrWriter w;
  w.put_header({0, stamp_ns, f.odom});
  w.put_string(f.base_link);
  put_pose(w, T_odom_body);
  for (int i = 0; i < 36; ++i) w.put(0.0);  // pose covariance: not given
  for (int i = 0; i < 6; ++i) w.put(0.0);   // twist: not given
  for (int i = 0; i < 36; ++i) w.put(0.0);
  return w.take();
}

std::vector<std::uint8_t> encode_path(const std::vector<TumPose>& poses, const std::string& frame) {
  detail::CdrWriter w;
  w.put_header({0, ns_from_seconds(poses.back().stamp_s), frame});
  w.put<std::uint32_t>(static_cast<std::uint32_t>(poses.size()));
  for (const TumPose& p : poses) {
    w.put_header({0, ns_from_seconds(p.stamp_s), frame});
    put_pose(w, p.T);
  }
  return w.take();
}

std::vector<std::uint8_t> encode_cloud(std::int64_t stamp_ns, const std::string& frame,
                                       const std::vector<Eigen::Vector3f>& points) {
  detail::CdrWriter w;
  w.put_header({0, stamp_ns, frame});
  w.put<std::uint32_t>(1);  // height: unordered
  w.put<std::uint32_t>(static_cast<std::uint32_t>(points.size()));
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
  w.put<std::uint32_t>(static_cast<std::uint32_t>(12 * points.size()));
  w.put<std::uint32_t>(static_cast<std::uint32_t>(12 * points.size()));
  const std::size_t at = w.grow(12 * points.size());
  std::uint8_t* out = w.bytes().data() + at;
  for (const Eigen::Vector3f& p : points) {
    std::memcpy(out, p.data(), 12);
    out += 12;
  }
  w.put<std::uint8_t>(1);  // is_dense
  return w.take();
}

}  // namespace

void write_lio_result_mcap(const std::string& path, const std::vector<TumPose>& T_map_body,
                           const Eigen::Isometry3d& T_body_lidar,
                           const std::vector<Eigen::Vector3f>& map_points,
                           const LioResultFrames& frames) {
  EAROL_CHECK(!T_map_body.empty(), "result '" << path << "': no poses to write");
  EAROL_CHECK(T_body_lidar.matrix().allFinite(),
              "result '" << path << "': T_body_lidar is not finite");
  for (std::size_t i = 0; i < T_map_body.size(); ++i) {
    EAROL_CHECK(T_map_body[i].T.matrix().allFinite() && std::isfinite(T_map_body[i].stamp_s),
                "result '" << path << "': pose " << i << " is not finite");
    EAROL_CHECK(i == 0 || T_map_body[i].stamp_s >= T_map_body[i - 1].stamp_s,
                "result '" << path << "': pose " << i << " is earlier than the one before");
  }
  McapWriter w(path);
  const std::uint16_t tf_static =
      w.add_channel("/tf_static", "tf2_msgs/msg/TFMessage", tf_definition());
  const std::uint16_t tf = w.add_channel("/tf", "tf2_msgs/msg/TFMessage", tf_definition());
  const std::uint16_t odom =
      w.add_channel("/odometry", "nav_msgs/msg/Odometry", odometry_definition());
  const std::uint16_t path_ch = w.add_channel("/path", "nav_msgs/msg/Path", path_definition());
  const std::uint16_t map =
      w.add_channel("/map", "sensor_msgs/msg/PointCloud2", cloud_definition());
  auto write = [&w](std::uint16_t channel, std::int64_t t, const std::vector<std::uint8_t>& b) {
    w.write(channel, t, b.data(), b.size());
  };
  const std::int64_t t0 = ns_from_seconds(T_map_body.front().stamp_s);
  const std::int64_t t1 = ns_from_seconds(T_map_body.back().stamp_s);
  write(tf_static, t0,
        encode_tf(t0, {{frames.map, frames.odom, Eigen::Isometry3d::Identity()},
                       {frames.base_link, frames.lidar, T_body_lidar}}));
  for (const TumPose& p : T_map_body) {
    const std::int64_t t = ns_from_seconds(p.stamp_s);
    // odom coincides with map: the odometry's map frame is never corrected afterwards.
    write(tf, t, encode_tf(t, {{frames.odom, frames.base_link, p.T}}));
    write(odom, t, encode_odometry(t, frames, p.T));
  }
  write(path_ch, t1, encode_path(T_map_body, frames.map));
  write(map, t1, encode_cloud(t1, frames.map, map_points));
  w.close();
}

}  // namespace earol::io
