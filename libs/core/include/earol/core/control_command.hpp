#pragma once
/// \file
/// `ControlCommand`: what the controller sends to a PX4-class flight controller in offboard
/// mode, and what the simulated vehicle's inner body-rate loop accepts.

#include <Eigen/Core>

#include "earol/core/time.hpp"

namespace earol {

struct ControlCommand {
  Seconds stamp_s = 0.0;
  double thrust_n = 0.0;                                     ///< collective thrust along body z [N]
  Eigen::Vector3d body_rate_rads = Eigen::Vector3d::Zero();  ///< desired body rates (FLU) [rad/s]
};

}  // namespace earol
