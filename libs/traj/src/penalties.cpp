#include "earol/traj/penalties.hpp"

namespace earol::traj {

double quadrature_weight(Quadrature q, int j, int kappa) {
  if (q == Quadrature::kSimpson) {
    if (j == 0 || j == kappa) return 1.0 / 3.0;
    return (j % 2 == 1) ? 4.0 / 3.0 : 2.0 / 3.0;
  }
  return (j == 0 || j == kappa) ? 0.5 : 1.0;
}

namespace {

// One feasibility term ψ(x) = λ φ((‖x‖² − L²)/L²) of a sampled derivative x; returns φ and
// writes ∂(λφ)/∂x. The violation is normalised by L² so that one weight fits all limits.
double feasibility(const Eigen::RowVector3d& x, double limit, double mu, double weight,
                   Eigen::RowVector3d* grad) {
  const double inv_l2 = 1.0 / (limit * limit);
  const double violation = (x.squaredNorm() - limit * limit) * inv_l2;
  double dphi = 0.0;
  const double phi = smoothed_hinge(violation, mu, &dphi);
  *grad = (weight * dphi * 2.0 * inv_l2) * x;
  return phi;
}

// β^{(d)}(τ) for d = 0 … 4 in one pass over the powers of τ.
template <int NC>
void basis_rows(double tau, Eigen::Matrix<double, 5, NC, Eigen::RowMajor>& beta) {
  double power[NC];
  power[0] = 1.0;
  for (int k = 1; k < NC; ++k) power[k] = power[k - 1] * tau;
  for (int k = 0; k < NC; ++k) {
    double falling = 1.0;
    for (int d = 0; d < 5; ++d) {
      beta(d, k) = k >= d ? falling * power[k - d] : 0.0;
      falling *= static_cast<double>(k - d);
    }
  }
}

// The sampling loop with the number of coefficients per piece fixed at compile time, so
// every small product below is a fixed-size Eigen expression (no GEMM dispatch, no heap).
template <int NC>
PenaltyTerms sampled_penalties_impl(const Config& cfg, const Minco& minco,
                                    const DistanceField* field, Minco::Coefficients& grad_coeffs,
                                    Eigen::VectorXd& grad_durations) {
  PenaltyTerms terms;
  const int kappa = cfg.samples_per_piece;
  const Minco::Coefficients& c = minco.coefficients();
  const Eigen::VectorXd& T = minco.durations();
  Eigen::Matrix<double, 5, NC, Eigen::RowMajor> beta;  // β^{(d)}(τ), d = 0 … 4
  Eigen::Matrix<double, 5, 3> deriv;                    // rows: p, v, a, j, snap at the sample
  Eigen::Matrix<double, NC, 3> ci, gi;

  for (int i = 0; i < minco.pieces(); ++i) {
    ci = c.template middleRows<NC>(NC * i);
    gi.setZero();
    double grad_T = 0.0;
    const double step = T(i) / kappa;
    for (int j = 0; j <= kappa; ++j) {
      const double tau = step * j;
      basis_rows<NC>(tau, beta);
      deriv.noalias() = beta * ci;
      const double omega = quadrature_weight(cfg.quadrature, j, kappa);
      const double w = omega * step;        // quadrature weight of this sample in time
      const double dw_dT = omega / kappa;   // its derivative to T_i
      const double dtau_dT = static_cast<double>(j) / kappa;

      // Gradient of the weighted integrand with respect to p, v, a, j at this sample.
      Eigen::Matrix<double, 4, 3> g = Eigen::Matrix<double, 4, 3>::Zero();
      double weighted_value = 0.0;
      Eigen::RowVector3d gx;

      if (cfg.weight_velocity > 0.0) {
        const double phi = feasibility(deriv.row(1), cfg.max_vel_mps, cfg.smoothing_feasibility,
                                       cfg.weight_velocity, &gx);
        terms.velocity += w * phi;
        weighted_value += cfg.weight_velocity * phi;
        g.row(1) += gx;
      }
      if (cfg.weight_acceleration > 0.0) {
        const double phi = feasibility(deriv.row(2), cfg.max_acc_mps2,
                                       cfg.smoothing_feasibility, cfg.weight_acceleration, &gx);
        terms.acceleration += w * phi;
        weighted_value += cfg.weight_acceleration * phi;
        g.row(2) += gx;
      }
      if (cfg.weight_jerk > 0.0) {
        const double phi = feasibility(deriv.row(3), cfg.max_jerk_mps3,
                                       cfg.smoothing_feasibility, cfg.weight_jerk, &gx);
        terms.jerk += w * phi;
        weighted_value += cfg.weight_jerk * phi;
        g.row(3) += gx;
      }
      if (field != nullptr && cfg.weight_obstacle > 0.0) {
        const Eigen::Vector3d p = deriv.row(0).transpose();
        if (field->contains(p)) {
          Eigen::Vector3d grad_dist;
          const double dist = field->distance(p, &grad_dist);
          double dphi = 0.0;
          const double phi = smoothed_hinge(cfg.clearance_m - dist, cfg.smoothing_obstacle_m, &dphi);
          if (phi > 0.0 || dphi > 0.0) {
            terms.obstacle += w * phi;
            weighted_value += cfg.weight_obstacle * phi;
            g.row(0) -= (cfg.weight_obstacle * dphi) * grad_dist.transpose();
          }
        }
      }
      if (weighted_value == 0.0 && g.isZero(0.0)) continue;

      // ∂/∂c_k = w Σ_d β^{(d)}_k g_d; ∂/∂T_i = dw/dT ψ + w Σ_d g_d·x^{(d+1)} dτ/dT.
      gi.noalias() += w * beta.template topRows<4>().transpose() * g;
      grad_T += dw_dT * weighted_value;
      for (int d = 0; d < 4; ++d) grad_T += w * dtau_dT * g.row(d).dot(deriv.row(d + 1));
    }
    grad_coeffs.template middleRows<NC>(NC * i) += gi;
    grad_durations(i) += grad_T;
  }
  terms.weighted = cfg.weight_velocity * terms.velocity +
                   cfg.weight_acceleration * terms.acceleration + cfg.weight_jerk * terms.jerk +
                   cfg.weight_obstacle * terms.obstacle;
  return terms;
}

}  // namespace

PenaltyTerms add_sampled_penalties(const Config& cfg, const Minco& minco,
                                   const DistanceField* field, Minco::Coefficients& grad_coeffs,
                                   Eigen::VectorXd& grad_durations) {
  switch (minco.s()) {
    case 2: return sampled_penalties_impl<4>(cfg, minco, field, grad_coeffs, grad_durations);
    case 3: return sampled_penalties_impl<6>(cfg, minco, field, grad_coeffs, grad_durations);
    default: return sampled_penalties_impl<8>(cfg, minco, field, grad_coeffs, grad_durations);
  }
}

}  // namespace earol::traj
