# earol lio on a Livox MID360 mounted upside-down and tilted 20° (EAROL paper), FAST-LIO's
# file layout: keys of FAST-LIO mean the same thing here; `earol:` holds the rest.
# Extrinsics of the body come from --platform / --mount; this file sets the LiDAR–IMU part.
common:
  lid_topic: /livox/lidar
  imu_topic: /livox/imu
  time_offset_lidar_to_imu: 0.0   # [s] added to LiDAR stamps
  acc_unit: auto                  # g | m/s2 | auto (the MID360 driver publishes g)
preprocess:
  lidar_type: 1                   # accepted, the reader detects CustomMsg / PointCloud2
  blind: 0.3                      # [m] returns closer than this are the airframe
  point_filter_num: 1             # keep every n-th return
mapping:
  acc_cov: 0.1                    # [(m/s²)²] per-sample variance (FAST-LIO semantics)
  gyr_cov: 0.1                    # [(rad/s)²]
  b_acc_cov: 0.0001               # [(m/s²)²]
  b_gyr_cov: 0.0001               # [(rad/s)²]
  filter_size_surf: 0.3           # [m] scan voxel (start value of the adaptive voxel)
  filter_size_map: 0.15           # [m] min spacing of map points
  max_iteration: 4
  det_range: 100.0                # [m]
  extrinsic_est_en: false
  extrinsic_T: [-0.011, -0.02329, 0.04412]   # [m] LiDAR in the IMU frame (MID360 manual)
  extrinsic_R: [1, 0, 0,
                0, 1, 0,
                0, 0, 1]
earol:
  mode: earol                     # earol (all additions) | baseline (FAST-LIO2-equivalent)
  init_duration_s: 1.0            # [s] at rest before the filter starts
  voxel_centroids: true           # scan voxel = centroid of its deskewed returns (FAST-LIO2); false: first return
  degeneracy_lambda: 10.0
  adaptive_target_density: 3.0    # raw points per occupied voxel
