#pragma once
/// \file
/// `TargetEstimate`: the tracked target (the ring on the ground vehicle) as the yaw planner
/// and the state machine see it.

#include <Eigen/Core>

#include "earol/core/time.hpp"

namespace earol {

struct TargetEstimate {
  Seconds stamp_s = 0.0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< target centre [m]
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();  ///< [m/s]
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();  ///< [p, v]
  bool tracked = false;   ///< false before acquisition and after loss
  int detections = 0;     ///< detections fused since acquisition
  /// How sure the tracker is that this track is the target and not clutter, in [0, 1]
  /// (0 when not tracked). The yaw planner scales its tracking weight β by it.
  double confidence = 0.0;

  /// Constant-velocity prediction of the position at time t.
  Eigen::Vector3d predict_position(Seconds t) const { return p_world + v_world * (t - stamp_s); }
};

}  // namespace earol
