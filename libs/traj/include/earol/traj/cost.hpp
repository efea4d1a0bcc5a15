#pragma once
/// \file
/// `TrajectoryCost`: the objective of EAROL §V-A, min_{Q,T} Σ λ_i J_i with
/// J = λ_s J_s + λ_t J_t + λ_v J_v + λ_a J_a + λ_j J_j + λ_o J_o, as a function of the
/// unconstrained decision vector x = [vec(Q); τ] (τ → T through time_map.hpp), with its exact
/// gradient: forward pass (τ → T, MINCO solve, sample penalties) then backward pass
/// (penalty gradients → MINCO adjoint → time-map derivative).

#include <Eigen/Core>

#include "earol/core/distance_field.hpp"
#include "earol/traj/config.hpp"
#include "earol/traj/minco.hpp"
#include "earol/traj/penalties.hpp"

namespace earol::traj {

/// The value of each term at one evaluation.
struct CostBreakdown {
  double smoothness = 0.0;  ///< J_s
  double time = 0.0;        ///< J_t = ΣT_i [s]
  PenaltyTerms penalties;   ///< J_v, J_a, J_j, J_o
  double total = 0.0;       ///< Σ λ_i J_i
};

class TrajectoryCost {
 public:
  /// `field` may be null (no obstacle term) and must outlive the cost. With
  /// optimize_waypoints = false the inner waypoints stay at `fixed_waypoints` and x = τ.
  TrajectoryCost(const Config& cfg, const Eigen::Matrix3Xd& head_state,
                 const Eigen::Matrix3Xd& tail_state, int pieces, const DistanceField* field,
                 bool optimize_waypoints = true,
                 const Eigen::Matrix3Xd& fixed_waypoints = Eigen::Matrix3Xd());

  int pieces() const { return pieces_; }
  int dimension() const;

  /// Pack / unpack the decision vector.
  Eigen::VectorXd pack(const Eigen::Matrix3Xd& inner_waypoints,
                       const Eigen::VectorXd& durations_s) const;
  void unpack(const Eigen::VectorXd& x, Eigen::Matrix3Xd& inner_waypoints,
              Eigen::VectorXd& durations_s) const;

  /// Cost at x; writes ∂cost/∂x into grad (resized). Non-finite x gives +∞ (so a line
  /// search backs off) and a zero gradient.
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& grad);

  /// Terms of the last evaluate() and the MINCO state it left behind.
  const CostBreakdown& last_breakdown() const { return breakdown_; }
  const Minco& minco() const { return minco_; }
  int evaluations() const { return evaluations_; }

 private:
  Config cfg_;
  int pieces_;
  const DistanceField* field_;
  bool optimize_waypoints_;
  Eigen::Matrix3Xd fixed_waypoints_;
  Minco minco_;
  CostBreakdown breakdown_;
  int evaluations_ = 0;
  // Buffers reused across evaluations.
  Eigen::Matrix3Xd waypoints_;
  Eigen::VectorXd taus_, durations_;
  Minco::Coefficients grad_coeffs_;
  Eigen::VectorXd grad_durations_partial_, grad_durations_;
  Eigen::Matrix3Xd grad_waypoints_;
};

}  // namespace earol::traj
