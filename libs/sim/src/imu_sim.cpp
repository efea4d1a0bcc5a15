// IMU simulation with lever arm, white noise and bias random walk.
#include "earol/sim/imu_sim.hpp"

#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "rng.hpp"

namespace earol::sim {

void ImuSimConfig::validate() const {
  EAROL_CHECK(initial_gyro_bias_std_rads >= 0.0 && std::isfinite(initial_gyro_bias_std_rads),
              "imu initial_gyro_bias_std_rads must be >= 0");
  EAROL_CHECK(initial_acc_bias_std_mps2 >= 0.0 && std::isfinite(initial_acc_bias_std_mps2),
              "imu initial_acc_bias_std_mps2 must be >= 0");
}

ImuSimulator::ImuSimulator(const ImuParams& params, const Eigen::Isometry3d& T_body_imu,
                           const ImuSimConfig& config)
    : params_(params), T_body_imu_(T_body_imu), config_(config) {
  params_.validate();
  config_.validate();
  EAROL_CHECK(T_body_imu.matrix().allFinite(), "T_body_imu must be finite");
  rng_state_ = detail::mix_seed(config_.seed, 0x696d75ULL);
  if (config_.noise) {
    for (int k = 0; k < 3; ++k) gyro_bias_[k] = config_.initial_gyro_bias_std_rads * gaussian();
    for (int k = 0; k < 3; ++k) acc_bias_[k] = config_.initial_acc_bias_std_mps2 * gaussian();
  }
}

double ImuSimulator::gaussian() { return detail::gaussian(rng_state_); }

ImuSample ImuSimulator::ideal(const KinematicState& k, const Eigen::Isometry3d& T_body_imu) {
  const Eigen::Vector3d& r = T_body_imu.translation();  // lever arm, body frame
  const Eigen::Vector3d& w = k.omega_body;
  // Acceleration of the IMU point: a + R (ω̇ × r + ω × (ω × r)).
  const Eigen::Vector3d a_imu_world =
      k.a_world + k.R_world_body * (k.omega_dot_body.cross(r) + w.cross(w.cross(r)));
  const Eigen::Matrix3d R_world_imu = k.R_world_body * T_body_imu.linear();
  ImuSample s;
  s.stamp_s = k.t_s;
  s.acc_imu = R_world_imu.transpose() * (a_imu_world + kGravity * Eigen::Vector3d::UnitZ());
  s.gyro_imu = T_body_imu.linear().transpose() * w;
  return s;
}

ImuSample ImuSimulator::measure(const KinematicState& k) {
  ImuSample s = ideal(k, T_body_imu_);
  if (!config_.noise) return s;
  const double dt = 1.0 / params_.rate_hz;
  // Discrete white noise: σ_d = N·√rate; bias random walk: σ_b = K·√dt per sample.
  const double sg = params_.gyro_noise_density * std::sqrt(params_.rate_hz);
  const double sa = params_.acc_noise_density * std::sqrt(params_.rate_hz);
  const double bg = params_.gyro_bias_random_walk * std::sqrt(dt);
  const double ba = params_.acc_bias_random_walk * std::sqrt(dt);
  for (int i = 0; i < 3; ++i) s.gyro_imu[i] += gyro_bias_[i] + sg * gaussian();
  for (int i = 0; i < 3; ++i) s.acc_imu[i] += acc_bias_[i] + sa * gaussian();
  for (int i = 0; i < 3; ++i) gyro_bias_[i] += bg * gaussian();
  for (int i = 0; i < 3; ++i) acc_bias_[i] += ba * gaussian();
  return s;
}

}  // namespace earol::sim
