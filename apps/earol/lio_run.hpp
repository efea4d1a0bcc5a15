#pragma once
/// \file
/// What `earol lio` and `earol bench localization` share about a run of the LiDAR-inertial
/// odometry: the configuration of a vehicle in a mode, the stats.json fields (docs/design.md names)
/// and the output files (trajectory.tum, map.pcd).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "earol/core/platform.hpp"
#include "earol/io/trajectory_eval.hpp"
#include "earol/io/tum.hpp"
#include "earol/lio/config.hpp"
#include "earol/lio/odometry.hpp"
#include "earol/lio/run_recorder.hpp"

namespace earol::app {

/// Peak resident set size of this process [MB] (VmHWM of /proc/self/status; 0 if unknown).
double peak_rss_mb();

/// Current resident set size of this process [MB] (resident pages of /proc/self/statm; 0 if
/// unknown).
double current_rss_mb();

/// lio::Config of a vehicle (extrinsics and sensor noise) in a mode: "earol" (the paper's
/// additions on) or "baseline" (FAST-LIO2-equivalent). Throws earol::Error for another mode.
lio::Config lio_config_for_mode(const VehicleConfig& vehicle, const std::string& mode);

/// The recorded body trajectory (T_world_body at scan ends) as TUM poses.
std::vector<io::TumPose> tum_poses(const lio::RunRecorder& recorder);

/// The same poses in the filter's own map frame, before the levelling by the current gravity
/// estimate (lio::Odometry::T_world_map()): the frame FAST-LIO2 outputs.
std::vector<io::TumPose> map_frame_poses(const lio::RunRecorder& recorder);

/// The odometry's gravity estimate at the same stamps in the map frame of map_frame_poses()
/// (io::evaluate_trajectory's levelled z drifts, `earol eval --est-gravity`).
std::vector<io::StampedGravity> map_frame_gravity(const lio::RunRecorder& recorder);

/// The recorded body pose covariances ([δp world, δθ body], lio::body_pose_covariance()) at
/// the stamps of tum_poses().
std::vector<io::StampedPoseCovariance> pose_covariances(const lio::RunRecorder& recorder);

/// The NEES fields of a run's JSON (io::evaluate_nees of the output trajectory against the
/// reference): nees_position_mean, nees_rotation_mean, nees_position_median,
/// nees_rotation_median, nees_position_over_chi2_99_pct, nees_rotation_over_chi2_99_pct,
/// nees_poses.
nlohmann::json nees_json(const lio::RunRecorder& recorder, const std::vector<io::TumPose>& reference,
                         const io::EvalConfig& config);

/// evaluate_trajectory() of the output trajectory, with the levelled z drifts of the
/// map-frame poses levelled by the odometry's own gravity (per pose and by the last one).
io::EvalResult evaluate_lio_run(const lio::RunRecorder& recorder,
                                const std::vector<io::TumPose>& reference,
                                const io::EvalConfig& config);

/// The stats.json fields of a run: scans, ms_per_scan_median, ms_per_scan_p99,
/// degenerate_scans, peak_rss_mb and the odometry's health counters.
nlohmann::json lio_stats_json(const lio::Odometry& odom, const lio::RunRecorder& recorder);

/// Writes `dir`/trajectory.tum, `dir`/trajectory_map.tum with `dir`/gravity_map.txt
/// (map_frame_poses(), map_frame_gravity()) and, when the global map has points, `dir`/map.pcd (creating
/// `dir`). Throws earol::Error when a file cannot be written.
void write_lio_outputs(const std::string& dir, const lio::Odometry& odom,
                       const lio::RunRecorder& recorder);

}  // namespace earol::app
