#pragma once
/// \file
/// Sampled penalties of EAROL §V-A: the feasibility terms J_v, J_a, J_j (Eq. J_f) and the
/// obstacle term J_o = Σ max(D − dis(p), 0), integrated along every piece with quadrature
/// weights, each max(·, 0) replaced by a C² smoothing so that L-BFGS sees a smooth cost.
/// The functions add ∂/∂c and the explicit ∂/∂T; `Minco::propagate_gradient` then applies
/// the chain rule through c(Q, T).

#include <Eigen/Core>

#include "earol/core/distance_field.hpp"
#include "earol/traj/config.hpp"
#include "earol/traj/minco.hpp"

namespace earol::traj {

/// C² smoothing of max(x, 0) with width mu > 0 (a smoothed L1 hinge):
///   0 for x ≤ 0, (mu − x/2)(x/mu)³ for 0 < x < mu, x − mu/2 for x ≥ mu.
/// Value, first and second derivatives are continuous at 0 and mu. Writes df/dx to dfdx.
inline double smoothed_hinge(double x, double mu, double* dfdx) {
  if (x <= 0.0) {
    *dfdx = 0.0;
    return 0.0;
  }
  if (x >= mu) {
    *dfdx = 1.0;
    return x - 0.5 * mu;
  }
  const double r = x / mu;
  const double r2 = r * r;
  *dfdx = r2 * (3.0 - 2.0 * r);
  return (mu - 0.5 * x) * r2 * r;
}

/// The individual (unweighted and weighted) sampled penalties.
struct PenaltyTerms {
  double velocity = 0.0;      ///< J_v (unweighted)
  double acceleration = 0.0;  ///< J_a
  double jerk = 0.0;          ///< J_j
  double obstacle = 0.0;      ///< J_o
  double weighted = 0.0;      ///< λ_v J_v + λ_a J_a + λ_j J_j + λ_o J_o
};

/// Quadrature weight of sample j of κ intervals (without the T/κ factor).
double quadrature_weight(Quadrature q, int j, int kappa);

/// Evaluate the sampled penalties of the current MINCO solution and add their weighted
/// gradients to grad_coeffs (∂/∂c) and grad_durations (explicit ∂/∂T). `field` may be null
/// (no obstacle term); samples outside field->contains() are not penalised.
PenaltyTerms add_sampled_penalties(const Config& cfg, const Minco& minco,
                                   const DistanceField* field, Minco::Coefficients& grad_coeffs,
                                   Eigen::VectorXd& grad_durations);

}  // namespace earol::traj
