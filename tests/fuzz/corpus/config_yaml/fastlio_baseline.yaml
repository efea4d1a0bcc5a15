# The FAST-LIO2-equivalent baseline: the same filter with the paper's additions switched off.
common:
  lid_topic: /livox/lidar
  imu_topic: /livox/imu
preprocess:
  blind: 0.3
mapping:
  acc_cov: 0.1
  gyr_cov: 0.1
  b_acc_cov: 0.0001
  b_gyr_cov: 0.0001
  filter_size_surf: 0.3
  filter_size_map: 0.15
  max_iteration: 4
  extrinsic_est_en: false
  extrinsic_T: [-0.011, -0.02329, 0.04412]
  extrinsic_R: [1, 0, 0, 0, 1, 0, 0, 0, 1]
earol:
  mode: baseline
  voxel_centroids: true           # pcl::VoxelGrid centroids of the deskewed scan, as FAST-LIO2
