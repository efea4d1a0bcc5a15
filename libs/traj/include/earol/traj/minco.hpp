#pragma once
/// \file
/// `Minco`: minimum-control-effort piecewise polynomials (EAROL §V-A, Eq. p_i(t) = C_i β(t);
/// Wang et al., "Geometrically Constrained Trajectory Optimization for Multicopters", T-RO
/// 2022). For s ∈ {2, 3, 4} (min-acceleration, min-jerk, min-snap) every piece has degree
/// 2s − 1. Given the start and end states p^{(0:s−1)}, the M − 1 inner waypoints Q and the M
/// durations T, the coefficients c solve the banded system A(T) c = b(Q) in O(M).
///
/// Lifecycle (as in GCOPTER): set_conditions() → set_parameters(Q, T) (forward pass) → read
/// trajectory(), energy(), add_energy_gradient() → propagate_gradient() (backward pass:
/// one adjoint solve Aᵀ λ = ∂K/∂c turns gradients to c into gradients to Q and T).

#include <Eigen/Core>

#include "earol/core/trajectory.hpp"
#include "earol/traj/banded.hpp"

namespace earol::traj {

class Minco {
 public:
  /// Coefficient matrix: row 2s·i + k holds c_{i,k} (piece i, power k) as a row 3-vector.
  using Coefficients = Eigen::Matrix<double, Eigen::Dynamic, 3>;

  /// s = 2 (min-acceleration, cubic), 3 (min-jerk, quintic), 4 (min-snap, septic).
  explicit Minco(int s = 3);

  int s() const { return s_; }
  int pieces() const { return pieces_; }

  /// Boundary states: column d is the d-th derivative (d = 0 … s − 1) at the start / end.
  /// Throws on a wrong shape, non-finite values or pieces < 1.
  void set_conditions(const Eigen::Matrix3Xd& head_state, const Eigen::Matrix3Xd& tail_state,
                      int pieces);

  /// Forward pass: solve A(T) c = b(Q). inner_waypoints is 3 × (M − 1), durations_s has M
  /// positive entries. Throws earol::Error on shape errors, non-finite input, T ≤ 0 or a
  /// singular system.
  void set_parameters(const Eigen::Matrix3Xd& inner_waypoints, const Eigen::VectorXd& durations_s);

  const Coefficients& coefficients() const { return coeffs_; }
  const Eigen::VectorXd& durations() const { return durations_; }
  const Eigen::Matrix3Xd& head_state() const { return head_; }
  const Eigen::Matrix3Xd& tail_state() const { return tail_; }

  /// J_s = Σ_i ∫_0^{T_i} ‖p_i^{(s)}(t)‖² dt (EAROL Eq. for J_s), in closed form.
  double energy() const;

  /// Adds ∂J_s/∂c to grad_coeffs and the explicit ∂J_s/∂T (c held fixed) to grad_durations,
  /// both scaled by `weight`. Shapes must match coefficients() / durations().
  void add_energy_gradient(double weight, Coefficients& grad_coeffs,
                           Eigen::VectorXd& grad_durations) const;

  /// Backward pass. Given the partial gradient of a cost K with respect to the coefficients
  /// (grad_coeffs) and its explicit partial to the durations (grad_durations_partial), return
  /// the total gradients through c(Q, T): grad_waypoints (3 × (M − 1)) and grad_durations (M).
  /// Solves Aᵀ λ = ∂K/∂c once: ∂K/∂Q_i = λ at the waypoint row, ∂K/∂T_i −= λᵀ (∂A/∂T_i) c.
  void propagate_gradient(const Coefficients& grad_coeffs,
                          const Eigen::VectorXd& grad_durations_partial,
                          Eigen::Matrix3Xd& grad_waypoints, Eigen::VectorXd& grad_durations) const;

  /// The solved curve as core's piecewise polynomial.
  Trajectory trajectory() const;

  /// d-th derivative of the monomial basis β(τ) = [1, τ, …, τ^{n−1}] at τ, written into out.
  static void basis_derivative(int n_coeffs, int order, double tau, double* out) {
    double power = 1.0;  // τ^{k − order}
    for (int k = 0; k < n_coeffs; ++k) {
      if (k < order) {
        out[k] = 0.0;
        continue;
      }
      double falling = 1.0;  // k! / (k − order)!
      for (int m = 0; m < order; ++m) falling *= static_cast<double>(k - m);
      out[k] = falling * power;
      power *= tau;
    }
  }

 private:
  int s_ = 3;
  int n_coeffs_ = 6;  // 2s per piece and axis
  int pieces_ = 0;
  Eigen::Matrix3Xd head_;
  Eigen::Matrix3Xd tail_;
  Eigen::VectorXd durations_;
  BandedLu lu_;          // factorised A(T)
  Coefficients coeffs_;  // c, (2sM) × 3
  mutable Coefficients adjoint_;  // λ, reused by propagate_gradient
};

}  // namespace earol::traj
