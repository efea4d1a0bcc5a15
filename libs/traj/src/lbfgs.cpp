#include "earol/traj/lbfgs.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <vector>

namespace earol::traj {

std::string to_string(LbfgsStatus s) {
  switch (s) {
    case LbfgsStatus::kConverged: return "converged";
    case LbfgsStatus::kStalled: return "stalled";
    case LbfgsStatus::kMaxIterations: return "max_iterations";
    case LbfgsStatus::kLineSearchFailed: return "line_search_failed";
    case LbfgsStatus::kInvalidStart: return "invalid_start";
  }
  return "unknown";
}

LineSearchResult weak_wolfe_line_search(const Objective& f, const Eigen::VectorXd& x,
                                        double f0, const Eigen::VectorXd& g0,
                                        const Eigen::VectorXd& d, double initial_step,
                                        const LbfgsParams& params, Eigen::VectorXd& x_out,
                                        Eigen::VectorXd& g_out) {
  LineSearchResult result;
  const double dg0 = g0.dot(d);
  double lo = 0.0;
  double hi = std::numeric_limits<double>::infinity();
  double t = std::min(initial_step, params.max_step);
  double best_cost = f0;
  Eigen::VectorXd x_trial(x.size()), g_trial(x.size());
  bool have_best = false;
  for (int k = 0; k < params.max_line_search; ++k) {
    x_trial = x + t * d;
    const double ft = f(x_trial, g_trial);
    ++result.evaluations;
    const bool finite = std::isfinite(ft) && g_trial.allFinite();
    if (finite && ft < best_cost) {
      best_cost = ft;
      x_out = x_trial;
      g_out = g_trial;
      result.step = t;
      have_best = true;
    }
    if (!finite || ft > f0 + params.armijo_c1 * t * dg0) {
      hi = t;  // too long: Armijo fails
    } else if (g_trial.dot(d) < params.curvature_c2 * dg0) {
      lo = t;  // too short: the slope is still steep
    } else {
      x_out = x_trial;
      g_out = g_trial;
      result.success = true;
      result.step = t;
      result.cost = ft;
      return result;
    }
    if (std::isinf(hi)) {
      t = std::min(2.0 * lo, params.max_step);
      if (lo >= params.max_step) break;
    } else {
      t = 0.5 * (lo + hi);
    }
    if (hi - lo < 1e-16 * std::max(1.0, hi)) break;
  }
  result.cost = have_best ? best_cost : f0;
  if (!have_best) {
    x_out = x;
    g_out = g0;
    result.step = 0.0;
  }
  return result;
}

LbfgsResult minimize_lbfgs(const Objective& f, Eigen::VectorXd& x, const LbfgsParams& params) {
  LbfgsResult result;
  const Eigen::Index n = x.size();
  Eigen::VectorXd g(n);
  double fx = f(x, g);
  result.evaluations = 1;
  if (!std::isfinite(fx) || !g.allFinite()) {
    result.status = LbfgsStatus::kInvalidStart;
    result.cost = fx;
    result.message = "non-finite cost or gradient at the initial point";
    return result;
  }
  const int m = params.memory;
  std::vector<Eigen::VectorXd> s_hist(m, Eigen::VectorXd(n)), y_hist(m, Eigen::VectorXd(n));
  std::vector<double> rho(m, 0.0), alpha(m, 0.0);
  int stored = 0, newest = -1;
  std::deque<double> history{fx};
  Eigen::VectorXd d(n), x_new(n), g_new(n);

  auto converged = [&](const Eigen::VectorXd& xx, const Eigen::VectorXd& gg) {
    return gg.lpNorm<Eigen::Infinity>() <=
           params.g_epsilon * std::max(1.0, xx.lpNorm<Eigen::Infinity>());
  };
  if (converged(x, g)) {
    result.status = LbfgsStatus::kConverged;
    result.cost = fx;
    result.message = "gradient below tolerance at the initial point";
    return result;
  }

  for (int iter = 1; iter <= params.max_iterations; ++iter) {
    // Two-loop recursion: d = −H g with H0 = (sᵀy / yᵀy) I.
    d = -g;
    for (int k = 0; k < stored; ++k) {
      const int idx = (newest - k + m) % m;
      alpha[idx] = rho[idx] * s_hist[idx].dot(d);
      d -= alpha[idx] * y_hist[idx];
    }
    if (stored > 0) {
      d *= s_hist[newest].dot(y_hist[newest]) / y_hist[newest].squaredNorm();
    }
    for (int k = stored - 1; k >= 0; --k) {
      const int idx = (newest - k + m) % m;
      const double beta = rho[idx] * y_hist[idx].dot(d);
      d += (alpha[idx] - beta) * s_hist[idx];
    }
    double dg = d.dot(g);
    if (!(dg < 0.0)) {  // lost descent (round-off): restart from steepest descent
      stored = 0;
      d = -g;
      dg = -g.squaredNorm();
    }
    // The first step (or after a restart) is scaled to unit length; later ones try t = 1.
    const double t0 = stored == 0 ? 1.0 / std::max(d.norm(), 1e-300) : 1.0;
    const LineSearchResult ls =
        weak_wolfe_line_search(f, x, fx, g, d, t0, params, x_new, g_new);
    result.evaluations += ls.evaluations;
    result.iterations = iter;
    if (!ls.success) {
      const bool improved = ls.cost < fx;
      if (improved) {
        x = x_new;
        g = g_new;
        fx = ls.cost;
      }
      if (stored > 0) {  // the quasi-Newton model may be stale: retry once from steepest descent
        stored = 0;
        continue;
      }
      result.status = LbfgsStatus::kLineSearchFailed;
      result.cost = fx;
      result.message = "no weak-Wolfe step along the search direction (at a kink or "
                       "at the round-off limit)";
      return result;
    }
    // Curvature pair; weak Wolfe guarantees yᵀs > 0 up to round-off.
    const int slot = (newest + 1) % m;
    s_hist[slot] = x_new - x;
    y_hist[slot] = g_new - g;
    const double ys = y_hist[slot].dot(s_hist[slot]);
    if (ys > 1e-12 * y_hist[slot].squaredNorm() && ys > 0.0) {
      rho[slot] = 1.0 / ys;
      newest = slot;
      stored = std::min(stored + 1, m);
    }
    x = x_new;
    g = g_new;
    fx = ls.cost;

    if (converged(x, g)) {
      result.status = LbfgsStatus::kConverged;
      result.cost = fx;
      result.message = "gradient below tolerance";
      return result;
    }
    history.push_back(fx);
    if (params.past > 0 && static_cast<int>(history.size()) > params.past) {
      const double old = history.front();
      history.pop_front();
      if ((old - fx) <= params.delta * std::max(1.0, std::abs(fx))) {
        result.status = LbfgsStatus::kStalled;
        result.cost = fx;
        result.message = "relative cost decrease below delta over the last iterations";
        return result;
      }
    }
  }
  result.status = LbfgsStatus::kMaxIterations;
  result.cost = fx;
  result.message = "iteration limit reached";
  return result;
}

}  // namespace earol::traj
