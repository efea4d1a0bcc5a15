#pragma once
/// \file
/// The unconstrained time variables of EAROL §V-A (docs/paper-notes.md, "MINCO"): every duration is
/// T = ½τ² + τ + 1 for τ > 0 and T = 1 / (½τ² − τ + 1) for τ ≤ 0, a C¹ bijection ℝ → (0, ∞)
/// with T(0) = 1 and T'(0) = 1, so L-BFGS can move τ freely while T stays positive.
/// Forward (τ → T), inverse (T → τ) and backward (∂K/∂T → ∂K/∂τ) maps.

#include <Eigen/Core>
#include <cmath>

namespace earol::traj {

/// T(τ).
inline double duration_from_tau(double tau) {
  return tau > 0.0 ? (0.5 * tau + 1.0) * tau + 1.0 : 1.0 / ((0.5 * tau - 1.0) * tau + 1.0);
}

/// τ(T) for T > 0 (the inverse of duration_from_tau).
inline double tau_from_duration(double T) {
  return T > 1.0 ? std::sqrt(2.0 * T - 1.0) - 1.0 : 1.0 - std::sqrt(2.0 / T - 1.0);
}

/// dT/dτ.
inline double duration_derivative(double tau) {
  if (tau > 0.0) return tau + 1.0;
  const double den = (0.5 * tau - 1.0) * tau + 1.0;
  return (1.0 - tau) / (den * den);
}

/// Element-wise maps of whole vectors.
inline Eigen::VectorXd durations_from_taus(const Eigen::VectorXd& tau) {
  return tau.unaryExpr([](double x) { return duration_from_tau(x); });
}
inline Eigen::VectorXd taus_from_durations(const Eigen::VectorXd& T) {
  return T.unaryExpr([](double x) { return tau_from_duration(x); });
}
/// Backward pass: ∂K/∂τ_i = ∂K/∂T_i · T'(τ_i).
inline Eigen::VectorXd backward_tau_gradient(const Eigen::VectorXd& tau,
                                             const Eigen::VectorXd& grad_T) {
  Eigen::VectorXd g(tau.size());
  for (Eigen::Index i = 0; i < tau.size(); ++i) g(i) = grad_T(i) * duration_derivative(tau(i));
  return g;
}

}  // namespace earol::traj
