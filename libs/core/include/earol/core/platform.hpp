#pragma once
/// \file
/// The vehicle and sensor parameters of the paper (Table I and section VII-A), with the
/// MID360 mount geometry of docs/paper-notes.md. One Config-style aggregate per concern, each with
/// a validate() that throws earol::Error naming the offending field.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"

namespace earol {

/// Airframe (EAROL Table I).
struct PlatformParams {
  double mass_kg = 1.89;                                     ///< take-off mass [kg]
  double max_thrust_n = 50.485;                              ///< total thrust at full throttle [N]
  Eigen::Vector3d inertia_kgm2{3.69e-3, 3.02e-3, 5.54e-3};   ///< diagonal inertia [kg·m²]
  double wheelbase_m = 0.35;                                 ///< motor-to-motor diagonal [m]
  double motor_time_constant_s = 0.03;                       ///< first-order rotor lag [s]
  double torque_coefficient_m = 0.016;                       ///< rotor drag torque / thrust [m]
  Eigen::Vector3d linear_drag_nspm{0.25, 0.25, 0.35};        ///< body-frame linear drag [N·s/m]
  double max_body_rate_rads = 6.0;                           ///< body-rate command limit [rad/s]
  double body_rate_time_constant_s = 0.04;                   ///< inner rate loop response [s]
  double collision_radius_m = 0.25;                          ///< airframe half-width + margin [m]

  double hover_thrust_n() const { return mass_kg * kGravity; }
  double thrust_to_weight() const { return max_thrust_n / hover_thrust_n(); }

  void validate() const {
    EAROL_CHECK(std::isfinite(mass_kg) && mass_kg > 0.0,
                "platform.mass_kg must be positive, got " << mass_kg);
    EAROL_CHECK(max_thrust_n > hover_thrust_n(),
                "platform.max_thrust_n (" << max_thrust_n << " N) must exceed the weight ("
                                          << hover_thrust_n() << " N)");
    EAROL_CHECK((inertia_kgm2.array() > 0.0).all(),
                "platform.inertia_kgm2 must be positive, got " << inertia_kgm2.transpose());
    EAROL_CHECK(wheelbase_m > 0.0, "platform.wheelbase_m must be positive, got " << wheelbase_m);
    EAROL_CHECK(motor_time_constant_s >= 0.0,
                "platform.motor_time_constant_s must be >= 0, got " << motor_time_constant_s);
    EAROL_CHECK(max_body_rate_rads > 0.0,
                "platform.max_body_rate_rads must be positive, got " << max_body_rate_rads);
    EAROL_CHECK(body_rate_time_constant_s > 0.0, "platform.body_rate_time_constant_s must be "
                                                 "positive, got " << body_rate_time_constant_s);
    EAROL_CHECK((linear_drag_nspm.array() >= 0.0).all(),
                "platform.linear_drag_nspm must be >= 0");
    EAROL_CHECK(collision_radius_m > 0.0,
                "platform.collision_radius_m must be positive, got " << collision_radius_m);
  }
};

/// Noise model of an IMU in continuous time (ICM40609-class defaults, the MID360's IMU).
struct ImuParams {
  double rate_hz = 200.0;                 ///< sample rate [Hz]
  double gyro_noise_density = 2.4e-4;     ///< white noise [rad/s/√Hz] (≈ 0.014 °/s/√Hz)
  double acc_noise_density = 1.5e-3;      ///< white noise [m/s²/√Hz] (≈ 150 µg/√Hz)
  double gyro_bias_random_walk = 2.0e-5;  ///< bias random walk [rad/s²/√Hz]
  double acc_bias_random_walk = 3.0e-4;   ///< bias random walk [m/s³/√Hz]
  bool acc_in_g = true;                   ///< the MID360 driver publishes acceleration in g

  void validate() const {
    EAROL_CHECK(rate_hz > 0.0, "imu.rate_hz must be positive, got " << rate_hz);
    EAROL_CHECK(gyro_noise_density >= 0.0 && acc_noise_density >= 0.0 &&
                    gyro_bias_random_walk >= 0.0 && acc_bias_random_walk >= 0.0,
                "imu noise densities must be >= 0");
  }
};

/// The two MID360 mounts of the paper.
enum class LidarMount { kTilted, kUpright };

inline const char* to_string(LidarMount mount) {
  return mount == LidarMount::kTilted ? "tilted" : "upright";
}

inline LidarMount lidar_mount_from_string(const std::string& name) {
  if (name == "tilted") return LidarMount::kTilted;
  if (name == "upright") return LidarMount::kUpright;
  throw Error("unknown LiDAR mount '" + name + "' (expected tilted or upright)");
}

/// Livox MID360 parameters (section VII-A) and its placement on the airframe.
struct LidarParams {
  double points_per_second = 200000.0;  ///< [1/s]
  double frame_rate_hz = 10.0;          ///< [Hz]
  double min_elevation_deg = -7.0;      ///< sensor-frame FOV lower edge [deg]
  double max_elevation_deg = 52.0;      ///< sensor-frame FOV upper edge [deg]
  double min_range_m = 0.1;             ///< [m]
  double max_range_m = 40.0;            ///< [m]
  double range_noise_std_m = 0.02;      ///< Gaussian range noise [m]
  double blind_radius_m = 0.3;          ///< returns closer than this are the airframe [m]
  LidarMount mount = LidarMount::kTilted;
  /// Sensor origin in the body frame [m]: under the airframe, slightly forward.
  Eigen::Vector3d t_body_lidar{0.10, 0.0, -0.08};
  /// The MID360's IMU inside its housing, in the LiDAR frame [m] (Livox MID360 manual).
  Eigen::Vector3d t_lidar_imu{0.011, 0.02329, -0.04412};

  /// Rotation of the mount (docs/paper-notes.md): tilted = R_y(−20°)·R_x(180°), upright = I.
  Eigen::Matrix3d R_body_lidar() const {
    if (mount == LidarMount::kTilted) {
      return so3::rot_y(deg_to_rad(-20.0)) * so3::rot_x(kPi);
    }
    return Eigen::Matrix3d::Identity();
  }

  Eigen::Isometry3d T_body_lidar() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_body_lidar();
    T.translation() = t_body_lidar;
    return T;
  }

  /// The IMU is rigidly inside the LiDAR housing with the LiDAR's axes.
  Eigen::Isometry3d T_lidar_imu() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = t_lidar_imu;
    return T;
  }

  Eigen::Isometry3d T_body_imu() const { return T_body_lidar() * T_lidar_imu(); }

  double points_per_frame() const { return points_per_second / frame_rate_hz; }

  void validate() const {
    EAROL_CHECK(points_per_second > 0.0, "lidar.points_per_second must be positive");
    EAROL_CHECK(frame_rate_hz > 0.0, "lidar.frame_rate_hz must be positive, got " << frame_rate_hz);
    EAROL_CHECK(min_elevation_deg < max_elevation_deg && min_elevation_deg >= -90.0 &&
                    max_elevation_deg <= 90.0,
                "lidar elevation range must satisfy -90 <= min < max <= 90, got ["
                    << min_elevation_deg << ", " << max_elevation_deg << "]");
    EAROL_CHECK(min_range_m >= 0.0 && min_range_m < max_range_m,
                "lidar range must satisfy 0 <= min_range_m < max_range_m, got ["
                    << min_range_m << ", " << max_range_m << "]");
    EAROL_CHECK(range_noise_std_m >= 0.0,
                "lidar.range_noise_std_m must be >= 0, got " << range_noise_std_m);
    EAROL_CHECK(blind_radius_m >= 0.0, "lidar.blind_radius_m must be >= 0, got " << blind_radius_m);
  }
};

/// Everything `config/platform.yaml` describes.
struct VehicleConfig {
  PlatformParams platform;
  ImuParams imu;
  LidarParams lidar;
  double control_rate_hz = 50.0;  ///< NMPC rate (paper) [Hz]

  void validate() const {
    platform.validate();
    imu.validate();
    lidar.validate();
    EAROL_CHECK(control_rate_hz > 0.0, "control_rate_hz must be positive, got " << control_rate_hz);
  }
};

}  // namespace earol
