#pragma once
/// \file
/// Real-time NMPC (paper Fig. 1(D)): a box-constrained iLQR (Gauss–Newton DDP) over
/// N = kHorizonSteps RK4 intervals. Each call
///   1. shifts the previous input sequence by the elapsed time (warm start),
///   2. rolls the model out from the measured state (predicted over the actuation delay),
///   3. runs at most `max_iterations` iterations, each a Riccati backward pass over the exact
///      RK4 Jacobians and a line-searched forward pass, stopping early on the wall-clock
///      budget `max_solve_ms`,
///   4. returns the first input.
/// Input bounds (thrust in [min_thrust_n, platform.max_thrust_n], |ω_i| ≤ max body rate) are
/// handled as in Box-DDP (Tassa, Mansard, Todorov, ICRA 2014): every stage's control step is a
/// 4-D box QP solved by projected Newton, and the feedback gains of clamped inputs are zero,
/// so the forward pass, which clamps, stays consistent with the backward pass.
/// All storage is fixed-size and preallocated: a call does not touch the heap.
///
/// The cost is Gauss–Newton on residuals r = [p − p_ref, v − v_ref, e_q, u − u_ref], where
/// e_q = 2·vec(q_ref⁻¹ ⊗ q) (small-angle rotation error, linear in q) and u_ref is the
/// differential-flatness feed-forward of `flat_state`.

#include <array>
#include <chrono>

#include "earol/core/platform.hpp"
#include "earol/nmpc/controller.hpp"

namespace earol::nmpc {

/// The optimisation alone: model, horizon, cost and bounds; no estimator, no time keeping
/// beyond the warm-start shift. Exposed for tests and benchmarks.
class NmpcSolver {
 public:
  using Gain = Eigen::Matrix<double, kInputDim, kStateDim>;

  struct Result {
    Input u0 = Input::Zero();
    Status status = Status::kConverged;
    int iterations = 0;
    double cost = 0.0;
    bool saturated = false;
  };

  NmpcSolver(const Config& config, const PlatformParams& platform);

  /// Solve from x0 (quaternion renormalised) tracking `reference` with model `params`.
  /// `deadline` bounds the wall-clock time; iterations stop once it has passed.
  Result solve(const State& x0, const ReferenceHorizon& reference, const ModelParams& params,
               std::chrono::steady_clock::time_point deadline);

  /// Drop the warm start.
  void reset() { have_warm_start_ = false; }

  double dt_s() const { return dt_s_; }
  const Input& input_lower() const { return u_lo_; }
  const Input& input_upper() const { return u_hi_; }
  /// The predicted state and input sequences of the last solve.
  const std::array<State, kHorizonSteps + 1>& predicted_states() const { return x_; }
  const std::array<Input, kHorizonSteps>& predicted_inputs() const { return u_; }

  /// Total cost of a rollout of `u` from `x0` under the current reference (for tests).
  double rollout_cost(const State& x0, const std::array<Input, kHorizonSteps>& u,
                      const ModelParams& params);

 private:
  void set_reference(const ReferenceHorizon& reference, const ModelParams& params, const State& x0);
  void warm_start(double t0_s);
  double rollout(const State& x0, const std::array<Input, kHorizonSteps>& u_in,
                 const ModelParams& params, std::array<State, kHorizonSteps + 1>& x_out);
  double stage_cost(const State& x, const Input& u, int k) const;
  double terminal_cost(const State& x) const;
  bool backward_pass(double regularization);
  double forward_pass(const State& x0, double alpha, const ModelParams& params);
  Input clamp(const Input& u) const;

  Config config_;
  PlatformParams platform_;
  double dt_s_;
  Input u_lo_, u_hi_;
  Eigen::Matrix<double, 9, 1> w_state_;  // diagonal weights of [p, v, e_q]
  Input w_input_;

  // Reference at the nodes.
  std::array<State, kHorizonSteps + 1> x_ref_{};
  std::array<Input, kHorizonSteps> u_ref_{};

  // Current iterate, candidate and their linearisation.
  std::array<State, kHorizonSteps + 1> x_{}, x_new_{};
  std::array<Input, kHorizonSteps> u_{}, u_new_{};
  std::array<StateMatrix, kHorizonSteps> A_{};
  std::array<InputMatrix, kHorizonSteps> B_{};
  std::array<Input, kHorizonSteps> k_ff_{};
  std::array<Gain, kHorizonSteps> K_fb_{};

  bool have_warm_start_ = false;
  double warm_t0_s_ = 0.0;
};

/// NMPC with the disturbance estimator and delay compensation: the `Controller` users call.
class NmpcController final : public Controller {
 public:
  NmpcController(const Config& config, const PlatformParams& platform);

  SolveResult compute(const OdometryState& state, const ReferenceHorizon& reference) override;
  void reset() override;
  const char* name() const override { return "nmpc"; }
  double reference_lead_s() const override { return config_.input_delay_s; }
  double horizon_dt_s() const override { return solver_.dt_s(); }
  const DisturbanceEstimator& estimator() const override { return estimator_; }
  const NmpcSolver& solver() const { return solver_; }

 private:
  Config config_;
  PlatformParams platform_;
  DisturbanceEstimator estimator_;
  NmpcSolver solver_;
  Input last_input_ = Input::Zero();
  bool have_last_input_ = false;
};

}  // namespace earol::nmpc
