#include "earol/nmpc/reference.hpp"

#include <cmath>

namespace earol::nmpc {

FlatState flat_state(const ReferencePoint& ref, const ModelParams& params) {
  FlatState out;
  const Eigen::Vector3d t_acc = ref.a_world - params.gravity_world - params.accel_disturbance_world;
  const double t_norm = t_acc.norm();
  const Eigen::Vector3d z_b =
      t_norm > 1e-3 ? Eigen::Vector3d(t_acc / t_norm) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d x_c(std::cos(ref.yaw_rad), std::sin(ref.yaw_rad), 0.0);
  Eigen::Vector3d y_b = z_b.cross(x_c);
  const double w_norm = y_b.norm();
  if (w_norm < 1e-6) {
    // Thrust axis horizontal along the heading: fall back to the world-y reference.
    y_b = z_b.cross(Eigen::Vector3d(-std::sin(ref.yaw_rad), std::cos(ref.yaw_rad), 0.0)).cross(z_b);
  }
  y_b.normalize();
  const Eigen::Vector3d x_b = y_b.cross(z_b);
  Eigen::Matrix3d R;
  R.col(0) = x_b;
  R.col(1) = y_b;
  R.col(2) = z_b;
  out.q_world_body = Eigen::Quaterniond(R).normalized();
  out.thrust_n = params.mass_kg * t_norm / params.thrust_scale;
  // ż_b = h; with w = z_b × x_c and y_b = w/‖w‖, ω_z = ẋ_b·y_b = −ẇ·x_b/‖w‖ exactly.
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  if (t_norm > 1e-3) {
    h = (ref.j_world - z_b.dot(ref.j_world) * z_b) / t_norm;
    out.body_rate_rads.x() = -h.dot(y_b);
    out.body_rate_rads.y() = h.dot(x_b);
  }
  if (w_norm >= 1e-6) {
    const Eigen::Vector3d x_c_dot =
        ref.yaw_rate_rads * Eigen::Vector3d(-std::sin(ref.yaw_rad), std::cos(ref.yaw_rad), 0.0);
    const Eigen::Vector3d w_dot = h.cross(x_c) + z_b.cross(x_c_dot);
    out.body_rate_rads.z() = -w_dot.dot(x_b) / w_norm;
  } else {
    out.body_rate_rads.z() = ref.yaw_rate_rads * z_b.z();
  }
  return out;
}

ReferencePoint sample_reference(const Trajectory& trajectory, const YawProfile& yaw, double t_s) {
  ReferencePoint r;
  r.t_s = t_s;
  const double tau = t_s - trajectory.start_time_s();
  r.p_world = trajectory.position(tau);
  if (tau < trajectory.duration()) {
    r.v_world = trajectory.velocity(tau);
    r.a_world = trajectory.acceleration(tau);
    r.j_world = trajectory.jerk(tau);
  }
  const YawSample y = yaw(t_s);
  r.yaw_rad = y.yaw_rad;
  r.yaw_rate_rads = y.yaw_rate_rads;
  return r;
}

void sample_horizon(const Trajectory& trajectory, const YawProfile& yaw, double t0_s, double dt_s,
                    ReferenceHorizon& out) {
  EAROL_CHECK(!trajectory.empty(), "nmpc reference: the trajectory is empty");
  EAROL_CHECK(static_cast<bool>(yaw), "nmpc reference: no yaw profile given");
  EAROL_CHECK(dt_s > 0.0 && std::isfinite(t0_s),
              "nmpc reference: bad time " << t0_s << ", dt " << dt_s);
  out.dt_s = dt_s;
  for (int k = 0; k <= kHorizonSteps; ++k) {
    out.nodes[k] = sample_reference(trajectory, yaw, t0_s + k * dt_s);
    EAROL_CHECK(out.nodes[k].finite(),
                "nmpc reference: non-finite sample at t = " << out.nodes[k].t_s << " s");
  }
}

ReferenceHorizon hold_horizon(const Eigen::Vector3d& p_world, double yaw_rad, double t0_s,
                              double dt_s) {
  ReferenceHorizon out;
  out.dt_s = dt_s;
  for (int k = 0; k <= kHorizonSteps; ++k) {
    out.nodes[k].t_s = t0_s + k * dt_s;
    out.nodes[k].p_world = p_world;
    out.nodes[k].yaw_rad = yaw_rad;
  }
  return out;
}

}  // namespace earol::nmpc
