// `earol lio --bag X [--config FILE] --out DIR`: run the LiDAR-inertial odometry over a
// recording (ROS 1 bag, rosbag2 folder, .db3 or .mcap) as fast as it goes and write
// DIR/trajectory.tum (T_world_body), DIR/map.pcd (the separate downsampled global map),
// DIR/stats.json and DIR/result.mcap (trajectory, tf, path and map for viewers; DIR/result.bag
// with --format ros1).
// Exit status: 0 for a run that kept track, 1 (kExitFailure) for a run that diverged or lost
// track (every output is still written; stats.json says why in `stop_reason`), 2 for bad input.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "app_common.hpp"
#include "earol/io/bag_reader.hpp"
#include "earol/io/lio_yaml.hpp"
#include "earol/io/mcap_results.hpp"
#include "earol/io/ros1_results.hpp"
#include "earol/io/rosbag.hpp"
#include "earol/io/vehicle_config.hpp"
#include "earol/lio/odometry.hpp"
#include "earol/lio/run_recorder.hpp"
#include "lio_run.hpp"
#include "mount_check.hpp"
#include "run_status.hpp"
#include "site_map_session.hpp"

namespace earol::app {

void add_lio_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* cmd =
      app.add_subcommand("lio", "Run the LiDAR-inertial odometry over a ROS 1 or ROS 2 recording");
  struct Options {
    std::string bag, config, out, json, platform, mount = "tilted", mode = "earol",
                format = "mcap", save_map, load_map;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--bag", o->bag,
                  "recording with IMU and LiDAR topics: ROS 1 bag, rosbag2 folder, .db3 or .mcap "
                  "(told by content)")
      ->required();
  cmd->add_option("--config", o->config,
                  "LIO YAML (FAST-LIO keys + earol section, e.g. config/lio/mid360_tilted.yaml)");
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_option("--platform", o->platform,
                  "platform YAML for the extrinsics (config/platform.yaml)");
  cmd->add_option("--mount", o->mount, "LiDAR mount when no platform file is given")
      ->check(CLI::IsMember({"tilted", "upright"}));
  cmd->add_option("--mode", o->mode,
                  "earol (paper additions on) or baseline (FAST-LIO2-equivalent)")
      ->check(CLI::IsMember({"earol", "baseline"}));
  cmd->add_option("--format", o->format,
                  "result file for viewers: mcap (DIR/result.mcap, ROS 2) or ros1 (DIR/result.bag)")
      ->check(CLI::IsMember({"mcap", "ros1"}));
  cmd->add_option("--json", o->json, "also write stats.json's content here");
  cmd->add_option("--save-map", o->save_map,
                  "write the site map (keyframes, descriptors, map, pose graph) to DIR");
  cmd->add_option("--load-map", o->load_map,
                  "start in the site map in DIR: relocalize once in flight, write poses in its frame");
  cmd->footer(
      "Exit status: 0 when the run kept track; 1 when it diverged or lost track (position std "
      "> 10 m, speed > 50 m/s, > 10 km from the start, or > 5 s without a LiDAR update; the "
      "outputs are still written and stats.json has diverged: true and stop_reason); 2 for bad "
      "input.");
  cmd->callback([&runner, o] {
    runner.run = [o] {
      VehicleConfig vehicle;
      if (!o->platform.empty()) {
        vehicle = io::load_vehicle_config(o->platform);
      } else {
        vehicle.lidar.mount = lidar_mount_from_string(o->mount);
      }
      io::LioRunConfig rc;
      rc.lio = lio_config_for_mode(vehicle, o->mode);
      if (!o->config.empty()) rc = io::load_lio_config(o->config, rc);
      rc.lio.validate();

      lio::Odometry odom(rc.lio);
      lio::RunRecorder rec;
      RunStatus status;
      // --save-map / --load-map: site_map_session.hpp.
      const Eigen::Isometry3d T_body_lidar0 = odom.T_body_imu() * rc.lio.T_imu_lidar;
      std::optional<SiteMapRecorder> site_out;
      std::optional<SiteMapLocalizer> site_in;
      if (!o->save_map.empty()) site_out.emplace(site_relocalizer_config(T_body_lidar0));
      if (!o->load_map.empty()) site_in.emplace(o->load_map, vehicle.lidar, T_body_lidar0);
      odom.set_scan_callback([&](const lio::ScanResult& r, const OdometryState& s) {
        rec.record(r, s, odom.T_world_map(), odom.T_body_imu());  // with the levelling: trajectory_map.tum
        status.record(r, s);
        if (site_out) site_out->on_scan(r, s, odom.last_scan_world());
        if (site_in) site_in->on_scan(r, s, odom.last_scan_world());
      });
      // Progress by message index: the recording's index says how many IMU and LiDAR messages
      // there are (unknown for an unindexed or cut file: then only counts are shown).
      const std::optional<std::size_t> total_messages =
          io::open_bag(o->bag)->message_count({rc.source.imu_topic, rc.source.lidar_topic});
      std::optional<Progress> progress(std::in_place, "lio");
      std::size_t messages = 0, scans_read = 0;
      double first_stamp = -1.0, last_stamp = -1.0;
      auto report_progress = [&](bool is_scan) {
        ++messages;
        if (is_scan) ++scans_read;
        const bool known = total_messages && *total_messages > 0;
        const double fraction = known ? static_cast<double>(messages) / *total_messages : 0.0;
        if (known ? !progress->would_redraw(fraction) : !is_scan || scans_read % 10 != 0) return;
        char detail[96];
        std::snprintf(detail, sizeof detail, "%d scans, %.1f s of data, %.1f ms/scan median",
                      rec.scans(), first_stamp < 0.0 ? 0.0 : last_stamp - first_stamp,
                      rec.ms_per_scan_median());
        if (known) {
          progress->update(fraction, detail);
        } else {
          progress->show(detail);
        }
      };
      double last_imu_stamp = -1.0;
      // The first second of IMU samples tells the mount; a contradicting one is refused there.
      std::vector<ImuSample> first_second;
      std::optional<MountCheck> mount_check;
      auto on_imu = [&](const ImuSample& s) {
        if (!mount_check) {
          if (first_second.empty() || s.stamp_s - first_second.front().stamp_s < 1.0) {
            first_second.push_back(s);
          } else {
            mount_check = check_mount_at_rest(first_second, vehicle);
            refuse_contradicting_mount(*mount_check, vehicle.lidar.mount);
          }
        }
        odom.push_imu(s);
        last_imu_stamp = s.stamp_s;
        report_progress(false);
      };
      auto on_scan = [&](const LidarScan& scan) {
        odom.push_scan(scan);
        if (first_stamp < 0.0) first_stamp = scan.stamp_s;
        last_stamp = scan.stamp_s;
        report_progress(true);
      };
      const io::BagReadReport report = io::read_bag(o->bag, rc.source, on_imu, on_scan);
      status.finish(last_imu_stamp);
      write_lio_outputs(o->out, odom, rec);
      if (site_out) site_out->save(o->save_map);
      if (site_in) write_site_outputs(o->out, *site_in, rec);
      // The same result for viewers: trajectory, tf, path and map in one MCAP file or bag.
      const std::vector<io::TumPose> poses = tum_poses(rec);
      if (!poses.empty()) {
        std::vector<Eigen::Vector3f> map;
        for (const Eigen::Vector3d& p : odom.global_map_points()) map.push_back(p.cast<float>());
        const Eigen::Isometry3d T_body_lidar = odom.T_body_imu() * rc.lio.T_imu_lidar;
        if (o->format == "ros1") {
          io::write_lio_result_bag(o->out + "/result.bag", poses, T_body_lidar, map);
        } else {
          io::write_lio_result_mcap(o->out + "/result.mcap", poses, T_body_lidar, map);
        }
      }
      nlohmann::json stats = lio_stats_json(odom, rec);
      stats["bag"] = o->bag;
      stats["bag_format"] = report.format;
      stats["imu_messages"] = report.imu_messages;
      stats["lidar_messages"] = report.lidar_messages;
      stats["skipped_messages"] = report.skipped_messages;
      stats["tag_filtered_points"] = report.tag_filtered_points;
      stats["truncated"] = report.truncated;
      stats["stop_reason"] = run_stop_reason(report.stop_reason, status);
      // The run status overrides the recorder's finite-only divergence test.
      stats["diverged"] = status.diverged() || rec.diverged();
      stats["scans_too_few_matches"] = status.scans_too_few_matches();
      stats["scans_updated"] = status.scans_updated();
      stats["longest_time_without_update_s"] = status.longest_time_without_update_s();
      stats["acc_in_g"] = report.acc_in_g;
      stats["lidar_type"] = report.lidar_type;
      if (!mount_check) mount_check = check_mount_at_rest(first_second, vehicle);
      stats["mount"] = vehicle.lidar.mount == LidarMount::kTilted ? "tilted" : "upright";
      stats["mount_detected"] = mount_check->detected;
      stats["mount_check"] = mount_check->note;
      if (site_out) stats["site_map_keyframes"] = site_out->keyframes();
      if (site_in) stats.update(site_in->stats());
      write_json(o->out + "/stats.json", stats);
      if (!o->json.empty()) write_json(o->json, stats);
      char detail[128];
      std::snprintf(detail, sizeof detail, "%d scans, %.2f ms/scan median, %d degenerate",
                    odom.stats().scans_processed, rec.ms_per_scan_median(),
                    odom.stats().degenerate_scans);
      const bool diverged = status.diverged() || rec.diverged();
      if (!diverged) progress->done(detail);
      progress.reset();
      if (report.truncated) {
        std::fprintf(stderr, "lio: bag truncated: %s (processed what was readable)\n",
                     report.stop_reason.c_str());
      }
      if (diverged) {
        std::fprintf(stderr,
                     "lio: LOST TRACK %s; %s, %d of %d scans with too few matches, "
                     "%.1f s longest without an update; outputs written to %s\n",
                     status.divergence().empty() ? "(non-finite estimate)"
                                                 : status.divergence().c_str(),
                     detail, status.scans_too_few_matches(), status.scans(),
                     status.longest_time_without_update_s(), o->out.c_str());
        return kExitFailure;
      }
      if (site_in && !site_in->relocalized()) {
        std::fprintf(stderr, "lio: NOT RELOCALIZED in %s after %d attempts (last: %s)\n",
                     o->load_map.c_str(), site_in->stats()["reloc_attempts"].get<int>(),
                     site_in->stats()["reloc_last_refusal"].get<std::string>().c_str());
        return kExitFailure;
      }
      return kExitOk;
    };
  });
}

}  // namespace earol::app
