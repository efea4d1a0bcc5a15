// Quadrotor rigid-body simulation with a PX4-style body-rate inner loop.
#include "earol/sim/quadrotor.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "rng.hpp"

namespace earol::sim {

namespace {

// Remaining fraction of a rate step after t for a rate loop of gain a [1/s] in cascade with
// a first-order motor of rate b = 1/τ_m whose lag is compensated by feed-forward (the error
// of the torque decays with τ_m): e(t) = (a e^{−bt} − b e^{−at}) / (a − b).
double cascade_remaining(double a, double b, double t) {
  if (std::abs(a - b) < 1e-9 * b) return (1.0 + b * t) * std::exp(-b * t);
  return (a * std::exp(-b * t) - b * std::exp(-a * t)) / (a - b);
}

// Rate gain that makes the step response reach 63 % (e^{−1} remaining) at tau_rate.
double solve_rate_gain(double tau_rate, double tau_motor, bool motor_lag) {
  if (!motor_lag || tau_motor <= 0.0) return 1.0 / tau_rate;
  const double b = 1.0 / tau_motor;
  double lo = 1.0 / tau_rate, hi = 1e5;
  for (int it = 0; it < 200; ++it) {
    const double mid = std::sqrt(lo * hi);
    if (cascade_remaining(mid, b, tau_rate) > std::exp(-1.0)) lo = mid; else hi = mid;
  }
  return std::sqrt(lo * hi);
}

Eigen::Matrix3d level_with_yaw(const Eigen::Matrix3d& R) {
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return so3::rot_z(yaw);
}

// Keep the torques of the rotor set-point and give up collective thrust first (PX4's mixer
// desaturation), then clip what still does not fit.
Eigen::Vector4d desaturate(const Eigen::Vector4d& f, double f_max) {
  Eigen::Vector4d out = f;
  const double over = out.maxCoeff() - f_max;  // > 0: some rotor above its maximum
  const double room_below = out.minCoeff();    // > 0: every rotor above zero
  const double under = -room_below;            // > 0: some rotor below zero
  const double room_above = -over;
  if (over > 0.0 && room_below > 0.0) {
    out.array() -= std::min(over, room_below);
  } else if (under > 0.0 && room_above > 0.0) {
    out.array() += std::min(under, room_above);
  }
  return out.cwiseMax(0.0).cwiseMin(f_max);
}

}  // namespace

void QuadrotorConfig::validate() const {
  EAROL_CHECK(step_s > 0.0 && step_s <= 0.01, "quadrotor step_s must be in (0, 0.01] s, got " << step_s);
  EAROL_CHECK(mass_scale > 0.1 && mass_scale < 10.0, "quadrotor mass_scale must be in (0.1, 10), got " << mass_scale);
  EAROL_CHECK(inertia_scale > 0.1 && inertia_scale < 10.0,
              "quadrotor inertia_scale must be in (0.1, 10), got " << inertia_scale);
  EAROL_CHECK(wind_world.allFinite(), "quadrotor wind_world must be finite");
  EAROL_CHECK(gust_std_mps >= 0.0 && gust_time_constant_s > 0.0,
              "quadrotor gust_std_mps must be >= 0 and gust_time_constant_s positive");
  EAROL_CHECK(rate_gain_per_s >= 0.0, "quadrotor rate_gain_per_s must be >= 0, got " << rate_gain_per_s);
  EAROL_CHECK(vibration_acc_mps2 >= 0.0 && vibration_frequency_hz > 0.0,
              "quadrotor vibration amplitude must be >= 0 and frequency positive");
  EAROL_CHECK(std::isfinite(ground_height_m), "quadrotor ground_height_m must be finite");
  EAROL_CHECK(gear_height_m >= 0.0, "quadrotor gear_height_m must be >= 0");
}

struct Quadrotor::Derivative {
  Eigen::Vector3d dp, dv;
  Eigen::Vector4d dq;  // quaternion derivative (w, x, y, z)
  Eigen::Vector3d dw;
  Eigen::Vector4d df;
};

Quadrotor::Quadrotor(const PlatformParams& platform, const QuadrotorConfig& config)
    : platform_(platform), config_(config) {
  platform_.validate();
  config_.validate();
  if (config_.motor_lag && platform_.motor_time_constant_s > 0.0) {
    EAROL_CHECK(platform_.body_rate_time_constant_s > platform_.motor_time_constant_s,
                "platform.body_rate_time_constant_s (" << platform_.body_rate_time_constant_s
                    << " s) must exceed motor_time_constant_s (" << platform_.motor_time_constant_s
                    << " s): the rotors cannot respond faster than their own lag");
  }
  mass_kg_ = platform_.mass_kg * config_.mass_scale;
  inertia_kgm2_ = platform_.inertia_kgm2 * config_.inertia_scale;
  rate_gain_ = config_.rate_gain_per_s > 0.0
                   ? config_.rate_gain_per_s
                   : solve_rate_gain(platform_.body_rate_time_constant_s,
                                     platform_.motor_time_constant_s, config_.motor_lag);
  rotor_max_n_ = platform_.max_thrust_n / 4.0;
  // X configuration, FLU body: rotors 0 front-left, 1 rear-left, 2 rear-right, 3 front-right;
  // spin directions alternate so that yaw torque = c_q (f0 − f1 + f2 − f3).
  const double a = 0.5 * platform_.wheelbase_m / std::sqrt(2.0);
  const double x[4] = {a, -a, -a, a};
  const double y[4] = {a, a, -a, -a};
  const double spin[4] = {1.0, -1.0, 1.0, -1.0};
  for (int i = 0; i < 4; ++i) {
    mixer_(0, i) = 1.0;
    mixer_(1, i) = y[i];    // roll torque = Σ y_i f_i
    mixer_(2, i) = -x[i];   // pitch torque = −Σ x_i f_i
    mixer_(3, i) = spin[i] * platform_.torque_coefficient_m;
  }
  mixer_inv_ = mixer_.inverse();
  rng_state_ = detail::mix_seed(config_.seed, 0x71756164ULL);
  for (int k = 0; k < 3; ++k) vibration_phase_[k] = 2.0 * kPi * detail::uniform01(rng_state_);
  QuadrotorState s;
  s.p_world = Eigen::Vector3d(0, 0, config_.ground_height_m + config_.gear_height_m);
  s.on_ground = true;
  reset(s);
}

Eigen::Vector4d Quadrotor::mix(double thrust_n, const Eigen::Vector3d& torque_body_nm) const {
  return mixer_inv_ * Eigen::Vector4d(thrust_n, torque_body_nm.x(), torque_body_nm.y(),
                                      torque_body_nm.z());
}

void Quadrotor::unmix(const Eigen::Vector4d& rotor_thrust_n, double* thrust_n,
                      Eigen::Vector3d* torque_body_nm) const {
  const Eigen::Vector4d w = mixer_ * rotor_thrust_n;
  if (thrust_n) *thrust_n = w[0];
  if (torque_body_nm) *torque_body_nm = w.tail<3>();
}

void Quadrotor::reset(const QuadrotorState& state) {
  EAROL_CHECK(state.p_world.allFinite() && state.v_world.allFinite() &&
                  state.R_world_body.allFinite() && state.omega_body.allFinite() &&
                  state.rotor_thrust_n.allFinite() && std::isfinite(state.t_s),
              "quadrotor state must be finite");
  state_ = state;
  state_.R_world_body = so3::normalized(state.R_world_body);
  state_.rotor_thrust_n = state.rotor_thrust_n.cwiseMax(0.0).cwiseMin(rotor_max_n_);
  const double rest_z = config_.ground_height_m + config_.gear_height_m;
  if (state_.p_world.z() <= rest_z + 1e-9) {
    double thrust = 0.0;
    unmix(state_.rotor_thrust_n, &thrust, nullptr);
    if (state_.on_ground || thrust * state_.R_world_body(2, 2) <= mass_kg_ * kGravity) {
      state_.on_ground = true;
      state_.p_world.z() = rest_z;
      state_.v_world.setZero();
      state_.omega_body.setZero();
      state_.R_world_body = level_with_yaw(state_.R_world_body);
    }
  }
  last_cmd_ = ControlCommand{};
  last_cmd_.thrust_n = 0.0;
  gust_world_.setZero();
  contact_dv_world_.setZero();
}

Quadrotor::Derivative Quadrotor::derivative(const Integrated& x, const ControlCommand& cmd) const {
  const Eigen::Matrix3d R = x.q.toRotationMatrix();
  const Eigen::Vector3d J_nom = platform_.inertia_kgm2;  // what the rate controller assumes
  const Eigen::Vector3d& J = inertia_kgm2_;

  // Plant: forces and torques of the rotors as they are now.
  const Eigen::Vector4d wrench = mixer_ * x.f;
  const Eigen::Vector3d torque = wrench.tail<3>();
  Eigen::Vector3d force_world = R.col(2) * wrench[0] - mass_kg_ * kGravity * Eigen::Vector3d::UnitZ();
  if (config_.drag) {
    const Eigen::Vector3d v_air_body = R.transpose() * (x.v - config_.wind_world - gust_world_);
    force_world -= R * platform_.linear_drag_nspm.cwiseProduct(v_air_body);
  }
  const Eigen::Vector3d Jw = J.cwiseProduct(x.w);
  const Eigen::Vector3d w_dot = (torque - x.w.cross(Jw)).cwiseQuotient(J);

  // Rate loop (PX4-like P on rate error with gyroscopic feed-forward), EAROL's NMPC sends
  // collective thrust + body rates to it.
  const Eigen::Vector3d w_cmd =
      cmd.body_rate_rads.cwiseMax(-platform_.max_body_rate_rads).cwiseMin(platform_.max_body_rate_rads);
  const double thrust_cmd = std::clamp(cmd.thrust_n, 0.0, platform_.max_thrust_n);
  const Eigen::Vector3d Jn_w = J_nom.cwiseProduct(x.w);
  const Eigen::Vector3d tau_des = J_nom.cwiseProduct(rate_gain_ * (w_cmd - x.w)) + x.w.cross(Jn_w);
  const Eigen::Vector4d f_des = mix(thrust_cmd, tau_des);

  Derivative d;
  d.dp = x.v;
  d.dv = force_world / mass_kg_;
  const Eigen::Quaterniond wq(0.0, x.w.x(), x.w.y(), x.w.z());
  const Eigen::Quaterniond qd = x.q * wq;
  d.dq = 0.5 * Eigen::Vector4d(qd.w(), qd.x(), qd.y(), qd.z());
  d.dw = w_dot;
  const double tau_m = platform_.motor_time_constant_s;
  if (config_.motor_lag && tau_m > 0.0) {
    // Lag compensation: command f_des + τ_m ḟ_des so that f − f_des decays with τ_m.
    const Eigen::Vector3d dtau_des = -J_nom.cwiseProduct(rate_gain_ * w_dot) +
                                     w_dot.cross(Jn_w) + x.w.cross(J_nom.cwiseProduct(w_dot));
    const Eigen::Vector4d df_des = mix(0.0, dtau_des);
    const Eigen::Vector4d u = desaturate(f_des + tau_m * df_des, rotor_max_n_);
    d.df = (u - x.f) / tau_m;
  } else {
    d.df = Eigen::Vector4d::Zero();
  }
  return d;
}

void Quadrotor::substep(const ControlCommand& cmd, double h) {
  Integrated x{state_.p_world, state_.v_world, Eigen::Quaterniond(state_.R_world_body),
               state_.omega_body, state_.rotor_thrust_n};
  const bool lag = config_.motor_lag && platform_.motor_time_constant_s > 0.0;
  auto instantaneous_rotors = [&](Integrated& s) {
    if (lag) return;
    const Eigen::Vector3d w_cmd = cmd.body_rate_rads.cwiseMax(-platform_.max_body_rate_rads)
                                      .cwiseMin(platform_.max_body_rate_rads);
    const Eigen::Vector3d Jn = platform_.inertia_kgm2;
    const Eigen::Vector3d tau = Jn.cwiseProduct(rate_gain_ * (w_cmd - s.w)) + s.w.cross(Jn.cwiseProduct(s.w));
    s.f = desaturate(mix(std::clamp(cmd.thrust_n, 0.0, platform_.max_thrust_n), tau), rotor_max_n_);
  };

  if (state_.on_ground) {
    // On the ground: the airframe is held by the contact and only the rotors spin up; like
    // PX4 before take-off, the rate loop does not act (no torque wind-up against the ground).
    ControlCommand ground_cmd = cmd;
    ground_cmd.body_rate_rads.setZero();
    Integrated g = x;
    g.w.setZero();
    if (!lag) {
      g.f = desaturate(mix(std::clamp(cmd.thrust_n, 0.0, platform_.max_thrust_n), Eigen::Vector3d::Zero()),
                       rotor_max_n_);
    }
    if (lag) {
      const Derivative d = derivative(g, ground_cmd);
      const double tau_m = platform_.motor_time_constant_s;
      // Exact first-order response over h to the (held) rotor command.
      const Eigen::Vector4d u = g.f + tau_m * d.df;
      g.f = u + (g.f - u) * std::exp(-h / tau_m);
    }
    state_.rotor_thrust_n = g.f.cwiseMax(0.0).cwiseMin(rotor_max_n_);
    state_.t_s += h;
    double thrust = 0.0;
    unmix(state_.rotor_thrust_n, &thrust, nullptr);
    if (thrust * state_.R_world_body(2, 2) > mass_kg_ * kGravity) state_.on_ground = false;
    return;
  }

  instantaneous_rotors(x);
  auto add = [](const Integrated& s, const Derivative& d, double k) {
    Integrated o;
    o.p = s.p + k * d.dp;
    o.v = s.v + k * d.dv;
    Eigen::Vector4d q(s.q.w(), s.q.x(), s.q.y(), s.q.z());
    q += k * d.dq;
    o.q = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
    o.w = s.w + k * d.dw;
    o.f = s.f + k * d.df;
    return o;
  };
  // Classic RK4.
  const Derivative k1 = derivative(x, cmd);
  Integrated x2 = add(x, k1, 0.5 * h);
  instantaneous_rotors(x2);
  const Derivative k2 = derivative(x2, cmd);
  Integrated x3 = add(x, k2, 0.5 * h);
  instantaneous_rotors(x3);
  const Derivative k3 = derivative(x3, cmd);
  Integrated x4 = add(x, k3, h);
  instantaneous_rotors(x4);
  const Derivative k4 = derivative(x4, cmd);
  Derivative sum;
  sum.dp = (k1.dp + 2.0 * k2.dp + 2.0 * k3.dp + k4.dp) / 6.0;
  sum.dv = (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv) / 6.0;
  sum.dq = (k1.dq + 2.0 * k2.dq + 2.0 * k3.dq + k4.dq) / 6.0;
  sum.dw = (k1.dw + 2.0 * k2.dw + 2.0 * k3.dw + k4.dw) / 6.0;
  sum.df = (k1.df + 2.0 * k2.df + 2.0 * k3.df + k4.df) / 6.0;
  Integrated xn = add(x, sum, h);
  instantaneous_rotors(xn);
  xn.f = xn.f.cwiseMax(0.0).cwiseMin(rotor_max_n_);

  state_.p_world = xn.p;
  state_.v_world = xn.v;
  state_.R_world_body = xn.q.toRotationMatrix();
  state_.omega_body = xn.w;
  state_.rotor_thrust_n = xn.f;
  state_.t_s += h;

  // Ground contact: touching down stops the vehicle on its gear, level, keeping its yaw.
  const double rest_z = config_.ground_height_m + config_.gear_height_m;
  if (state_.p_world.z() < rest_z) {
    state_.p_world.z() = rest_z;
    contact_dv_world_ -= state_.v_world;
    state_.v_world.setZero();
    state_.omega_body.setZero();
    state_.R_world_body = level_with_yaw(state_.R_world_body);
    state_.on_ground = true;
  }
}

void Quadrotor::update_gust(double h) {
  if (config_.gust_std_mps <= 0.0) return;
  // Ornstein–Uhlenbeck: exact discretisation keeps the stationary std at gust_std_mps.
  const double a = std::exp(-h / config_.gust_time_constant_s);
  const double s = config_.gust_std_mps * std::sqrt(1.0 - a * a);
  for (int k = 0; k < 3; ++k) gust_world_[k] = a * gust_world_[k] + s * detail::gaussian(rng_state_);
}

void Quadrotor::step(const ControlCommand& cmd, double dt_s) {
  EAROL_CHECK(std::isfinite(dt_s) && dt_s >= 0.0, "quadrotor step dt_s must be >= 0, got " << dt_s);
  EAROL_CHECK(std::isfinite(cmd.thrust_n) && cmd.body_rate_rads.allFinite(),
              "quadrotor command must be finite");
  last_cmd_ = cmd;
  double left = dt_s;
  while (left > 1e-12) {
    const double h = std::min(config_.step_s, left);
    update_gust(h);
    substep(cmd, h);
    left -= h;
  }
}

Eigen::Vector3d Quadrotor::acceleration_world() const {
  if (state_.on_ground) return Eigen::Vector3d::Zero();
  Integrated x{state_.p_world, state_.v_world, Eigen::Quaterniond(state_.R_world_body),
               state_.omega_body, state_.rotor_thrust_n};
  return derivative(x, last_cmd_).dv;
}

Eigen::Vector3d Quadrotor::angular_acceleration_body() const {
  if (state_.on_ground) return Eigen::Vector3d::Zero();
  Integrated x{state_.p_world, state_.v_world, Eigen::Quaterniond(state_.R_world_body),
               state_.omega_body, state_.rotor_thrust_n};
  return derivative(x, last_cmd_).dw;
}

Eigen::Vector3d Quadrotor::specific_force_body() const {
  Eigen::Vector3d f = state_.R_world_body.transpose() *
                      (acceleration_world() + kGravity * Eigen::Vector3d::UnitZ());
  if (config_.vibration_acc_mps2 > 0.0) {
    // Rotor vibration grows with the thrust; three axes with their own phases.
    double thrust = 0.0;
    unmix(state_.rotor_thrust_n, &thrust, nullptr);
    const double scale = config_.vibration_acc_mps2 * thrust / platform_.hover_thrust_n();
    for (int k = 0; k < 3; ++k) {
      f[k] += scale * std::sin(2.0 * kPi * config_.vibration_frequency_hz * state_.t_s *
                                   (1.0 + 0.07 * k) + vibration_phase_[k]);
    }
  }
  return f;
}

}  // namespace earol::sim
