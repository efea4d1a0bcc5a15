#pragma once
/// \file
/// YAML → `earol::lio::Config` and the bag source, in FAST-LIO's file layout where the keys
/// mean the same thing, plus an `earol:` section for everything FAST-LIO does not have.
///
///   common:     lid_topic, imu_topic, time_offset_lidar_to_imu [s] (IMU clock − LiDAR
///               clock, as FAST-LIO: added to LiDAR stamps), acc_unit (g | m/s2 | auto)
///   preprocess: blind [m], point_filter_num, livox_tag_filter (earol's: true (default)
///               drops CustomMsg points with tag bits 4–5 = 10 or 11, as FAST-LIO); lidar_type, scan_line, scan_rate,
///               timestamp_unit are accepted (the bag reader detects the format itself)
///   mapping:    acc_cov [(m/s²)²], gyr_cov [(rad/s)²], b_acc_cov, b_gyr_cov (per-sample
///               variances, FAST-LIO semantics), extrinsic_T [m] (LiDAR in the IMU frame),
///               extrinsic_R (row-major 3×3, R_imu_lidar), filter_size_surf [m],
///               filter_size_map [m], max_iteration, det_range [m] (max range);
///               fov_degree and extrinsic_est_en (must be false) are accepted
///   publish:, pcd_save:   accepted and ignored (ROS-side switches)
///   earol:      any lio::Config field by its C++ name (e.g. bezier_deskew: false),
///               body_imu_translation [m], body_imu_rpy_deg [deg] (T_body_imu), mode (earol |
///               baseline: the flag set to start from)
/// A ROS 2 parameter file (FAST-LIO's ROS 2 branch) wraps the same sections in
/// `/**: ros__parameters:` and has point_filter_num, max_iteration, filter_size_surf and
/// filter_size_map at that level (feature_extract_enable must be false; cube_side_length,
/// runtime_pos_log_enable, map_file_path and use_sim_time are accepted).
/// Unknown keys are errors naming the file and key.

#include <string>

#include "earol/io/bag_reader.hpp"
#include "earol/lio/config.hpp"

namespace earol::io {

struct LioRunConfig {
  lio::Config lio;
  BagSourceConfig source;
};

/// Reads `path` on top of `defaults`; validates the result.
LioRunConfig load_lio_config(const std::string& path, const LioRunConfig& defaults);

}  // namespace earol::io
