#pragma once
/// \file
/// `OdometryState`: what the odometry hands to the planner, controller and state machine.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "earol/core/time.hpp"

namespace earol {

/// Health of the estimate. Degenerate means some directions are weakly constrained by the
/// LiDAR (named in `OdometryState::degenerate_directions`), yet the estimate is usable.
enum class OdometryHealth { kOk, kDegenerate, kLost, kInitializing };

inline const char* to_string(OdometryHealth h) {
  switch (h) {
    case OdometryHealth::kOk: return "ok";
    case OdometryHealth::kDegenerate: return "degenerate";
    case OdometryHealth::kLost: return "lost";
    case OdometryHealth::kInitializing: return "initializing";
  }
  return "unknown";
}

/// Named pose axes, for the degenerate-direction summary (bit flags).
enum DegenerateAxis : unsigned {
  kAxisX = 1u << 0,
  kAxisY = 1u << 1,
  kAxisZ = 1u << 2,
  kAxisRoll = 1u << 3,
  kAxisPitch = 1u << 4,
  kAxisYaw = 1u << 5,
};

/// "x,y,yaw" for a bit set of DegenerateAxis flags ("" when none).
inline std::string degenerate_axes_to_string(unsigned axes) {
  static constexpr const char* kNames[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  std::string out;
  for (unsigned i = 0; i < 6; ++i) {
    if (axes & (1u << i)) {
      if (!out.empty()) out += ",";
      out += kNames[i];
    }
  }
  return out;
}

struct OdometryState {
  using Vec6 = Eigen::Matrix<double, 6, 1>;

  Seconds stamp_s = 0.0;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();          ///< body velocity [m/s]
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();       ///< body angular rate [rad/s]
  Eigen::Vector3d bias_acc = Eigen::Vector3d::Zero();         ///< accelerometer bias [m/s²]
  Eigen::Vector3d bias_gyro = Eigen::Vector3d::Zero();        ///< gyro bias [rad/s]
  Eigen::Vector3d gravity_world{0.0, 0.0, -9.81};             ///< estimated gravity [m/s²]
  /// Error-state covariance, order [p, θ, v, b_a, b_g, g] (18 × 18); θ is the right
  /// perturbation of R_world_imu.
  Eigen::Matrix<double, 18, 18> covariance = Eigen::Matrix<double, 18, 18>::Identity();
  OdometryHealth health = OdometryHealth::kInitializing;
  unsigned degenerate_axes = 0;                 ///< DegenerateAxis flags in the body frame
  std::vector<Vec6> degenerate_directions;      ///< unit pose directions [p; θ], body frame

  bool usable() const {
    return health == OdometryHealth::kOk || health == OdometryHealth::kDegenerate;
  }
};

}  // namespace earol
