#pragma once
/// \file
/// Unconstrained minimisation for the trajectory cost (EAROL §V-A: "solved efficiently by
/// unconstrained optimization algorithms such as L-BFGS").
/// `minimize_lbfgs`: earol's own limited-memory BFGS (Nocedal's two-loop recursion) with the
/// weak-Wolfe bracketing/bisection line search of Lewis & Overton ("Nonsmooth optimization via
/// quasi-Newton methods", Math. Prog. 2013), which needs no interpolation and so copes with
/// kinks that survive the smoothing (e.g. the medial axis of a distance field).

#include <Eigen/Core>
#include <functional>
#include <string>

#include "earol/traj/config.hpp"

namespace earol::traj {

/// f(x, grad) returns the cost and writes its gradient (resized to x.size()).
using Objective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& grad)>;

enum class LbfgsStatus {
  kConverged,          ///< ‖g‖∞ ≤ g_epsilon · max(1, ‖x‖∞)
  kStalled,            ///< relative decrease over `past` iterations below `delta`
  kMaxIterations,      ///< iteration cap reached (x is the best point found)
  kLineSearchFailed,   ///< no weak-Wolfe step found (typical end on a nonsmooth kink)
  kInvalidStart,       ///< non-finite cost or gradient at the start
};

std::string to_string(LbfgsStatus s);

struct LbfgsResult {
  LbfgsStatus status = LbfgsStatus::kInvalidStart;
  int iterations = 0;
  int evaluations = 0;
  double cost = 0.0;
  std::string message;
  /// Whether x is a usable result (every status except kInvalidStart).
  bool usable() const { return status != LbfgsStatus::kInvalidStart; }
};

/// Minimise f from x (overwritten with the best point found).
LbfgsResult minimize_lbfgs(const Objective& f, Eigen::VectorXd& x, const LbfgsParams& params);

/// Outcome of one line search along d from x (exposed for tests).
struct LineSearchResult {
  bool success = false;
  double step = 0.0;
  double cost = 0.0;
  int evaluations = 0;
};

/// Lewis–Overton weak-Wolfe line search: find t with
///   f(x + t d) ≤ f0 + c1 t g0ᵀd  and  g(x + t d)ᵀd ≥ c2 g0ᵀd
/// by doubling t until the bracket [lo, hi] closes, then bisecting. On success x_out, g_out
/// hold the accepted point; on failure the best (lowest-cost) trial point seen.
LineSearchResult weak_wolfe_line_search(const Objective& f, const Eigen::VectorXd& x,
                                        double f0, const Eigen::VectorXd& g0,
                                        const Eigen::VectorXd& d, double initial_step,
                                        const LbfgsParams& params, Eigen::VectorXd& x_out,
                                        Eigen::VectorXd& g_out);

}  // namespace earol::traj
