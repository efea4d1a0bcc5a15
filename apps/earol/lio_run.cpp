#include "lio_run.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/io/pcd.hpp"

namespace earol::app {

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

double current_rss_mb() {
  std::ifstream in("/proc/self/statm");
  double size_pages = 0.0, resident_pages = 0.0;
  if (!(in >> size_pages >> resident_pages)) return 0.0;
  const long page_bytes = sysconf(_SC_PAGESIZE);
  return page_bytes > 0 ? resident_pages * static_cast<double>(page_bytes) / (1024.0 * 1024.0) : 0.0;
}

lio::Config lio_config_for_mode(const VehicleConfig& vehicle, const std::string& mode) {
  EAROL_CHECK(mode == "earol" || mode == "baseline",
              "--mode must be earol or baseline, got '" << mode << "'");
  lio::Config c = mode == "earol" ? lio::Config::earol() : lio::Config::baseline();
  c.apply_vehicle(vehicle);
  return c;
}

std::vector<io::TumPose> tum_poses(const lio::RunRecorder& recorder) {
  std::vector<io::TumPose> poses;
  poses.reserve(recorder.trajectory().size());
  for (const lio::StampedBodyPose& p : recorder.trajectory()) {
    poses.push_back({p.stamp_s, p.T_world_body});
  }
  return poses;
}

std::vector<io::StampedPoseCovariance> pose_covariances(const lio::RunRecorder& recorder) {
  std::vector<io::StampedPoseCovariance> out;
  out.reserve(recorder.trajectory().size());
  for (const lio::StampedBodyPose& p : recorder.trajectory()) out.push_back({p.stamp_s, p.covariance});
  return out;
}

nlohmann::json nees_json(const lio::RunRecorder& recorder, const std::vector<io::TumPose>& reference,
                         const io::EvalConfig& config) {
  const io::NeesResult n =
      io::evaluate_nees(tum_poses(recorder), pose_covariances(recorder), reference, config);
  nlohmann::json j;
  j["nees_poses"] = n.poses;
  j["nees_position_mean"] = n.position_mean;
  j["nees_rotation_mean"] = n.rotation_mean;
  j["nees_position_median"] = n.position_median;
  j["nees_rotation_median"] = n.rotation_median;
  j["nees_position_over_chi2_99_pct"] = n.position_over_chi2_99_pct;
  j["nees_rotation_over_chi2_99_pct"] = n.rotation_over_chi2_99_pct;
  return j;
}

std::vector<io::TumPose> map_frame_poses(const lio::RunRecorder& recorder) {
  std::vector<io::TumPose> poses;
  poses.reserve(recorder.trajectory().size());
  for (const lio::StampedBodyPose& p : recorder.trajectory()) poses.push_back({p.stamp_s, p.T_map_body()});
  return poses;
}

std::vector<io::StampedGravity> map_frame_gravity(const lio::RunRecorder& recorder) {
  std::vector<io::StampedGravity> gravity;
  gravity.reserve(recorder.trajectory().size());
  for (const lio::StampedBodyPose& p : recorder.trajectory()) gravity.push_back({p.stamp_s, p.gravity_map()});
  return gravity;
}

io::EvalResult evaluate_lio_run(const lio::RunRecorder& recorder,
                                const std::vector<io::TumPose>& reference,
                                const io::EvalConfig& config) {
  io::EvalResult ev = io::evaluate_trajectory(tum_poses(recorder), reference, config);
  const io::EvalResult in_map = io::evaluate_trajectory(map_frame_poses(recorder), reference, config,
                                                        map_frame_gravity(recorder));
  ev.z_drift_max_m_levelled = in_map.z_drift_max_m_levelled;
  ev.z_drift_max_m_levelled_final = in_map.z_drift_max_m_levelled_final;
  return ev;
}

nlohmann::json lio_stats_json(const lio::Odometry& odom, const lio::RunRecorder& recorder) {
  const lio::OdometryStats& s = odom.stats();
  nlohmann::json j;
  j["scans"] = s.scans_processed;
  j["ms_per_scan_median"] = recorder.ms_per_scan_median();
  j["ms_per_scan_p99"] = recorder.ms_per_scan_p99();
  j["degenerate_scans"] = s.degenerate_scans;
  j["peak_rss_mb"] = peak_rss_mb();
  j["trajectory_poses"] = recorder.trajectory().size();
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
  j["diverged"] = recorder.diverged();
  j["max_position_std_m"] = recorder.max_position_std_m();
  j["mean_abs_residual_m"] = recorder.mean_abs_residual_m();
  j["mean_scan_voxel_m"] = recorder.mean_voxel_size_m();
  j["matching_map_voxels"] = odom.matching_map().num_voxels();
  const Eigen::Vector3d rpy = so3::roll_pitch_yaw(odom.T_body_imu().linear()) * 180.0 / kPi;
  j["T_body_imu_rpy_deg"] = {rpy.x(), rpy.y(), rpy.z()};
  return j;
}

void write_lio_outputs(const std::string& dir, const lio::Odometry& odom,
                       const lio::RunRecorder& recorder) {
  std::filesystem::create_directories(dir);
  io::write_tum(dir + "/trajectory.tum", tum_poses(recorder));
  io::write_tum(dir + "/trajectory_map.tum", map_frame_poses(recorder));
  io::write_gravity(dir + "/gravity_map.txt", map_frame_gravity(recorder));
  std::vector<Eigen::Vector3f> map;
  for (const Eigen::Vector3d& p : odom.global_map_points()) map.push_back(p.cast<float>());
  if (!map.empty()) io::write_pcd(dir + "/map.pcd", map);
}

}  // namespace earol::app
