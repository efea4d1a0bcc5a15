#pragma once
/// \file
/// `RunRecorder`: what a run of the odometry produced, collected from its scan callback —
/// the body trajectory at scan ends, per-scan processing times, degenerate scans — and the
/// summary figures of stats.json (median and p99 ms per scan). No file formats here.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "earol/core/so3.hpp"
#include "earol/lio/odometry.hpp"

namespace earol::lio {

/// Covariance of the body pose error [δp (world frame), δθ (body frame, right perturbation)]
/// from the odometry's IMU error state (`s.covariance`: δp and δθ of the IMU in the filter's
/// map frame), to first order: p_body = p_imu + R_map_imu t_imu_body, R_world_body =
/// R_world_imu R_imu_body, and δp_world = R_world_map δp_map (the levelling is no random
/// variable here).
inline Eigen::Matrix<double, 6, 6> body_pose_covariance(const OdometryState& s,
                                                        const Eigen::Isometry3d& T_body_imu,
                                                        const Eigen::Isometry3d& T_world_map) {
  const Eigen::Matrix3d R_world_imu = s.T_world_body.linear() * T_body_imu.linear();
  const Eigen::Vector3d t_imu_body = T_body_imu.inverse().translation();
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.topLeftCorner<3, 3>() = T_world_map.linear();
  J.topRightCorner<3, 3>() = -R_world_imu * so3::hat(t_imu_body);
  J.bottomRightCorner<3, 3>() = T_body_imu.linear();
  return J * s.covariance.topLeftCorner<6, 6>() * J.transpose();
}

struct StampedBodyPose {
  double stamp_s = 0.0;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  /// The odometry's gravity estimate in the same world frame [m/s²] (levelled: about −z).
  Eigen::Vector3d gravity_world = Eigen::Vector3d(0.0, 0.0, -9.81);
  /// The levelling of the filter's map frame at this scan (Odometry::T_world_map()).
  Eigen::Isometry3d T_world_map = Eigen::Isometry3d::Identity();
  /// Covariance of the pose error [δp world, δθ body] (body_pose_covariance()).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();

  /// The pose and gravity in the filter's own map frame, unlevelled (what FAST-LIO2 outputs:
  /// its first IMU frame and its gravity estimate there).
  Eigen::Isometry3d T_map_body() const { return T_world_map.inverse() * T_world_body; }
  Eigen::Vector3d gravity_map() const { return T_world_map.linear().transpose() * gravity_world; }
};

class RunRecorder {
 public:
  /// Installs itself as the scan callback of `odom` (which must outlive the recording).
  void attach(Odometry& odom) {
    odom.set_scan_callback([this, &odom](const ScanResult& r, const OdometryState& s) {
      record(r, s, odom.T_world_map(), odom.T_body_imu());
    });
  }

  /// `T_world_map`: the odometry's levelling at this scan, for the map-frame poses;
  /// `T_body_imu`: its body–IMU extrinsic, for the body pose covariance.
  void record(const ScanResult& r, const OdometryState& s,
              const Eigen::Isometry3d& T_world_map = Eigen::Isometry3d::Identity(),
              const Eigen::Isometry3d& T_body_imu = Eigen::Isometry3d::Identity()) {
    ms_per_scan_.push_back(r.process_ms);
    if (r.status == ScanResult::Status::kUpdated ||
        r.status == ScanResult::Status::kMapInitialised) {
      trajectory_.push_back({r.stamp_s, s.T_world_body, s.gravity_world, T_world_map,
                             body_pose_covariance(s, T_body_imu, T_world_map)});
    }
    if (!s.T_world_body.matrix().allFinite() || !s.covariance.allFinite()) diverged_ = true;
    max_position_std_m_ =
        std::max(max_position_std_m_, std::sqrt(s.covariance.block<3, 3>(0, 0).trace()));
    matches_.push_back(r.matches);
    residuals_.push_back(r.mean_abs_residual_m);
    voxel_sizes_.push_back(r.voxel_size_m);
    ++scans_;
  }

  const std::vector<StampedBodyPose>& trajectory() const { return trajectory_; }
  const std::vector<double>& ms_per_scan() const { return ms_per_scan_; }
  int scans() const { return scans_; }
  bool diverged() const { return diverged_; }
  double max_position_std_m() const { return max_position_std_m_; }

  /// Quantile q ∈ [0, 1] of `v` (nearest rank); 0 for an empty vector.
  static double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    const std::size_t k =
        std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * v.size())) - (q > 0.0));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
  }
  double ms_per_scan_median() const { return quantile(ms_per_scan_, 0.5); }
  double ms_per_scan_p99() const { return quantile(ms_per_scan_, 0.99); }
  double mean_abs_residual_m() const {
    double s = 0.0;
    for (double r : residuals_) s += r;
    return residuals_.empty() ? 0.0 : s / residuals_.size();
  }
  double mean_voxel_size_m() const {
    double s = 0.0;
    for (double r : voxel_sizes_) s += r;
    return voxel_sizes_.empty() ? 0.0 : s / voxel_sizes_.size();
  }

 private:
  std::vector<StampedBodyPose> trajectory_;
  std::vector<double> ms_per_scan_;
  std::vector<int> matches_;
  std::vector<double> residuals_;
  std::vector<double> voxel_sizes_;
  int scans_ = 0;
  bool diverged_ = false;
  double max_position_std_m_ = 0.0;
};

}  // namespace earol::lio
