#include "earol/traj/config.hpp"

#include <cmath>

#include "earol/core/error.hpp"

namespace earol::traj {
namespace {
bool positive(double x) { return std::isfinite(x) && x > 0.0; }
bool non_negative(double x) { return std::isfinite(x) && x >= 0.0; }
}  // namespace

void Config::validate() const {
  EAROL_CHECK(s >= 2 && s <= 4, "traj.s must be 2, 3 or 4, got " << s);
  EAROL_CHECK(positive(max_vel_mps), "traj.max_vel_mps must be positive, got " << max_vel_mps);
  EAROL_CHECK(positive(max_acc_mps2), "traj.max_acc_mps2 must be positive, got " << max_acc_mps2);
  EAROL_CHECK(positive(max_jerk_mps3),
              "traj.max_jerk_mps3 must be positive, got " << max_jerk_mps3);
  EAROL_CHECK(non_negative(clearance_m), "traj.clearance_m must be >= 0, got " << clearance_m);
  EAROL_CHECK(non_negative(collision_distance_m),
              "traj.collision_distance_m must be >= 0, got " << collision_distance_m);
  EAROL_CHECK(non_negative(weight_smoothness) && non_negative(weight_time) &&
                  non_negative(weight_velocity) && non_negative(weight_acceleration) &&
                  non_negative(weight_jerk) && non_negative(weight_obstacle),
              "traj weights must be finite and >= 0");
  EAROL_CHECK(weight_smoothness > 0.0 || weight_time > 0.0,
              "traj.weight_smoothness or traj.weight_time must be positive");
  EAROL_CHECK(samples_per_piece >= 2 && samples_per_piece <= 1000,
              "traj.samples_per_piece must be in [2, 1000], got " << samples_per_piece);
  EAROL_CHECK(quadrature != Quadrature::kSimpson || samples_per_piece % 2 == 0,
              "traj.samples_per_piece must be even for Simpson quadrature, got "
                  << samples_per_piece);
  EAROL_CHECK(positive(smoothing_feasibility),
              "traj.smoothing_feasibility must be positive, got " << smoothing_feasibility);
  EAROL_CHECK(positive(smoothing_obstacle_m),
              "traj.smoothing_obstacle_m must be positive, got " << smoothing_obstacle_m);
  EAROL_CHECK(lbfgs.memory >= 1 && lbfgs.memory <= 64,
              "traj.lbfgs.memory must be in [1, 64], got " << lbfgs.memory);
  EAROL_CHECK(lbfgs.max_iterations >= 1,
              "traj.lbfgs.max_iterations must be >= 1, got " << lbfgs.max_iterations);
  EAROL_CHECK(non_negative(lbfgs.g_epsilon) && non_negative(lbfgs.delta) && lbfgs.past >= 0,
              "traj.lbfgs.g_epsilon, delta, past must be >= 0");
  EAROL_CHECK(lbfgs.max_line_search >= 1, "traj.lbfgs.max_line_search must be >= 1");
  EAROL_CHECK(lbfgs.armijo_c1 > 0.0 && lbfgs.armijo_c1 < lbfgs.curvature_c2 &&
                  lbfgs.curvature_c2 < 1.0,
              "traj.lbfgs needs 0 < armijo_c1 < curvature_c2 < 1, got "
                  << lbfgs.armijo_c1 << ", " << lbfgs.curvature_c2);
  EAROL_CHECK(positive(lbfgs.max_step), "traj.lbfgs.max_step must be positive");
  EAROL_CHECK(positive(grid_resolution_m),
              "traj.grid_resolution_m must be positive, got " << grid_resolution_m);
  EAROL_CHECK(non_negative(search_inflation_m),
              "traj.search_inflation_m must be >= 0, got " << search_inflation_m);
  EAROL_CHECK(positive(piece_length_m),
              "traj.piece_length_m must be positive, got " << piece_length_m);
  EAROL_CHECK(pieces >= 0, "traj.pieces must be >= 0 (0 = automatic), got " << pieces);
  EAROL_CHECK(max_expansions >= 1, "traj.max_expansions must be >= 1");
  EAROL_CHECK(std::isfinite(search_heuristic_weight) && search_heuristic_weight >= 1.0,
              "traj.search_heuristic_weight must be >= 1, got " << search_heuristic_weight);
  EAROL_CHECK(allocation_speed_ratio > 0.0 && allocation_speed_ratio <= 1.0,
              "traj.allocation_speed_ratio must be in (0, 1], got " << allocation_speed_ratio);
}

std::string to_string(Quadrature q) { return q == Quadrature::kSimpson ? "simpson" : "trapezoid"; }
std::string to_string(SolverBackend b) { return b == SolverBackend::kNlopt ? "nlopt" : "lbfgs"; }

}  // namespace earol::traj
