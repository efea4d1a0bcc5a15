#include "earol/nmpc/nmpc_controller.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "earol/core/so3.hpp"
#include "earol/nmpc/box_qp.hpp"

namespace earol::nmpc {
namespace {

using Mat4 = BoxQpMatrix;
using AttJac = Eigen::Matrix<double, 3, 4>;

/// e_q = 2·vec(q_ref⁻¹ ⊗ q) = S q, with the sign chosen so that the scalar part of
/// q_ref⁻¹ ⊗ q is ≥ 0 (q and −q are the same attitude). Quaternions in Eigen order
/// (x, y, z, w).
Eigen::Vector3d attitude_residual(const Eigen::Vector4d& q_ref, const Eigen::Vector4d& q,
                                  AttJac* S_out) {
  const Eigen::Vector3d vr = q_ref.head<3>();
  const double wr = q_ref(3);
  const double sign = q_ref.dot(q) >= 0.0 ? 2.0 : -2.0;
  AttJac S;
  S.leftCols<3>() = sign * (wr * Eigen::Matrix3d::Identity() - so3::hat(vr));
  S.col(3) = -sign * vr;
  if (S_out) *S_out = S;
  return S * q;
}

}  // namespace

NmpcSolver::NmpcSolver(const Config& config, const PlatformParams& platform)
    : config_(config), platform_(platform) {
  config_.validate();
  platform_.validate();
  dt_s_ = config_.horizon_s / kHorizonSteps;
  const double rate = platform_.max_body_rate_rads * config_.body_rate_limit_scale;
  u_lo_ << config_.min_thrust_n, -rate, -rate, -rate;
  u_hi_ << platform_.max_thrust_n, rate, rate, rate;
  EAROL_CHECK(u_lo_(0) < u_hi_(0),
              "nmpc.min_thrust_n (" << u_lo_(0) << " N) must be below max thrust");
  w_state_ << Eigen::Vector3d::Constant(config_.weight_position),
      Eigen::Vector3d::Constant(config_.weight_velocity),
      Eigen::Vector3d::Constant(config_.weight_attitude);
  w_input_ << config_.weight_thrust, Eigen::Vector3d::Constant(config_.weight_body_rate);
}

Input NmpcSolver::clamp(const Input& u) const { return u.cwiseMax(u_lo_).cwiseMin(u_hi_); }

void NmpcSolver::set_reference(const ReferenceHorizon& reference, const ModelParams& params,
                               const State& x0) {
  Eigen::Vector4d q_prev = x0.segment<4>(kQuat);
  for (int k = 0; k <= kHorizonSteps; ++k) {
    const ReferencePoint& r = reference.nodes[k];
    const FlatState fs = flat_state(r, params);
    Eigen::Vector4d q = fs.q_world_body.coeffs();
    if (q.dot(q_prev) < 0.0) q = -q;  // one hemisphere along the horizon
    q_prev = q;
    x_ref_[k] << r.p_world, r.v_world, q;
    if (k < kHorizonSteps) u_ref_[k] << fs.thrust_n, fs.body_rate_rads;
  }
}

void NmpcSolver::warm_start(double t0_s) {
  const double shift = (t0_s - warm_t0_s_) / dt_s_;
  if (!have_warm_start_ || !(shift >= 0.0) || shift > kHorizonSteps) {
    for (int k = 0; k < kHorizonSteps; ++k) u_[k] = clamp(u_ref_[k]);
    return;
  }
  // Shift the previous plan by the elapsed time (piecewise-linear in the node index); past
  // its end, fall back on the feed-forward.
  std::array<Input, kHorizonSteps> shifted;
  for (int k = 0; k < kHorizonSteps; ++k) {
    const double pos = k + shift;
    const int i = static_cast<int>(std::floor(pos));
    const double f = pos - i;
    if (i + 1 < kHorizonSteps) {
      shifted[k] = (1.0 - f) * u_[i] + f * u_[i + 1];
    } else if (i < kHorizonSteps) {
      shifted[k] = (1.0 - f) * u_[i] + f * clamp(u_ref_[kHorizonSteps - 1]);
    } else {
      shifted[k] = clamp(u_ref_[std::min(k, kHorizonSteps - 1)]);
    }
  }
  u_ = shifted;
}

double NmpcSolver::stage_cost(const State& x, const Input& u, int k) const {
  Eigen::Matrix<double, 9, 1> r;
  r.head<6>() = x.head<6>() - x_ref_[k].head<6>();
  r.tail<3>() = attitude_residual(x_ref_[k].segment<4>(kQuat), x.segment<4>(kQuat), nullptr);
  const Input du = u - u_ref_[k];
  return 0.5 * (r.cwiseProduct(w_state_).dot(r) + du.cwiseProduct(w_input_).dot(du));
}

double NmpcSolver::terminal_cost(const State& x) const {
  Eigen::Matrix<double, 9, 1> r;
  r.head<6>() = x.head<6>() - x_ref_[kHorizonSteps].head<6>();
  r.tail<3>() =
      attitude_residual(x_ref_[kHorizonSteps].segment<4>(kQuat), x.segment<4>(kQuat), nullptr);
  return 0.5 * config_.terminal_weight_scale * r.cwiseProduct(w_state_).dot(r);
}

double NmpcSolver::rollout(const State& x0, const std::array<Input, kHorizonSteps>& u_in,
                           const ModelParams& params, std::array<State, kHorizonSteps + 1>& x_out) {
  x_out[0] = x0;
  double cost = 0.0;
  for (int k = 0; k < kHorizonSteps; ++k) {
    cost += stage_cost(x_out[k], u_in[k], k);
    x_out[k + 1] = rk4_step(x_out[k], u_in[k], dt_s_, params);
  }
  return cost + terminal_cost(x_out[kHorizonSteps]);
}

double NmpcSolver::rollout_cost(const State& x0, const std::array<Input, kHorizonSteps>& u,
                                const ModelParams& params) {
  std::array<State, kHorizonSteps + 1> xs;
  return rollout(x0, u, params, xs);
}

bool NmpcSolver::backward_pass(double regularization) {
  // Gradient and Gauss–Newton Hessian of the state cost at node k (weights scaled by s).
  const auto state_derivatives = [this](const State& x, int k, double s, State& lx,
                                        StateMatrix& lxx) {
    AttJac S;
    const Eigen::Vector3d e =
        attitude_residual(x_ref_[k].segment<4>(kQuat), x.segment<4>(kQuat), &S);
    lx.setZero();
    lxx.setZero();
    for (int i = 0; i < 6; ++i) {
      lx(i) = s * w_state_(i) * (x(i) - x_ref_[k](i));
      lxx(i, i) = s * w_state_(i);
    }
    const double wq = s * config_.weight_attitude;
    lx.segment<4>(kQuat) = wq * S.transpose() * e;
    lxx.block<4, 4>(kQuat, kQuat) = wq * S.transpose() * S;
  };

  State Vx;
  StateMatrix Vxx;
  state_derivatives(x_[kHorizonSteps], kHorizonSteps, config_.terminal_weight_scale, Vx, Vxx);

  State lx;
  StateMatrix lxx;
  for (int k = kHorizonSteps - 1; k >= 0; --k) {
    state_derivatives(x_[k], k, 1.0, lx, lxx);
    const StateMatrix& A = A_[k];
    const InputMatrix& B = B_[k];
    const Input lu = w_input_.cwiseProduct(u_[k] - u_ref_[k]);

    const Eigen::Matrix<double, kStateDim, kInputDim> VxxB = Vxx * B;
    const State Qx = lx + A.transpose() * Vx;
    const Input Qu = lu + B.transpose() * Vx;
    const StateMatrix Qxx = lxx + A.transpose() * Vxx * A;
    Mat4 Quu = B.transpose() * VxxB;
    Quu.diagonal() += w_input_ + Input::Constant(regularization);
    const Gain Qux = VxxB.transpose() * A;

    // Control step within the box around the current input (Box-DDP).
    Input delta = k_ff_[k];  // previous feed-forward as the QP's start
    std::array<bool, kInputDim> free{};
    Eigen::LLT<Mat4> llt;
    solve_box_qp(Quu, Qu, u_lo_ - u_[k], u_hi_ - u_[k], delta, free, llt);
    if (llt.info() != Eigen::Success) return false;
    Gain K = -llt.solve(Qux);
    for (int i = 0; i < kInputDim; ++i) {
      if (!free[i]) K.row(i).setZero();
    }
    k_ff_[k] = delta;
    K_fb_[k] = K;

    // Value function (exact for the clamped quadratic model).
    Vx = Qx + K.transpose() * (Quu * delta) + K.transpose() * Qu + Qux.transpose() * delta;
    Vxx = Qxx + K.transpose() * Quu * K + K.transpose() * Qux + Qux.transpose() * K;
    Vxx = 0.5 * (Vxx + Vxx.transpose()).eval();
  }
  return true;
}

double NmpcSolver::forward_pass(const State& x0, double alpha, const ModelParams& params) {
  x_new_[0] = x0;
  double cost = 0.0;
  for (int k = 0; k < kHorizonSteps; ++k) {
    const State dx = x_new_[k] - x_[k];
    u_new_[k] = clamp(u_[k] + alpha * k_ff_[k] + K_fb_[k] * dx);
    cost += stage_cost(x_new_[k], u_new_[k], k);
    x_new_[k + 1] = rk4_step(x_new_[k], u_new_[k], dt_s_, params);
  }
  return cost + terminal_cost(x_new_[kHorizonSteps]);
}

NmpcSolver::Result NmpcSolver::solve(const State& x0_in, const ReferenceHorizon& reference,
                                     const ModelParams& params,
                                     std::chrono::steady_clock::time_point deadline) {
  State x0 = x0_in;
  x0.segment<4>(kQuat).normalize();
  set_reference(reference, params, x0);
  warm_start(reference.nodes[0].t_s);
  for (auto& kf : k_ff_) kf.setZero();

  double cost = rollout(x0, u_, params, x_);
  Result result;
  result.status = Status::kIterationLimit;
  double regularization = 1e-6;
  for (int it = 0; it < config_.max_iterations; ++it) {
    for (int k = 0; k < kHorizonSteps; ++k) {
      rk4_step(x_[k], u_[k], dt_s_, params, &A_[k], &B_[k]);
    }
    if (!backward_pass(regularization)) {
      regularization *= 100.0;
      continue;
    }
    ++result.iterations;
    // Line search on the true cost (the step of the quadratic model may overshoot).
    bool accepted = false;
    double new_cost = cost;
    for (const double alpha : {1.0, 0.5, 0.25, 0.1}) {
      new_cost = forward_pass(x0, alpha, params);
      if (std::isfinite(new_cost) && new_cost < cost) {
        accepted = true;
        break;
      }
    }
    if (accepted) {
      const double decrease = (cost - new_cost) / std::max(cost, 1e-9);
      x_ = x_new_;
      u_ = u_new_;
      cost = new_cost;
      if (decrease < config_.cost_tolerance) {
        result.status = Status::kConverged;
        break;
      }
    } else {
      result.status = Status::kConverged;  // no descent left at this linearisation
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline && it + 1 < config_.max_iterations) {
      result.status = Status::kTimeLimit;
      break;
    }
  }

  have_warm_start_ = true;
  warm_t0_s_ = reference.nodes[0].t_s;
  result.u0 = u_[0];
  result.cost = cost;
  for (int i = 0; i < kInputDim; ++i) {
    if (u_[0](i) <= u_lo_(i) + 1e-9 || u_[0](i) >= u_hi_(i) - 1e-9) result.saturated = true;
  }
  return result;
}

NmpcController::NmpcController(const Config& config, const PlatformParams& platform)
    : config_(config),
      platform_(platform),
      estimator_(config, platform),
      solver_(config, platform) {}

void NmpcController::reset() {
  estimator_.reset();
  solver_.reset();
  have_last_input_ = false;
}

SolveResult NmpcController::compute(const OdometryState& state, const ReferenceHorizon& reference) {
  const auto start = std::chrono::steady_clock::now();
  SolveResult out;
  const auto elapsed_ms = [&start] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
  };
  if (!state_is_valid(state)) {
    out.status = Status::kInvalidState;
    out.command = safe_command(platform_, state.stamp_s);
    solver_.reset();
    have_last_input_ = false;
    out.solve_ms = elapsed_ms();
    return out;
  }
  bool reference_ok = std::isfinite(reference.dt_s) && reference.dt_s > 0.0;
  for (const ReferencePoint& r : reference.nodes) reference_ok = reference_ok && r.finite();
  if (!reference_ok) {
    out.status = Status::kInvalidReference;
    out.command = safe_command(platform_, state.stamp_s);
    out.solve_ms = elapsed_ms();
    return out;
  }

  // Offset-free tracking: fold the latest odometry into the model error (part 3).
  estimator_.update(state);
  const ModelParams params = estimator_.model_params();

  // Measured state, predicted over the actuation delay with the input still acting.
  const Eigen::Quaterniond q(state.T_world_body.linear());
  State x0 = make_state(state.T_world_body.translation(), state.v_world, q.normalized());
  if (config_.input_delay_s > 0.0 && have_last_input_) {
    x0 = rk4_step(x0, last_input_, config_.input_delay_s, params);
  }

  const auto deadline =
      start + std::chrono::microseconds(static_cast<long>(config_.max_solve_ms * 1000.0));
  const NmpcSolver::Result r = solver_.solve(x0, reference, params, deadline);

  out.command = make_command(r.u0, state.stamp_s);
  out.iterations = r.iterations;
  out.cost = r.cost;
  out.saturated = r.saturated;
  out.status = r.saturated ? Status::kSaturated : r.status;
  last_input_ = r.u0;
  have_last_input_ = true;
  estimator_.command_applied(out.command.thrust_n);
  out.solve_ms = elapsed_ms();
  return out;
}

}  // namespace earol::nmpc
