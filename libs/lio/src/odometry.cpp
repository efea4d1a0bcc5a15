#include "earol/lio/odometry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace earol::lio {

namespace {

constexpr double kClockJumpS = 1.0;  ///< a jump by more than this re-anchors the filter [s]

ImuSample interpolate(const ImuSample& a, const ImuSample& b, double t) {
  ImuSample s;
  s.stamp_s = t;
  const double span = b.stamp_s - a.stamp_s;
  const double w = span > 0.0 ? std::clamp((t - a.stamp_s) / span, 0.0, 1.0) : 1.0;
  s.gyro_imu = (1.0 - w) * a.gyro_imu + w * b.gyro_imu;
  s.acc_imu = (1.0 - w) * a.acc_imu + w * b.acc_imu;
  return s;
}

mapping::VoxelMapConfig fine_map_config(const Config& c) {
  mapping::VoxelMapConfig m;
  m.voxel_size_m = c.map_voxel_m;
  m.max_points_per_voxel = c.map_points_per_voxel;
  m.min_point_spacing_m = c.filter_size_map;
  m.view_directions = c.view_consistent_map;
  return m;
}

/// The matching map: the fine layer above and the coarse plane summaries of EAROL's dual-layer
/// map, with the acceptance the LIO's k-NN planes have (half the plane thickness on √λ_min,
/// λ_min ≤ 0.1 λ_mid, at least 5 points). Only points within map_radius_m of the vehicle are
/// inserted and voxels beyond it are evicted (dynamic activation).
mapping::DualLayerMapConfig matching_map_config(const Config& c) {
  mapping::DualLayerMapConfig m;
  m.fine = fine_map_config(c);
  m.coarse_voxel_size_m = c.coarse_voxel_m;
  m.min_coarse_points = 5;
  m.max_coarse_thickness_m = 0.5 * c.plane_thickness_m;
  m.max_coarse_flatness_ratio = 0.1;
  m.coarse_layer = c.dual_layer_map;
  m.active_radius_m = c.map_radius_m;
  m.eviction_margin_m = 0.0;
  m.eviction_interval_m = 2.0;
  return m;
}

mapping::AdaptiveVoxelFilterConfig adaptive_voxel_config(const Config& c) {
  mapping::AdaptiveVoxelFilterConfig a;
  a.initial_size_m = std::clamp(c.filter_size_surf, c.adaptive_min_voxel_m, c.adaptive_max_voxel_m);
  a.min_size_m = c.adaptive_min_voxel_m;
  a.max_size_m = c.adaptive_max_voxel_m;
  a.target_density = c.adaptive_target_density;
  a.gain = c.adaptive_eta;
  return a;
}

mapping::DownsampledCloudConfig global_map_config(const Config& c) {
  mapping::DownsampledCloudConfig m;
  m.voxel_size_m = c.export_voxel_m;
  // No two export points closer than a voxel: later passes over a surface then add no points
  // next to the ones it already has (only the noise's tails opened new voxels).
  m.min_spacing_m = c.export_voxel_m;
  return m;
}

/// Across an IMU gap the motion is unknown: the mean of the two bracketing samples is held,
/// and the covariance grows by what an unmodelled acceleration of up to `a_max` could do
/// (position ½·a·dt², velocity a·dt), so that the next scans may pull the state back. One
/// unknown acceleration moves both, so the two errors are fully correlated per axis: without
/// the p–v term the first post-gap registrations corrected the position and left the
/// velocity wrong (maze seed 3, a 0.3 s gap: ATE 0.25 → 0.09 m over the flight, RESULTS.md
/// "flight stack", session 6).
void inflate_for_gap(Mat18& P, double dt_s, double a_max_mps2) {
  const double sp = 0.5 * a_max_mps2 * dt_s * dt_s;
  const double sv = a_max_mps2 * dt_s;
  P.block<3, 3>(kP, kP).diagonal().array() += sp * sp;
  P.block<3, 3>(kV, kV).diagonal().array() += sv * sv;
  P.block<3, 3>(kP, kV).diagonal().array() += sp * sv;
  P.block<3, 3>(kV, kP).diagonal().array() += sp * sv;
}

}  // namespace

Odometry::Odometry(const Config& config)
    : config_(config),
      T_body_imu_(config.T_body_imu),
      rest_(config.rest_gyro_max_rads, config.rest_acc_std_max, config.tilt_lowpass_alpha),
      map_((config.validate(), matching_map_config(config))),
      global_map_(global_map_config(config)),
      adaptive_voxel_(adaptive_voxel_config(config)),
      voxel_size_m_(config.filter_size_surf),
      match_options_(MatchOptions::from(config)) {
  noise_.acc_cov = config.acc_cov;
  noise_.gyr_cov = config.gyr_cov;
  noise_.b_acc_cov = config.b_acc_cov;
  noise_.b_gyr_cov = config.b_gyr_cov;
}

// --- Streaming input --------------------------------------------------------------------

void Odometry::push_imu(const ImuSample& s) {
  if (!std::isfinite(s.stamp_s) || !s.gyro_imu.allFinite() || !s.acc_imu.allFinite()) {
    ++stats_.imu_nonfinite;
    return;
  }
  if (last_imu_s_ > -1e299) {
    const double gap = s.stamp_s - last_imu_s_;
    if (gap <= 0.0) {
      if (gap < -kClockJumpS) {
        reanchor(s);
      } else {
        ++stats_.imu_out_of_order;
      }
      return;
    }
    if (gap > config_.max_imu_gap_s) {
      ++stats_.imu_gaps;
      stats_.imu_max_gap_s = std::max(stats_.imu_max_gap_s, gap);
      if (gap > kClockJumpS) {
        reanchor(s);
        return;
      }
    }
  }
  last_imu_s_ = s.stamp_s;
  ++stats_.imu_samples;

  if (!initialized_) {
    if (first_imu_s_ < 0.0) first_imu_s_ = s.stamp_s;
    rest_.push(s);
    const RestDetector::Estimate e = rest_.estimate();
    // Start after init_duration_s at rest; a start in motion is accepted after 3× as long.
    if ((e.at_rest && e.duration_s >= config_.init_duration_s) ||
        s.stamp_s - first_imu_s_ >= 3.0 * config_.init_duration_s) {
      initialize(s);
    }
    return;
  }

  imu_buf_.push_back(s);
  // Latest state at IMU rate: the mean of the interval's two samples, as in the core.
  const double dt = s.stamp_s - t_latest_;
  if (dt > 0.0) {
    propagate(x_latest_, P_latest_, 0.5 * (latest_imu_.gyro_imu + s.gyro_imu),
              0.5 * (latest_imu_.acc_imu + s.acc_imu), dt, noise_);
  }
  t_latest_ = s.stamp_s;
  latest_imu_ = s;
  try_process_scans();
}

void Odometry::push_scan(const LidarScan& scan_in) {
  if (!initialized_) {
    ++stats_.scans_skipped_uninitialised;
    return;
  }
  LidarScan scan = scan_in;
  scan.stamp_s += config_.lidar_time_offset_s;  // FAST-LIO's sign: IMU clock − LiDAR clock
  if (!std::isfinite(scan.stamp_s) || !std::isfinite(scan.duration_s) ||
      scan.duration_s < 0.0 || scan.end_stamp_s() <= t_core_ ||
      scan.end_stamp_s() <= last_scan_end_s_) {
    ++stats_.scans_out_of_order;
    return;
  }
  last_scan_end_s_ = scan.end_stamp_s();
  scans_.push_back(std::move(scan));
  try_process_scans();
}

void Odometry::reanchor(const ImuSample& s) {
  // A clock jump: no propagation across it. Pending scans are dropped, the state is kept
  // and its velocity uncertainty inflated; the filter continues from the new stamp.
  ++stats_.clock_jumps;
  stats_.scans_out_of_order += static_cast<int>(scans_.size());
  scans_.clear();
  imu_buf_.clear();
  last_imu_s_ = s.stamp_s;
  last_scan_end_s_ = -1e300;
  if (!initialized_) {
    rest_.reset();
    first_imu_s_ = s.stamp_s;
    return;
  }
  x_ = x_latest_;
  P_ = P_latest_;
  P_.block<3, 3>(kV, kV) += Mat3::Identity();
  t_core_ = s.stamp_s;
  core_imu_ = s;
  refresh_latest();
}

void Odometry::initialize(const ImuSample& last) {
  const RestDetector::Estimate e = rest_.estimate();
  stats_.rest_detected = e.at_rest;
  const Vec3 f = e.mean_acc_imu;
  rest_acc_imu_ = f;
  // EAROL Eq. (1)–(2): the mount's roll and pitch from the low-passed accelerometer at
  // rest, assuming the body rests level; it replaces the nominal rotation of T_body_imu.
  if (config_.tilt_calibration && e.at_rest) {
    T_body_imu_.linear() = calibrate_mount(e.lowpass_acc_imu, config_.T_body_imu.linear());
  }
  // Gravity-aligned world (the mean specific force points up), yaw of the body from config.
  const Mat3 R_level = level_rotation(f);
  const Mat3 R_body_imu = T_body_imu_.linear();
  const Mat3 R_wb_level = R_level * R_body_imu.transpose();
  const double yaw = so3::roll_pitch_yaw(R_wb_level)(2);
  const Mat3 R_world_imu = so3::rot_z(config_.initial_yaw_rad - yaw) * R_level;
  x_ = NavState{};
  x_.R_world_imu = R_world_imu;
  const Mat3 R_world_body = R_world_imu * R_body_imu.transpose();
  x_.p_world_imu = config_.initial_p_world_body + R_world_body * T_body_imu_.translation();
  x_.bias_gyro = e.at_rest ? e.mean_gyro_imu : Vec3::Zero();
  x_.gravity_world = Vec3(0.0, 0.0, -f.norm());
  P_.setZero();
  P_.block<3, 3>(kP, kP).diagonal().setConstant(square(config_.init_pos_std_m));
  P_.block<3, 3>(kR, kR).diagonal().setConstant(square(config_.init_rot_std_rad));
  P_.block<3, 3>(kV, kV).diagonal().setConstant(square(config_.init_vel_std_mps));
  P_.block<3, 3>(kBa, kBa).diagonal().setConstant(square(config_.init_bias_acc_std));
  P_.block<3, 3>(kBg, kBg).diagonal().setConstant(square(config_.init_bias_gyro_std));
  P_.block<3, 3>(kG, kG).diagonal().setConstant(square(config_.init_gravity_std));
  t_core_ = last.stamp_s;
  core_imu_ = last;
  initialized_ = true;
  health_ = OdometryHealth::kOk;
  refresh_latest();
}

void Odometry::try_process_scans() {
  bool processed = false;
  while (!scans_.empty() && !imu_buf_.empty() &&
         imu_buf_.back().stamp_s >= scans_.front().end_stamp_s()) {
    const ScanResult r = process_scan(scans_.front());
    scans_.pop_front();
    processed = true;
    // The callback sees the corrected state at the scan end, not the stale prediction.
    if (scan_callback_) {
      scan_callback_(r, make_state(x_, P_, t_core_, core_imu_.gyro_imu - x_.bias_gyro));
    }
  }
  // Without scans the core follows the IMU one second behind, so the buffer stays bounded.
  if (scans_.empty() && !imu_buf_.empty() && imu_buf_.back().stamp_s - t_core_ > 2.0) {
    propagate_core_to(imu_buf_.back().stamp_s - 1.0, segment_);
    processed = true;
  }
  if (processed) refresh_latest();
}

void Odometry::refresh_latest() {
  x_latest_ = x_;
  P_latest_ = P_;
  t_latest_ = t_core_;
  latest_imu_ = core_imu_;
  for (const ImuSample& s : imu_buf_) {
    const double dt = s.stamp_s - t_latest_;
    if (dt <= 0.0) continue;
    propagate(x_latest_, P_latest_, 0.5 * (latest_imu_.gyro_imu + s.gyro_imu),
              0.5 * (latest_imu_.acc_imu + s.acc_imu), dt, noise_);
    t_latest_ = s.stamp_s;
    latest_imu_ = s;
  }
}

void Odometry::propagate_core_to(double t_s, std::vector<ImuSample>& segment) {
  // The samples of [t_core_, t_s]: the core's sample, the buffered ones before t_s, and one
  // interpolated at t_s (between the last sample before and the first at or after it).
  segment.clear();
  segment.push_back(core_imu_);
  while (!imu_buf_.empty() && imu_buf_.front().stamp_s < t_s) {
    segment.push_back(imu_buf_.front());
    imu_buf_.pop_front();
  }
  const ImuSample end = imu_buf_.empty() ? segment.back() : interpolate(segment.back(),
                                                                         imu_buf_.front(), t_s);
  segment.push_back(end);
  segment.back().stamp_s = t_s;
  // EAROL section IV-B: propagation at every IMU sample.
  for (std::size_t k = 0; k + 1 < segment.size(); ++k) {
    const double dt = segment[k + 1].stamp_s - segment[k].stamp_s;
    if (dt <= 0.0) continue;
    propagate(x_, P_, 0.5 * (segment[k].gyro_imu + segment[k + 1].gyro_imu),
              0.5 * (segment[k].acc_imu + segment[k + 1].acc_imu), dt, noise_);
    if (dt > config_.max_imu_gap_s) inflate_for_gap(P_, dt, config_.gap_max_accel_mps2);
  }
  t_core_ = t_s;
  core_imu_ = segment.back();
}

// --- The pipeline of one scan --------------------------------------------------------------

ScanResult Odometry::process_scan(const LidarScan& scan) {
  const auto t_start = std::chrono::steady_clock::now();
  ScanResult r;
  const double t_end = scan.end_stamp_s();
  r.stamp_s = t_end;

  // 1. IMU propagation to the scan end (EAROL Eq. (3)–(4)); keep the prior at the start.
  const NavState x_start = x_;
  propagate_core_to(t_end, segment_);

  // 2. Points: drop NaN, blind and far returns; into the IMU frame with their times.
  preprocess(scan, r);

  if (raw_imu_.empty()) {
    ++stats_.empty_scans;
    r.status = ScanResult::Status::kEmpty;
  } else {
    // 3. Motion table over the scan (piecewise constant or Bézier, EAROL Eq. (5)) from the
    //    state at the segment's start, 4. voxel downsampling (adaptive: Eq. (12)), deskew.
    build_motion_table(segment_, x_start, config_.bezier_deskew, config_.bezier_substeps,
                       nodes_);
    downsample_and_deskew(t_end, r);

    if (map_.empty()) {
      update_map(x_);
      r.status = ScanResult::Status::kMapInitialised;
    } else {
      // 5. Iterated ESKF update on point-to-plane residuals (EAROL Eq. (9), (13); FAST-LIO2
      //    Eq. 18), damped along degenerate directions (Eq. (10)–(11)).
      // The Cauchy scale grows with the prior's position uncertainty: after an IMU gap the
      // prediction can be decimetres off, and a 2 cm kernel would discard the very residuals
      // that pull it back.
      if (config_.robust_kernel) {
        const double var_p = P_.block<3, 3>(kP, kP).diagonal().maxCoeff();
        match_options_.robust_scale_m = std::sqrt(square(config_.robust_scale_m) + var_p);
      }
      int iteration = 0;
      auto measure = [&](const NavState& x, LinearizedMeasurement& lin) {
        return linearize(x, iteration++ < 2, lin, r);
      };
      auto damping = [&](const LinearizedMeasurement& lin) {
        r.degeneracy = detect_degeneracy(lin.HtWH, lin.weight_sum, degeneracy_options(config_));
        UpdateDamping d;
        if (config_.degeneracy_damping) {
          d.damping = r.degeneracy.damping;
          d.keep = Mat6::Identity() - r.degeneracy.P_degen;
        }
        return d;
      };
      const IeskfResult u = iterated_update(x_, P_, config_.max_iteration,
                                            config_.convergence_eps, config_.min_matches,
                                            measure, damping);
      r.iterations = u.iterations;
      r.matches = u.num_matches;
      r.information = u.information;
      if (u.status == IeskfResult::Status::kTooFewMatches) {
        r.status = ScanResult::Status::kTooFewMatches;
        ++stats_.scans_too_few_matches;
      } else {
        r.status = ScanResult::Status::kUpdated;
        // 6. Map update with the corrected pose.
        update_map(x_);
      }
    }
  }

  // Health: degenerate axes named in the body frame.
  const Mat3 R_body_imu = T_body_imu_.linear();
  const Mat3 R_body_world = R_body_imu * x_.R_world_imu.transpose();
  r.degenerate_axes = degenerate_axes(r.degeneracy.directions, R_body_world, R_body_imu);
  degenerate_dirs_.clear();
  for (const Vec6& d : r.degeneracy.directions) {
    Vec6 b;
    b.head<3>() = R_body_world * d.head<3>();
    b.tail<3>() = R_body_imu * d.tail<3>();
    degenerate_dirs_.push_back(b);
  }
  degenerate_axes_ = r.degenerate_axes;
  if (r.status == ScanResult::Status::kUpdated && r.degeneracy.degenerate()) {
    ++stats_.degenerate_scans;
  }
  if (!x_.all_finite() || !P_.allFinite()) {
    health_ = OdometryHealth::kLost;
  } else if (r.status == ScanResult::Status::kTooFewMatches) {
    health_ = OdometryHealth::kDegenerate;
  } else {
    health_ = r.degeneracy.degenerate() ? OdometryHealth::kDegenerate : OdometryHealth::kOk;
  }
  if (config_.tilt_online_refine) refine_tilt();
  ++stats_.scans_processed;
  r.voxel_size_m = voxel_size_m_;
  r.process_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start)
          .count();
  return r;
}

void Odometry::preprocess(const LidarScan& scan, ScanResult& r) {
  raw_imu_.clear();
  raw_t_.clear();
  r.raw_points = static_cast<int>(scan.points.size());
  const double blind2 = square(config_.blind_m);
  const double max2 = square(config_.max_range_m);
  const Mat3 R = config_.T_imu_lidar.linear();
  const Vec3 t = config_.T_imu_lidar.translation();
  int kept = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const LidarPoint& lp = scan.points[i];
    if (!std::isfinite(lp.x) || !std::isfinite(lp.y) || !std::isfinite(lp.z) ||
        !std::isfinite(lp.time_offset_s)) {
      ++r.dropped_nonfinite;
      continue;
    }
    const Vec3 p = lp.position();
    const double d2 = p.squaredNorm();
    if (d2 < blind2 || d2 > max2) continue;
    if ((kept++ % config_.point_stride) != 0) continue;
    raw_imu_.push_back(R * p + t);
    raw_t_.push_back(scan.stamp_s + lp.time_offset_s);
  }
  stats_.nonfinite_points += r.dropped_nonfinite;
  r.valid_points = static_cast<int>(raw_imu_.size());
}

void Odometry::downsample_and_deskew(double t_end_s, ScanResult& r) {
  std::size_t occupied = 0;
  if (config_.voxel_centroids) {
    // FAST-LIO2: deskew every return (in place), then one centroid per voxel (pcl::VoxelGrid).
    deskew_points(nodes_, t_end_s, raw_t_, raw_imu_);
    centroid_filter_.apply(raw_imu_, voxel_size_m_, pts_imu_, nullptr,
                           mapping::VoxelRepresentative::kCentroid);
    occupied = pts_imu_.size();
  } else {
    // The first return of each voxel, then only the kept points are deskewed.
    first_filter_.apply(raw_imu_, voxel_size_m_, pts_imu_, &kept_,
                        mapping::VoxelRepresentative::kFirst);
    const std::vector<std::uint32_t>& kept = kept_;
    pts_imu_.clear();
    pts_t_.clear();
    for (const std::uint32_t i : kept) {
      pts_imu_.push_back(raw_imu_[i]);
      pts_t_.push_back(raw_t_[i]);
    }
    occupied = kept.size();
    deskew_points(nodes_, t_end_s, pts_t_, pts_imu_);
  }
  r.downsampled_points = static_cast<int>(pts_imu_.size());
  r.voxel_size_m = voxel_size_m_;
  if (config_.adaptive_voxel && occupied > 0) {
    // EAROL Eq. (12) with N = raw points per occupied voxel (docs/paper-notes.md).
    const double density = static_cast<double>(raw_imu_.size()) / occupied;
    voxel_size_m_ = mapping::adaptive_voxel_size(voxel_size_m_, density, adaptive_voxel_);
  }
}

bool Odometry::linearize(const NavState& x, bool research, LinearizedMeasurement& lin,
                         ScanResult& r) {
  const MatchStats st = linearize_point_to_plane(
      x, pts_imu_, map_.fine(), config_.dual_layer_map ? &map_ : nullptr, match_options_, research,
      match_cache_, lin);
  r.coarse_matches = st.coarse_matches;
  r.mean_abs_residual_m = st.mean_abs_residual_m;
  return st.matches > 0;
}

void Odometry::update_map(const NavState& x) {
  // The downsampled, deskewed points enter the map (FAST-LIO2); inserting every raw return
  // instead was measured slower (16 vs 2 ms per scan) and no more accurate.
  scan_world_.resize(pts_imu_.size());
  for (std::size_t i = 0; i < pts_imu_.size(); ++i) {
    scan_world_[i] = x.R_world_imu * pts_imu_[i] + x.p_world_imu;
  }
  if (config_.view_consistent_map) {
    // Each point with the direction towards the LiDAR at the scan end (the deskewed frame).
    const Vec3 origin_imu = config_.T_imu_lidar.translation();
    scan_views_.resize(pts_imu_.size());
    for (std::size_t i = 0; i < pts_imu_.size(); ++i) {
      scan_views_[i] = (x.R_world_imu * (origin_imu - pts_imu_[i])).normalized();
    }
    map_.update(scan_world_, scan_views_, x.p_world_imu);
  } else {
    map_.update(scan_world_, x.p_world_imu);
  }
  if (config_.keep_global_map) global_map_.insert(scan_world_);
  const Eigen::Isometry3d T_world_map = this->T_world_map();
  scan_world_out_.resize(scan_world_.size());
  for (std::size_t i = 0; i < scan_world_.size(); ++i) scan_world_out_[i] = T_world_map * scan_world_[i];
}

void Odometry::refine_tilt() {
  // After take-off the filter knows b_a better than the rest window could: the mount's
  // roll and pitch follow from the bias-corrected specific force at rest (docs/paper-notes.md).
  if (!config_.tilt_calibration || !stats_.rest_detected) return;
  const double sigma_ba = std::sqrt(P_.block<3, 3>(kBa, kBa).diagonal().maxCoeff());
  if (sigma_ba > 0.5 * config_.init_bias_acc_std) return;
  T_body_imu_.linear() = calibrate_mount(rest_acc_imu_ - x_.bias_acc, config_.T_body_imu.linear());
}

// --- Output ------------------------------------------------------------------------------

Eigen::Isometry3d Odometry::T_world_map() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (!initialized_ || !(x_.gravity_world.norm() > 0.0)) return T;
  // The smallest rotation taking the estimated gravity direction to −z: its axis is
  // horizontal, so the levelling never changes yaw.
  const Vec3 down = x_.gravity_world.normalized();
  const Vec3 axis = down.cross(-Vec3::UnitZ());
  const double s = axis.norm();
  const double c = -down.z();
  if (s > 1e-12) T.linear() = so3::exp(axis / s * std::atan2(s, c));
  const Vec3& p0 = config_.initial_p_world_body;
  T.translation() = p0 - T.linear() * p0;
  return T;
}

std::vector<Vec3> Odometry::global_map_points() const {
  std::vector<Vec3> pts = global_map_.points();
  const Eigen::Isometry3d T = T_world_map();
  for (Vec3& p : pts) p = T * p;
  return pts;
}

OdometryState Odometry::make_state(const NavState& x, const Mat18& P, double t_s,
                                   const Vec3& omega_imu) const {
  OdometryState s;
  s.stamp_s = t_s;
  Eigen::Isometry3d T_map_imu = Eigen::Isometry3d::Identity();
  T_map_imu.linear() = x.R_world_imu;
  T_map_imu.translation() = x.p_world_imu;
  const Eigen::Isometry3d T_map_body = T_map_imu * T_body_imu_.inverse();
  // v_body = v_imu + ω × (p_body − p_imu), ω in the map frame.
  const Vec3 omega_map = x.R_world_imu * omega_imu;
  const Vec3 v_map = x.v_world + omega_map.cross(T_map_body.translation() - x.p_world_imu);
  // Outputs in the levelled world frame (T_world_map); the covariance stays in the filter's
  // error-state coordinates (the levelling is a fraction of a degree).
  const Eigen::Isometry3d T_world_map = this->T_world_map();
  s.T_world_body = T_world_map * T_map_body;
  s.v_world = T_world_map.linear() * v_map;
  s.omega_body = T_body_imu_.linear() * omega_imu;
  s.bias_acc = x.bias_acc;
  s.bias_gyro = x.bias_gyro;
  s.gravity_world = T_world_map.linear() * x.gravity_world;
  s.covariance = P;
  s.health = initialized_ ? health_ : OdometryHealth::kInitializing;
  s.degenerate_axes = degenerate_axes_;
  s.degenerate_directions = degenerate_dirs_;
  return s;
}

OdometryState Odometry::state() const {
  if (!initialized_) {
    OdometryState s;
    s.health = OdometryHealth::kInitializing;
    return s;
  }
  return make_state(x_latest_, P_latest_, t_latest_, latest_imu_.gyro_imu - x_latest_.bias_gyro);
}

}  // namespace earol::lio
