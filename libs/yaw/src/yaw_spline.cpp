#include "earol/yaw/yaw_spline.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"
#include "earol/yaw/angles.hpp"

namespace earol::yaw {

void YawSpline::build(double t0_s, double dt_s, const std::vector<double>& yaw_unwrapped,
                      double initial_rate_rads, double max_rate_rads) {
  EAROL_CHECK(dt_s > 0.0 && std::isfinite(dt_s), "YawSpline dt_s must be positive, got " << dt_s);
  EAROL_CHECK(!yaw_unwrapped.empty(), "YawSpline needs at least one knot");
  EAROL_CHECK(max_rate_rads > 0.0, "YawSpline max_rate_rads must be positive");
  t0_s_ = t0_s;
  dt_s_ = dt_s;
  yaw_ = yaw_unwrapped;
  const std::size_t n = yaw_.size();
  slope_.assign(n, 0.0);
  if (n == 1) return;
  // Fritsch–Butland slopes at interior knots.
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double a = (yaw_[k] - yaw_[k - 1]) / dt_s;
    const double b = (yaw_[k + 1] - yaw_[k]) / dt_s;
    slope_[k] = a * b > 0.0 ? 2.0 * a * b / (a + b) : 0.0;
  }
  slope_[n - 1] = 0.0;  // come to rest at the end of the horizon
  slope_[0] = std::clamp(std::isfinite(initial_rate_rads) ? initial_rate_rads : 0.0, -max_rate_rads,
                         max_rate_rads);
  // A current rate against the first secant can push the first piece's interior peak over ω:
  // shrink it (bisection on the scale; at scale 0 the bound of the file comment holds).
  const double tol = max_rate_rads * (1.0 + 1e-9);
  if (piece_max_abs_rate(0) > tol) {
    const double m0 = slope_[0];
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      slope_[0] = mid * m0;
      (piece_max_abs_rate(0) > tol ? hi : lo) = mid;
    }
    slope_[0] = lo * m0;
  }
}

double YawSpline::piece_max_abs_rate(int k) const {
  // ψ̇(s)·Δt on s ∈ [0, 1] is the quadratic h(s) = 6δ s(1−s) + m0 Δt (1−4s+3s²) + m1 Δt (3s²−2s).
  const double delta = yaw_[static_cast<std::size_t>(k) + 1] - yaw_[static_cast<std::size_t>(k)];
  const double a0 = slope_[static_cast<std::size_t>(k)] * dt_s_;
  const double a1 = slope_[static_cast<std::size_t>(k) + 1] * dt_s_;
  // h(s) = c0 + c1 s + c2 s².
  const double c0 = a0;
  const double c1 = 6.0 * delta - 4.0 * a0 - 2.0 * a1;
  const double c2 = -6.0 * delta + 3.0 * a0 + 3.0 * a1;
  auto h = [&](double s) { return c0 + s * (c1 + s * c2); };
  double m = std::max(std::abs(h(0.0)), std::abs(h(1.0)));
  if (std::abs(c2) > 1e-15) {
    const double sv = -c1 / (2.0 * c2);
    if (sv > 0.0 && sv < 1.0) m = std::max(m, std::abs(h(sv)));
  }
  return m / dt_s_;
}

double YawSpline::max_abs_rate() const {
  double m = 0.0;
  for (int k = 0; k < segments(); ++k) m = std::max(m, piece_max_abs_rate(k));
  return m;
}

YawSpline::Sample YawSpline::sample(double t_s) const {
  Sample out;
  if (yaw_.empty()) return out;
  const int segs = segments();
  const double u = (t_s - t0_s_) / dt_s_;
  if (segs == 0 || u < 0.0 || !std::isfinite(u)) {
    out.yaw_unwrapped_rad = yaw_.front();  // held before the first knot: rate 0
    out.yaw_rad = wrap_angle(out.yaw_unwrapped_rad);
    return out;
  }
  if (u >= segs) {
    out.yaw_unwrapped_rad = yaw_.back();
    out.yaw_rad = wrap_angle(out.yaw_unwrapped_rad);
    return out;
  }
  const int k = std::min(static_cast<int>(u), segs - 1);
  const double s = u - k;
  const double p0 = yaw_[static_cast<std::size_t>(k)];
  const double p1 = yaw_[static_cast<std::size_t>(k) + 1];
  const double a0 = slope_[static_cast<std::size_t>(k)] * dt_s_;
  const double a1 = slope_[static_cast<std::size_t>(k) + 1] * dt_s_;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;
  const double e00 = 12 * s - 6, e10 = 6 * s - 4, e01 = -12 * s + 6, e11 = 6 * s - 2;
  out.yaw_unwrapped_rad = h00 * p0 + h10 * a0 + h01 * p1 + h11 * a1;
  out.yaw_rate_rads = (d00 * p0 + d10 * a0 + d01 * p1 + d11 * a1) / dt_s_;
  out.yaw_acc_rads2 = (e00 * p0 + e10 * a0 + e01 * p1 + e11 * a1) / (dt_s_ * dt_s_);
  out.yaw_rad = wrap_angle(out.yaw_unwrapped_rad);
  return out;
}

}  // namespace earol::yaw
