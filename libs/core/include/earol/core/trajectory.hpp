#pragma once
/// \file
/// `Trajectory`: a piecewise polynomial curve in 3-D, the vocabulary type between the
/// trajectory optimizer, the yaw planner, the controller and the simulator.
/// Piece i spans local time τ ∈ [0, T_i] with p_i(τ) = Σ_k c_{i,k} τ^k (ascending powers,
/// one 3-vector column per power).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "earol/core/error.hpp"

namespace earol {

class Trajectory {
 public:
  /// Coefficients of one piece: column k multiplies τ^k.
  using Coefficients = Eigen::Matrix<double, 3, Eigen::Dynamic>;

  struct Piece {
    double duration_s = 0.0;
    Coefficients coeffs;
  };

  Trajectory() = default;

  /// Append a piece. Throws when the duration is not positive or coefficients are not finite.
  void add_piece(double duration_s, const Coefficients& coeffs) {
    EAROL_CHECK(duration_s > 0.0 && std::isfinite(duration_s),
                "Trajectory piece duration must be positive and finite, got " << duration_s);
    EAROL_CHECK(coeffs.cols() >= 1 && coeffs.allFinite(),
                "Trajectory piece coefficients must be non-empty and finite");
    pieces_.push_back(Piece{duration_s, coeffs});
    piece_start_s_.push_back(duration_s_);
    duration_s_ += duration_s;
  }

  /// A straight line from a to b over `duration_s` with a quintic rest-to-rest profile.
  static Trajectory rest_to_rest(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 double duration_s) {
    return moving_to_rest(a, Eigen::Vector3d::Zero(), b, duration_s);
  }

  /// A quintic from position a at velocity v_a (zero acceleration) to rest at b after
  /// `duration_s`: the reference that stops a vehicle in motion without a velocity step.
  /// With v_a = 0 it is the rest-to-rest quintic. Boundary conditions p(0) = a, ṗ(0) = v_a,
  /// p̈(0) = 0, p(T) = b, ṗ(T) = p̈(T) = 0.
  static Trajectory moving_to_rest(const Eigen::Vector3d& a, const Eigen::Vector3d& v_a,
                                   const Eigen::Vector3d& b, double duration_s) {
    Trajectory traj;
    Coefficients c = Coefficients::Zero(3, 6);
    const Eigen::Vector3d d = b - a;
    const double T = duration_s;
    c.col(0) = a;
    c.col(1) = v_a;
    c.col(3) = (20.0 * d - 12.0 * v_a * T) / (2.0 * T * T * T);
    c.col(4) = (-30.0 * d + 16.0 * v_a * T) / (2.0 * T * T * T * T);
    c.col(5) = (12.0 * d - 6.0 * v_a * T) / (2.0 * T * T * T * T * T);
    traj.add_piece(T, c);
    return traj;
  }

  /// A constant point held for `duration_s`.
  static Trajectory hold(const Eigen::Vector3d& p, double duration_s) {
    Trajectory traj;
    Coefficients c(3, 1);
    c.col(0) = p;
    traj.add_piece(duration_s, c);
    return traj;
  }

  bool empty() const { return pieces_.empty(); }
  std::size_t piece_count() const { return pieces_.size(); }
  const Piece& piece(std::size_t i) const { return pieces_.at(i); }
  const std::vector<Piece>& pieces() const { return pieces_; }
  double duration() const { return duration_s_; }

  /// Time at which the trajectory starts in the caller's clock (e.g. mission time) [s].
  double start_time_s() const { return start_time_s_; }
  void set_start_time_s(double t) { start_time_s_ = t; }

  /// The `order`-th derivative at time t (relative to the start; clamped into [0, duration]).
  Eigen::Vector3d derivative(double t, int order) const {
    EAROL_CHECK(!pieces_.empty(), "Trajectory is empty");
    EAROL_CHECK(order >= 0, "derivative order must be >= 0, got " << order);
    const auto [i, tau] = locate(t);
    const Coefficients& c = pieces_[i].coeffs;
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    // Horner's scheme on the differentiated polynomial.
    for (int k = static_cast<int>(c.cols()) - 1; k >= order; --k) {
      double factor = 1.0;
      for (int m = 0; m < order; ++m) factor *= static_cast<double>(k - m);
      out = out * tau + factor * c.col(k);
    }
    return out;
  }

  Eigen::Vector3d position(double t) const { return derivative(t, 0); }
  Eigen::Vector3d velocity(double t) const { return derivative(t, 1); }
  Eigen::Vector3d acceleration(double t) const { return derivative(t, 2); }
  Eigen::Vector3d jerk(double t) const { return derivative(t, 3); }
  Eigen::Vector3d snap(double t) const { return derivative(t, 4); }

  /// Piece index and local time for t, clamped into the trajectory's span.
  std::pair<std::size_t, double> locate(double t) const {
    EAROL_CHECK(!pieces_.empty(), "Trajectory is empty");
    const double tc = std::clamp(t, 0.0, duration_s_);
    auto it = std::upper_bound(piece_start_s_.begin(), piece_start_s_.end(), tc);
    std::size_t i = static_cast<std::size_t>(std::distance(piece_start_s_.begin(), it));
    i = i == 0 ? 0 : i - 1;
    const double tau = std::min(tc - piece_start_s_[i], pieces_[i].duration_s);
    return {i, tau};
  }

 private:
  std::vector<Piece> pieces_;
  std::vector<double> piece_start_s_;
  double duration_s_ = 0.0;
  double start_time_s_ = 0.0;
};

}  // namespace earol
