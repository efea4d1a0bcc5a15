#pragma once
/// \file
/// References for the controllers: a core `Trajectory` (p, v, a, j) and a yaw profile ψ(t),
/// ψ̇(t) (from the yaw planner), sampled onto the NMPC horizon, with the feed-forward
/// attitude, thrust and body rates from differential flatness (Mellinger & Kumar, ICRA 2011:
/// the thrust direction is the required acceleration minus gravity; body rates follow from
/// the jerk projected off the thrust axis).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <functional>

#include "earol/core/trajectory.hpp"
#include "earol/nmpc/config.hpp"
#include "earol/nmpc/model.hpp"

namespace earol::nmpc {

/// One reference sample.
struct ReferencePoint {
  double t_s = 0.0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d j_world = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_rads = 0.0;

  bool finite() const {
    return p_world.allFinite() && v_world.allFinite() && a_world.allFinite() &&
           j_world.allFinite() && std::isfinite(yaw_rad) && std::isfinite(yaw_rate_rads) &&
           std::isfinite(t_s);
  }
};

/// ψ(t) and ψ̇(t) at a time of the caller's clock.
struct YawSample {
  double yaw_rad = 0.0;
  double yaw_rate_rads = 0.0;
};
using YawProfile = std::function<YawSample(double t_s)>;

/// A constant heading.
inline YawProfile constant_yaw(double yaw_rad) {
  return [yaw_rad](double) { return YawSample{yaw_rad, 0.0}; };
}

/// The reference over the horizon: nodes k = 0…N at t0 + k·dt.
struct ReferenceHorizon {
  std::array<ReferencePoint, kHorizonSteps + 1> nodes{};
  double dt_s = 0.05;  ///< node spacing [s]
};

/// The flat-output map: attitude, collective thrust and body rates that realise the
/// reference under the model (with its disturbance estimate).
struct FlatState {
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  double thrust_n = 0.0;
  Eigen::Vector3d body_rate_rads = Eigen::Vector3d::Zero();
};

/// Differential flatness: z_b ∥ a − g − d, x_b in the vertical plane of ψ; thrust
/// m‖a − g − d‖/(1 + η); ω_x = −h·y_b, ω_y = h·x_b with h = (j − (z_b·j) z_b)/‖a − g − d‖,
/// ω_z exact for this construction of x_b (derivative of the heading projection). A thrust vector
/// shorter than 1e-3 m/s² (free fall) keeps z_b = e_z.
FlatState flat_state(const ReferencePoint& ref, const ModelParams& params);

/// Sample trajectory and yaw at t_s (caller's clock; the trajectory's start_time_s is
/// subtracted, times beyond its end hold the end point at rest).
ReferencePoint sample_reference(const Trajectory& trajectory, const YawProfile& yaw, double t_s);

/// Fill `out` with nodes at t0_s + k·dt_s. Throws earol::Error for an empty trajectory, a
/// missing yaw profile or a non-finite sample.
void sample_horizon(const Trajectory& trajectory, const YawProfile& yaw, double t0_s, double dt_s,
                    ReferenceHorizon& out);

/// A horizon that holds one point at rest with a fixed yaw (hover, take-off targets).
ReferenceHorizon hold_horizon(const Eigen::Vector3d& p_world, double yaw_rad, double t0_s,
                              double dt_s);

}  // namespace earol::nmpc
