#pragma once
/// \file
/// `earol::lio::Config`: every parameter of the odometry, with its unit. Keys that FAST-LIO's
/// YAML files share are named after them (preprocess/blind → blind_m, mapping/acc_cov →
/// acc_cov, ...) and mean the same thing, so a FAST-LIO MID360 config carries over.
///
/// The paper's additions (EAROL section IV) are separate flags, all on in `earol()` and all
/// off in `baseline()` (the FAST-LIO2-equivalent filter).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/platform.hpp"

namespace earol::lio {

struct Config {
  // --- Sensors -----------------------------------------------------------------------------
  /// Pose of the IMU in the vehicle body frame (nominal mount; tilt calibration refines R).
  Eigen::Isometry3d T_body_imu = Eigen::Isometry3d::Identity();
  /// Pose of the LiDAR in the IMU frame (FAST-LIO extrinsic_T / extrinsic_R).
  Eigen::Isometry3d T_imu_lidar = Eigen::Isometry3d::Identity();
  /// IMU clock − LiDAR clock [s], added to scan stamps (FAST-LIO's time_offset_lidar_to_imu and
  /// io::BagSourceConfig::lidar_time_offset_s mean the same).
  double lidar_time_offset_s = 0.0;
  double blind_m = 0.3;              ///< returns closer than this are dropped (preprocess/blind) [m]
  double max_range_m = 100.0;        ///< returns farther than this are dropped [m]
  int point_stride = 1;              ///< keep every n-th return (FAST-LIO point_filter_num)
  double range_noise_std_m = 0.02;   ///< LiDAR range noise, for the weighted residual [m]

  // --- IMU noise, FAST-LIO semantics: per-sample variances, covariance grows by cov·dt² ----
  double acc_cov = 0.1;       ///< accelerometer white noise variance [(m/s²)²] (mapping/acc_cov)
  double gyr_cov = 0.1;       ///< gyro white noise variance [(rad/s)²] (mapping/gyr_cov)
  double b_acc_cov = 1e-4;    ///< accelerometer bias walk variance [(m/s²)²] (mapping/b_acc_cov)
  double b_gyr_cov = 1e-4;    ///< gyro bias walk variance [(rad/s)²] (mapping/b_gyr_cov)
  double max_imu_gap_s = 0.1; ///< longer gaps are reported (and propagated across) [s]
  double gap_max_accel_mps2 = 5.0;  ///< unmodelled acceleration assumed across a gap [m/s²]

  // --- Initialisation from the resting start --------------------------------------------------
  double init_duration_s = 1.0;         ///< IMU at rest collected before the filter starts [s]
  double rest_gyro_max_rads = 0.05;     ///< rest: mean gyro norm below this [rad/s]
  double rest_acc_std_max = 0.15;       ///< rest: accelerometer-norm std below this [m/s²]
  double initial_yaw_rad = 0.0;         ///< yaw of the body at the start (unobservable) [rad]
  Eigen::Vector3d initial_p_world_body = Eigen::Vector3d::Zero();  ///< start position [m]
  double init_pos_std_m = 1e-3;         ///< initial σ of position [m]
  double init_rot_std_rad = 1e-2;       ///< initial σ of attitude [rad]
  double init_vel_std_mps = 1e-2;       ///< initial σ of velocity [m/s]
  double init_bias_acc_std = 0.05;      ///< initial σ of b_a [m/s²]
  double init_bias_gyro_std = 1e-3;     ///< initial σ of b_g [rad/s]
  /// Initial σ of gravity in the map frame [m/s²]. Not pinned: the resting start cannot
  /// tell accelerometer bias from tilt (5 mg ≈ 0.3° ≈ 0.05 m/s² across gravity), and the
  /// map frame inherits that tilt; gravity free to move by about as much lets the filter
  /// find the map frame's vertical once it flies (FAST-LIO2 estimates gravity as well).
  double init_gravity_std = 0.05;

  // --- Map and downsampling ---------------------------------------------------------------
  double filter_size_surf = 0.3;   ///< voxel edge of the scan downsampling [m] (FAST-LIO key)
  /// How a scan voxel is represented. true (default, both modes): FAST-LIO2's order, every
  /// return deskewed and then one centroid per voxel, as pcl::VoxelGrid gives; the range noise
  /// averages over the voxel's returns. Tilted maze seeds 1–6: ATE 0.017 m on each with the
  /// first return → 0.009–0.018 m, z drift lower on 5 of 6 (benchmarks/RESULTS.md "lio",
  /// session 6). false: the first return of each voxel, and only the kept points deskewed
  /// (cheaper; a real measured point with its own time).
  bool voxel_centroids = true;
  /// Min spacing of points in the matching map [m] (FAST-LIO key). 0.15 m, half the scan
  /// voxel: with σ = 2 cm range noise the planes fitted to 5 map points 0.3 m apart tilted the
  /// tilted-mount registrations (maze ATE 0.022–0.030 m at 0.3 m, 0.017 m at 0.15 m on seeds
  /// 1–6, benchmarks/RESULTS.md "lio", session 5). Shared by both modes.
  double filter_size_map = 0.15;
  double map_voxel_m = 1.0;        ///< hash-voxel edge of the fine matching map [m]
  int map_points_per_voxel = 60;   ///< points kept per fine voxel (room for a plane through a
                                   ///< 1 m voxel at filter_size_map spacing, ≈ (1/0.15)²)
  bool keep_global_map = true;     ///< keep the separate downsampled global map (map.pcd)
  double coarse_voxel_m = 1.2;     ///< coarse-layer edge of the dual-layer map [m]
  double map_radius_m = 60.0;      ///< voxels beyond this from the vehicle are evicted [m]
  double export_voxel_m = 0.1;     ///< voxel of the separate global map for map.pcd [m]

  // --- Registration and the iterated update ------------------------------------------------
  int max_iteration = 4;              ///< IESKF iterations per scan (FAST-LIO key)
  int num_neighbors = 5;              ///< points per plane fit (FAST-LIO NUM_MATCH_POINTS)
  double max_neighbor_dist_m = 2.2;   ///< farthest usable neighbour [m] (FAST-LIO: √5)
  double plane_thickness_m = 0.1;     ///< every neighbour within this of the plane [m]
  double laser_point_cov = 0.001;     ///< point-to-plane variance of the baseline [m²]
  double max_residual_m = 0.5;        ///< matches with larger |r| are outliers [m]
  double convergence_eps = 1e-3;      ///< |δx| (rad or m) below which the iteration stops
  int min_matches = 20;               ///< fewer matched points: the scan only propagates
  /// Cauchy M-estimator on the point-to-plane residuals (IRLS over the iterations). A point
  /// whose nearest map points lie on another surface (a floor point next to a wall, an edge
  /// in a sparse map) otherwise pulls the pose with full weight: on the cropped maze this
  /// biased the attitude by 0.3–1.7° at the true pose (measured, RESULTS.md). Not part of
  /// FAST-LIO2, so off in baseline().
  bool robust_kernel = true;
  double robust_scale_m = 0.02;       ///< Cauchy scale c [m]
  /// View-consistent matching map: every map point keeps the direction it was seen from
  /// (mapping::VoxelMapConfig::view_directions); a point seen from a direction more than 90°
  /// away does not block an insertion, and a plane whose points were seen from the other side
  /// of it than the scan point is no match (lio::seen_from_other_side). The two faces
  /// of a wall thinner than filter_size_map otherwise collapse into the face seen first, and
  /// scans of the other face register onto it: on maze seed 1 the odometry slid by the wall
  /// thickness (0.2 m) along a room whose end wall had been seen from behind (RESULTS.md).
  /// Not part of FAST-LIO2 (its ikd-tree keeps one point per box), so off in baseline().
  bool view_consistent_map = true;

  // --- The paper's additions (switchable) ------------------------------------------------
  bool tilt_calibration = true;        ///< EAROL Eq. (1)–(2): mount roll/pitch from rest
  double tilt_lowpass_alpha = 0.05;    ///< α of the low-pass of Eq. (2)
  bool tilt_online_refine = true;      ///< refine the tilt through b̂_a after take-off
  bool bezier_deskew = true;           ///< quadratic Bézier rate model over IMU triples
  int bezier_substeps = 4;             ///< integration steps per IMU interval
  bool mahalanobis_residuals = true;   ///< weight r by 1/√(nᵀΣn + range noise)
  bool degeneracy_damping = true;      ///< entropy-based detection + λ·P_degen damping
  double degeneracy_entropy_threshold = 0.9;  ///< H_th on each 3×3 block (ln 3 = 1.10)
  double degeneracy_gamma_threshold = 0.05;   ///< θ_th on normalised eigenvalues γ_i
  /// and the information per unit weight below this (degeneracy.hpp): translation, the share
  /// of the residual weight whose normals see along the direction. Measured per scan (seed 1,
  /// tilted, earol): the weakest horizontal share is 0.003–0.004 over the open field,
  /// 0.004–0.009 outdoors, 0.025 and more in the maze, while σ of those directions stays at
  /// millimetres (ATE 4–30 mm); at 0.005 most outdoor scans were flagged and the remapped
  /// update diverged (seed 1, ATE 67 m), at 0.001 outdoor seeds 1–3 flagged 86–93 scans and
  /// lost 1–4 mm of ATE, at 0.0005 seed 2 flagged 23 (RESULTS.md "lio"). A corridor's axis
  /// and a sphere's cross shifts have none (tests/lio/test_degeneracy.cpp).
  double degeneracy_min_info_translation = 0.0005;
  /// rotation, a mean squared lever arm [m²] (the weakest: maze roll 0.10–0.12, open-field
  /// yaw 0.4–0.6, outdoor 2–4)
  double degeneracy_min_info_rotation_m2 = 0.05;
  double degeneracy_lambda = 10.0;     ///< damping λ, relative to the block's largest eigenvalue
  bool adaptive_voxel = true;          ///< density-controlled scan voxel size, EAROL Eq. (12)
  double adaptive_eta = 0.3;           ///< gain η of Eq. (12)
  double adaptive_target_density = 3.0;  ///< N_target: raw points per occupied voxel
  double adaptive_min_voxel_m = 0.15;  ///< clamp of the adaptive voxel [m]
  /// Upper clamp of the adaptive voxel [m]. At 0.8 m the upright mount over the open field
  /// coarsened to 0.78 m (4,800 returns left), every scan was flagged degenerate and the
  /// damped filter drifted 0.5–1.5 m (RESULTS.md); 0.5 m keeps it at 0.006–0.008 m ATE.
  double adaptive_max_voxel_m = 0.5;
  bool dual_layer_map = true;          ///< coarse summaries when the fine layer has no match

  /// Switches every addition of the paper (and the robust kernel) on or off together: the one
  /// list of what `--mode earol` adds to `--mode baseline`.
  void set_additions(bool on) {
    tilt_calibration = on;
    tilt_online_refine = on;
    bezier_deskew = on;
    mahalanobis_residuals = on;
    degeneracy_damping = on;
    adaptive_voxel = on;
    dual_layer_map = on;
    robust_kernel = on;
    view_consistent_map = on;
  }

  /// Everything off: the FAST-LIO2-equivalent baseline (same code).
  static Config baseline() {
    Config c;
    c.set_additions(false);
    return c;
  }
  /// Everything on: EAROL.
  static Config earol() { return Config{}; }

  /// Takes the extrinsics, blind radius, range noise and IMU noise of a vehicle. The IMU's
  /// continuous densities become FAST-LIO's per-sample variances: white noise σ²·rate,
  /// bias random walk σ_rw²·rate (so that cov·dt² = σ_rw²·dt per step).
  void apply_vehicle(const VehicleConfig& v) {
    T_body_imu = v.lidar.T_body_imu();
    T_imu_lidar = v.lidar.T_lidar_imu().inverse();
    blind_m = v.lidar.blind_radius_m;
    range_noise_std_m = v.lidar.range_noise_std_m;
    max_range_m = v.lidar.max_range_m;
    acc_cov = square(v.imu.acc_noise_density) * v.imu.rate_hz;
    gyr_cov = square(v.imu.gyro_noise_density) * v.imu.rate_hz;
    b_acc_cov = square(v.imu.acc_bias_random_walk) * v.imu.rate_hz;
    b_gyr_cov = square(v.imu.gyro_bias_random_walk) * v.imu.rate_hz;
  }

  void validate() const {
    EAROL_CHECK(T_body_imu.matrix().allFinite() && T_imu_lidar.matrix().allFinite(),
                "lio extrinsics must be finite");
    EAROL_CHECK(std::abs(T_body_imu.linear().determinant() - 1.0) < 1e-6 &&
                    std::abs(T_imu_lidar.linear().determinant() - 1.0) < 1e-6,
                "lio extrinsic rotations must be proper rotations (det = 1)");
    EAROL_CHECK(std::isfinite(lidar_time_offset_s) && std::abs(lidar_time_offset_s) < 1.0,
                "lio.lidar_time_offset_s must be finite and below 1 s, got " << lidar_time_offset_s);
    EAROL_CHECK(blind_m >= 0.0 && max_range_m > blind_m,
                "lio: need 0 <= blind_m < max_range_m, got " << blind_m << ", " << max_range_m);
    EAROL_CHECK(point_stride >= 1, "lio.point_stride must be >= 1, got " << point_stride);
    EAROL_CHECK(range_noise_std_m >= 0.0, "lio.range_noise_std_m must be >= 0");
    EAROL_CHECK(acc_cov > 0.0 && gyr_cov > 0.0 && b_acc_cov >= 0.0 && b_gyr_cov >= 0.0,
                "lio IMU covariances must be positive (acc_cov, gyr_cov) and >= 0 (biases)");
    EAROL_CHECK(max_imu_gap_s > 0.0, "lio.max_imu_gap_s must be positive");
    EAROL_CHECK(gap_max_accel_mps2 >= 0.0, "lio.gap_max_accel_mps2 must be >= 0");
    EAROL_CHECK(init_duration_s > 0.0 && init_duration_s < 30.0,
                "lio.init_duration_s must be in (0, 30) s, got " << init_duration_s);
    EAROL_CHECK(rest_gyro_max_rads > 0.0 && rest_acc_std_max > 0.0,
                "lio rest-detection thresholds must be positive");
    EAROL_CHECK(init_pos_std_m > 0.0 && init_rot_std_rad > 0.0 && init_vel_std_mps > 0.0 &&
                    init_bias_acc_std > 0.0 && init_bias_gyro_std > 0.0 && init_gravity_std > 0.0,
                "lio initial standard deviations must be positive");
    EAROL_CHECK(filter_size_surf > 0.0 && filter_size_map > 0.0 && coarse_voxel_m > filter_size_map &&
                    map_voxel_m > filter_size_map && map_points_per_voxel >= 1,
                "lio voxel sizes must be positive, coarse_voxel_m and map_voxel_m > filter_size_map");
    EAROL_CHECK(map_radius_m > 0.0 && export_voxel_m > 0.0, "lio map radii must be positive");
    EAROL_CHECK(max_iteration >= 1 && max_iteration <= 50,
                "lio.max_iteration must be in [1, 50], got " << max_iteration);
    EAROL_CHECK(num_neighbors >= 3 && num_neighbors <= 20,
                "lio.num_neighbors must be in [3, 20], got " << num_neighbors);
    EAROL_CHECK(max_neighbor_dist_m > 0.0 && plane_thickness_m > 0.0 && laser_point_cov > 0.0 &&
                    max_residual_m > 0.0 && convergence_eps > 0.0 && min_matches >= 6,
                "lio registration thresholds must be positive (min_matches >= 6)");
    EAROL_CHECK(robust_scale_m > 0.0, "lio.robust_scale_m must be positive, got " << robust_scale_m);
    EAROL_CHECK(tilt_lowpass_alpha > 0.0 && tilt_lowpass_alpha <= 1.0,
                "lio.tilt_lowpass_alpha must be in (0, 1]");
    EAROL_CHECK(bezier_substeps >= 1 && bezier_substeps <= 64, "lio.bezier_substeps in [1, 64]");
    EAROL_CHECK(degeneracy_entropy_threshold > 0.0 && degeneracy_gamma_threshold > 0.0 &&
                    degeneracy_gamma_threshold < 1.0 / 3.0 && degeneracy_lambda >= 0.0 &&
                    degeneracy_min_info_translation > 0.0 && degeneracy_min_info_rotation_m2 > 0.0,
                "lio degeneracy thresholds: H_th > 0, 0 < θ_th < 1/3, λ >= 0");
    EAROL_CHECK(adaptive_eta > 0.0 && adaptive_target_density > 1.0 &&
                    adaptive_min_voxel_m > 0.0 && adaptive_max_voxel_m > adaptive_min_voxel_m,
                "lio adaptive voxel: η > 0, N_target > 1, 0 < min < max");
  }
};

}  // namespace earol::lio
