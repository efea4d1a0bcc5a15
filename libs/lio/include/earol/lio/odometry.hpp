#pragma once
/// \file
/// `earol::lio::Odometry`: the LiDAR-inertial odometry of EAROL section IV as one facade.
///
/// Streaming use, as a flight controller needs it: push IMU samples and scans in time order
/// (a scan may arrive after the IMU samples that follow its end: it is processed once the IMU
/// has passed its end), read `state()` at IMU rate between LiDAR updates.
///
///   lio::Odometry odom(config);
///   odom.push_imu(sample);            // 200 Hz
///   odom.push_scan(scan);             // 10 Hz, LiDAR frame, per-point time offsets
///   const OdometryState s = odom.state();

#include <deque>
#include <functional>
#include <vector>

#include "earol/core/odometry_state.hpp"
#include "earol/core/sensor_data.hpp"
#include "earol/lio/config.hpp"
#include "earol/lio/degeneracy.hpp"
#include "earol/lio/deskew.hpp"
#include "earol/lio/ieskf.hpp"
#include "earol/lio/imu_propagation.hpp"
#include "earol/lio/initializer.hpp"
#include "earol/lio/nav_state.hpp"
#include "earol/lio/registration.hpp"
#include "earol/mapping/downsampled_cloud.hpp"
#include "earol/mapping/dual_layer_map.hpp"
#include "earol/mapping/voxel_filter.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::lio {

/// What happened to one scan.
struct ScanResult {
  enum class Status {
    kUpdated,         ///< iterated update ran
    kMapInitialised,  ///< first scan: its points started the map
    kEmpty,           ///< no usable points: propagation only
    kTooFewMatches,   ///< too few planes matched: propagation only
  };
  Status status = Status::kEmpty;
  double stamp_s = 0.0;          ///< scan end time (IMU clock) [s]
  int raw_points = 0;            ///< points in the message
  int dropped_nonfinite = 0;     ///< NaN / infinite points dropped
  int valid_points = 0;          ///< after blind / range / stride
  int downsampled_points = 0;    ///< after the voxel filter
  int matches = 0;               ///< point-to-plane residuals at the last iteration
  int coarse_matches = 0;        ///< of which from the coarse layer
  int iterations = 0;
  double voxel_size_m = 0.0;     ///< scan voxel used
  double mean_abs_residual_m = 0.0;  ///< mean |r| over the matches at the last iteration
  double process_ms = 0.0;       ///< wall time of process_scan [ms]
  DegeneracyResult degeneracy;
  unsigned degenerate_axes = 0;  ///< DegenerateAxis flags (body frame)
  /// HᵀR⁻¹H of the pose [δp, δθ] at the last iterate (map frame, θ in the IMU frame).
  Mat6 information = Mat6::Zero();
};

/// Counters of everything unusual the input did.
struct OdometryStats {
  int scans_processed = 0;
  int scans_skipped_uninitialised = 0;  ///< arrived before the initialisation finished
  int scans_out_of_order = 0;           ///< older than an already processed scan: dropped
  int empty_scans = 0;
  int degenerate_scans = 0;
  int scans_too_few_matches = 0;
  long long nonfinite_points = 0;
  int imu_samples = 0;
  int imu_out_of_order = 0;             ///< rejected (stamp not after the previous sample)
  int imu_nonfinite = 0;                ///< rejected (NaN / infinite values)
  int imu_gaps = 0;                     ///< gaps longer than max_imu_gap_s
  double imu_max_gap_s = 0.0;
  int clock_jumps = 0;                  ///< jumps by more than 1 s (the filter re-anchored)
  bool rest_detected = false;           ///< initialisation found the vehicle at rest
};

class Odometry {
 public:
  explicit Odometry(const Config& config);

  /// Adds one IMU sample; propagates the latest state and processes due scans.
  void push_imu(const ImuSample& sample);
  /// Adds one scan (LiDAR frame). It is processed when the IMU passes its end time.
  void push_scan(const LidarScan& scan);

  /// Latest state of the vehicle body, at the newest IMU stamp.
  OdometryState state() const;
  bool initialized() const { return initialized_; }
  const OdometryStats& stats() const { return stats_; }
  /// Current mount estimate (the tilt calibration updates its rotation).
  const Eigen::Isometry3d& T_body_imu() const { return T_body_imu_; }
  const Config& config() const { return config_; }

  /// Called after every processed scan with its result and the state at its end.
  void set_scan_callback(std::function<void(const ScanResult&, const OdometryState&)> cb) {
    scan_callback_ = std::move(cb);
  }
  /// The last scan's downsampled, deskewed points in the world frame (what entered the map).
  const std::vector<Vec3>& last_scan_world() const { return scan_world_out_; }
  /// The separate downsampled global map (for map.pcd), world frame: at most one point per
  /// `export_voxel_m` voxel, the first seen, none closer than a voxel to another (positions
  /// quantised to 1/65536 of 8 voxels).
  std::vector<Vec3> global_map_points() const;
  /// The global map itself, in the filter's map frame.
  const mapping::DownsampledCloud& global_map() const { return global_map_; }
  /// The matching layers live in the filter's map frame (see `T_world_map()`).
  const mapping::VoxelHashMap& matching_map() const { return map_.fine(); }
  /// Both layers of the matching map (fine points and coarse plane summaries).
  const mapping::DualLayerMap& dual_layer_map() const { return map_; }
  /// Levelling of the filter's map frame: the world frame of every output is the map frame
  /// rotated (about the start position) so that the estimated gravity points along −z.
  ///
  /// The map frame is fixed by the attitude at the resting start, which carries the
  /// accelerometer bias as tilt (5 mg ≈ 0.3°); the scans registered against the map keep
  /// that tilt. The filter estimates gravity in the map frame (FAST-LIO2 does too), and once
  /// motion separates bias from tilt the estimate points along the map frame's true
  /// vertical. Outputs are expressed in the levelled frame, so that "z" is height.
  Eigen::Isometry3d T_world_map() const;

  /// The paper's pipeline for one scan whose IMU samples up to (and past) its end are
  /// buffered: propagate → deskew → downsample → iterated update → map update.
  ScanResult process_scan(const LidarScan& scan);

 private:
  void initialize(const ImuSample& last);
  void try_process_scans();
  void refresh_latest();
  void reanchor(const ImuSample& s);
  void propagate_core_to(double t_s, std::vector<ImuSample>& segment);
  void preprocess(const LidarScan& scan, ScanResult& r);
  void downsample_and_deskew(double t_end_s, ScanResult& r);
  bool linearize(const NavState& x, bool research, LinearizedMeasurement& lin, ScanResult& r);
  void update_map(const NavState& x);
  void refine_tilt();
  OdometryState make_state(const NavState& x, const Mat18& P, double t_s,
                           const Vec3& omega_imu) const;

  Config config_;
  ImuNoise noise_;
  Eigen::Isometry3d T_body_imu_;
  RestDetector rest_;
  Vec3 rest_acc_imu_ = Vec3::Zero();
  bool initialized_ = false;
  double first_imu_s_ = -1.0;

  // Core filter: state at t_core_ (the last processed scan end), raw input sample there.
  NavState x_;
  Mat18 P_ = Mat18::Identity();
  double t_core_ = 0.0;
  ImuSample core_imu_;
  std::deque<ImuSample> imu_buf_;  ///< samples after t_core_
  std::deque<LidarScan> scans_;
  double last_imu_s_ = -1e300;
  double last_scan_end_s_ = -1e300;

  // Latest state at the newest IMU stamp.
  NavState x_latest_;
  Mat18 P_latest_ = Mat18::Identity();
  double t_latest_ = 0.0;
  ImuSample latest_imu_;
  OdometryHealth health_ = OdometryHealth::kInitializing;
  unsigned degenerate_axes_ = 0;
  std::vector<Vec6> degenerate_dirs_;

  // Maps.
  mapping::DualLayerMap map_;             ///< the matching map (EAROL's dual-layer map)
  mapping::DownsampledCloud global_map_;  ///< the export map (map.pcd)
  mapping::AdaptiveVoxelFilterConfig adaptive_voxel_;  ///< EAROL Eq. (12)'s law and clamps

  // Per-scan buffers, reused.
  std::vector<ImuSample> segment_;
  std::vector<MotionNode> nodes_;
  std::vector<Vec3> raw_imu_;         ///< valid returns, IMU frame (deskewed in place with voxel_centroids)
  std::vector<double> raw_t_;
  std::vector<Vec3> pts_imu_;
  std::vector<double> pts_t_;
  std::vector<Vec3> scan_world_;      ///< map frame, what entered the map
  std::vector<Vec3> scan_views_;      ///< their view directions (towards the LiDAR), map frame
  std::vector<Vec3> scan_world_out_;  ///< the same in the levelled world frame
  mapping::VoxelDownsampler first_filter_;  ///< first return per voxel (default)
  std::vector<std::uint32_t> kept_;         ///< its kept indices
  mapping::VoxelDownsampler centroid_filter_;  ///< Config::voxel_centroids
  double voxel_size_m_ = 0.3;
  MatchOptions match_options_;
  MatchCache match_cache_;

  OdometryStats stats_;
  std::function<void(const ScanResult&, const OdometryState&)> scan_callback_;
};

}  // namespace earol::lio
