# earol platform: the paper's airframe (EAROL Table I) with a Livox MID360 mounted
# upside-down and tilted 20° (docs/paper-notes.md). Units are in the key names.
platform:
  mass_kg: 1.89                       # take-off mass
  max_thrust_n: 50.485                # thrust-to-weight 2.67
  inertia_kgm2: [3.69e-3, 3.02e-3, 5.54e-3]
  wheelbase_m: 0.35
  motor_time_constant_s: 0.03         # first-order rotor lag
  torque_coefficient_m: 0.016         # rotor drag torque per newton of thrust
  linear_drag_nspm: [0.25, 0.25, 0.35]
  max_body_rate_rads: 6.0             # body-rate command limit of the flight controller
  body_rate_time_constant_s: 0.04     # inner rate loop response
  collision_radius_m: 0.25            # half the wheelbase plus propeller tips and margin

imu:                                  # MID360 built-in IMU (ICM40609 class)
  rate_hz: 200
  gyro_noise_density: 2.4e-4          # rad/s/sqrt(Hz)
  acc_noise_density: 1.5e-3           # m/s^2/sqrt(Hz)
  gyro_bias_random_walk: 2.0e-5       # rad/s^2/sqrt(Hz)
  acc_bias_random_walk: 3.0e-4        # m/s^3/sqrt(Hz)
  acc_in_g: true                      # the Livox driver publishes acceleration in g

lidar:                                # Livox MID360
  points_per_second: 200000
  frame_rate_hz: 10
  min_elevation_deg: -7
  max_elevation_deg: 52
  min_range_m: 0.1
  max_range_m: 40
  range_noise_std_m: 0.02
  blind_radius_m: 0.3
  mount: tilted                       # tilted (paper) or upright (conventional)
  t_body_lidar: [0.10, 0.0, -0.08]    # sensor origin in the body frame
  t_lidar_imu: [0.011, 0.02329, -0.04412]

control_rate_hz: 50
