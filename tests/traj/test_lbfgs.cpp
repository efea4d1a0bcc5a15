// L-BFGS (own and NLopt) on smooth and nonsmooth test functions with known minimisers.
#include <gtest/gtest.h>

#include <cmath>

#include "earol/traj/lbfgs.hpp"
#include "earol/traj/nlopt_backend.hpp"

namespace earol::traj {
namespace {

// Extended Rosenbrock in n dimensions; minimiser at all ones, f* = 0.
double rosenbrock(const Eigen::VectorXd& x, Eigen::VectorXd& g) {
  g.setZero(x.size());
  double f = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) {
    const double t1 = 1.0 - x(i);
    const double t2 = 10.0 * (x(i + 1) - x(i) * x(i));
    g(i + 1) = 20.0 * t2;
    g(i) = -2.0 * (x(i) * g(i + 1) + t1);
    f += t1 * t1 + t2 * t2;
  }
  return f;
}

// Nesterov–Chebyshev–Rosenbrock (nonsmooth, Lewis & Overton §5):
// f = ¼(x1 − 1)² + Σ |x_{i+1} − 2x_i² + 1|, minimiser at x1 = 1, x_{i+1} = 2x_i² − 1 = 1.
double nonsmooth_rosenbrock(const Eigen::VectorXd& x, Eigen::VectorXd& g) {
  g.setZero(x.size());
  double f = 0.25 * (x(0) - 1.0) * (x(0) - 1.0);
  g(0) = 0.5 * (x(0) - 1.0);
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
    const double r = x(i + 1) - 2.0 * x(i) * x(i) + 1.0;
    const double sgn = r > 0.0 ? 1.0 : (r < 0.0 ? -1.0 : 0.0);
    f += std::abs(r);
    g(i + 1) += sgn;
    g(i) += -4.0 * x(i) * sgn;
  }
  return f;
}

TEST(Lbfgs, MinimisesRosenbrock) {
  LbfgsParams p;
  p.max_iterations = 500;
  p.g_epsilon = 1e-8;
  p.delta = 0.0;
  Eigen::VectorXd x(10);
  for (int i = 0; i < 10; i += 2) x.segment(i, 2) << -1.2, 1.0;
  const LbfgsResult r = minimize_lbfgs(rosenbrock, x, p);
  EXPECT_EQ(r.status, LbfgsStatus::kConverged) << r.message;
  EXPECT_LT((x - Eigen::VectorXd::Ones(10)).norm(), 1e-6);
  EXPECT_LT(r.cost, 1e-12);
  EXPECT_LT(r.iterations, 200);
}

TEST(NloptLbfgs, MinimisesRosenbrock) {
  LbfgsParams p;
  p.max_iterations = 500;
  p.delta = 1e-14;
  Eigen::VectorXd x(10);
  for (int i = 0; i < 10; i += 2) x.segment(i, 2) << -1.2, 1.0;
  const LbfgsResult r = minimize_nlopt_lbfgs(rosenbrock, x, p);
  EXPECT_TRUE(r.usable()) << r.message;
  EXPECT_LT((x - Eigen::VectorXd::Ones(10)).norm(), 1e-4);
}

TEST(Lbfgs, MakesProgressOnNonsmoothRosenbrock) {
  // BFGS with the weak-Wolfe search converges on this nonsmooth function (Lewis–Overton);
  // limited memory is slower, so a generous budget and a moderate accuracy are asked.
  LbfgsParams p;
  p.memory = 20;
  p.max_iterations = 3000;
  p.g_epsilon = 0.0;
  p.delta = 0.0;
  p.max_line_search = 60;
  Eigen::VectorXd x(2);
  x << -0.5, 2.0;
  Eigen::VectorXd g;
  const double f0 = nonsmooth_rosenbrock(x, g);
  const LbfgsResult r = minimize_lbfgs(nonsmooth_rosenbrock, x, p);
  EXPECT_TRUE(r.usable());
  EXPECT_LT(r.cost, 1e-4 * f0) << to_string(r.status) << " after " << r.iterations;
  EXPECT_LT((x - Eigen::VectorXd::Ones(2)).norm(), 1e-2) << x.transpose();
}

TEST(Lbfgs, NonsmoothAbsoluteValueEndsAtTheKink) {
  // f = |x1| + 2|x2| + 0.1‖x‖²: minimiser at the kink (0, 0), where no gradient vanishes.
  auto f = [](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g.resize(2);
    g(0) = (x(0) > 0 ? 1.0 : -1.0) + 0.2 * x(0);
    g(1) = 2.0 * (x(1) > 0 ? 1.0 : -1.0) + 0.2 * x(1);
    return std::abs(x(0)) + 2.0 * std::abs(x(1)) + 0.1 * x.squaredNorm();
  };
  LbfgsParams p;
  p.max_iterations = 500;
  p.delta = 0.0;
  Eigen::VectorXd x(2);
  x << 3.0, -2.0;
  const LbfgsResult r = minimize_lbfgs(f, x, p);
  EXPECT_TRUE(r.usable());
  EXPECT_LT(x.norm(), 1e-6) << x.transpose() << " " << to_string(r.status);
}

TEST(LineSearch, AcceptedStepSatisfiesWeakWolfe) {
  auto f = [](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g = 4.0 * x.array().cube().matrix();
    return x.array().pow(4).sum();
  };
  LbfgsParams p;
  Eigen::VectorXd x(2), g0, xo, go;
  x << 1.0, -2.0;
  const double f0 = f(x, g0);
  const Eigen::VectorXd d = -g0;
  const LineSearchResult ls = weak_wolfe_line_search(f, x, f0, g0, d, 10.0, p, xo, go);
  ASSERT_TRUE(ls.success);
  EXPECT_LE(ls.cost, f0 + p.armijo_c1 * ls.step * g0.dot(d));
  EXPECT_GE(go.dot(d), p.curvature_c2 * g0.dot(d));
}

TEST(Lbfgs, NonFiniteStartIsReportedNotThrown) {
  auto f = [](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g = x;
    return std::log(-1.0 - x.squaredNorm());
  };
  Eigen::VectorXd x = Eigen::VectorXd::Ones(3);
  EXPECT_EQ(minimize_lbfgs(f, x, LbfgsParams{}).status, LbfgsStatus::kInvalidStart);
  EXPECT_EQ(minimize_nlopt_lbfgs(f, x, LbfgsParams{}).status, LbfgsStatus::kInvalidStart);
}

}  // namespace
}  // namespace earol::traj
