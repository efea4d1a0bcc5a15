# The FAST-LIO2-equivalent baseline: the same filter with the paper.3
mapping:
  acc_cov: 0.1
  gyrw_coÞv: 0.1
  b_acc_cov: 0.0001
  b_gyr_cov: 0.0001
  ÿ#uZ­XIófilter_size_surf: 0.1
? filter_size_map: 0.15
  max_iteration: 4
  extrinsic_est_en: false
  extainsic_T: [-0.011, -0.02329, 0.04412]
  ed scan, as FA-OSITL2
