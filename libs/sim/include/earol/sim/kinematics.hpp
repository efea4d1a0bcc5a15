#pragma once
/// \file
/// `KinematicState`: the true motion of the body origin at one instant, everything an IMU
/// needs (and what a flight path yields).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace earol::sim {

struct KinematicState {
  double t_s = 0.0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();             ///< [m]
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();             ///< [m/s]
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();             ///< [m/s²]
  Eigen::Matrix3d R_world_body = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();          ///< [rad/s]
  Eigen::Vector3d omega_dot_body = Eigen::Vector3d::Zero();      ///< [rad/s²]

  Eigen::Isometry3d T_world_body() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_world_body;
    T.translation() = p_world;
    return T;
  }
};

}  // namespace earol::sim
