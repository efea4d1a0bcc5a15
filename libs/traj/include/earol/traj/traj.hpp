#pragma once
/// \file
/// Umbrella header of earol::traj (EAROL §V-A): MINCO, the cost and its penalties, the
/// L-BFGS minimisers, the front end and the `TrajectoryOptimizer` facade.

#include "earol/traj/banded.hpp"
#include "earol/traj/config.hpp"
#include "earol/traj/cost.hpp"
#include "earol/traj/front_end.hpp"
#include "earol/traj/lbfgs.hpp"
#include "earol/traj/minco.hpp"
#include "earol/traj/nlopt_backend.hpp"
#include "earol/traj/optimizer.hpp"
#include "earol/traj/penalties.hpp"
#include "earol/traj/primitive_field.hpp"
#include "earol/traj/time_map.hpp"
