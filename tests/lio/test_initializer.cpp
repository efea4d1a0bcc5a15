// Initialisation and tilt auto-calibration (EAROL Eq. (1)–(2)) with an injected mount error
// and accelerometer bias.
#include <gtest/gtest.h>

#include <random>

#include "earol/lio/initializer.hpp"

namespace earol::lio {
namespace {

double angle_between(const Mat3& a, const Mat3& b) { return so3::log(a.transpose() * b).norm(); }

TEST(Tilt, LevelRotationMapsSpecificForceUp) {
  const Vec3 f(3.0, -1.0, 8.0);
  EXPECT_LT((level_rotation(f) * f.normalized() - Vec3::UnitZ()).norm(), 1e-12);
  // Eq. (1) for a pure pitch: |pitch| = |atan(a_x / a_z)| (the sign is the IMU's axis
  // convention: a frame pitched by +p reads a_x = −g sin p).
  const double pitch = 0.3;
  const Vec3 f_pitch = so3::rot_y(pitch).transpose() * Vec3(0, 0, 9.81);
  const Vec3 rpy = so3::roll_pitch_yaw(level_rotation(f_pitch));
  EXPECT_NEAR(rpy(1), -std::atan(f_pitch.x() / f_pitch.z()), 1e-9);
  EXPECT_NEAR(rpy(1), pitch, 1e-9);
  EXPECT_NEAR(rpy(0), 0.0, 1e-9);
}

TEST(Tilt, CalibratesInjectedMountErrorWithin05Deg) {
  // Nominal: the paper's mount R_y(−20°)·R_x(180°). True mount a few degrees off.
  const Mat3 nominal = so3::rot_y(deg_to_rad(-20.0)) * so3::rot_x(kPi);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> err(-4.0, 4.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Mat3 truth = so3::rot_y(deg_to_rad(-20.0 + err(rng))) *
                       so3::rot_x(kPi + deg_to_rad(err(rng))) *
                       so3::rot_z(deg_to_rad(0.5 * err(rng)));
    // Bias ≤ 5 mg in a random direction; ICM40609-class noise at 200 Hz.
    const Vec3 bias = Vec3(n(rng), n(rng), n(rng)).normalized() * 0.005 * 9.81;
    RestDetector rest(0.05, 0.15, 0.01);
    const double yaw = 0.7;  // any heading of the level body
    const Mat3 R_world_imu = so3::rot_z(yaw) * truth;
    for (int k = 0; k < 400; ++k) {
      ImuSample s;
      s.stamp_s = k * 0.005;
      s.acc_imu = R_world_imu.transpose() * Vec3(0, 0, 9.81) + bias +
                  Vec3(n(rng), n(rng), n(rng)) * 0.02;
      s.gyro_imu = Vec3(0.002, -0.001, 0.003) + Vec3(n(rng), n(rng), n(rng)) * 0.003;
      rest.push(s);
    }
    const RestDetector::Estimate e = rest.estimate();
    ASSERT_TRUE(e.at_rest);
    EXPECT_NEAR(e.duration_s, 1.995, 1e-9);
    EXPECT_LT((e.mean_gyro_imu - Vec3(0.002, -0.001, 0.003)).norm(), 1e-3);
    const Mat3 est = calibrate_mount(e.lowpass_acc_imu, nominal);
    // Roll and pitch are observable; the yaw of the mount comes from the nominal config,
    // so compare the gravity direction in the body (the tilt) and the whole rotation with
    // the truth's yaw component restored.
    const Vec3 up_true = truth * R_world_imu.transpose() * Vec3::UnitZ();
    const Vec3 up_est = est * R_world_imu.transpose() * Vec3::UnitZ();
    EXPECT_LT(std::acos(std::min(1.0, up_true.dot(up_est))), deg_to_rad(0.5)) << trial;
    const Mat3 est_true_yaw = calibrate_mount(e.lowpass_acc_imu, truth);
    EXPECT_LT(angle_between(est_true_yaw, truth), deg_to_rad(0.5)) << trial;
    // The nominal mount is several degrees away from the truth: the calibration matters.
    EXPECT_GT(angle_between(nominal, truth), angle_between(est_true_yaw, truth));
  }
}

TEST(Rest, MotionRestartsTheWindow) {
  RestDetector rest(0.05, 0.15, 0.05);
  for (int k = 0; k < 100; ++k) {
    ImuSample s;
    s.stamp_s = k * 0.005;
    s.acc_imu = Vec3(0, 0, 9.81);
    s.gyro_imu = (k == 60) ? Vec3(0, 0, 2.0) : Vec3::Zero();
    rest.push(s);
  }
  const RestDetector::Estimate e = rest.estimate();
  EXPECT_TRUE(e.at_rest);
  EXPECT_EQ(e.samples, 39);  // samples 61..99
}

}  // namespace
}  // namespace earol::lio
