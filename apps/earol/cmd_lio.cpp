// `earol lio --bag X.bag [--config FILE] --out DIR`: run the LiDAR-inertial odometry over a
// ROS 1 bag as fast as it goes and write DIR/trajectory.tum (T_world_body), DIR/map.pcd (the
// separate downsampled global map) and DIR/stats.json.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "app_common.hpp"
#include "earol/core/error.hpp"
#include "earol/io/lio_yaml.hpp"
#include "earol/io/pcd.hpp"
#include "earol/io/rosbag.hpp"
#include "earol/io/tum.hpp"
#include "earol/io/vehicle_config.hpp"
#include "earol/lio/odometry.hpp"
#include "earol/lio/run_recorder.hpp"

namespace earol::app {

/// Peak resident set size of this process [MB] (VmHWM of /proc/self/status; 0 if unknown).
double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      double kb = 0.0;
      in >> kb;
      return kb / 1024.0;
    }
    std::string rest;
    std::getline(in, rest);
  }
  return 0.0;
}

/// lio::Config of a vehicle (extrinsics and sensor noise) in a mode. Shared with
/// cmd_bench_localization.cpp (same executable).
lio::Config lio_config_for(const VehicleConfig& vehicle, const std::string& mode) {
  EAROL_CHECK(mode == "earol" || mode == "baseline",
              "--mode must be earol or baseline, got '" << mode << "'");
  lio::Config c = mode == "earol" ? lio::Config::earol() : lio::Config::baseline();
  c.apply_vehicle(vehicle);
  return c;
}

/// The stats.json fields of a run (DESIGN.md names). Shared with cmd_bench_localization.cpp.
nlohmann::json lio_stats_json(const lio::Odometry& odom, const lio::RunRecorder& rec) {
  const lio::OdometryStats& s = odom.stats();
  nlohmann::json j;
  j["scans"] = s.scans_processed;
  j["ms_per_scan_median"] = rec.ms_per_scan_median();
  j["ms_per_scan_p99"] = rec.ms_per_scan_p99();
  j["degenerate_scans"] = s.degenerate_scans;
  j["peak_rss_mb"] = peak_rss_mb();
  j["trajectory_poses"] = rec.trajectory().size();
  j["empty_scans"] = s.empty_scans;
  j["scans_too_few_matches"] = s.scans_too_few_matches;
  j["scans_skipped_uninitialised"] = s.scans_skipped_uninitialised;
  j["scans_out_of_order"] = s.scans_out_of_order;
  j["nonfinite_points"] = s.nonfinite_points;
  j["imu_samples"] = s.imu_samples;
  j["imu_out_of_order"] = s.imu_out_of_order;
  j["imu_nonfinite"] = s.imu_nonfinite;
  j["imu_gaps"] = s.imu_gaps;
  j["imu_max_gap_s"] = s.imu_max_gap_s;
  j["clock_jumps"] = s.clock_jumps;
  j["rest_detected"] = s.rest_detected;
  j["diverged"] = rec.diverged();
  j["max_position_std_m"] = rec.max_position_std_m();
  j["mean_abs_residual_m"] = rec.mean_abs_residual_m();
  j["mean_scan_voxel_m"] = rec.mean_voxel_size_m();
  j["matching_map_voxels"] = odom.matching_map().num_voxels();
  const Eigen::Vector3d rpy = so3::roll_pitch_yaw(odom.T_body_imu().linear()) * 180.0 / kPi;
  j["T_body_imu_rpy_deg"] = {rpy.x(), rpy.y(), rpy.z()};
  return j;
}

/// Writes trajectory.tum and map.pcd of a run into `dir`.
void write_lio_outputs(const std::string& dir, const lio::Odometry& odom,
                       const lio::RunRecorder& rec) {
  std::filesystem::create_directories(dir);
  std::vector<io::TumPose> poses;
  for (const lio::StampedBodyPose& p : rec.trajectory()) poses.push_back({p.stamp_s, p.T_world_body});
  io::write_tum(dir + "/trajectory.tum", poses);
  std::vector<Eigen::Vector3f> map;
  for (const Eigen::Vector3d& p : odom.global_map_points()) map.push_back(p.cast<float>());
  if (!map.empty()) io::write_pcd(dir + "/map.pcd", map);
}

void add_lio_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* cmd = app.add_subcommand("lio", "Run the LiDAR-inertial odometry over a ROS 1 bag");
  struct Options {
    std::string bag, config, out, json, platform, mount = "tilted", mode = "earol";
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--bag", o->bag, "ROS 1 bag with IMU and LiDAR topics")->required();
  cmd->add_option("--config", o->config,
                  "LIO YAML (FAST-LIO keys + earol section, e.g. config/lio/mid360_tilted.yaml)");
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_option("--platform", o->platform, "platform YAML for the extrinsics (config/platform.yaml)");
  cmd->add_option("--mount", o->mount, "LiDAR mount when no platform file is given")
      ->check(CLI::IsMember({"tilted", "upright"}));
  cmd->add_option("--mode", o->mode, "earol (paper additions on) or baseline (FAST-LIO2-equivalent)")
      ->check(CLI::IsMember({"earol", "baseline"}));
  cmd->add_option("--json", o->json, "also write stats.json's content here");
  cmd->callback([&runner, o] {
    runner.run = [o] {
      VehicleConfig vehicle;
      if (!o->platform.empty()) {
        vehicle = io::load_vehicle_config(o->platform);
      } else {
        vehicle.lidar.mount = lidar_mount_from_string(o->mount);
      }
      io::LioRunConfig rc;
      rc.lio = lio_config_for(vehicle, o->mode);
      if (!o->config.empty()) rc = io::load_lio_config(o->config, rc);
      rc.lio.validate();

      lio::Odometry odom(rc.lio);
      lio::RunRecorder rec;
      rec.attach(odom);
      Progress progress("lio");
      double first_stamp = -1.0;
      auto on_imu = [&](const ImuSample& s) { odom.push_imu(s); };
      auto on_scan = [&](const LidarScan& scan) {
        odom.push_scan(scan);
        if (first_stamp < 0.0) first_stamp = scan.stamp_s;
        if (rec.scans() % 10 == 0) {
          char detail[96];
          std::snprintf(detail, sizeof detail, "%d scans, %.1f s of data, %.1f ms/scan median",
                        rec.scans(), scan.stamp_s - first_stamp, rec.ms_per_scan_median());
          progress.update(0.0, detail);
        }
      };
      const io::BagReadReport report = io::read_bag(o->bag, rc.source, on_imu, on_scan);
      write_lio_outputs(o->out, odom, rec);
      nlohmann::json stats = lio_stats_json(odom, rec);
      stats["bag"] = o->bag;
      stats["imu_messages"] = report.imu_messages;
      stats["lidar_messages"] = report.lidar_messages;
      stats["skipped_messages"] = report.skipped_messages;
      stats["truncated"] = report.truncated;
      stats["stop_reason"] = report.stop_reason;
      stats["acc_in_g"] = report.acc_in_g;
      stats["lidar_type"] = report.lidar_type;
      write_json(o->out + "/stats.json", stats);
      if (!o->json.empty()) write_json(o->json, stats);
      char detail[128];
      std::snprintf(detail, sizeof detail, "%d scans, %.2f ms/scan median, %d degenerate",
                    odom.stats().scans_processed, rec.ms_per_scan_median(),
                    odom.stats().degenerate_scans);
      progress.done(detail);
      if (report.truncated) {
        std::fprintf(stderr, "lio: bag truncated: %s (processed what was readable)\n",
                     report.stop_reason.c_str());
      }
      return kExitOk;
    };
  });
}

}  // namespace earol::app
