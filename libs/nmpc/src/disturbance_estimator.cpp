#include "earol/nmpc/disturbance_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace earol::nmpc {

DisturbanceEstimator::DisturbanceEstimator(const Config& config, const PlatformParams& platform)
    : config_(config), platform_(platform) {
  config_.validate();
  platform_.validate();
  reset();
}

void DisturbanceEstimator::reset() {
  d_world_.setZero();
  eta_ = 0.0;
  P_.setZero();
  P_.topLeftCorner<3, 3>().diagonal().setConstant(square(1.0));  // prior: ±1 m/s²
  P_(3, 3) = square(0.1);                                        // prior: ±10 % thrust
  have_previous_ = false;
  thrust_rotor_n_ = platform_.hover_thrust_n();
  thrust_cmd_n_ = thrust_rotor_n_;
}

void DisturbanceEstimator::command_applied(double thrust_n) {
  if (std::isfinite(thrust_n)) thrust_cmd_n_ = thrust_n;
}

void DisturbanceEstimator::update(const OdometryState& state) {
  const Eigen::Matrix3d R = state.T_world_body.linear();
  const bool finite = state.v_world.allFinite() && R.allFinite() && std::isfinite(state.stamp_s);
  if (!finite || !config_.estimate_disturbance) {
    have_previous_ = false;
    return;
  }
  const Eigen::Vector3d z_body = R.col(2);
  const double dt = state.stamp_s - prev_t_s_;
  if (!have_previous_ || dt <= 1e-4 || dt > 0.5) {
    have_previous_ = true;
    prev_t_s_ = state.stamp_s;
    prev_v_world_ = state.v_world;
    prev_z_body_ = z_body;
    return;
  }

  // Mean rotor thrust over the interval under the first-order lag T_r' = (T_cmd − T_r)/τ.
  const double tau = platform_.motor_time_constant_s;
  double thrust_mean = thrust_cmd_n_;
  if (tau > 1e-6) {
    const double decay = std::exp(-dt / tau);
    thrust_mean = thrust_cmd_n_ + (thrust_rotor_n_ - thrust_cmd_n_) * tau / dt * (1.0 - decay);
    thrust_rotor_n_ = thrust_cmd_n_ + (thrust_rotor_n_ - thrust_cmd_n_) * decay;
  } else {
    thrust_rotor_n_ = thrust_cmd_n_;
  }

  // Predict: random walks.
  P_.topLeftCorner<3, 3>().diagonal().array() += square(config_.disturbance_process_std) * dt;
  P_(3, 3) += square(config_.thrust_scale_process_std) * dt;

  // Measure: a − g − (T/m) z = d + η (T/m) z.
  const Eigen::Vector3d z_mid = (prev_z_body_ + z_body).normalized();
  const Eigen::Vector3d thrust_acc = thrust_mean / platform_.mass_kg * z_mid;
  const Eigen::Vector3d gravity(0.0, 0.0, -kGravity);
  const Eigen::Vector3d a_meas = (state.v_world - prev_v_world_) / dt;
  const Eigen::Vector3d y = a_meas - gravity - thrust_acc;
  Eigen::Matrix<double, 3, 4> H;
  H.leftCols<3>().setIdentity();
  H.col(3) = thrust_acc;
  const Eigen::Vector3d innovation = y - d_world_ - eta_ * thrust_acc;
  const Eigen::Matrix3d S =
      H * P_ * H.transpose() + square(config_.acceleration_noise_std) * Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, 4, 3> K = P_ * H.transpose() * S.inverse();
  const Eigen::Vector4d delta = K * innovation;
  d_world_ += delta.head<3>();
  eta_ += delta(3);
  P_ = (Eigen::Matrix4d::Identity() - K * H) * P_;
  P_ = 0.5 * (P_ + P_.transpose()).eval();

  // Physical bounds: a filter fed with a crash or a lag transient must not command nonsense.
  const double dn = d_world_.norm();
  if (dn > config_.max_disturbance_mps2) d_world_ *= config_.max_disturbance_mps2 / dn;
  eta_ = std::clamp(eta_, -config_.max_thrust_scale_error, config_.max_thrust_scale_error);

  prev_t_s_ = state.stamp_s;
  prev_v_world_ = state.v_world;
  prev_z_body_ = z_body;
}

ModelParams DisturbanceEstimator::model_params() const {
  ModelParams p;
  p.mass_kg = platform_.mass_kg;
  p.thrust_scale = 1.0 + eta_;
  p.accel_disturbance_world = d_world_;
  return p;
}

}  // namespace earol::nmpc
