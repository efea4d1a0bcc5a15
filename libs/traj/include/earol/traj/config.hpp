#pragma once
/// \file
/// `traj::Config`: every tunable of the trajectory optimizer (EAROL §V-A) in one place, with
/// units, defaults and `validate()`.

#include <string>

namespace earol::traj {

/// Which quadrature integrates the sampled penalties along each piece.
enum class Quadrature { kTrapezoid, kSimpson };

/// Which L-BFGS implementation minimises the cost.
enum class SolverBackend {
  kLbfgs,  ///< earol's own L-BFGS with the Lewis–Overton weak-Wolfe line search
  kNlopt,  ///< NLopt's LD_LBFGS (Liu–Nocedal, More–Thuente line search)
};

/// Stopping rule and memory of the L-BFGS minimisers (both backends read it).
struct LbfgsParams {
  int memory = 8;                 ///< stored correction pairs m
  int max_iterations = 200;       ///< iteration cap (NLopt: evaluation cap = 4 × this)
  double g_epsilon = 1e-5;        ///< stop when ‖g‖∞ ≤ g_epsilon · max(1, ‖x‖∞)
  int past = 3;                   ///< stop when the cost fell by less than
  double delta = 1e-4;            ///<   delta · max(1, |f|) over the last `past` iterations
  int max_line_search = 40;       ///< trial steps per line search
  double armijo_c1 = 1e-4;        ///< sufficient decrease (weak Wolfe c1)
  double curvature_c2 = 0.9;      ///< weak curvature condition (c2)
  double max_step = 1e20;         ///< cap on the line-search step
};

struct Config {
  // MINCO (EAROL §V-A).
  int s = 3;  ///< minimised derivative: 2 acceleration, 3 jerk (default, degree 5), 4 snap

  // Dynamic limits (EAROL Eq. J_v, J_a, J_j).
  double max_vel_mps = 2.0;     ///< vel_max [m/s]
  double max_acc_mps2 = 3.0;    ///< acc_max [m/s²]
  double max_jerk_mps3 = 15.0;  ///< jer_max [m/s³]

  // Obstacle penalty (EAROL Eq. J_o).
  double clearance_m = 0.4;  ///< D: distance below which J_o penalises [m]
  /// A solution that comes this close to an obstacle (or closer) is rejected with
  /// Status::kCollision [m]. J_o is a soft penalty, so an optimum can sit inside D; with a
  /// field of distances to the raw map, set this to the airframe's collision radius.
  double collision_distance_m = 0.0;

  // Weights λ_i of the cost Σ λ_i J_i (EAROL Eq. min Σλ_i J_i).
  double weight_smoothness = 1.0;  ///< λ_s on J_s = ∫‖p^{(s)}‖² [m²/s^{2s−1}]
  double weight_time = 30.0;       ///< λ_t on J_t = ΣT_i [s]
  double weight_velocity = 1e3;    ///< λ_v on J_v (normalised violation, per second)
  double weight_acceleration = 1e3;  ///< λ_a on J_a
  double weight_jerk = 1e2;        ///< λ_j on J_j
  double weight_obstacle = 1e4;    ///< λ_o on J_o [per m·s]

  // Penalty sampling and smoothing.
  int samples_per_piece = 16;  ///< κ: quadrature intervals per piece (even for Simpson)
  Quadrature quadrature = Quadrature::kTrapezoid;
  /// Width of the C² smoothing of max(x, 0) for J_v, J_a, J_j, where x is the violation
  /// normalised by the squared limit ((‖v‖² − v_max²)/v_max²) [-].
  double smoothing_feasibility = 5e-2;
  double smoothing_obstacle_m = 2e-2;  ///< width of the smoothing of max(D − dis, 0) [m]

  // Solver.
  SolverBackend backend = SolverBackend::kLbfgs;
  LbfgsParams lbfgs;

  // Front end (A* on the inflated occupancy, shortening, time allocation).
  double grid_resolution_m = 0.1;   ///< cell size of the search grid built from a field [m]
  /// A cell is free when dis(centre) > this [m]. Keep it ≥ clearance_m: a gap the search
  /// squeezes through must leave room for D on both sides, or J_o cannot be satisfied there.
  double search_inflation_m = 0.4;
  double piece_length_m = 1.5;      ///< target length of one MINCO piece [m]
  int pieces = 0;                   ///< > 0: use exactly this many pieces
  int max_expansions = 2000000;     ///< A* gives up after this many expanded cells
  /// Weight w ≥ 1 on the A* heuristic (weighted A*: paths ≤ w × optimal before shortening).
  double search_heuristic_weight = 1.5;
  /// Time allocation speed as a fraction of max_vel_mps / max_acc_mps2 (a slower initial
  /// guess starts feasible; the time penalty then speeds it up).
  double allocation_speed_ratio = 0.8;

  /// Throws earol::Error naming the first nonsensical field.
  void validate() const;
};

std::string to_string(Quadrature q);
std::string to_string(SolverBackend b);

}  // namespace earol::traj
