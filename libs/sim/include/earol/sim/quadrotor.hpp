#pragma once
/// \file
/// `Quadrotor`: the simulated airframe. It takes what a PX4-class flight controller takes in
/// offboard mode (collective thrust + body rates, earol::ControlCommand) and closes a body-rate
/// inner loop itself: rate error → torques → rotor thrusts through the X-mixer → first-order
/// motor lag → rigid body with the paper's mass and inertia (EAROL Table I), linear body drag,
/// optional wind, gusts and mass mismatch, and ground contact. Fixed-step RK4 (1 kHz default).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "earol/core/control_command.hpp"
#include "earol/core/platform.hpp"

namespace earol::sim {

/// Full state of the simulated vehicle.
struct QuadrotorState {
  double t_s = 0.0;                                               ///< simulation time [s]
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();              ///< body origin [m]
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();              ///< [m/s]
  Eigen::Matrix3d R_world_body = Eigen::Matrix3d::Identity();     ///< attitude (FLU body)
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();           ///< body rates [rad/s]
  Eigen::Vector4d rotor_thrust_n = Eigen::Vector4d::Zero();       ///< per-rotor thrust [N]
  bool on_ground = false;                                         ///< resting on the ground
};

/// Simulation options of the airframe (what the platform file does not say).
struct QuadrotorConfig {
  double step_s = 1e-3;                 ///< fixed integration step (RK4) [s]
  double mass_scale = 1.0;              ///< true mass / nominal mass (model mismatch) [-]
  double inertia_scale = 1.0;           ///< true inertia / nominal inertia [-]
  Eigen::Vector3d wind_world = Eigen::Vector3d::Zero();  ///< mean wind velocity [m/s]
  double gust_std_mps = 0.0;            ///< std of the gust (Ornstein–Uhlenbeck) per axis [m/s]
  double gust_time_constant_s = 2.0;    ///< gust correlation time [s]
  bool drag = true;                     ///< linear body drag on/off
  bool motor_lag = true;                ///< first-order rotor lag on/off (else instantaneous)
  /// Rate-loop bandwidth. 0 = derive the gain so that the step response (rate loop and motor
  /// lag together) reaches 63 % after PlatformParams::body_rate_time_constant_s.
  double rate_gain_per_s = 0.0;         ///< proportional rate gain [1/s] (0 = automatic)
  double vibration_acc_mps2 = 0.0;      ///< rotor-induced vibration amplitude at hover [m/s²]
  double vibration_frequency_hz = 140.0;  ///< rotor vibration frequency [Hz]
  double ground_height_m = 0.0;         ///< z of the (flat) ground under the vehicle [m]
  double gear_height_m = 0.15;          ///< body origin above the ground when resting [m]
  std::uint64_t seed = 0;               ///< gusts and vibration phases

  void validate() const;
};

class Quadrotor {
 public:
  explicit Quadrotor(const PlatformParams& platform, const QuadrotorConfig& config = {});

  /// Set the state; a state at or below gear height with no thrust is put on the ground.
  void reset(const QuadrotorState& state);

  /// Advance by dt_s (split into config.step_s RK4 steps; dt_s need not be a multiple, the
  /// last sub-step is shortened). The command is held constant (zero-order hold).
  void step(const ControlCommand& cmd, double dt_s);

  const QuadrotorState& state() const { return state_; }

  /// Specific force (accelerometer without noise) at the body origin, body frame [m/s²],
  /// evaluated at the current state and last command; includes vibration when configured.
  Eigen::Vector3d specific_force_body() const;
  /// Angular acceleration of the body at the current state [rad/s²].
  Eigen::Vector3d angular_acceleration_body() const;
  /// Acceleration of the body origin in the world at the current state [m/s²].
  Eigen::Vector3d acceleration_world() const;
  /// Velocity change imposed by ground contact since the last call, world frame [m/s], and
  /// reset. Touch-down stops the vehicle within one step, an impulse that the instantaneous
  /// acceleration_world() misses; an IMU sampling every dt adds Δv/dt to the acceleration it
  /// measures, as a real accelerometer integrating over its sample period would see it.
  Eigen::Vector3d take_contact_delta_v_world() {
    const Eigen::Vector3d dv = contact_dv_world_;
    contact_dv_world_.setZero();
    return dv;
  }

  /// Rotor thrusts that would produce collective thrust and body torque (X mixer), unclipped.
  Eigen::Vector4d mix(double thrust_n, const Eigen::Vector3d& torque_body_nm) const;
  /// Collective thrust and body torque of given rotor thrusts.
  void unmix(const Eigen::Vector4d& rotor_thrust_n, double* thrust_n,
             Eigen::Vector3d* torque_body_nm) const;

  double mass_kg() const { return mass_kg_; }
  const Eigen::Vector3d& inertia_kgm2() const { return inertia_kgm2_; }
  double rate_gain_per_s() const { return rate_gain_; }
  const PlatformParams& platform() const { return platform_; }
  const QuadrotorConfig& config() const { return config_; }

 private:
  struct Derivative;
  struct Integrated {
    Eigen::Vector3d p, v;
    Eigen::Quaterniond q;
    Eigen::Vector3d w;
    Eigen::Vector4d f;
  };
  Derivative derivative(const Integrated& x, const ControlCommand& cmd) const;
  void substep(const ControlCommand& cmd, double h);
  void update_gust(double h);

  PlatformParams platform_;
  QuadrotorConfig config_;
  double mass_kg_ = 0.0;
  Eigen::Vector3d inertia_kgm2_;
  double rate_gain_ = 0.0;
  double rotor_max_n_ = 0.0;
  Eigen::Matrix4d mixer_;      ///< rotor thrusts → (T, τx, τy, τz)
  Eigen::Matrix4d mixer_inv_;  ///< (T, τx, τy, τz) → rotor thrusts
  QuadrotorState state_;
  ControlCommand last_cmd_;
  Eigen::Vector3d gust_world_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d contact_dv_world_ = Eigen::Vector3d::Zero();  ///< see take_contact_delta_v_world
  std::uint64_t rng_state_ = 0;
  Eigen::Vector3d vibration_phase_ = Eigen::Vector3d::Zero();
};

}  // namespace earol::sim
