#include "earol/traj/cost.hpp"

#include <limits>

#include "earol/core/error.hpp"
#include "earol/traj/time_map.hpp"

namespace earol::traj {

TrajectoryCost::TrajectoryCost(const Config& cfg, const Eigen::Matrix3Xd& head_state,
                               const Eigen::Matrix3Xd& tail_state, int pieces,
                               const DistanceField* field, bool optimize_waypoints,
                               const Eigen::Matrix3Xd& fixed_waypoints)
    : cfg_(cfg),
      pieces_(pieces),
      field_(field),
      optimize_waypoints_(optimize_waypoints),
      fixed_waypoints_(fixed_waypoints),
      minco_(cfg.s) {
  cfg_.validate();
  minco_.set_conditions(head_state, tail_state, pieces);
  if (!optimize_waypoints_) {
    EAROL_CHECK(fixed_waypoints_.cols() == pieces - 1 && fixed_waypoints_.allFinite(),
                "TrajectoryCost: need " << pieces - 1 << " finite fixed waypoints, got "
                                        << fixed_waypoints_.cols());
  }
}

int TrajectoryCost::dimension() const {
  return (optimize_waypoints_ ? 3 * (pieces_ - 1) : 0) + pieces_;
}

Eigen::VectorXd TrajectoryCost::pack(const Eigen::Matrix3Xd& inner_waypoints,
                                     const Eigen::VectorXd& durations_s) const {
  Eigen::VectorXd x(dimension());
  EAROL_CHECK(durations_s.size() == pieces_ &&
                  (!optimize_waypoints_ || inner_waypoints.cols() == pieces_ - 1),
              "TrajectoryCost::pack: expected " << pieces_ - 1 << " waypoints and " << pieces_
                                                << " durations");
  if (optimize_waypoints_) {
    x.head(3 * (pieces_ - 1)) = Eigen::Map<const Eigen::VectorXd>(inner_waypoints.data(),
                                                                   3 * (pieces_ - 1));
  }
  x.tail(pieces_) = taus_from_durations(durations_s);
  return x;
}

void TrajectoryCost::unpack(const Eigen::VectorXd& x, Eigen::Matrix3Xd& inner_waypoints,
                            Eigen::VectorXd& durations_s) const {
  if (optimize_waypoints_) {
    inner_waypoints = Eigen::Map<const Eigen::Matrix3Xd>(x.data(), 3, pieces_ - 1);
  } else {
    inner_waypoints = fixed_waypoints_;
  }
  durations_s = durations_from_taus(x.tail(pieces_));
}

double TrajectoryCost::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& grad) {
  ++evaluations_;
  grad.setZero(dimension());
  if (x.size() != dimension() || !x.allFinite()) return std::numeric_limits<double>::infinity();

  // Forward: τ → T, then the MINCO solve c(Q, T).
  unpack(x, waypoints_, durations_);
  for (int i = 0; i < pieces_; ++i) {
    // A vanishing or exploding duration makes the system singular: report +∞ so the line
    // search shortens its step instead of failing.
    if (!(durations_(i) > 1e-6) || !(durations_(i) < 1e6)) {
      return std::numeric_limits<double>::infinity();
    }
  }
  minco_.set_parameters(waypoints_, durations_);

  // Cost terms and their partial gradients (to c, and explicitly to T).
  grad_coeffs_.setZero(minco_.coefficients().rows(), 3);
  grad_durations_partial_.setZero(pieces_);
  breakdown_ = CostBreakdown{};
  breakdown_.smoothness = minco_.energy();                          // EAROL Eq. J_s
  minco_.add_energy_gradient(cfg_.weight_smoothness, grad_coeffs_, grad_durations_partial_);
  breakdown_.time = durations_.sum();                               // EAROL Eq. J_t
  grad_durations_partial_.array() += cfg_.weight_time;
  breakdown_.penalties =                                            // EAROL Eq. J_f, J_o
      add_sampled_penalties(cfg_, minco_, field_, grad_coeffs_, grad_durations_partial_);
  breakdown_.total = cfg_.weight_smoothness * breakdown_.smoothness +
                     cfg_.weight_time * breakdown_.time + breakdown_.penalties.weighted;

  // Backward: adjoint through MINCO, then through the time map.
  minco_.propagate_gradient(grad_coeffs_, grad_durations_partial_, grad_waypoints_,
                            grad_durations_);
  if (optimize_waypoints_) {
    grad.head(3 * (pieces_ - 1)) =
        Eigen::Map<const Eigen::VectorXd>(grad_waypoints_.data(), 3 * (pieces_ - 1));
  }
  grad.tail(pieces_) = backward_tau_gradient(x.tail(pieces_), grad_durations_);
  return breakdown_.total;
}

}  // namespace earol::traj
