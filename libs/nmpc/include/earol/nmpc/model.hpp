#pragma once
/// \file
/// The quadrotor model the NMPC predicts with (docs/paper-notes.md "Control": states p, v, q;
/// inputs collective thrust and body rates, what a PX4-class flight controller takes in offboard
/// mode). Continuous dynamics
///   ṗ = v,   v̇ = (1 + η)·(T/m)·R(q)·e_z + g + d,   q̇ = ½ q ⊗ (0, ω),
/// with the thrust-model error η and the external acceleration d (world frame) supplied by
/// the disturbance estimator, discretised with one classical RK4 step per horizon interval.
/// The Jacobians of the discrete map are exact derivatives of the RK4 stages (chain rule
/// through k1…k4), not finite differences.
///
/// State layout x = [p_world (3), v_world (3), q_world_body (4: x, y, z, w as Eigen stores
/// it)], input u = [thrust_n, ω_x, ω_y, ω_z] (body FLU, rad/s).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "earol/core/control_command.hpp"
#include "earol/core/math.hpp"

namespace earol::nmpc {

constexpr int kStateDim = 10;
constexpr int kInputDim = 4;

using State = Eigen::Matrix<double, kStateDim, 1>;
using Input = Eigen::Matrix<double, kInputDim, 1>;
using StateMatrix = Eigen::Matrix<double, kStateDim, kStateDim>;
using InputMatrix = Eigen::Matrix<double, kStateDim, kInputDim>;

/// Indices into State.
constexpr int kPos = 0;
constexpr int kVel = 3;
constexpr int kQuat = 6;  ///< q.x at 6, q.y at 7, q.z at 8, q.w at 9

/// What the model knows of the vehicle, updated each call from the estimator.
struct ModelParams {
  double mass_kg = 1.89;                                              ///< nominal mass [kg]
  double thrust_scale = 1.0;                                          ///< 1 + η [-]
  Eigen::Vector3d accel_disturbance_world = Eigen::Vector3d::Zero();  ///< d [m/s²]
  Eigen::Vector3d gravity_world{0.0, 0.0, -kGravity};                 ///< g [m/s²]
};

/// Pack / unpack helpers.
inline State make_state(const Eigen::Vector3d& p_world, const Eigen::Vector3d& v_world,
                        const Eigen::Quaterniond& q_world_body) {
  State x;
  x.segment<3>(kPos) = p_world;
  x.segment<3>(kVel) = v_world;
  x.segment<4>(kQuat) = q_world_body.coeffs();
  return x;
}

inline Eigen::Quaterniond state_quaternion(const State& x) {
  return Eigen::Quaterniond(x(kQuat + 3), x(kQuat), x(kQuat + 1), x(kQuat + 2));
}

inline Input make_input(const ControlCommand& cmd) {
  Input u;
  u << cmd.thrust_n, cmd.body_rate_rads;
  return u;
}

inline ControlCommand make_command(const Input& u, double stamp_s) {
  ControlCommand cmd;
  cmd.stamp_s = stamp_s;
  cmd.thrust_n = u(0);
  cmd.body_rate_rads = u.tail<3>();
  return cmd;
}

/// Continuous dynamics ẋ = f(x, u) with optional Jacobians ∂f/∂x and ∂f/∂u.
State dynamics(const State& x, const Input& u, const ModelParams& params,
               StateMatrix* J_f_x = nullptr, InputMatrix* J_f_u = nullptr);

/// One RK4 step of length dt_s with optional exact Jacobians of the discrete map.
State rk4_step(const State& x, const Input& u, double dt_s, const ModelParams& params,
               StateMatrix* J_next_x = nullptr, InputMatrix* J_next_u = nullptr);

}  // namespace earol::nmpc
