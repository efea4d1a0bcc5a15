#include "earol/nmpc/geometric_controller.hpp"

#include <algorithm>
#include <chrono>

#include "earol/core/so3.hpp"

namespace earol::nmpc {

GeometricController::GeometricController(const Config& config, const PlatformParams& platform)
    : config_(config), platform_(platform), estimator_(config, platform) {
  config_.validate();
  platform_.validate();
}

SolveResult GeometricController::compute(const OdometryState& state,
                                         const ReferenceHorizon& reference) {
  const auto start = std::chrono::steady_clock::now();
  SolveResult out;
  out.iterations = 1;
  const auto finish = [&] {
    out.solve_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return out;
  };
  if (!state_is_valid(state)) {
    out.status = Status::kInvalidState;
    out.command = safe_command(platform_, state.stamp_s);
    return finish();
  }
  const ReferencePoint& ref = reference.nodes[0];
  if (!ref.finite()) {
    out.status = Status::kInvalidReference;
    out.command = safe_command(platform_, state.stamp_s);
    return finish();
  }

  estimator_.update(state);
  const ModelParams params = estimator_.model_params();

  const Eigen::Matrix3d R = state.T_world_body.linear();
  const Eigen::Vector3d e_p = state.T_world_body.translation() - ref.p_world;
  const Eigen::Vector3d e_v = state.v_world - ref.v_world;
  const Eigen::Vector3d a_cmd = -config_.geometric_kp * e_p - config_.geometric_kv * e_v +
                                ref.a_world - params.gravity_world - params.accel_disturbance_world;

  // Desired attitude from the commanded thrust direction and the heading (Lee Eq. 15), via
  // the same construction as the flatness map.
  ReferencePoint desired = ref;
  desired.a_world = a_cmd + params.gravity_world + params.accel_disturbance_world;
  const FlatState fs = flat_state(desired, params);
  const Eigen::Matrix3d R_d = fs.q_world_body.toRotationMatrix();

  const double thrust = params.mass_kg * a_cmd.dot(R.col(2)) / params.thrust_scale;
  const Eigen::Vector3d e_R = 0.5 * so3::vee(R_d.transpose() * R - R.transpose() * R_d);
  const Eigen::Vector3d omega_d = flat_state(ref, params).body_rate_rads;
  const Eigen::Vector3d omega = R.transpose() * R_d * omega_d - config_.geometric_kr * e_R;

  const double rate_max = platform_.max_body_rate_rads * config_.body_rate_limit_scale;
  out.command.stamp_s = state.stamp_s;
  out.command.thrust_n = std::clamp(thrust, config_.min_thrust_n, platform_.max_thrust_n);
  out.command.body_rate_rads = omega.cwiseMax(-rate_max).cwiseMin(rate_max);
  out.saturated = out.command.thrust_n != thrust || (omega.cwiseAbs().array() > rate_max).any();
  out.status = out.saturated ? Status::kSaturated : Status::kConverged;
  const double e = e_p.squaredNorm();
  out.cost = 0.5 * e;
  estimator_.command_applied(out.command.thrust_n);
  return finish();
}

}  // namespace earol::nmpc
