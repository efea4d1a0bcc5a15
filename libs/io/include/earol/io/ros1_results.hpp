#pragma once
/// \file
/// An odometry result as a ROS 1 bag (`earol lio --format ros1`): the same topics, frames and
/// messages as write_lio_result_mcap(), in ROS 1 serialization with full message definitions,
/// so that `rosbag info`, python3-rosbag, rqt_bag and RViz (through `rosbag play`) read it.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "earol/io/mcap_results.hpp"
#include "earol/io/tum.hpp"

namespace earol::io {

/// Writes `path` (ROS 1 bag) with
///   /tf_static  tf2_msgs/TFMessage: map → odom (identity), base_link → lidar (T_body_lidar)
///   /tf         tf2_msgs/TFMessage: odom → base_link, one per pose
///   /odometry   nav_msgs/Odometry: pose of base_link in odom, one per pose (no twist)
///   /path       nav_msgs/Path: every pose in map, once at the last stamp
///   /map        sensor_msgs/PointCloud2: `map_points` (x, y, z float32) in map, once
/// Throws earol::Error for an empty or unsorted trajectory, non-finite values, stamps a ROS 1
/// time cannot hold (< 0 or ≥ 4e9 s), a file that cannot be written, or a build without
/// librosbag.
void write_lio_result_bag(const std::string& path, const std::vector<TumPose>& T_map_body,
                          const Eigen::Isometry3d& T_body_lidar,
                          const std::vector<Eigen::Vector3f>& map_points,
                          const LioResultFrames& frames = {});

}  // namespace earol::io
