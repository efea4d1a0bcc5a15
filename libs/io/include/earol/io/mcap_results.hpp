#pragma once
/// \file
/// An odometry result as an MCAP file a viewer opens as it is (RViz through `ros2 bag play`,
/// Foxglove directly): the trajectory as nav_msgs/msg/Odometry and tf, the path as
/// nav_msgs/msg/Path and the map as sensor_msgs/msg/PointCloud2, in the frames REP 105 names.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "earol/io/tum.hpp"

namespace earol::io {

/// Frame names of the result (REP 105: map → odom → base_link → the sensor).
struct LioResultFrames {
  std::string map = "map";              ///< the odometry's gravity-levelled map frame
  std::string odom = "odom";            ///< equal to map here (no loop closure moves it)
  std::string base_link = "base_link";  ///< the vehicle body
  std::string lidar = "livox_frame";    ///< the LiDAR, as the MID360 driver names it
};

/// Writes `path` (MCAP, CDR messages, ros2msg schemas) with
///   /tf_static  tf2_msgs/msg/TFMessage: map → odom (identity), base_link → lidar (T_body_lidar)
///   /tf         tf2_msgs/msg/TFMessage: odom → base_link, one per pose
///   /odometry   nav_msgs/msg/Odometry: pose of base_link in odom, one per pose (no twist)
///   /path       nav_msgs/msg/Path: every pose in map, once at the last stamp
///   /map        sensor_msgs/msg/PointCloud2: `map_points` (x, y, z float32) in map, once
/// Throws earol::Error for an empty or unsorted trajectory, non-finite values or a file that
/// cannot be written.
void write_lio_result_mcap(const std::string& path, const std::vector<TumPose>& T_map_body,
                           const Eigen::Isometry3d& T_body_lidar,
                           const std::vector<Eigen::Vector3f>& map_points,
                           const LioResultFrames& frames = {});

}  // namespace earol::io
