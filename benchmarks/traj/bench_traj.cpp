// Google Benchmark kernels of earol::traj: the MINCO forward + backward pass for M = 3, 9,
// 30 (s = 3), the full optimisation of a 9-piece forest problem, and earol's L-BFGS vs
// NLopt's LD_LBFGS side by side on the same problems.
#include <benchmark/benchmark.h>

#include <random>

#include "earol/traj/cost.hpp"
#include "earol/traj/minco.hpp"
#include "earol/traj/optimizer.hpp"
#include "earol/traj/primitive_field.hpp"

namespace {

using earol::traj::Config;
using earol::traj::Minco;

struct WaypointProblem {
  Eigen::Matrix3Xd head = Eigen::Matrix3Xd::Zero(3, 3), tail = Eigen::Matrix3Xd::Zero(3, 3);
  Eigen::Matrix3Xd Q;
  Eigen::VectorXd T;
};

WaypointProblem make_problem(int M) {
  WaypointProblem p;
  std::mt19937 rng(static_cast<unsigned>(M));
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  p.Q.resize(3, M - 1);
  for (int i = 0; i < M - 1; ++i) p.Q.col(i) = Eigen::Vector3d(1.5 * (i + 1), u(rng), 1 + u(rng));
  p.tail.col(0) = Eigen::Vector3d(1.5 * M, 0, 1);
  p.head.col(0) = Eigen::Vector3d(0, 0, 1);
  p.T = Eigen::VectorXd::Constant(M, 1.0);
  return p;
}

// MINCO forward (banded solve) + energy + gradient + backward (adjoint solve).
void BM_MincoSolveAndGradient(benchmark::State& state) {
  const int M = static_cast<int>(state.range(0));
  const WaypointProblem p = make_problem(M);
  Minco minco(3);
  minco.set_conditions(p.head, p.tail, M);
  Minco::Coefficients gc;
  Eigen::VectorXd gT, gT_total;
  Eigen::Matrix3Xd gQ;
  for (auto _ : state) {
    minco.set_parameters(p.Q, p.T);
    gc.setZero(6 * M, 3);
    gT.setZero(M);
    benchmark::DoNotOptimize(minco.energy());
    minco.add_energy_gradient(1.0, gc, gT);
    minco.propagate_gradient(gc, gT, gQ, gT_total);
    benchmark::DoNotOptimize(gQ.data());
  }
  state.SetLabel("s=3, pieces=" + std::to_string(M));
}
BENCHMARK(BM_MincoSolveAndGradient)->Arg(3)->Arg(9)->Arg(30);

// One evaluation of the full cost (MINCO + all sampled penalties + backward pass).
void BM_FullCostEvaluation(benchmark::State& state) {
  const int M = static_cast<int>(state.range(0));
  const WaypointProblem p = make_problem(M);
  earol::traj::PrimitiveField::ForestSpec spec;
  spec.centers_max = Eigen::Vector2d(1.5 * M, 4.0);
  spec.bounds_max = Eigen::Vector3d(1.5 * M + 2, 6, 3);
  const auto field = earol::traj::PrimitiveField::random_forest(1, spec);
  Config cfg;
  earol::traj::TrajectoryCost cost(cfg, p.head, p.tail, M, &field);
  const Eigen::VectorXd x = cost.pack(p.Q, p.T);
  Eigen::VectorXd g;
  for (auto _ : state) benchmark::DoNotOptimize(cost.evaluate(x, g));
  state.SetLabel("pieces=" + std::to_string(M) + ", 20 cylinders, 16 samples/piece");
}
BENCHMARK(BM_FullCostEvaluation)->Arg(3)->Arg(9)->Arg(30);

struct ForestProblem {
  earol::traj::PrimitiveField field;
  earol::traj::KinematicState start, goal;
  earol::traj::InitialGuess guess;
};

ForestProblem make_forest(unsigned seed) {
  ForestProblem f;
  earol::traj::PrimitiveField::ForestSpec spec;
  spec.count = 24;
  spec.centers_min = {1.5, -4.0};
  spec.centers_max = {16.5, 4.0};
  spec.keep_free = {{0, 0, 1}, {18, 0, 1}};
  f.field = earol::traj::PrimitiveField::random_forest(seed, spec);
  f.start.p_world = {0, 0, 1};
  f.goal.p_world = {18, 0, 1};
  Config cfg;
  const earol::traj::DistanceFieldOccupancy occ(f.field, {-1, -5, 0.5}, {19, 5, 1.5},
                                                cfg.grid_resolution_m, cfg.search_inflation_m);
  const auto search = earol::traj::astar_search(occ, f.start.p_world, f.goal.p_world, 1000000);
  const auto path = earol::traj::shorten_path(occ, search.path);
  f.guess = earol::traj::make_initial_guess(path, 9, cfg.piece_length_m, 0.8 * cfg.max_vel_mps,
                                            0.8 * cfg.max_acc_mps2);
  return f;
}

// The back end on a 9-piece forest problem, own L-BFGS (arg 0) vs NLopt (arg 1).
void BM_ForestOptimization(benchmark::State& state) {
  const ForestProblem f = make_forest(static_cast<unsigned>(state.range(1)));
  Config cfg;
  cfg.backend = state.range(0) == 0 ? earol::traj::SolverBackend::kLbfgs
                                    : earol::traj::SolverBackend::kNlopt;
  const earol::traj::TrajectoryOptimizer opt(cfg);
  int iterations = 0, evaluations = 0;
  for (auto _ : state) {
    const auto r = opt.optimize(f.start, f.goal, f.guess.inner_waypoints, f.guess.durations_s,
                                &f.field, true);
    iterations = r.iterations;
    evaluations = r.evaluations;
    benchmark::DoNotOptimize(r.cost);
  }
  state.counters["iterations"] = iterations;
  state.counters["evaluations"] = evaluations;
  state.SetLabel(std::string(state.range(0) == 0 ? "earol L-BFGS" : "NLopt LD_LBFGS") +
                 ", forest seed " + std::to_string(state.range(1)));
}
BENCHMARK(BM_ForestOptimization)
    ->ArgsProduct({{0, 1}, {1, 2, 3}})
    ->Unit(benchmark::kMillisecond);

// Pure waypoint problems (durations only), own L-BFGS vs NLopt.
void BM_WaypointOptimization(benchmark::State& state) {
  const int M = static_cast<int>(state.range(1));
  const WaypointProblem p = make_problem(M);
  Config cfg;
  cfg.backend = state.range(0) == 0 ? earol::traj::SolverBackend::kLbfgs
                                    : earol::traj::SolverBackend::kNlopt;
  const earol::traj::TrajectoryOptimizer opt(cfg);
  earol::traj::KinematicState start, goal;
  start.p_world = p.head.col(0);
  goal.p_world = p.tail.col(0);
  int evaluations = 0;
  for (auto _ : state) {
    const auto r = opt.optimize(start, goal, p.Q, p.T, nullptr, false);
    evaluations = r.evaluations;
    benchmark::DoNotOptimize(r.cost);
  }
  state.counters["evaluations"] = evaluations;
  state.SetLabel(std::string(state.range(0) == 0 ? "earol L-BFGS" : "NLopt LD_LBFGS") +
                 ", pieces=" + std::to_string(M));
}
BENCHMARK(BM_WaypointOptimization)
    ->ArgsProduct({{0, 1}, {3, 9, 30}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
