// The stage box QP of the constrained iLQR against brute force: for a strictly convex 4-D
// QP the minimiser over the box is the best feasible point among the 3⁴ assignments of
// each input to {lower bound, upper bound, free} (free inputs solved from the equality
// system), which is an independent way to get the same unique answer.
#include <gtest/gtest.h>

#include <random>

#include "earol/nmpc/box_qp.hpp"

namespace earol::nmpc {
namespace {

double objective(const BoxQpMatrix& H, const Input& g, const Input& x) {
  return 0.5 * x.dot(H * x) + g.dot(x);
}

Input brute_force(const BoxQpMatrix& H, const Input& g, const Input& lo, const Input& hi) {
  double best = std::numeric_limits<double>::infinity();
  Input best_x = Input::Zero();
  for (int code = 0; code < 81; ++code) {
    int c = code;
    std::array<int, kInputDim> kind{};  // 0 free, 1 lower, 2 upper
    for (int i = 0; i < kInputDim; ++i) {
      kind[i] = c % 3;
      c /= 3;
    }
    Input x = Input::Zero();
    std::vector<int> fr;
    for (int i = 0; i < kInputDim; ++i) {
      if (kind[i] == 1) x(i) = lo(i);
      if (kind[i] == 2) x(i) = hi(i);
      if (kind[i] == 0) fr.push_back(i);
    }
    if (!fr.empty()) {
      const int n = static_cast<int>(fr.size());
      Eigen::MatrixXd Hff(n, n);
      Eigen::VectorXd rhs(n);
      for (int a = 0; a < n; ++a) {
        rhs(a) = -g(fr[a]);
        for (int i = 0; i < kInputDim; ++i) {
          if (kind[i] != 0) rhs(a) -= H(fr[a], i) * x(i);
        }
        for (int b = 0; b < n; ++b) Hff(a, b) = H(fr[a], fr[b]);
      }
      const Eigen::VectorXd xf = Hff.ldlt().solve(rhs);
      for (int a = 0; a < n; ++a) x(fr[a]) = xf(a);
    }
    if ((x.array() < lo.array() - 1e-12).any() || (x.array() > hi.array() + 1e-12).any()) continue;
    const double f = objective(H, g, x);
    if (f < best) {
      best = f;
      best_x = x;
    }
  }
  return best_x;
}

TEST(BoxQp, MatchesBruteForceOnRandomProblems) {
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  int with_active_bounds = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) M(i) = n(rng);
    // Condition numbers up to ~10⁴, like Q_uu with thrust in N and rates in rad/s.
    const Eigen::Vector4d scale(1.0, 0.1 + std::abs(n(rng)), 10.0 * std::abs(n(rng)) + 0.01, 1.0);
    const BoxQpMatrix H = scale.asDiagonal() *
                          (M * M.transpose() + 0.1 * Eigen::Matrix4d::Identity()) *
                          scale.asDiagonal();
    Input g;
    for (int i = 0; i < 4; ++i) g(i) = 3.0 * n(rng);
    Input lo, hi;
    for (int i = 0; i < 4; ++i) {
      const double a = n(rng), b = std::abs(n(rng)) + 0.05;
      lo(i) = a - b;
      hi(i) = a + b;
    }
    Input x = Input::Zero();
    std::array<bool, kInputDim> free{};
    Eigen::LLT<BoxQpMatrix> llt;
    solve_box_qp(H, g, lo, hi, x, free, llt);
    const Input ref = brute_force(H, g, lo, hi);
    EXPECT_LT((x - ref).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + ref.cwiseAbs().maxCoeff()))
        << "trial " << trial << "\nqp " << x.transpose() << "\nbrute " << ref.transpose();
    EXPECT_TRUE((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all());
    for (int i = 0; i < 4; ++i) {
      if (!free[i]) ++with_active_bounds;
    }
  }
  EXPECT_GT(with_active_bounds, 100) << "the problems must exercise active bounds";
}

TEST(BoxQp, InteriorMinimumIsTheNewtonStep) {
  BoxQpMatrix H = BoxQpMatrix::Identity() * 2.0;
  H(0, 1) = H(1, 0) = 0.5;
  const Input g(1.0, -1.0, 0.5, 0.0);
  const Input lo = Input::Constant(-10.0), hi = Input::Constant(10.0);
  Input x = Input::Zero();
  std::array<bool, kInputDim> free{};
  Eigen::LLT<BoxQpMatrix> llt;
  solve_box_qp(H, g, lo, hi, x, free, llt);
  EXPECT_LT((x - (-H.ldlt().solve(g))).norm(), 1e-12);
  for (bool f : free) EXPECT_TRUE(f);
}

}  // namespace
}  // namespace earol::nmpc
