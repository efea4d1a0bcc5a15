#include "earol/traj/minco.hpp"

#include <cmath>

#include "earol/core/error.hpp"

namespace earol::traj {
namespace {

double falling_factorial(int k, int order) {
  double f = 1.0;
  for (int m = 0; m < order; ++m) f *= static_cast<double>(k - m);
  return f;
}

// p_i^{(order)}(τ) of one piece whose 2s coefficient rows start at `row0`.
Eigen::RowVector3d piece_derivative(const Minco::Coefficients& c, int row0, int n_coeffs,
                                    int order, double tau) {
  Eigen::RowVector3d out = Eigen::RowVector3d::Zero();
  for (int k = n_coeffs - 1; k >= order; --k) {
    out = out * tau + falling_factorial(k, order) * c.row(row0 + k);
  }
  return out;
}

// out[e] = T^e for e = 0 … n − 1.
void power_table(double T, int n, double* out) {
  out[0] = 1.0;
  for (int e = 1; e < n; ++e) out[e] = out[e - 1] * T;
}

// Row of the continuity condition of order d in the block of junction rows starting at r0:
// orders s … 2s − 2 first, the waypoint row at r0 + s − 1, then orders 0 … s − 1.
int junction_row_impl(int r0, int s, int d) { return d >= s ? r0 + d - s : r0 + s + d; }

}  // namespace

Minco::Minco(int s) : s_(s), n_coeffs_(2 * s) {
  EAROL_CHECK(s >= 2 && s <= 4, "Minco: s must be 2, 3 or 4 (got " << s << ")");
}

void Minco::set_conditions(const Eigen::Matrix3Xd& head_state, const Eigen::Matrix3Xd& tail_state,
                           int pieces) {
  EAROL_CHECK(pieces >= 1, "Minco: need at least one piece, got " << pieces);
  EAROL_CHECK(head_state.cols() == s_ && tail_state.cols() == s_,
              "Minco: boundary states need s = " << s_ << " columns (p, v, …), got "
                                                 << head_state.cols() << " and "
                                                 << tail_state.cols());
  EAROL_CHECK(head_state.allFinite() && tail_state.allFinite(),
              "Minco: boundary states must be finite");
  head_ = head_state;
  tail_ = tail_state;
  pieces_ = pieces;
  const int n = n_coeffs_ * pieces_;
  lu_.resize(n, 2 * s_, 2 * s_);
  coeffs_.setZero(n, 3);
  durations_.setZero(pieces_);
}

void Minco::set_parameters(const Eigen::Matrix3Xd& inner_waypoints,
                           const Eigen::VectorXd& durations_s) {
  EAROL_CHECK(pieces_ >= 1, "Minco: call set_conditions() before set_parameters()");
  EAROL_CHECK(inner_waypoints.cols() == pieces_ - 1,
              "Minco: expected " << pieces_ - 1 << " inner waypoints, got "
                                 << inner_waypoints.cols());
  EAROL_CHECK(durations_s.size() == pieces_,
              "Minco: expected " << pieces_ << " durations, got " << durations_s.size());
  EAROL_CHECK(inner_waypoints.allFinite(), "Minco: inner waypoints must be finite");
  for (int i = 0; i < pieces_; ++i) {
    EAROL_CHECK(durations_s(i) > 0.0 && std::isfinite(durations_s(i)),
                "Minco: duration T_" << i << " must be positive and finite, got "
                                     << durations_s(i));
  }
  durations_ = durations_s;
  const int s = s_;
  const int nc = n_coeffs_;
  const int M = pieces_;
  lu_.set_zero();
  coeffs_.setZero();
  double beta[8];

  // Start state: p^{(d)}(0) of piece 0 = head_d.
  for (int d = 0; d < s; ++d) {
    lu_(d, d) = falling_factorial(d, d);
    coeffs_.row(d) = head_.col(d).transpose();
  }
  // Junction i: continuity of derivatives s … 2s − 2, then position = q_i, then continuity
  // of derivatives 0 … s − 1 (the optimality conditions of the min-effort problem make the
  // spline C^{2s−2}). This row order puts a structurally non-zero entry on every diagonal,
  // so the banded LU needs no pivoting (the order GCOPTER uses).
  for (int i = 0; i + 1 < M; ++i) {
    const int r0 = s + nc * i;
    const int col_i = nc * i;
    const int col_next = nc * (i + 1);
    const double T = durations_(i);
    for (int d = 0; d <= 2 * s - 2; ++d) {
      const int r = junction_row_impl(r0, s, d);
      basis_derivative(nc, d, T, beta);
      for (int k = d; k < nc; ++k) lu_(r, col_i + k) = beta[k];
      lu_(r, col_next + d) = -falling_factorial(d, d);
    }
    basis_derivative(nc, 0, T, beta);
    for (int k = 0; k < nc; ++k) lu_(r0 + s - 1, col_i + k) = beta[k];
    coeffs_.row(r0 + s - 1) = inner_waypoints.col(i).transpose();
  }
  // End state: p^{(d)}(T_M) of the last piece = tail_d.
  {
    const int r0 = s + nc * (M - 1);
    const int col = nc * (M - 1);
    for (int d = 0; d < s; ++d) {
      basis_derivative(nc, d, durations_(M - 1), beta);
      for (int k = d; k < nc; ++k) lu_(r0 + d, col + k) = beta[k];
      coeffs_.row(r0 + d) = tail_.col(d).transpose();
    }
  }
  EAROL_CHECK(lu_.factorize(), "Minco: the linear system is singular (durations "
                                   << durations_.transpose() << ")");
  lu_.solve_in_place(coeffs_);
}

double Minco::energy() const {
  const int s = s_;
  const int nc = n_coeffs_;
  double total = 0.0;
  for (int i = 0; i < pieces_; ++i) {
    double Tp[10];  // T^e for e = 0 … 2s − 1
    power_table(durations_(i), nc, Tp);
    for (int k = s; k < nc; ++k) {
      const double ak = falling_factorial(k, s);
      for (int l = s; l < nc; ++l) {
        const double al = falling_factorial(l, s);
        const int e = k + l - 2 * s + 1;
        total += ak * al * coeffs_.row(nc * i + k).dot(coeffs_.row(nc * i + l)) * Tp[e] / e;
      }
    }
  }
  return total;
}

void Minco::add_energy_gradient(double weight, Coefficients& grad_coeffs,
                                Eigen::VectorXd& grad_durations) const {
  EAROL_CHECK(grad_coeffs.rows() == coeffs_.rows() && grad_durations.size() == pieces_,
              "Minco::add_energy_gradient: gradient shapes do not match the problem");
  const int s = s_;
  const int nc = n_coeffs_;
  for (int i = 0; i < pieces_; ++i) {
    double Tp[10];
    power_table(durations_(i), nc, Tp);
    double dT = 0.0;
    for (int k = s; k < nc; ++k) {
      const double ak = falling_factorial(k, s);
      for (int l = s; l < nc; ++l) {
        const double al = falling_factorial(l, s);
        const int e = k + l - 2 * s + 1;
        const double Te1 = Tp[e - 1];
        grad_coeffs.row(nc * i + k) +=
            weight * 2.0 * ak * al * Tp[e] / e * coeffs_.row(nc * i + l);
        dT += ak * al * coeffs_.row(nc * i + k).dot(coeffs_.row(nc * i + l)) * Te1;
      }
    }
    grad_durations(i) += weight * dT;
  }
}

void Minco::propagate_gradient(const Coefficients& grad_coeffs,
                               const Eigen::VectorXd& grad_durations_partial,
                               Eigen::Matrix3Xd& grad_waypoints,
                               Eigen::VectorXd& grad_durations) const {
  EAROL_CHECK(grad_coeffs.rows() == coeffs_.rows() && grad_durations_partial.size() == pieces_,
              "Minco::propagate_gradient: gradient shapes do not match the problem");
  const int s = s_;
  const int nc = n_coeffs_;
  const int M = pieces_;
  // Adjoint solve Aᵀ λ = ∂K/∂c.
  adjoint_ = grad_coeffs;
  lu_.solve_transposed_in_place(adjoint_);

  grad_waypoints.resize(3, M - 1);
  grad_durations = grad_durations_partial;
  for (int i = 0; i + 1 < M; ++i) {
    const int r0 = s + nc * i;
    const int r_wp = r0 + s - 1;
    grad_waypoints.col(i) = adjoint_.row(r_wp).transpose();
    // ∂(row r of A c)/∂T_i is the next derivative of piece i at T_i.
    const double T = durations_(i);
    double g = adjoint_.row(r_wp).dot(piece_derivative(coeffs_, nc * i, nc, 1, T));
    for (int d = 0; d <= 2 * s - 2; ++d) {
      g += adjoint_.row(junction_row_impl(r0, s, d)).dot(piece_derivative(coeffs_, nc * i, nc, d + 1, T));
    }
    grad_durations(i) -= g;
  }
  {
    const int r0 = s + nc * (M - 1);
    const double T = durations_(M - 1);
    double g = 0.0;
    for (int d = 0; d < s; ++d) {
      g += adjoint_.row(r0 + d).dot(piece_derivative(coeffs_, nc * (M - 1), nc, d + 1, T));
    }
    grad_durations(M - 1) -= g;
  }
}

Trajectory Minco::trajectory() const {
  Trajectory traj;
  for (int i = 0; i < pieces_; ++i) {
    traj.add_piece(durations_(i), coeffs_.block(n_coeffs_ * i, 0, n_coeffs_, 3).transpose());
  }
  return traj;
}

}  // namespace earol::traj
