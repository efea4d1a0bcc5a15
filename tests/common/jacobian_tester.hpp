#pragma once
/// \file
/// One shared finite-difference tester for every analytic Jacobian in earol (docs/design.md,
/// code style 9: every analytic Jacobian is checked against finite differences on the
/// manifold, by this one tester). The caller supplies how to perturb the input (retraction) and how to compare
/// outputs (local coordinates), so the same routine serves vectors, SO(3) and SE(3).

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>
#include <string>

namespace earol::testing {

/// Central-difference Jacobian of f at x:
///   J(:, i) = (local(f(retract(x, +h e_i)), f0) − local(f(retract(x, −h e_i)), f0)) / 2h.
template <typename In, typename Out>
Eigen::MatrixXd numeric_jacobian(const In& x, int in_dim, int out_dim,
                                 const std::function<Out(const In&)>& f,
                                 const std::function<In(const In&, const Eigen::VectorXd&)>& retract,
                                 const std::function<Eigen::VectorXd(const Out&, const Out&)>& local,
                                 double h = 1e-6) {
  const Out f0 = f(x);
  Eigen::MatrixXd J(out_dim, in_dim);
  for (int i = 0; i < in_dim; ++i) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(in_dim);
    d(i) = h;
    const Eigen::VectorXd up = local(f(retract(x, d)), f0);
    const Eigen::VectorXd down = local(f(retract(x, -d)), f0);
    J.col(i) = (up - down) / (2.0 * h);
  }
  return J;
}

/// Vector-space conveniences.
inline Eigen::VectorXd vector_retract(const Eigen::VectorXd& x, const Eigen::VectorXd& d) {
  return x + d;
}
inline Eigen::VectorXd vector_local(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a - b;
}

/// Expect analytic ≈ numeric element-wise within `tol` (absolute, scaled by max(1, |J|)).
inline ::testing::AssertionResult jacobians_match(const Eigen::MatrixXd& analytic,
                                                  const Eigen::MatrixXd& numeric, double tol) {
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    return ::testing::AssertionFailure() << "shape " << analytic.rows() << "x" << analytic.cols()
                                         << " vs " << numeric.rows() << "x" << numeric.cols();
  }
  const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
  const double err = (analytic - numeric).cwiseAbs().maxCoeff();
  if (err <= tol * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max error " << err << " > " << tol * scale
                                       << "\nanalytic:\n" << analytic << "\nnumeric:\n" << numeric;
}

}  // namespace earol::testing
