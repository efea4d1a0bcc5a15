#pragma once
/// \file
/// The one `Config` of earol::nmpc: the NMPC solver, the geometric baseline, the disturbance
/// estimator and the flight state machine. Vehicle constants (mass, thrust and rate limits)
/// come from `earol::PlatformParams`; this holds only the controller's own choices.

#include <cmath>

#include "earol/core/error.hpp"

namespace earol::nmpc {

/// Horizon length, fixed at compile time so every matrix in the solver is fixed-size
/// (issue 9: N = 20 over 1 s).
constexpr int kHorizonSteps = 20;

/// Guards and set-points of the flight state machine (`FlightFsm`).
struct FsmConfig {
  double takeoff_height_m = 1.0;     ///< climb above the take-off point [m]
  double arrive_tolerance_m = 0.15;  ///< position tolerance that ends the climb [m]
  double arrive_speed_mps = 0.3;     ///< speed below which the vehicle counts as settled [m/s]
  double landed_height_m = 0.2;      ///< height above the take-off point that counts as down [m]
  double land_speed_mps = 0.5;       ///< descent rate of Land and Failsafe [m/s]
  double state_timeout_s = 0.5;      ///< odometry older than this → Failsafe [s]
  double command_timeout_s = 1.0;    ///< plan/reference older than this in Mission, Track,
                                     ///< Search → Failsafe [s]
  double lost_hover_s = 2.0;         ///< hover this long on lost odometry, then land [s]
  double target_lost_s = 1.0;        ///< target unseen this long → Search [s]
  double search_timeout_s = 10.0;    ///< Search this long without the target → Mission [s]
  double caution_speed_scale = 0.5;  ///< speed scale while the odometry is degenerate [-]

  void validate() const {
    EAROL_CHECK(takeoff_height_m > 0.0, "fsm.takeoff_height_m must be positive");
    EAROL_CHECK(arrive_tolerance_m > 0.0 && arrive_speed_mps > 0.0,
                "fsm.arrive_tolerance_m and fsm.arrive_speed_mps must be positive");
    EAROL_CHECK(landed_height_m > 0.0 && landed_height_m < takeoff_height_m,
                "fsm.landed_height_m must be in (0, takeoff_height_m)");
    EAROL_CHECK(land_speed_mps > 0.0, "fsm.land_speed_mps must be positive");
    EAROL_CHECK(state_timeout_s > 0.0 && command_timeout_s > 0.0 && lost_hover_s >= 0.0 &&
                    target_lost_s > 0.0 && search_timeout_s > 0.0,
                "fsm timeouts must be positive");
    EAROL_CHECK(caution_speed_scale > 0.0 && caution_speed_scale <= 1.0,
                "fsm.caution_speed_scale must be in (0, 1], got " << caution_speed_scale);
  }
};

struct Config {
  // --- NMPC (paper Fig. 1(D): receding-horizon NMPC at 50 Hz) ---
  double horizon_s = 1.0;           ///< prediction horizon, N = kHorizonSteps nodes [s]
  double weight_position = 1000.0;  ///< stage weight on position error [1/m²]
  double weight_velocity = 50.0;    ///< stage weight on velocity error [s²/m²]
  double weight_attitude = 5.0;     ///< stage weight on attitude error [1/rad²]
  double weight_thrust = 0.05;      ///< weight on thrust deviation from feed-forward [1/N²]
  double weight_body_rate = 0.1;    ///< weight on body-rate deviation from feed-forward [s²/rad²]
  double terminal_weight_scale = 5.0;  ///< terminal state weight = scale × stage weight [-]
  int max_iterations = 2;              ///< SQP/iLQR iterations per call (real-time budget) [-]
  double max_solve_ms = 1.5;  ///< wall-clock budget per call; stops after an iteration [ms]
  double min_thrust_n = 0.0;  ///< lower collective-thrust bound (paper: 0 N) [N]
  double body_rate_limit_scale = 1.0;  ///< fraction of platform.max_body_rate_rads usable [-]
  double cost_tolerance = 1e-6;        ///< relative cost decrease treated as converged [-]
  double input_delay_s = 0.0;          ///< actuation latency compensated by forward prediction [s]

  // --- Offset-free tracking: disturbance estimator ---
  bool estimate_disturbance = true;      ///< run the estimator (false: nominal model) [-]
  double disturbance_process_std = 2.0;  ///< random walk of the external acceleration [m/s²/√s]
  double thrust_scale_process_std = 0.05;  ///< random walk of the thrust-model error [1/√s]
  double acceleration_noise_std = 1.0;     ///< noise of the measured acceleration [m/s²]
  double max_disturbance_mps2 = 5.0;       ///< clamp on the estimated external acceleration [m/s²]
  double max_thrust_scale_error = 0.3;     ///< clamp on |η| of thrust = (1 + η)·command [-]

  // --- Geometric SE(3) baseline (Lee, Leok, McClamroch, CDC 2010) ---
  double geometric_kp = 12.0;  ///< position gain [1/s²]
  double geometric_kv = 6.0;   ///< velocity gain [1/s]
  double geometric_kr = 8.0;   ///< attitude gain of the rate-output attitude loop [1/s]

  FsmConfig fsm;  ///< flight state machine

  void validate() const {
    fsm.validate();
    EAROL_CHECK(std::isfinite(horizon_s) && horizon_s > 0.0,
                "nmpc.horizon_s must be positive, got " << horizon_s);
    EAROL_CHECK(weight_position >= 0.0 && weight_velocity >= 0.0 && weight_attitude >= 0.0,
                "nmpc state weights must be >= 0");
    EAROL_CHECK(weight_thrust > 0.0 && weight_body_rate > 0.0,
                "nmpc input weights must be > 0 (they make the QP strictly convex), got "
                    << weight_thrust << ", " << weight_body_rate);
    EAROL_CHECK(terminal_weight_scale >= 0.0, "nmpc.terminal_weight_scale must be >= 0");
    EAROL_CHECK(max_iterations >= 1 && max_iterations <= 50,
                "nmpc.max_iterations must be in [1, 50], got " << max_iterations);
    EAROL_CHECK(max_solve_ms > 0.0, "nmpc.max_solve_ms must be positive, got " << max_solve_ms);
    EAROL_CHECK(min_thrust_n >= 0.0, "nmpc.min_thrust_n must be >= 0, got " << min_thrust_n);
    EAROL_CHECK(body_rate_limit_scale > 0.0 && body_rate_limit_scale <= 1.0,
                "nmpc.body_rate_limit_scale must be in (0, 1], got " << body_rate_limit_scale);
    EAROL_CHECK(input_delay_s >= 0.0 && input_delay_s < 0.2,
                "nmpc.input_delay_s must be in [0, 0.2), got " << input_delay_s);
    EAROL_CHECK(disturbance_process_std > 0.0 && thrust_scale_process_std > 0.0 &&
                    acceleration_noise_std > 0.0,
                "nmpc disturbance estimator noise levels must be positive");
    EAROL_CHECK(
        max_disturbance_mps2 > 0.0 && max_thrust_scale_error > 0.0 && max_thrust_scale_error < 1.0,
        "nmpc disturbance clamps must be positive (thrust scale error < 1)");
    EAROL_CHECK(geometric_kp > 0.0 && geometric_kv > 0.0 && geometric_kr > 0.0,
                "nmpc geometric gains must be positive");
  }
};

}  // namespace earol::nmpc
