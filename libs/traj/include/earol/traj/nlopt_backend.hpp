#pragma once
/// \file
/// NLopt's LD_LBFGS as an alternative backend with the same interface as minimize_lbfgs.
/// nlopt.hpp stays inside src/nlopt_backend.cpp (docs/design.md, code style 11).

#include "earol/traj/lbfgs.hpp"

namespace earol::traj {

/// Minimise f with NLopt LD_LBFGS (vector storage = params.memory, stopping on
/// ftol_rel = params.delta, evaluation cap = 4 × params.max_iterations). `iterations` in the
/// result counts objective evaluations (NLopt does not expose its iteration count).
LbfgsResult minimize_nlopt_lbfgs(const Objective& f, Eigen::VectorXd& x,
                                 const LbfgsParams& params);

}  // namespace earol::traj
