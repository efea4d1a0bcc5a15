#include "earol/nmpc/model.hpp"

#include "earol/core/so3.hpp"

namespace earol::nmpc {

State dynamics(const State& x, const Input& u, const ModelParams& params, StateMatrix* J_f_x,
               InputMatrix* J_f_u) {
  const double qx = x(kQuat), qy = x(kQuat + 1), qz = x(kQuat + 2), qw = x(kQuat + 3);
  const Eigen::Vector3d qv(qx, qy, qz);
  const Eigen::Vector3d omega = u.tail<3>();
  const double thrust_acc = params.thrust_scale * u(0) / params.mass_kg;

  // Body z axis in the world, R(q)·e_z, written for a possibly non-unit q (RK4 stages leave
  // the unit sphere slightly; the solver renormalises only the measured state).
  const Eigen::Vector3d z_body(2.0 * (qx * qz + qw * qy), 2.0 * (qy * qz - qw * qx),
                               1.0 - 2.0 * (qx * qx + qy * qy));

  State xdot;
  xdot.segment<3>(kPos) = x.segment<3>(kVel);
  xdot.segment<3>(kVel) =
      thrust_acc * z_body + params.gravity_world + params.accel_disturbance_world;
  // q ⊗ (0, ω) = (w ω + q_v × ω, −q_v·ω) for a Hamilton quaternion.
  xdot.segment<3>(kQuat) = 0.5 * (qw * omega + qv.cross(omega));
  xdot(kQuat + 3) = -0.5 * qv.dot(omega);

  if (J_f_x) {
    StateMatrix& F = *J_f_x;
    F.setZero();
    F.block<3, 3>(kPos, kVel).setIdentity();
    Eigen::Matrix<double, 3, 4> dz_dq;                // columns: qx, qy, qz, qw
    dz_dq << 2.0 * qz, 2.0 * qw, 2.0 * qx, 2.0 * qy,  //
        -2.0 * qw, 2.0 * qz, 2.0 * qy, -2.0 * qx,     //
        -4.0 * qx, -4.0 * qy, 0.0, 0.0;
    F.block<3, 4>(kVel, kQuat) = thrust_acc * dz_dq;
    F.block<3, 3>(kQuat, kQuat) = -0.5 * so3::hat(omega);  // ∂(q_v × ω)/∂q_v = −[ω]×
    F.block<3, 1>(kQuat, kQuat + 3) = 0.5 * omega;
    F.block<1, 3>(kQuat + 3, kQuat) = -0.5 * omega.transpose();
  }
  if (J_f_u) {
    InputMatrix& G = *J_f_u;
    G.setZero();
    G.block<3, 1>(kVel, 0) = (params.thrust_scale / params.mass_kg) * z_body;
    G.block<3, 3>(kQuat, 1) = 0.5 * (qw * Eigen::Matrix3d::Identity() + so3::hat(qv));
    G.block<1, 3>(kQuat + 3, 1) = -0.5 * qv.transpose();
  }
  return xdot;
}

State rk4_step(const State& x, const Input& u, double dt_s, const ModelParams& params,
               StateMatrix* J_next_x, InputMatrix* J_next_u) {
  const double h = dt_s;
  if (!J_next_x && !J_next_u) {
    const State k1 = dynamics(x, u, params);
    const State k2 = dynamics(x + 0.5 * h * k1, u, params);
    const State k3 = dynamics(x + 0.5 * h * k2, u, params);
    const State k4 = dynamics(x + h * k3, u, params);
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  // Chain rule through the stages: k_i = f(x + c_i h k_{i−1}), so
  //   ∂k_i/∂x = F_i (I + c_i h ∂k_{i−1}/∂x),  ∂k_i/∂u = F_i c_i h ∂k_{i−1}/∂u + G_i.
  StateMatrix F;
  InputMatrix G;
  const StateMatrix I = StateMatrix::Identity();
  const State k1 = dynamics(x, u, params, &F, &G);
  const StateMatrix K1x = F;
  const InputMatrix K1u = G;
  const State k2 = dynamics(x + 0.5 * h * k1, u, params, &F, &G);
  const StateMatrix K2x = F * (I + 0.5 * h * K1x);
  const InputMatrix K2u = F * (0.5 * h * K1u) + G;
  const State k3 = dynamics(x + 0.5 * h * k2, u, params, &F, &G);
  const StateMatrix K3x = F * (I + 0.5 * h * K2x);
  const InputMatrix K3u = F * (0.5 * h * K2u) + G;
  const State k4 = dynamics(x + h * k3, u, params, &F, &G);
  if (J_next_x) {
    const StateMatrix K4x = F * (I + h * K3x);
    *J_next_x = I + (h / 6.0) * (K1x + 2.0 * K2x + 2.0 * K3x + K4x);
  }
  if (J_next_u) {
    const InputMatrix K4u = F * (h * K3u) + G;
    *J_next_u = (h / 6.0) * (K1u + 2.0 * K2u + 2.0 * K3u + K4u);
  }
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace earol::nmpc
