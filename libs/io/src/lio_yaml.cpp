#include "earol/io/lio_yaml.hpp"

#include <sstream>
#include <vector>

#include "earol/core/so3.hpp"
#include "earol/io/yaml_reader.hpp"

namespace earol::io {

namespace {

void read_earol_section(YamlReader& y, lio::Config& c) {
  std::string mode;
  y.read("mode", mode);
  if (!mode.empty()) {
    if (mode != "earol" && mode != "baseline") y.fail("mode", "expected earol or baseline");
    c.set_additions(mode == "earol");
  }
  Eigen::Vector3d t = c.T_body_imu.translation();
  Eigen::Vector3d rpy_deg = so3::roll_pitch_yaw(c.T_body_imu.linear()) * 180.0 / kPi;
  y.read("body_imu_translation", t);
  y.read("body_imu_rpy_deg", rpy_deg);
  c.T_body_imu.translation() = t;
  c.T_body_imu.linear() = so3::from_roll_pitch_yaw(deg_to_rad(rpy_deg(0)), deg_to_rad(rpy_deg(1)),
                                                   deg_to_rad(rpy_deg(2)));
#define EAROL_LIO_KEY(name) y.read(#name, c.name)
  EAROL_LIO_KEY(lidar_time_offset_s);
  EAROL_LIO_KEY(max_range_m);
  EAROL_LIO_KEY(range_noise_std_m);
  EAROL_LIO_KEY(max_imu_gap_s);
  EAROL_LIO_KEY(gap_max_accel_mps2);
  EAROL_LIO_KEY(init_duration_s);
  EAROL_LIO_KEY(rest_gyro_max_rads);
  EAROL_LIO_KEY(rest_acc_std_max);
  EAROL_LIO_KEY(initial_yaw_rad);
  EAROL_LIO_KEY(init_pos_std_m);
  EAROL_LIO_KEY(init_rot_std_rad);
  EAROL_LIO_KEY(init_vel_std_mps);
  EAROL_LIO_KEY(init_bias_acc_std);
  EAROL_LIO_KEY(init_bias_gyro_std);
  EAROL_LIO_KEY(init_gravity_std);
  EAROL_LIO_KEY(voxel_centroids);
  EAROL_LIO_KEY(map_voxel_m);
  EAROL_LIO_KEY(map_points_per_voxel);
  EAROL_LIO_KEY(keep_global_map);
  EAROL_LIO_KEY(coarse_voxel_m);
  EAROL_LIO_KEY(map_radius_m);
  EAROL_LIO_KEY(export_voxel_m);
  EAROL_LIO_KEY(num_neighbors);
  EAROL_LIO_KEY(max_neighbor_dist_m);
  EAROL_LIO_KEY(plane_thickness_m);
  EAROL_LIO_KEY(laser_point_cov);
  EAROL_LIO_KEY(max_residual_m);
  EAROL_LIO_KEY(convergence_eps);
  EAROL_LIO_KEY(min_matches);
  EAROL_LIO_KEY(robust_kernel);
  EAROL_LIO_KEY(robust_scale_m);
  EAROL_LIO_KEY(view_consistent_map);
  EAROL_LIO_KEY(tilt_calibration);
  EAROL_LIO_KEY(tilt_lowpass_alpha);
  EAROL_LIO_KEY(tilt_online_refine);
  EAROL_LIO_KEY(bezier_deskew);
  EAROL_LIO_KEY(bezier_substeps);
  EAROL_LIO_KEY(mahalanobis_residuals);
  EAROL_LIO_KEY(degeneracy_damping);
  EAROL_LIO_KEY(degeneracy_entropy_threshold);
  EAROL_LIO_KEY(degeneracy_gamma_threshold);
  EAROL_LIO_KEY(degeneracy_min_info_translation);
  EAROL_LIO_KEY(degeneracy_min_info_rotation_m2);
  EAROL_LIO_KEY(degeneracy_lambda);
  EAROL_LIO_KEY(adaptive_voxel);
  EAROL_LIO_KEY(adaptive_eta);
  EAROL_LIO_KEY(adaptive_target_density);
  EAROL_LIO_KEY(adaptive_min_voxel_m);
  EAROL_LIO_KEY(adaptive_max_voxel_m);
  EAROL_LIO_KEY(dual_layer_map);
#undef EAROL_LIO_KEY
}

/// Read `key` when present and reject a value outside `ok`, naming file, line and key (the
/// Config's validate() would name neither the line nor the FAST-LIO key).
template <typename T, typename Ok>
void read_checked(YamlReader& y, const std::string& key, T& out, Ok ok, const char* requirement) {
  if (!y.has(key)) return;
  T value = out;
  y.read(key, value);
  if (!ok(value)) {
    std::ostringstream msg;
    msg << "must be " << requirement << ", got " << value;
    y.fail(key, msg.str());
  }
  out = value;
}

bool positive(double v) { return v > 0.0; }      // false for NaN
bool non_negative(double v) { return v >= 0.0; }  // false for NaN

/// Keys FAST-LIO files carry that have no effect here: read so that they are not unknown.
template <typename T>
void accept(YamlReader& y, const std::string& key) {
  T ignored{};
  y.read(key, ignored);
}

/// The sections of a FAST-LIO file (the top level of a ROS 1 file, `ros__parameters` of a ROS 2
/// one) onto `out`.
void read_fast_lio(YamlReader& root, LioRunConfig& out, bool ros2) {
  lio::Config& c = out.lio;
  if (ros2) {
    // What ROS 1 FAST-LIO takes from its launch file sits here in a ROS 2 parameter file.
    read_checked(root, "point_filter_num", c.point_stride, [](int n) { return n >= 1; }, ">= 1");
    read_checked(root, "max_iteration", c.max_iteration, [](int n) { return n >= 1 && n <= 50; },
                 "in [1, 50]");
    read_checked(root, "filter_size_surf", c.filter_size_surf, positive, "> 0 [m]");
    read_checked(root, "filter_size_map", c.filter_size_map, positive, "> 0 [m]");
    bool features = false;
    root.read("feature_extract_enable", features);
    if (features) {
      root.fail("feature_extract_enable",
                "feature extraction is not part of FAST-LIO2's pipeline here; set false");
    }
    accept<double>(root, "cube_side_length");
    accept<bool>(root, "runtime_pos_log_enable");
    accept<std::string>(root, "map_file_path");
    accept<bool>(root, "use_sim_time");
  }
  if (root.has("common")) {
    YamlReader y = root.child("common");
    y.read("lid_topic", out.source.lidar_topic);
    y.read("imu_topic", out.source.imu_topic);
    y.read("time_offset_lidar_to_imu", out.source.lidar_time_offset_s);
    std::string unit;
    y.read("acc_unit", unit);
    if (unit == "g") out.source.acc_unit = BagSourceConfig::AccUnit::kG;
    else if (unit == "m/s2") out.source.acc_unit = BagSourceConfig::AccUnit::kMetersPerSecond2;
    else if (unit == "auto") out.source.acc_unit = BagSourceConfig::AccUnit::kAuto;
    else if (!unit.empty()) y.fail("acc_unit", "expected g, m/s2 or auto, got '" + unit + "'");
    accept<bool>(y, "time_sync_en");
  }
  if (root.has("preprocess")) {
    YamlReader y = root.child("preprocess");
    read_checked(y, "blind", c.blind_m, non_negative, ">= 0 [m]");
    read_checked(y, "point_filter_num", c.point_stride, [](int n) { return n >= 1; }, ">= 1");
    accept<int>(y, "lidar_type");
    accept<int>(y, "scan_line");
    accept<int>(y, "scan_rate");
    accept<int>(y, "timestamp_unit");
    y.read("livox_tag_filter", out.source.livox_tag_filter);
    bool deskew = out.source.require_point_time;
    y.read("require_point_time", deskew);
    out.source.require_point_time = deskew;
  }
  if (root.has("mapping")) {
    YamlReader y = root.child("mapping");
    // Per-sample variances (FAST-LIO semantics): white noise > 0, a bias walk may be 0.
    read_checked(y, "acc_cov", c.acc_cov, positive, "> 0 [(m/s²)²]");
    read_checked(y, "gyr_cov", c.gyr_cov, positive, "> 0 [(rad/s)²]");
    read_checked(y, "b_acc_cov", c.b_acc_cov, non_negative, ">= 0 [(m/s²)²]");
    read_checked(y, "b_gyr_cov", c.b_gyr_cov, non_negative, ">= 0 [(rad/s)²]");
    read_checked(y, "filter_size_surf", c.filter_size_surf, positive, "> 0 [m]");
    read_checked(y, "filter_size_map", c.filter_size_map, positive, "> 0 [m]");
    read_checked(y, "max_iteration", c.max_iteration, [](int n) { return n >= 1 && n <= 50; },
                 "in [1, 50]");
    read_checked(y, "det_range", c.max_range_m, positive, "> 0 [m]");
    accept<double>(y, "fov_degree");
    bool est = false;
    y.read("extrinsic_est_en", est);
    if (est) y.fail("extrinsic_est_en", "online extrinsic estimation is not supported; set false");
    Eigen::Vector3d t = c.T_imu_lidar.translation();
    y.read("extrinsic_T", t);
    if (!t.allFinite()) y.fail("extrinsic_T", "expected 3 finite numbers [m]");
    std::vector<double> R;
    y.read("extrinsic_R", R);
    if (!R.empty()) {
      if (R.size() != 9) y.fail("extrinsic_R", "expected 9 numbers (row-major 3×3)");
      Eigen::Matrix3d M;
      M << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
      // Written so that NaN entries fail too.
      if (!((M * M.transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-3) ||
          !(M.determinant() > 0.0))
        y.fail("extrinsic_R", "not a rotation matrix");
      c.T_imu_lidar.linear() = so3::normalized(M);
    }
    c.T_imu_lidar.translation() = t;
  }
  if (root.has("publish")) {
    YamlReader y = root.child("publish");
    for (const std::string& k : y.keys()) accept<bool>(y, k);
  }
  if (root.has("pcd_save")) {
    YamlReader y = root.child("pcd_save");
    accept<bool>(y, "pcd_save_en");
    accept<int>(y, "interval");
  }
  if (root.has("earol")) {
    YamlReader y = root.child("earol");
    read_earol_section(y, c);
  }
}

}  // namespace

LioRunConfig load_lio_config(const std::string& path, const LioRunConfig& defaults) {
  YamlReader root = YamlReader::from_file(path);
  LioRunConfig out = defaults;
  // ROS 2 parameter files wrap the same keys as `/**: ros__parameters:` (or a node's fully
  // qualified name, which starts with '/', in place of the wildcard).
  std::string node;
  for (const std::string& k : root.keys()) {
    if (!k.empty() && k[0] == '/' && node.empty()) node = k;
  }
  if (!node.empty()) {
    YamlReader wrapper = root.child(node);
    if (!wrapper.has("ros__parameters")) {
      wrapper.fail("ros__parameters",
                   "a ROS 2 parameter file needs '" + node + ": ros__parameters:' around the keys");
    }
    YamlReader params = wrapper.child("ros__parameters");
    read_fast_lio(params, out, true);
  } else {
    read_fast_lio(root, out, false);
  }
  root.finish_all();
  root.validate([&] {
    out.lio.validate();
    out.source.validate();
  });
  return out;
}

}  // namespace earol::io
