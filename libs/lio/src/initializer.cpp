#include "earol/lio/initializer.hpp"

#include <cmath>

namespace earol::lio {

Mat3 level_rotation(const Vec3& f_imu) {
  const Vec3 up = f_imu.normalized();
  return Eigen::Quaterniond::FromTwoVectors(up, Vec3::UnitZ()).toRotationMatrix();
}

Mat3 calibrate_mount(const Vec3& f_imu, const Mat3& R_body_imu_nominal) {
  // Every R with R f̂ = ẑ is Rz(α)·R_level; pick α so that R is closest to the nominal mount.
  const Mat3 R_level = level_rotation(f_imu);
  const Mat3 M = R_body_imu_nominal * R_level.transpose();
  const double alpha = std::atan2(M(1, 0) - M(0, 1), M(0, 0) + M(1, 1));
  return so3::rot_z(alpha) * R_level;
}

Vec3 tilt_roll_pitch_yaw(const Mat3& R_body_imu) { return so3::roll_pitch_yaw(R_body_imu); }

void RestDetector::reset() {
  n_ = 0;
  sum_acc_.setZero();
  sum_gyro_.setZero();
  sum_norm_ = sum_norm2_ = 0.0;
}

void RestDetector::push(const ImuSample& s) {
  if (!s.acc_imu.allFinite() || !s.gyro_imu.allFinite()) return;
  // Rest breaks when the rate is large, or |ã| leaves the running mean by 4 allowed σ.
  bool moving = s.gyro_imu.norm() > 3.0 * gyro_max_rads_;
  if (n_ >= 10) {
    const double mean_norm = sum_norm_ / n_;
    moving = moving || std::abs(s.acc_imu.norm() - mean_norm) > 4.0 * acc_std_max_ ||
             (sum_gyro_ / n_).norm() > gyro_max_rads_;
  }
  if (moving) {  // the moving sample itself does not start the new window
    reset();
    return;
  }
  if (n_ == 0) {
    t0_ = s.stamp_s;
    lowpass_ = s.acc_imu;
  }
  // EAROL Eq. (2): a_filtered(k) = α a(k) + (1 − α) a_filtered(k − 1).
  lowpass_ = alpha_ * s.acc_imu + (1.0 - alpha_) * lowpass_;
  ++n_;
  t_last_ = s.stamp_s;
  sum_acc_ += s.acc_imu;
  sum_gyro_ += s.gyro_imu;
  const double nrm = s.acc_imu.norm();
  sum_norm_ += nrm;
  sum_norm2_ += nrm * nrm;
}

RestDetector::Estimate RestDetector::estimate() const {
  Estimate e;
  e.samples = n_;
  if (n_ == 0) return e;
  e.mean_acc_imu = sum_acc_ / n_;
  e.mean_gyro_imu = sum_gyro_ / n_;
  e.lowpass_acc_imu = lowpass_;
  const double mean = sum_norm_ / n_;
  e.acc_norm_std = std::sqrt(std::max(0.0, sum_norm2_ / n_ - mean * mean));
  e.duration_s = t_last_ - t0_;
  e.at_rest = n_ >= 10 && e.acc_norm_std < acc_std_max_ && e.mean_gyro_imu.norm() < gyro_max_rads_;
  return e;
}

}  // namespace earol::lio
