#pragma once
/// \file
/// The interface both controllers share: estimated state (`OdometryState`) and a sampled
/// reference in, `ControlCommand` (collective thrust + body rates) out, failure as data.

#include "earol/core/control_command.hpp"
#include "earol/core/odometry_state.hpp"
#include "earol/nmpc/disturbance_estimator.hpp"
#include "earol/nmpc/reference.hpp"

namespace earol::nmpc {

enum class Status {
  kConverged,         ///< cost decrease fell below tolerance within the budget
  kIterationLimit,    ///< used every iteration of the budget (normal for real-time iterations)
  kTimeLimit,         ///< stopped by the wall-clock budget
  kSaturated,         ///< the command sits on an input bound (thrust or body rate)
  kInvalidState,      ///< the state is not finite; a level, below-hover command is returned
  kInvalidReference,  ///< the reference is not finite; same safe command
};

inline const char* to_string(Status s) {
  switch (s) {
    case Status::kConverged:
      return "converged";
    case Status::kIterationLimit:
      return "iteration_limit";
    case Status::kTimeLimit:
      return "time_limit";
    case Status::kSaturated:
      return "saturated";
    case Status::kInvalidState:
      return "invalid_state";
    case Status::kInvalidReference:
      return "invalid_reference";
  }
  return "unknown";
}

struct SolveResult {
  ControlCommand command;
  Status status = Status::kConverged;
  int iterations = 0;
  double cost = 0.0;
  double solve_ms = 0.0;   ///< wall-clock time of this call [ms]
  bool saturated = false;  ///< the command touches a thrust or body-rate bound
};

/// Common interface of `NmpcController` and `GeometricController`.
class Controller {
 public:
  virtual ~Controller() = default;
  /// One control step at state.stamp_s; `reference.nodes[0]` is the reference at that time.
  virtual SolveResult compute(const OdometryState& state, const ReferenceHorizon& reference) = 0;
  /// Forget warm starts and disturbance estimates (e.g. after landing).
  virtual void reset() = 0;
  virtual const char* name() const = 0;
  virtual const DisturbanceEstimator& estimator() const = 0;
  /// The reference time of node 0 minus the state's stamp: the NMPC compensates its
  /// actuation delay by predicting the state forward, so it wants the reference that far
  /// ahead too [s].
  virtual double reference_lead_s() const { return 0.0; }
  /// Node spacing the controller wants in its `ReferenceHorizon` [s].
  virtual double horizon_dt_s() const { return 0.05; }

  /// Convenience: sample `trajectory` and `yaw` at state.stamp_s + reference_lead_s() onto
  /// the horizon and call `compute`. Throws earol::Error for an empty trajectory.
  SolveResult track(const OdometryState& state, const Trajectory& trajectory,
                    const YawProfile& yaw) {
    const double t0 = std::isfinite(state.stamp_s) ? state.stamp_s + reference_lead_s() : 0.0;
    sample_horizon(trajectory, yaw, t0, horizon_dt_s(), reference_buffer_);
    return compute(state, reference_buffer_);
  }

 private:
  ReferenceHorizon reference_buffer_;
};

/// True when position, velocity and attitude are finite and the rotation is proper.
inline bool state_is_valid(const OdometryState& s) {
  const Eigen::Matrix3d R = s.T_world_body.linear();
  return s.T_world_body.translation().allFinite() && s.v_world.allFinite() && R.allFinite() &&
         std::isfinite(s.stamp_s) &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-3;
}

/// The command given when the state or reference cannot be trusted: level attitude hold
/// (zero rates) and slightly less than hover thrust, a slow descent (issue 9 failsafe).
inline ControlCommand safe_command(const PlatformParams& platform, double stamp_s) {
  ControlCommand c;
  c.stamp_s = stamp_s;
  c.thrust_n = 0.9 * platform.hover_thrust_n();
  c.body_rate_rads.setZero();
  return c;
}

}  // namespace earol::nmpc
