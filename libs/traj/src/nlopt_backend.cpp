#include "earol/traj/nlopt_backend.hpp"

#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <vector>

namespace earol::traj {
namespace {

struct NloptContext {
  const Objective* objective = nullptr;
  Eigen::VectorXd x, g;
  int evaluations = 0;
  double scale = 1.0;  // objective scale so that the first unit step along −g has length 1
  double best_cost = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_x;
};

// The one void* trampoline between NLopt's C-style callback and a typed Objective.
double nlopt_trampoline(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  auto* ctx = static_cast<NloptContext*>(data);
  ctx->x = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  const double f = (*ctx->objective)(ctx->x, ctx->g);
  ++ctx->evaluations;
  if (!grad.empty()) {
    Eigen::Map<Eigen::VectorXd>(grad.data(), ctx->g.size()) = ctx->scale * ctx->g;
  }
  if (std::isfinite(f) && f < ctx->best_cost) {
    ctx->best_cost = f;
    ctx->best_x = ctx->x;
  }
  // NLopt's line search cannot step back from +∞; a huge finite value has the same effect.
  return std::isfinite(f) ? ctx->scale * f : std::numeric_limits<double>::max() / 4;
}

}  // namespace

LbfgsResult minimize_nlopt_lbfgs(const Objective& f, Eigen::VectorXd& x,
                                 const LbfgsParams& params) {
  LbfgsResult result;
  const auto n = static_cast<unsigned>(x.size());
  NloptContext ctx;
  ctx.objective = &f;
  {
    Eigen::VectorXd g0;
    const double f0 = f(x, g0);
    ++ctx.evaluations;
    if (!std::isfinite(f0) || !g0.allFinite()) {
      result.status = LbfgsStatus::kInvalidStart;
      result.cost = f0;
      result.evaluations = ctx.evaluations;
      result.message = "non-finite cost or gradient at the initial point";
      return result;
    }
    ctx.best_cost = f0;
    ctx.best_x = x;
    // LD_LBFGS starts with a unit step along the raw gradient; with ‖g‖ in the thousands
    // (penalty weights) that step lands far outside the useful region and its backtracking
    // gives up. Minimising f / ‖g0‖ makes that first step unit length (what minimize_lbfgs
    // does explicitly); minimiser and ftol_rel are unchanged.
    ctx.scale = 1.0 / std::max(1.0, g0.norm());
  }
  nlopt::opt opt(nlopt::LD_LBFGS, n);
  opt.set_vector_storage(static_cast<unsigned>(params.memory));
  opt.set_min_objective(nlopt_trampoline, &ctx);
  opt.set_ftol_rel(params.delta);
  opt.set_maxeval(4 * params.max_iterations);
  std::vector<double> xv(x.data(), x.data() + x.size());
  double fmin = 0.0;
  nlopt::result code = nlopt::FAILURE;
  try {
    code = opt.optimize(xv, fmin);
    result.message = "nlopt: " + std::string(opt.get_errmsg() ? opt.get_errmsg() : "ok");
  } catch (const nlopt::roundoff_limited&) {
    code = nlopt::ROUNDOFF_LIMITED;
    result.message = "nlopt: roundoff limited";
  } catch (const std::exception& e) {
    code = nlopt::FAILURE;
    result.message = std::string("nlopt: ") + e.what();
  }
  x = ctx.best_x;
  result.cost = ctx.best_cost;
  result.evaluations = ctx.evaluations;
  result.iterations = ctx.evaluations;
  switch (code) {
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED:
    case nlopt::STOPVAL_REACHED:
      result.status = LbfgsStatus::kStalled;
      break;
    case nlopt::SUCCESS:
      result.status = LbfgsStatus::kConverged;
      break;
    case nlopt::MAXEVAL_REACHED:
    case nlopt::MAXTIME_REACHED:
      result.status = LbfgsStatus::kMaxIterations;
      break;
    default:
      result.status = LbfgsStatus::kLineSearchFailed;
      break;
  }
  return result;
}

}  // namespace earol::traj
