#pragma once
/// \file
/// Offset-free tracking (issue 9, part 3): a Kalman filter on the model error, shared by the
/// NMPC and the geometric baseline. The translational model is
///   v̇ = (1 + η)·(T/m)·R e_z + g + d,
/// with d an external acceleration in the world frame (unmodelled drag, wind, a payload's
/// weight) and η a thrust-model error (mass mismatch, battery sag, propeller wear). Both are
/// random walks; the measurement is the finite-difference acceleration of consecutive
/// odometry velocities, with the thrust that actually acted between them (the commanded
/// thrust through the first-order rotor lag). d and η separate whenever the thrust
/// direction or magnitude varies; in a steady hover only their sum along z is observable,
/// which is all a hover needs.

#include <Eigen/Core>

#include "earol/core/odometry_state.hpp"
#include "earol/core/platform.hpp"
#include "earol/nmpc/config.hpp"
#include "earol/nmpc/model.hpp"

namespace earol::nmpc {

class DisturbanceEstimator {
 public:
  DisturbanceEstimator(const Config& config, const PlatformParams& platform);

  /// Forget everything (estimates to zero, prior covariance).
  void reset();

  /// Fold in one odometry sample. The thrust last passed to `command_applied` is taken to
  /// have acted since the previous sample. Samples that are non-finite, out of order or
  /// more than 0.5 s apart restart the differencing without changing the estimate.
  void update(const OdometryState& state);

  /// The thrust command sent to the vehicle from now on [N].
  void command_applied(double thrust_n);

  /// The model with the current estimates folded in.
  ModelParams model_params() const;

  const Eigen::Vector3d& accel_disturbance_world() const { return d_world_; }
  double thrust_scale_error() const { return eta_; }

 private:
  Config config_;
  PlatformParams platform_;
  Eigen::Vector3d d_world_ = Eigen::Vector3d::Zero();
  double eta_ = 0.0;
  Eigen::Matrix4d P_ = Eigen::Matrix4d::Identity();
  bool have_previous_ = false;
  double prev_t_s_ = 0.0;
  Eigen::Vector3d prev_v_world_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_z_body_ = Eigen::Vector3d::UnitZ();
  double thrust_cmd_n_ = 0.0;    // command acting since the previous sample
  double thrust_rotor_n_ = 0.0;  // rotor thrust state of the lag model
};

}  // namespace earol::nmpc
