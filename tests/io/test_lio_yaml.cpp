// FAST-LIO-style YAML → lio::Config and the bag source: the keys FAST-LIO shares mean the same
// thing and keep their units; bad files are rejected with file:line: key in the message.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/data_dir.hpp"
#include "earol/core/error.hpp"
#include "earol/io/lio_yaml.hpp"

namespace {

using earol::io::LioRunConfig;
using earol::io::load_lio_config;

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("earol_lio_yaml_" + name + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

/// The message of the earol::Error that loading `text` throws ("" when it loads).
std::string load_error(const std::string& name, const std::string& text) {
  const std::string path = write_temp(name, text);
  try {
    load_lio_config(path, LioRunConfig{});
  } catch (const earol::Error& e) {
    return e.what();
  }
  return "";
}

/// The error names the file, the line and the qualified key.
void expect_error_at(const std::string& name, const std::string& text, int line,
                     const std::string& key) {
  const std::string path = write_temp(name, text);
  const std::string err = load_error(name, text);
  ASSERT_FALSE(err.empty()) << name << ": loaded without error";
  EXPECT_NE(err.find(path + ":" + std::to_string(line) + ":"), std::string::npos)
      << name << ": " << err;
  EXPECT_NE(err.find(key), std::string::npos) << name << ": " << err;
}

// FAST-LIO's MID360 file (config/mid360.yaml of FAST_LIO) with the launch-file parameters
// filter_size_surf / filter_size_map / max_iteration under mapping, values off every default.
const char* kFastLioYaml = R"(common:
    lid_topic:  "/livox/lidar_192_168_1_3"
    imu_topic:  "/livox/imu_192_168_1_3"
    time_sync_en: false
    time_offset_lidar_to_imu: 0.0
preprocess:
    lidar_type: 1
    scan_line: 4
    blind: 0.5
mapping:
    acc_cov: 0.2
    gyr_cov: 0.05
    b_acc_cov: 0.0002
    b_gyr_cov: 0.00005
    fov_degree: 360
    det_range: 80.0
    extrinsic_est_en: false
    extrinsic_T: [ -0.011, -0.02329, 0.04412 ]
    extrinsic_R: [ 0, -1, 0,
                   1, 0, 0,
                   0, 0, 1 ]
    filter_size_surf: 0.4
    filter_size_map: 0.25
    max_iteration: 3
publish:
    path_en: false
    scan_publish_en: true
    dense_publish_en: true
    scan_bodyframe_pub_en: true
pcd_save:
    pcd_save_en: true
    interval: -1
)";

TEST(LioYaml, FastLioFileMapsOntoTheConfigWithItsUnits) {
  const LioRunConfig defaults;
  const LioRunConfig rc = load_lio_config(write_temp("fastlio", kFastLioYaml), defaults);
  EXPECT_EQ(rc.source.lidar_topic, "/livox/lidar_192_168_1_3");
  EXPECT_EQ(rc.source.imu_topic, "/livox/imu_192_168_1_3");
  EXPECT_DOUBLE_EQ(rc.source.lidar_time_offset_s, 0.0);
  EXPECT_DOUBLE_EQ(rc.lio.blind_m, 0.5);  // [m]
  // FAST-LIO semantics: per-sample variances, taken as they are (no density conversion).
  EXPECT_DOUBLE_EQ(rc.lio.acc_cov, 0.2);
  EXPECT_DOUBLE_EQ(rc.lio.gyr_cov, 0.05);
  EXPECT_DOUBLE_EQ(rc.lio.b_acc_cov, 0.0002);
  EXPECT_DOUBLE_EQ(rc.lio.b_gyr_cov, 0.00005);
  EXPECT_DOUBLE_EQ(rc.lio.max_range_m, 80.0);  // det_range [m]
  EXPECT_DOUBLE_EQ(rc.lio.filter_size_surf, 0.4);
  EXPECT_DOUBLE_EQ(rc.lio.filter_size_map, 0.25);
  EXPECT_EQ(rc.lio.max_iteration, 3);

  // extrinsic_T is the LiDAR's position in the IMU frame [m]; extrinsic_R is row-major
  // R_imu_lidar (FAST-LIO's Lidar_R_wrt_IMU): here +90° about z, so the LiDAR's x axis is
  // the IMU's y axis. A transposed read would map x to −y.
  const Eigen::Vector3d t(-0.011, -0.02329, 0.04412);
  EXPECT_TRUE(rc.lio.T_imu_lidar.translation().isApprox(t, 1e-12));
  const Eigen::Matrix3d R_expected =
      Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(rc.lio.T_imu_lidar.linear().isApprox(R_expected, 1e-9))
      << rc.lio.T_imu_lidar.linear();
  const Eigen::Vector3d p_lidar(1.0, 0.0, 0.0);
  EXPECT_TRUE((rc.lio.T_imu_lidar * p_lidar).isApprox(Eigen::Vector3d(0.0, 1.0, 0.0) + t, 1e-9));

  // What the file does not set keeps the caller's defaults.
  EXPECT_TRUE(rc.lio.T_body_imu.isApprox(defaults.lio.T_body_imu));
  EXPECT_EQ(rc.lio.point_stride, defaults.lio.point_stride);
  EXPECT_EQ(rc.lio.bezier_deskew, defaults.lio.bezier_deskew);
  EXPECT_EQ(rc.source.require_point_time, defaults.source.require_point_time);
}

// FAST-LIO's ROS 2 branch (config/mid360.yaml): the same sections inside
// `/**: ros__parameters:`, with the former launch-file parameters at that level. The values are
// those of kFastLioYaml, so both files must give the same configuration.
const char* kFastLioRos2Yaml = R"(/**:
    ros__parameters:
        feature_extract_enable: false
        point_filter_num: 3
        max_iteration: 3
        filter_size_surf: 0.4
        filter_size_map: 0.25
        cube_side_length: 1000.0
        runtime_pos_log_enable: false
        map_file_path: "./test.pcd"

        common:
            lid_topic:  "/livox/lidar_192_168_1_3"
            imu_topic:  "/livox/imu_192_168_1_3"
            time_sync_en: false
            time_offset_lidar_to_imu: 0.0

        preprocess:
            lidar_type: 1
            scan_line: 4
            blind: 0.5
            timestamp_unit: 3
            scan_rate: 10

        mapping:
            acc_cov: 0.2
            gyr_cov: 0.05
            b_acc_cov: 0.0002
            b_gyr_cov: 0.00005
            fov_degree: 360.0
            det_range: 80.0
            extrinsic_est_en: false
            extrinsic_T: [ -0.011, -0.02329, 0.04412 ]
            extrinsic_R: [ 0., -1., 0.,
                           1., 0., 0.,
                           0., 0., 1. ]

        publish:
            path_en: true
            map_en: true
            scan_publish_en: true
            dense_publish_en: false
            scan_bodyframe_pub_en: true

        pcd_save:
            pcd_save_en: true
            interval: -1
)";

TEST(LioYaml, FastLioRos2FileLoadsLikeTheRos1One) {
  const LioRunConfig defaults;
  const LioRunConfig ros1 = load_lio_config(write_temp("fastlio_ros1", kFastLioYaml), defaults);
  const LioRunConfig ros2 = load_lio_config(write_temp("fastlio_ros2", kFastLioRos2Yaml), defaults);
  EXPECT_EQ(ros2.source.lidar_topic, ros1.source.lidar_topic);
  EXPECT_EQ(ros2.source.imu_topic, ros1.source.imu_topic);
  EXPECT_EQ(ros2.source.lidar_time_offset_s, ros1.source.lidar_time_offset_s);
  EXPECT_EQ(ros2.lio.blind_m, ros1.lio.blind_m);
  EXPECT_EQ(ros2.lio.acc_cov, ros1.lio.acc_cov);
  EXPECT_EQ(ros2.lio.gyr_cov, ros1.lio.gyr_cov);
  EXPECT_EQ(ros2.lio.b_acc_cov, ros1.lio.b_acc_cov);
  EXPECT_EQ(ros2.lio.b_gyr_cov, ros1.lio.b_gyr_cov);
  EXPECT_EQ(ros2.lio.max_range_m, ros1.lio.max_range_m);
  EXPECT_EQ(ros2.lio.filter_size_surf, 0.4);
  EXPECT_EQ(ros2.lio.filter_size_map, 0.25);
  EXPECT_EQ(ros2.lio.max_iteration, 3);
  EXPECT_EQ(ros2.lio.point_stride, 3);  // point_filter_num at the ros__parameters level
  EXPECT_NE(ros2.lio.point_stride, defaults.lio.point_stride);
  EXPECT_TRUE(ros2.lio.T_imu_lidar.isApprox(ros1.lio.T_imu_lidar, 1e-15));
  EXPECT_NE(ros2.lio.acc_cov, defaults.lio.acc_cov);

  // A node's fully qualified name in place of the wildcard works the same way.
  std::string named = kFastLioRos2Yaml;
  named.replace(0, 3, "/laser_mapping");
  const LioRunConfig by_name = load_lio_config(write_temp("fastlio_named", named), defaults);
  EXPECT_EQ(by_name.lio.acc_cov, ros1.lio.acc_cov);
}

TEST(LioYaml, OnlyTheKeysOfTheFileChangeTheDefaults) {
  LioRunConfig defaults;
  defaults.lio.acc_cov = 0.7;
  defaults.lio.max_iteration = 7;
  const LioRunConfig rc =
      load_lio_config(write_temp("partial", "mapping:\n  gyr_cov: 0.3\n"), defaults);
  EXPECT_DOUBLE_EQ(rc.lio.gyr_cov, 0.3);
  EXPECT_DOUBLE_EQ(rc.lio.acc_cov, 0.7);
  EXPECT_EQ(rc.lio.max_iteration, 7);
}

TEST(LioYaml, LivoxTagFilterIsOnByDefaultAndAPreprocessKey) {
  EXPECT_TRUE(LioRunConfig{}.source.livox_tag_filter);
  const LioRunConfig off =
      load_lio_config(write_temp("tags_off", "preprocess:\n  livox_tag_filter: false\n"), {});
  EXPECT_FALSE(off.source.livox_tag_filter);
  const LioRunConfig kept = load_lio_config(write_temp("tags_default", "preprocess:\n  blind: 0.3\n"), {});
  EXPECT_TRUE(kept.source.livox_tag_filter);
}

TEST(LioYaml, ShippedConfigsLoad) {
  for (const char* name : {"mid360_tilted", "mid360_upright", "fastlio_baseline"}) {
    const std::string path =
        earol::testing::source_dir() + "/config/lio/" + std::string(name) + ".yaml";
    LioRunConfig rc;
    EXPECT_NO_THROW(rc = load_lio_config(path, LioRunConfig{})) << path;
    EXPECT_EQ(rc.source.lidar_topic, "/livox/lidar") << path;
  }
  const LioRunConfig baseline = load_lio_config(
      earol::testing::source_dir() + "/config/lio/fastlio_baseline.yaml", LioRunConfig{});
  EXPECT_FALSE(baseline.lio.bezier_deskew);  // earol: mode: baseline
  EXPECT_FALSE(baseline.lio.degeneracy_damping);
  EXPECT_FALSE(baseline.lio.robust_kernel);  // every addition, including the Cauchy kernel
  EXPECT_FALSE(baseline.lio.view_consistent_map);
}

TEST(LioYaml, TheViewConsistentMapIsAKey) {
  const LioRunConfig rc =
      load_lio_config(write_temp("view", "earol:\n  view_consistent_map: false\n"), LioRunConfig{});
  EXPECT_FALSE(rc.lio.view_consistent_map);
  EXPECT_TRUE(rc.lio.robust_kernel);  // the others keep their defaults
}

TEST(LioYaml, TheScanVoxelRepresentativeIsAKey) {
  EXPECT_TRUE(LioRunConfig{}.lio.voxel_centroids);  // FAST-LIO2's centroids by default
  const LioRunConfig rc =
      load_lio_config(write_temp("centroids", "earol:\n  voxel_centroids: false\n"), LioRunConfig{});
  EXPECT_FALSE(rc.lio.voxel_centroids);
}

/// A file that must be rejected: its text, the line and the key the message must name.
struct BadFile {
  std::string name, yaml;
  int line;
  std::string key;
};

void expect_errors(const std::vector<BadFile>& files) {
  for (const BadFile& f : files) expect_error_at(f.name, f.yaml, f.line, f.key);
}

TEST(LioYaml, Ros2FileErrorsNameTheKeyUnderRosParameters) {
  expect_errors({
      {"ros2_unknown", "/**:\n  ros__parameters:\n    mapping:\n      acc_covv: 0.1\n", 4,
       "/**.ros__parameters.mapping.acc_covv"},
      {"ros2_unknown_top", "/**:\n  ros__parameters:\n    filter_size: 0.1\n", 3,
       "/**.ros__parameters.filter_size"},
      {"ros2_features", "/**:\n  ros__parameters:\n    feature_extract_enable: true\n", 3,
       "feature_extract_enable"},
      {"ros2_no_params", "/**:\n  common:\n    lid_topic: /a\n", 2, "ros__parameters"},
  });
}

TEST(LioYaml, UnknownKeysNameFileLineAndKey) {
  expect_errors({
      {"unknown_mapping", "mapping:\n  acc_cov: 0.1\n  filter_size_srf: 0.5\n", 3,
       "mapping.filter_size_srf"},
      {"unknown_common", "common:\n  lid_topic: /a\n  lidar_topic: /b\n", 3, "common.lidar_topic"},
      {"unknown_section", "preprocess:\n  blind: 0.3\nmaping:\n  acc_cov: 0.1\n", 3, "maping"},
      {"unknown_earol", "earol:\n  bezier_deskw: false\n", 2, "earol.bezier_deskw"},
  });
}

TEST(LioYaml, WrongTypesNameFileLineAndKey) {
  expect_errors({
      {"type_cov", "mapping:\n  acc_cov: high\n", 2, "mapping.acc_cov"},
      {"type_iter", "mapping:\n  max_iteration: 2.5\n", 2, "mapping.max_iteration"},
      {"type_blind", "preprocess:\n  blind: [0.3]\n", 2, "preprocess.blind"},
      {"type_topic", "common:\n  imu_topic: [a, b]\n", 2, "common.imu_topic"},
      {"type_T", "mapping:\n  extrinsic_T: [0.1, 0.2]\n", 2, "mapping.extrinsic_T"},
      {"type_R", "mapping:\n  extrinsic_R: identity\n", 2, "mapping.extrinsic_R"},
      {"type_section", "mapping: 3\n", 1, "mapping"},
      {"type_flag", "earol:\n  bezier_deskew: maybe\n", 2, "earol.bezier_deskew"},
  });
}

TEST(LioYaml, ExtrinsicsMustBeANineElementRotationAndAFiniteTranslation) {
  expect_errors({
      {"r3", "mapping:\n  extrinsic_T: [0, 0, 0]\n  extrinsic_R: [1, 0, 0]\n", 3,
       "mapping.extrinsic_R"},
      // A reflection (det −1), a scaled matrix and NaN entries are not rotations.
      {"r_reflect", "mapping:\n  extrinsic_R: [1, 0, 0, 0, 1, 0, 0, 0, -1]\n", 2,
       "mapping.extrinsic_R"},
      {"r_scaled", "mapping:\n  extrinsic_R: [2, 0, 0, 0, 2, 0, 0, 0, 2]\n", 2,
       "mapping.extrinsic_R"},
      {"r_nan", "mapping:\n  extrinsic_R: [.nan, 0, 0, 0, 1, 0, 0, 0, 1]\n", 2,
       "mapping.extrinsic_R"},
      {"t_inf", "mapping:\n  extrinsic_T: [0, .inf, 0]\n", 2, "mapping.extrinsic_T"},
  });
}

TEST(LioYaml, NegativeOrNonFiniteCovariancesNameFileLineAndKey) {
  std::vector<BadFile> files;
  for (const std::string k : {"acc_cov", "gyr_cov", "b_acc_cov", "b_gyr_cov"}) {
    files.push_back({"neg_" + k, "mapping:\n  max_iteration: 3\n  " + k + ": -0.01\n", 3,
                     "mapping." + k});
    files.push_back({"nan_" + k, "mapping:\n  " + k + ": .nan\n", 2, "mapping." + k});
  }
  // White noise must be positive; a zero bias walk (a constant bias) is allowed.
  files.push_back({"zero_acc", "mapping:\n  acc_cov: 0\n", 2, "mapping.acc_cov"});
  expect_errors(files);
  EXPECT_EQ(load_error("zero_bias", "mapping:\n  b_acc_cov: 0\n  b_gyr_cov: 0.0\n"), "");
}

TEST(LioYaml, OtherOutOfRangeValuesNameTheirKey) {
  expect_errors({
      {"neg_blind", "preprocess:\n  blind: -0.1\n", 2, "preprocess.blind"},
      {"zero_stride", "preprocess:\n  point_filter_num: 0\n", 2, "preprocess.point_filter_num"},
      {"zero_surf", "mapping:\n  filter_size_surf: 0\n", 2, "mapping.filter_size_surf"},
      {"neg_map", "mapping:\n  filter_size_map: -0.3\n", 2, "mapping.filter_size_map"},
      {"zero_iter", "mapping:\n  max_iteration: 0\n", 2, "mapping.max_iteration"},
      {"neg_range", "mapping:\n  det_range: -5\n", 2, "mapping.det_range"},
      {"est_on", "mapping:\n  extrinsic_est_en: true\n", 2, "mapping.extrinsic_est_en"},
      {"acc_unit", "common:\n  acc_unit: furlongs\n", 2, "common.acc_unit"},
  });
}

TEST(LioYaml, MissingFileAndBrokenYamlAreErrors) {
  try {
    load_lio_config("/nonexistent/lio.yaml", LioRunConfig{});
    ADD_FAILURE() << "no error for a missing file";
  } catch (const earol::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/lio.yaml"), std::string::npos) << e.what();
  }
  expect_error_at("broken", "mapping:\n  acc_cov: [0.1\n", 3, "not valid YAML");
}

}  // namespace
