#pragma once
// A test plant independent of the controller's model: rotation matrices (not quaternions),
// first-order body-rate loop and rotor lag, thrust saturation, mass mismatch and linear
// body-frame drag, integrated with explicit sub-steps at 1 kHz. Used before (and besides)
// the simulator's quadrotor.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>

#include "earol/core/control_command.hpp"
#include "earol/core/odometry_state.hpp"
#include "earol/core/platform.hpp"
#include "earol/core/so3.hpp"

namespace earol::nmpc::testing {

struct LagPlant {
  PlatformParams platform;
  double mass_scale = 1.1;  // true mass / nominal
  bool drag = true;
  double t_s = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  double thrust_n = 0.0;
  Eigen::Vector3d external_acc_world = Eigen::Vector3d::Zero();  // e.g. a steady wind push

  void step(const ControlCommand& cmd, double dt_s) {
    const int n = std::max(1, static_cast<int>(std::round(dt_s / 1e-3)));
    const double h = dt_s / n;
    const double t_cmd = std::clamp(cmd.thrust_n, 0.0, platform.max_thrust_n);
    for (int i = 0; i < n; ++i) {
      thrust_n += (t_cmd - thrust_n) * (1.0 - std::exp(-h / platform.motor_time_constant_s));
      omega +=
          (cmd.body_rate_rads - omega) * (1.0 - std::exp(-h / platform.body_rate_time_constant_s));
      const double m = platform.mass_kg * mass_scale;
      Eigen::Vector3d f = thrust_n * R.col(2) + m * Eigen::Vector3d(0, 0, -kGravity);
      if (drag) f -= R * platform.linear_drag_nspm.cwiseProduct(R.transpose() * v);
      f += m * external_acc_world;
      p += h * v + 0.5 * h * h * f / m;
      v += h * f / m;
      R = so3::normalized(R * so3::exp(h * omega));
      t_s += h;
    }
  }

  OdometryState odometry() const {
    OdometryState s;
    s.stamp_s = t_s;
    s.T_world_body.linear() = R;
    s.T_world_body.translation() = p;
    s.v_world = v;
    s.omega_body = omega;
    s.health = OdometryHealth::kOk;
    return s;
  }
};

}  // namespace earol::nmpc::testing
