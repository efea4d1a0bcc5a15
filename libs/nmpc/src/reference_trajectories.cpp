#include "earol/nmpc/reference_trajectories.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "earol/core/error.hpp"

namespace earol::nmpc {

Trajectory::Coefficients hermite_quintic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                                         const Eigen::Vector3d& a0, const Eigen::Vector3d& p1,
                                         const Eigen::Vector3d& v1, const Eigen::Vector3d& a1,
                                         double T) {
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  Trajectory::Coefficients c(3, 6);
  c.col(0) = p0;
  c.col(1) = v0;
  c.col(2) = 0.5 * a0;
  c.col(3) = (20.0 * (p1 - p0) - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T2) / (2.0 * T3);
  c.col(4) =
      (30.0 * (p0 - p1) + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T2) / (2.0 * T4);
  c.col(5) = (12.0 * (p1 - p0) - 6.0 * (v1 + v0) * T - (a0 - a1) * T2) / (2.0 * T5);
  return c;
}

double FigureEight::angular_rate_rads() const {
  // At θ = 0: |ṗ| = ω √(A² + 4B²).
  return peak_speed_mps /
         std::sqrt(half_length_m * half_length_m + 4.0 * half_width_m * half_width_m);
}

void FigureEight::evaluate(double t_s, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a,
                           Eigen::Vector3d& j) const {
  const double w = angular_rate_rads();
  const double th = w * t_s;
  const double A = half_length_m, B = half_width_m;
  p = center_world + Eigen::Vector3d(A * std::sin(th), B * std::sin(2.0 * th), 0.0);
  v = Eigen::Vector3d(A * w * std::cos(th), 2.0 * B * w * std::cos(2.0 * th), 0.0);
  a = Eigen::Vector3d(-A * w * w * std::sin(th), -4.0 * B * w * w * std::sin(2.0 * th), 0.0);
  j = Eigen::Vector3d(-A * w * w * w * std::cos(th), -8.0 * B * w * w * w * std::cos(2.0 * th),
                      0.0);
}

Trajectory FigureEight::trajectory() const {
  EAROL_CHECK(half_length_m > 0.0 && half_width_m > 0.0 && peak_speed_mps > 0.0 && laps > 0.0 &&
                  piece_duration_s > 0.0,
              "figure-8: sizes, speed, laps and piece duration must be positive");
  const double period = 2.0 * M_PI / angular_rate_rads();
  const int pieces = static_cast<int>(std::ceil(laps * period / piece_duration_s));
  const double T = laps * period / pieces;
  Trajectory traj;
  Eigen::Vector3d p0, v0, a0, j0, p1, v1, a1, j1;
  evaluate(0.0, p0, v0, a0, j0);
  for (int i = 0; i < pieces; ++i) {
    evaluate((i + 1) * T, p1, v1, a1, j1);
    traj.add_piece(T, hermite_quintic(p0, v0, a0, p1, v1, a1, T));
    p0 = p1;
    v0 = v1;
    a0 = a1;
  }
  return traj;
}

namespace {

constexpr int kDegree = 5;
constexpr int kOrder = kDegree + 1;

double binomial(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

/// Power-basis coefficients (in u ∈ [0, 1]) of the kOrder uniform B-spline blending
/// functions active on one span: b_j(u) = N₅(u + 5 − j), N₅ the cardinal B-spline on
/// [0, 6], N₅(x) = (1/5!) Σ_k (−1)^k C(6, k) (x − k)₊⁵ (the truncated powers that are
/// active on the whole span are those with 5 − j − k ≥ 0).
Eigen::Matrix<double, kOrder, kOrder> blending_matrix() {
  Eigen::Matrix<double, kOrder, kOrder> M = Eigen::Matrix<double, kOrder, kOrder>::Zero();
  double fact = 1.0;
  for (int i = 2; i <= kDegree; ++i) fact *= i;
  for (int j = 0; j < kOrder; ++j) {
    for (int k = 0; k <= kOrder; ++k) {
      const int shift = kDegree - j - k;  // (u + shift)^5
      if (shift < 0) continue;
      const double sign_c = ((k % 2) ? -1.0 : 1.0) * binomial(kOrder, k) / fact;
      for (int m = 0; m <= kDegree; ++m) {
        M(j, m) += sign_c * binomial(kDegree, m) * std::pow(shift, kDegree - m);
      }
    }
  }
  return M;  // b_j(u) = Σ_m M(j, m) u^m
}

}  // namespace

Trajectory fit_trajectory(const std::vector<double>& t_s,
                          const std::vector<Eigen::Vector3d>& p_world, const FitOptions& options) {
  EAROL_CHECK(t_s.size() == p_world.size(),
              "fit_trajectory: " << t_s.size() << " times but " << p_world.size() << " points");
  EAROL_CHECK(t_s.size() >= 10, "fit_trajectory: need at least 10 samples, got " << t_s.size());
  EAROL_CHECK(options.knot_spacing_s > 0.0 && options.smoothing >= 0.0,
              "fit_trajectory: knot spacing must be positive and smoothing >= 0");
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    EAROL_CHECK(std::isfinite(t_s[i]) && p_world[i].allFinite(),
                "fit_trajectory: non-finite sample " << i);
    EAROL_CHECK(
        i == 0 || t_s[i] > t_s[i - 1],
        "fit_trajectory: times must increase strictly (sample " << i << " at " << t_s[i] << " s)");
  }
  const double t0 = t_s.front();
  const double span = t_s.back() - t0;
  EAROL_CHECK(span >= 2.0, "fit_trajectory: need at least 2 s of data, got " << span << " s");
  const double h = options.knot_spacing_s;
  const int spans = static_cast<int>(std::floor(span / h));
  const int n_ctrl = spans + kDegree;
  const auto M = blending_matrix();

  // Normal equations of Σ‖p(t_i) − p_i‖² + λ ∫‖p'''‖² (jerk over each span, computed on
  // the blending polynomials), banded but small enough for a dense solve.
  Eigen::MatrixXd AtA = Eigen::MatrixXd::Zero(n_ctrl, n_ctrl);
  Eigen::MatrixXd Atb = Eigen::MatrixXd::Zero(n_ctrl, 3);
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    const double s = (t_s[i] - t0) / h;
    const int seg = std::min(static_cast<int>(std::floor(s)), spans - 1);
    const double u = s - seg;
    Eigen::Matrix<double, kOrder, 1> pw;
    for (int m = 0; m < kOrder; ++m) pw(m) = std::pow(u, m);
    const Eigen::Matrix<double, kOrder, 1> b = M * pw;
    AtA.block<kOrder, kOrder>(seg, seg) += b * b.transpose();
    Atb.block<kOrder, 3>(seg, 0) += b * p_world[i].transpose();
  }
  // Jerk Gram matrix of one span: ∫₀¹ b'''(u) b'''(u)ᵀ du / h⁵ (time units), scaled so that
  // `smoothing` is relative to the data term's size per span.
  Eigen::Matrix<double, kOrder, kOrder> D3 = Eigen::Matrix<double, kOrder, kOrder>::Zero();
  for (int m = 3; m < kOrder; ++m) D3(m, m - 3) = m * (m - 1) * (m - 2);  // d³/du³ of u^m
  Eigen::Matrix<double, kOrder, kOrder> G = Eigen::Matrix<double, kOrder, kOrder>::Zero();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) G(a, b) = 1.0 / (a + b + 1);  // ∫ u^(a+b)
  }
  const Eigen::Matrix<double, kOrder, kOrder> MD = M * D3;
  const Eigen::Matrix<double, kOrder, kOrder> J = MD * G * MD.transpose();
  const double samples_per_span = static_cast<double>(t_s.size()) / spans;
  for (int seg = 0; seg < spans; ++seg) {
    AtA.block<kOrder, kOrder>(seg, seg) += options.smoothing * samples_per_span * J;
  }
  AtA.diagonal().array() += 1e-12;
  const Eigen::MatrixXd C = AtA.ldlt().solve(Atb);  // control points, one row each
  EAROL_CHECK(C.allFinite(), "fit_trajectory: the fit is singular (too few samples per knot?)");

  // Each span as a polynomial in local time τ = u h: coefficient of τ^m is (Σ_j C_j M_jm)/h^m.
  Trajectory traj;
  for (int seg = 0; seg < spans; ++seg) {
    Trajectory::Coefficients coeffs(3, kOrder);
    const Eigen::Matrix<double, kOrder, 3> P = C.block<kOrder, 3>(seg, 0);
    for (int m = 0; m < kOrder; ++m) {
      coeffs.col(m) = (M.col(m).transpose() * P).transpose() / std::pow(h, m);
    }
    traj.add_piece(h, coeffs);
  }
  traj.set_start_time_s(t0);
  return traj;
}

}  // namespace earol::nmpc
