#pragma once
/// \file
/// `ImuSimulator`: the MID360's built-in IMU (ICM40609-class, earol::ImuParams) from the true
/// kinematics of the body. The IMU sits in the LiDAR housing (LidarParams::T_body_imu()), so
/// its specific force carries the lever-arm terms ω̇×r + ω×(ω×r). Noise model: white noise
/// (density·√rate per sample) and a bias random walk (random-walk density·√dt per sample),
/// the continuous-time model of Kalibr / FAST-LIO's process noise.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "earol/core/platform.hpp"
#include "earol/core/sensor_data.hpp"
#include "earol/sim/kinematics.hpp"

namespace earol::sim {

struct ImuSimConfig {
  bool noise = true;                         ///< add white noise and bias random walk
  double initial_gyro_bias_std_rads = 1e-3;  ///< std of the turn-on gyro bias [rad/s]
  double initial_acc_bias_std_mps2 = 0.02;   ///< std of the turn-on accelerometer bias [m/s²]
  std::uint64_t seed = 0;

  void validate() const;
};

class ImuSimulator {
 public:
  ImuSimulator(const ImuParams& params, const Eigen::Isometry3d& T_body_imu,
               const ImuSimConfig& config = {});

  /// One sample at k.t_s (acceleration in m/s²). Advances the bias random walk by one
  /// sample period; call at the IMU rate.
  ImuSample measure(const KinematicState& k);

  /// Noiseless specific force and rate in the IMU frame (static: the reference of the tests).
  static ImuSample ideal(const KinematicState& k, const Eigen::Isometry3d& T_body_imu);

  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  const Eigen::Vector3d& acc_bias() const { return acc_bias_; }
  const ImuParams& params() const { return params_; }

 private:
  double gaussian();

  ImuParams params_;
  Eigen::Isometry3d T_body_imu_;
  ImuSimConfig config_;
  std::uint64_t rng_state_ = 0;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc_bias_ = Eigen::Vector3d::Zero();
};

}  // namespace earol::sim
