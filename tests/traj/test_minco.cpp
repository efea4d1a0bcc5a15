// MINCO against independent references: a dense KKT solve of the minimum-effort problem,
// finite differences of the energy, numeric quadrature, and a dense solve of the banded LU.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "earol/core/error.hpp"
#include "earol/traj/banded.hpp"
#include "earol/traj/minco.hpp"
#include "earol/traj/time_map.hpp"

namespace earol::traj {
namespace {

double falling(int k, int o) {
  double f = 1.0;
  for (int m = 0; m < o; ++m) f *= (k - m);
  return f;
}

Eigen::RowVectorXd basis(int n, int order, double t) {
  Eigen::RowVectorXd b = Eigen::RowVectorXd::Zero(n);
  for (int k = order; k < n; ++k) b(k) = falling(k, order) * std::pow(t, k - order);
  return b;
}

struct Problem {
  Eigen::Matrix3Xd head, tail, Q;
  Eigen::VectorXd T;
};

Problem random_problem(int s, int M, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ut(0.5, 2.0);
  Problem p;
  p.head = Eigen::Matrix3Xd::Zero(3, s);
  p.tail = Eigen::Matrix3Xd::Zero(3, s);
  for (int d = 0; d < s; ++d)
    for (int a = 0; a < 3; ++a) {
      p.head(a, d) = u(rng);
      p.tail(a, d) = u(rng);
    }
  p.tail.col(0) += Eigen::Vector3d(M, 0.5 * M, 0.0);
  p.Q.resize(3, M - 1);
  for (int i = 0; i < M - 1; ++i)
    p.Q.col(i) = Eigen::Vector3d(i + 1 + 0.3 * u(rng), 0.5 * (i + 1) + 0.3 * u(rng), u(rng));
  p.T.resize(M);
  for (int i = 0; i < M; ++i) p.T(i) = ut(rng);
  return p;
}

// Dense KKT of min Σ∫‖p^{(s)}‖² over piecewise degree-(2s−1) polynomials that are only
// C^{s−1} at the junctions (the optimum is C^{2s−2} by optimality, not by construction).
Eigen::MatrixXd dense_kkt_solution(int s, const Problem& p) {
  const int M = static_cast<int>(p.T.size());
  const int nc = 2 * s;
  const int n = nc * M;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < M; ++i)
    for (int k = s; k < nc; ++k)
      for (int l = s; l < nc; ++l) {
        const int e = k + l - 2 * s + 1;
        H(nc * i + k, nc * i + l) = falling(k, s) * falling(l, s) * std::pow(p.T(i), e) / e;
      }
  const int m = s + (M - 1) * (1 + s) + s;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, n);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(m, 3);
  int r = 0;
  for (int d = 0; d < s; ++d, ++r) {
    A.block(r, 0, 1, nc) = basis(nc, d, 0.0);
    b.row(r) = p.head.col(d).transpose();
  }
  for (int i = 0; i + 1 < M; ++i) {
    A.block(r, nc * i, 1, nc) = basis(nc, 0, p.T(i));
    b.row(r++) = p.Q.col(i).transpose();
    for (int d = 0; d < s; ++d, ++r) {
      A.block(r, nc * i, 1, nc) = basis(nc, d, p.T(i));
      A.block(r, nc * (i + 1), 1, nc) = -basis(nc, d, 0.0);
    }
  }
  for (int d = 0; d < s; ++d, ++r) {
    A.block(r, nc * (M - 1), 1, nc) = basis(nc, d, p.T(M - 1));
    b.row(r) = p.tail.col(d).transpose();
  }
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = 2.0 * H;
  K.topRightCorner(n, m) = A.transpose();
  K.bottomLeftCorner(m, n) = A;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n + m, 3);
  rhs.bottomRows(m) = b;
  const Eigen::MatrixXd sol = K.fullPivLu().solve(rhs);
  return sol.topRows(n);
}

class MincoOrder : public ::testing::TestWithParam<int> {};

TEST_P(MincoOrder, MatchesDenseKktSolve) {
  const int s = GetParam();
  for (int M : {1, 2, 5, 9}) {
    const Problem p = random_problem(s, M, 7u + M);
    Minco minco(s);
    minco.set_conditions(p.head, p.tail, M);
    minco.set_parameters(p.Q, p.T);
    const Eigen::MatrixXd ref = dense_kkt_solution(s, p);
    const double scale = std::max(1.0, ref.cwiseAbs().maxCoeff());
    EXPECT_LT((minco.coefficients() - ref).cwiseAbs().maxCoeff(), 1e-9 * scale)
        << "s = " << s << ", M = " << M;
  }
}

TEST_P(MincoOrder, TrajectoryInterpolatesAndIsC2sMinus2) {
  const int s = GetParam();
  const Problem p = random_problem(s, 6, 3u);
  Minco minco(s);
  minco.set_conditions(p.head, p.tail, 6);
  minco.set_parameters(p.Q, p.T);
  const Trajectory traj = minco.trajectory();
  ASSERT_EQ(traj.piece_count(), 6u);
  for (int d = 0; d < s; ++d) {
    EXPECT_LT((traj.derivative(0.0, d) - p.head.col(d)).norm(), 1e-9);
    EXPECT_LT((traj.derivative(traj.duration(), d) - p.tail.col(d)).norm(), 1e-8);
  }
  double t = 0.0;
  for (int i = 0; i < 5; ++i) {
    t += p.T(i);
    EXPECT_LT((traj.position(t) - p.Q.col(i)).norm(), 1e-9);
    // Derivatives up to 2s − 2 are continuous across the junction.
    const auto& c0 = traj.piece(i).coeffs;
    const auto& c1 = traj.piece(i + 1).coeffs;
    for (int d = 0; d <= 2 * s - 2; ++d) {
      const Eigen::Vector3d left = c0 * basis(2 * s, d, p.T(i)).transpose();
      const Eigen::Vector3d right = c1 * basis(2 * s, d, 0.0).transpose();
      EXPECT_LT((left - right).norm(), 1e-7 * std::max(1.0, left.norm())) << "d = " << d;
    }
  }
}

TEST_P(MincoOrder, EnergyMatchesQuadrature) {
  const int s = GetParam();
  const Problem p = random_problem(s, 4, 11u);
  Minco minco(s);
  minco.set_conditions(p.head, p.tail, 4);
  minco.set_parameters(p.Q, p.T);
  const Trajectory traj = minco.trajectory();
  // Composite Simpson per piece on ‖p^{(s)}‖² (a polynomial; 2000 intervals are plenty).
  double integral = 0.0;
  double t0 = 0.0;
  for (int i = 0; i < 4; ++i) {
    const int n = 2000;
    const double h = p.T(i) / n;
    for (int j = 0; j <= n; ++j) {
      const double w = (j == 0 || j == n) ? 1.0 : (j % 2 ? 4.0 : 2.0);
      const auto& c = traj.piece(i).coeffs;
      const Eigen::Vector3d x = c * basis(2 * s, s, j * h).transpose();
      integral += w * h / 3.0 * x.squaredNorm();
    }
    t0 += p.T(i);
  }
  EXPECT_NEAR(minco.energy(), integral, 1e-8 * integral);
}

TEST_P(MincoOrder, EnergyGradientsMatchCentralDifferences) {
  const int s = GetParam();
  const int M = 5;
  const Problem p = random_problem(s, M, 5u);
  Minco minco(s);
  minco.set_conditions(p.head, p.tail, M);
  auto energy_at = [&](const Eigen::Matrix3Xd& Q, const Eigen::VectorXd& T) {
    Minco m(s);
    m.set_conditions(p.head, p.tail, M);
    m.set_parameters(Q, T);
    return m.energy();
  };
  minco.set_parameters(p.Q, p.T);
  Minco::Coefficients gc = Minco::Coefficients::Zero(minco.coefficients().rows(), 3);
  Eigen::VectorXd gT = Eigen::VectorXd::Zero(M);
  minco.add_energy_gradient(1.0, gc, gT);
  Eigen::Matrix3Xd gQ;
  Eigen::VectorXd gT_total;
  minco.propagate_gradient(gc, gT, gQ, gT_total);

  const double h = 1e-6;
  Eigen::Matrix3Xd nQ(3, M - 1);
  for (int i = 0; i < M - 1; ++i)
    for (int a = 0; a < 3; ++a) {
      Eigen::Matrix3Xd Qp = p.Q, Qm = p.Q;
      Qp(a, i) += h;
      Qm(a, i) -= h;
      nQ(a, i) = (energy_at(Qp, p.T) - energy_at(Qm, p.T)) / (2 * h);
    }
  Eigen::VectorXd nT(M);
  for (int i = 0; i < M; ++i) {
    Eigen::VectorXd Tp = p.T, Tm = p.T;
    Tp(i) += h;
    Tm(i) -= h;
    nT(i) = (energy_at(p.Q, Tp) - energy_at(p.Q, Tm)) / (2 * h);
  }
  EXPECT_LT((gQ - nQ).norm(), 1e-6 * nQ.norm()) << "analytic\n" << gQ << "\nnumeric\n" << nQ;
  EXPECT_LT((gT_total - nT).norm(), 1e-6 * nT.norm())
      << "analytic " << gT_total.transpose() << "\nnumeric " << nT.transpose();
}

INSTANTIATE_TEST_SUITE_P(Orders, MincoOrder, ::testing::Values(2, 3, 4));

TEST(Minco, ClosedFormRestToRestMinJerkSinglePiece) {
  // One piece from rest to rest: the min-jerk solution is the classic 10-15-6 quintic.
  Minco minco(3);
  Eigen::Matrix3Xd head = Eigen::Matrix3Xd::Zero(3, 3), tail = Eigen::Matrix3Xd::Zero(3, 3);
  tail.col(0) = Eigen::Vector3d(2.0, -1.0, 0.5);
  minco.set_conditions(head, tail, 1);
  Eigen::VectorXd T(1);
  T << 1.7;
  minco.set_parameters(Eigen::Matrix3Xd(3, 0), T);
  const Trajectory ref = Trajectory::rest_to_rest(head.col(0), tail.col(0), 1.7);
  for (double t = 0.0; t <= 1.7; t += 0.01) {
    EXPECT_LT((minco.trajectory().position(t) - ref.position(t)).norm(), 1e-12);
  }
}

TEST(Minco, RejectsBadInput) {
  Minco minco(3);
  Eigen::Matrix3Xd head = Eigen::Matrix3Xd::Zero(3, 3);
  EXPECT_THROW(minco.set_conditions(head, head, 0), Error);
  EXPECT_THROW(minco.set_conditions(Eigen::Matrix3Xd::Zero(3, 2), head, 2), Error);
  minco.set_conditions(head, head, 2);
  Eigen::VectorXd T(2);
  T << 1.0, -1.0;
  EXPECT_THROW(minco.set_parameters(Eigen::Matrix3Xd::Zero(3, 1), T), Error);
  T << 1.0, 1.0;
  Eigen::Matrix3Xd Q = Eigen::Matrix3Xd::Zero(3, 1);
  Q(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(minco.set_parameters(Q, T), Error);
  EXPECT_THROW(Minco(5), Error);
}

TEST(BandedLu, MatchesDenseSolveAndTransposedSolve) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 40, lo = 4, up = 2;
  BandedLu band;
  band.resize(n, lo, up);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - lo); j <= std::min(n - 1, i + up); ++j) {
      const double v = u(rng) + (i == j ? 8.0 : 0.0);  // diagonally dominant: no pivoting needed
      band(i, j) = v;
      dense(i, j) = v;
    }
  ASSERT_TRUE(band.factorize());
  Eigen::MatrixXd b = Eigen::MatrixXd::Random(n, 3);
  Eigen::MatrixXd x = b, xt = b;
  band.solve_in_place(x);
  band.solve_transposed_in_place(xt);
  EXPECT_LT((x - dense.partialPivLu().solve(b)).norm(), 1e-12);
  EXPECT_LT((xt - dense.transpose().partialPivLu().solve(b)).norm(), 1e-12);
}

TEST(TimeMap, InverseAndDerivative) {
  for (double tau : {-5.0, -1.0, -0.1, 0.0, 0.1, 1.0, 5.0}) {
    const double T = duration_from_tau(tau);
    EXPECT_GT(T, 0.0);
    EXPECT_NEAR(tau_from_duration(T), tau, 1e-12);
    const double h = 1e-6;
    const double fd = (duration_from_tau(tau + h) - duration_from_tau(tau - h)) / (2 * h);
    EXPECT_NEAR(duration_derivative(tau), fd, 1e-7);
  }
}

}  // namespace
}  // namespace earol::traj
