#pragma once
/// \file
/// Initialisation from the resting start and the tilt auto-calibration of EAROL section IV-A.
///
/// At rest the accelerometer measures the specific force f̄ = R_imu_world·(−g) + β_a, which
/// points up. Eq. (1) (pitch = atan(a_x/a_z)) generalises to the rotation that takes f̄ to +ẑ:
/// it fixes roll and pitch; yaw is unobservable and comes from the config (docs/paper-notes.md).
/// Eq. (2) is the first-order low-pass of the accelerometer used for it.

#include <Eigen/Core>
#include <vector>

#include "earol/core/sensor_data.hpp"
#include "earol/lio/nav_state.hpp"

namespace earol::lio {

/// The yaw-free rotation R with R·f/|f| = +ẑ (shortest arc): the attitude of a frame whose
/// accelerometer reads f at rest, up to yaw.
Mat3 level_rotation(const Vec3& f_imu);

/// The mount R_body_imu implied by a body that is level at rest while the IMU reads f_imu:
/// roll and pitch from f, the remaining yaw taken from `R_body_imu_nominal`.
Mat3 calibrate_mount(const Vec3& f_imu, const Mat3& R_body_imu_nominal);

/// Roll and pitch [rad] of a rotation, as the mount's tilt is reported.
Vec3 tilt_roll_pitch_yaw(const Mat3& R_body_imu);

/// Rest detection and averaging over the first seconds of IMU data.
class RestDetector {
 public:
  struct Estimate {
    bool at_rest = false;
    int samples = 0;
    Vec3 mean_acc_imu = Vec3::Zero();      ///< mean specific force f̄ [m/s²]
    Vec3 lowpass_acc_imu = Vec3::Zero();   ///< EAROL Eq. (2) low-passed accelerometer [m/s²]
    Vec3 mean_gyro_imu = Vec3::Zero();     ///< mean angular rate = gyro bias at rest [rad/s]
    double acc_norm_std = 0.0;             ///< std of |ã| over the window [m/s²]
    double duration_s = 0.0;
  };

  RestDetector(double gyro_max_rads, double acc_std_max, double lowpass_alpha)
      : gyro_max_rads_(gyro_max_rads), acc_std_max_(acc_std_max), alpha_(lowpass_alpha) {}

  /// Add a sample; a sample that breaks rest restarts the window.
  void push(const ImuSample& s);
  Estimate estimate() const;
  void reset();

 private:
  double gyro_max_rads_, acc_std_max_, alpha_;
  int n_ = 0;
  double t0_ = 0.0, t_last_ = 0.0;
  Vec3 sum_acc_ = Vec3::Zero(), sum_gyro_ = Vec3::Zero(), lowpass_ = Vec3::Zero();
  double sum_norm_ = 0.0, sum_norm2_ = 0.0;
};

}  // namespace earol::lio
