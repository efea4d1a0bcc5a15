#pragma once
/// \file
/// ψ(t), ψ̇(t), ψ̈(t) for the controller: a C¹ piecewise cubic Hermite curve through the
/// unwrapped layer yaws (EAROL section V-B output, made smooth for the NMPC).
///
/// Knot slopes follow Fritsch–Butland (harmonic mean of adjacent secants, zero at a sign
/// change), so the curve never overshoots a knot, and the last knot has zero slope so the
/// yaw comes to rest at the end of the horizon, where it is then held. Rate bound: if every
/// secant |Δψ_k/Δt| ≤ (2/3)·ω and every slope |m_k| ≤ ω with the sign of its secants, the
/// cubic's |ψ̇| ≤ ω on the whole interval (its rate peaks at 1.5× the secant when both slopes
/// are zero, and same-sign slopes only lower the interior peak). The planner therefore prunes
/// at (2/3)·ω_max·Δt per layer. The one slope that may disagree in sign is the vehicle's
/// current yaw rate at the first knot; `build` shrinks it until the first piece respects ω.

#include <vector>

namespace earol::yaw {

class YawSpline {
 public:
  struct Sample {
    double yaw_rad = 0.0;  ///< wrapped into [−π, π)
    double yaw_unwrapped_rad = 0.0;
    double yaw_rate_rads = 0.0;
    double yaw_acc_rads2 = 0.0;
  };

  /// Build through knots at t0_s + k·dt_s with unwrapped yaws `yaw_unwrapped[k]` (k = 0 … L),
  /// first-knot slope `initial_rate_rads`; `max_rate_rads` > 0 bounds |ψ̇| (see file comment).
  /// Reuses its buffers.
  void build(double t0_s, double dt_s, const std::vector<double>& yaw_unwrapped,
             double initial_rate_rads, double max_rate_rads);

  /// Evaluate at time t; before t0 the first knot is held, after the last knot the last.
  Sample sample(double t_s) const;

  bool empty() const { return yaw_.empty(); }
  double start_time_s() const { return t0_s_; }
  double end_time_s() const { return t0_s_ + dt_s_ * static_cast<double>(segments()); }
  int segments() const { return yaw_.empty() ? 0 : static_cast<int>(yaw_.size()) - 1; }
  const std::vector<double>& knot_yaws_unwrapped() const { return yaw_; }
  const std::vector<double>& knot_rates() const { return slope_; }
  /// The largest |ψ̇| of the curve, from the analytic extrema of each piece [rad/s].
  double max_abs_rate() const;

 private:
  double piece_max_abs_rate(int k) const;

  double t0_s_ = 0.0;
  double dt_s_ = 1.0;
  std::vector<double> yaw_;
  std::vector<double> slope_;
};

}  // namespace earol::yaw
