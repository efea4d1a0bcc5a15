#pragma once
/// \file
/// `RunRecorder`: what a run of the odometry produced, collected from its scan callback —
/// the body trajectory at scan ends, per-scan processing times, degenerate scans — and the
/// summary figures of stats.json (median and p99 ms per scan). No file formats here.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "earol/lio/odometry.hpp"

namespace earol::lio {

struct StampedBodyPose {
  double stamp_s = 0.0;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  /// The odometry's gravity estimate in the same world frame [m/s²] (levelled: about −z).
  Eigen::Vector3d gravity_world = Eigen::Vector3d(0.0, 0.0, -9.81);
  /// The levelling of the filter's map frame at this scan (Odometry::T_world_map()).
  Eigen::Isometry3d T_world_map = Eigen::Isometry3d::Identity();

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
      record(r, s, odom.T_world_map());
    });
  }

  /// `T_world_map`: the odometry's levelling at this scan, for the map-frame poses.
  void record(const ScanResult& r, const OdometryState& s,
              const Eigen::Isometry3d& T_world_map = Eigen::Isometry3d::Identity()) {
    ms_per_scan_.push_back(r.process_ms);
    if (r.status == ScanResult::Status::kUpdated ||
        r.status == ScanResult::Status::kMapInitialised) {
      trajectory_.push_back({r.stamp_s, s.T_world_body, s.gravity_world, T_world_map});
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
