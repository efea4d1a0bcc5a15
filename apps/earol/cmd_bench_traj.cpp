// `earol bench traj --json F`: the trajectory optimizer's fixed suite (issue 7): a corridor
// through the built-in maze (ESDF from the mapping module, FCL against the true walls),
// seeded cylinder forests (exact analytic distance field, FCL against the true cylinders)
// and pure waypoint problems of 3, 9 and 30 pieces. Each case is solved `--repeats` times;
// the figures come from the last solve, the time is the median over all.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <ctime>
#include <string>
#include <vector>

#include "app_common.hpp"
#include "earol/core/error.hpp"
#include "earol/mapping/collision.hpp"
#include "earol/mapping/esdf.hpp"
#include "earol/mapping/occupancy_grid.hpp"
#include "earol/sim/world.hpp"
#include "earol/traj/optimizer.hpp"
#include "earol/traj/primitive_field.hpp"

namespace earol::app {
namespace {

using Clock = std::chrono::steady_clock;

// CPU time of this thread [ms]: on the shared 2-core machine the wall clock also counts the
// time other jobs held the core, so both are reported.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double excess_ratio(double max_value, double limit) {
  return std::max(0.0, (max_value - limit) / limit);
}

// One benchmark problem: how to solve it once, and what to check the result against.
struct Case {
  std::string name;
  std::string kind;                        // maze | forest | waypoints
  std::function<traj::PlanResult(const traj::TrajectoryOptimizer&)> solve;
  const DistanceField* field = nullptr;    // the field the optimizer used (clearance)
  const mapping::CollisionChecker* checker = nullptr;  // true obstacles (nullptr: none)
  traj::Config config;
};

// True geometry of a sim::World as FCL obstacles (boxes and cylinders, the ground as a slab).
void add_world_obstacles(const sim::World& world, mapping::CollisionChecker& checker) {
  std::vector<mapping::ObstacleBox> boxes;
  std::vector<mapping::ObstacleCylinder> cylinders;
  for (const sim::Shape& s : world.shapes()) {
    const Eigen::Vector3d c = s.T_world_shape.translation();
    if (s.type == sim::ShapeType::kBox) {
      const Eigen::Matrix3d R = s.T_world_shape.rotation();
      boxes.push_back({c, s.dims, std::atan2(R(1, 0), R(0, 0))});
    } else if (s.type == sim::ShapeType::kCylinder) {
      cylinders.push_back({c, s.dims.x(), 2.0 * s.dims.z()});
    } else {
      // Spheres and rings: their bounding box (conservative).
      const double r = s.dims.x();
      boxes.push_back({c, Eigen::Vector3d::Constant(r), 0.0});
    }
  }
  if (world.ground().enabled) {
    const Eigen::Vector3d mid = world.info().bounds.center();
    const Eigen::Vector3d half = 0.5 * world.info().bounds.sizes();
    boxes.push_back({Eigen::Vector3d(mid.x(), mid.y(), world.ground().height_m - 0.5),
                     Eigen::Vector3d(half.x() + 5.0, half.y() + 5.0, 0.5), 0.0});
  }
  checker.set_obstacles(boxes, cylinders);
}

// The maze's ESDF, built from an occupancy grid whose cells touch the true walls.
struct MazeFixture {
  sim::World world;
  mapping::OccupancyGrid grid;
  mapping::Esdf esdf;
  mapping::CollisionChecker checker;
  MazeFixture(double resolution_m)
      : world(sim::World::builtin("maze")),
        grid([&] {
          mapping::OccupancyGridConfig g;
          g.resolution_m = resolution_m;
          g.size_cells = Eigen::Vector3i(static_cast<int>(std::ceil(19.0 / resolution_m)),
                                         static_cast<int>(std::ceil(14.0 / resolution_m)),
                                         static_cast<int>(std::ceil(3.0 / resolution_m)));
          return g;
        }()),
        esdf([] {
          mapping::EsdfConfig e;
          e.max_distance_m = 1.5;
          return e;
        }()) {
    grid.place_window(Eigen::Vector3d(-1.0, -1.0, -0.5));
    const Eigen::Vector3i lo = grid.window_min_index();
    const Eigen::Vector3i n = grid.size_cells();
    const double half_cell = 0.5 * resolution_m;
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          const Eigen::Vector3i idx = lo + Eigen::Vector3i(i, j, k);
          if (world.distance(grid.cell_center(idx)) <= half_cell) {
            grid.set_cell(idx, mapping::CellState::kOccupied);
          }
        }
    esdf.update(grid);
    add_world_obstacles(world, checker);
  }
};

struct ForestFixture {
  traj::PrimitiveField field;
  mapping::CollisionChecker checker;
};

std::unique_ptr<ForestFixture> make_forest(unsigned seed) {
  auto f = std::make_unique<ForestFixture>();
  traj::PrimitiveField::ForestSpec spec;
  spec.count = 24;
  spec.centers_min = {1.5, -4.0};
  spec.centers_max = {16.5, 4.0};
  spec.keep_free = {{0, 0, 1}, {18, 0, 1}};
  spec.bounds_min = {-2, -6, 0};
  spec.bounds_max = {20, 6, 3};
  f->field = traj::PrimitiveField::random_forest(seed, spec);
  std::vector<mapping::ObstacleCylinder> cyl;
  for (const auto& c : f->field.cylinders()) {
    cyl.push_back({Eigen::Vector3d(c.center_xy.x(), c.center_xy.y(), 1.0), c.radius_m, 20.0});
  }
  f->checker.set_obstacles({}, cyl);
  return f;
}

// A seeded zig-zag of M pieces, about 1.5 m per piece.
void waypoint_problem(int pieces, unsigned seed, Eigen::Matrix3Xd& Q, Eigen::VectorXd& T,
                      traj::KinematicState& start, traj::KinematicState& goal) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> heading(-0.8, 0.8), dz(-0.2, 0.2), len(1.0, 2.0);
  std::vector<Eigen::Vector3d> pts{Eigen::Vector3d(0, 0, 1)};
  double yaw = 0.0;
  for (int i = 0; i < pieces; ++i) {
    yaw += heading(rng);
    const double l = len(rng);
    pts.push_back(pts.back() + Eigen::Vector3d(l * std::cos(yaw), l * std::sin(yaw), dz(rng)));
  }
  start = traj::KinematicState{};
  goal = traj::KinematicState{};
  start.p_world = pts.front();
  goal.p_world = pts.back();
  Q.resize(3, pieces - 1);
  for (int i = 1; i < pieces; ++i) Q.col(i - 1) = pts[i];
  T.resize(pieces);
  for (int i = 0; i < pieces; ++i) T(i) = (pts[i + 1] - pts[i]).norm() / 1.0;  // 1 m/s guess
}

nlohmann::json run_case(const Case& c, traj::SolverBackend backend, int repeats) {
  traj::Config cfg = c.config;
  cfg.backend = backend;
  const traj::TrajectoryOptimizer opt(cfg);
  std::vector<double> total_ms, back_ms, front_ms, cpu_ms, back_cpu_ms;
  traj::PlanResult r;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = Clock::now();
    const double c0 = thread_cpu_ms();
    r = c.solve(opt);
    cpu_ms.push_back(thread_cpu_ms() - c0);
    total_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    back_ms.push_back(r.optimize_ms);
    back_cpu_ms.push_back(r.optimize_cpu_ms);
    front_ms.push_back(r.front_end_ms);
  }
  nlohmann::json j;
  j["name"] = c.name;
  j["kind"] = c.kind;
  j["backend"] = traj::to_string(backend);
  j["status"] = traj::to_string(r.status);
  j["message"] = r.message;
  j["solver_status"] = traj::to_string(r.solver_status);
  j["solve_ms_median"] = median(back_ms);
  j["solve_cpu_ms_median"] = median(back_cpu_ms);
  j["front_end_ms_median"] = median(front_ms);
  j["total_ms_median"] = median(total_ms);
  j["total_cpu_ms_median"] = median(cpu_ms);
  j["iterations"] = r.iterations;
  j["evaluations"] = r.evaluations;
  j["cost"] = r.cost;
  j["pieces"] = r.durations_s.size();
  if (r.trajectory.empty()) {
    j["collision_free"] = false;
    return j;
  }
  j["duration_s"] = r.trajectory.duration();
  const traj::TrajectoryReport rep = traj::inspect_trajectory(r.trajectory, 0.001, c.field);
  j["max_vel_mps"] = rep.max_vel_mps;
  j["max_acc_mps2"] = rep.max_acc_mps2;
  j["max_jerk_mps3"] = rep.max_jerk_mps3;
  j["max_vel_excess_ratio"] = excess_ratio(rep.max_vel_mps, cfg.max_vel_mps);
  j["max_acc_excess_ratio"] = excess_ratio(rep.max_acc_mps2, cfg.max_acc_mps2);
  j["max_jerk_excess_ratio"] = excess_ratio(rep.max_jerk_mps3, cfg.max_jerk_mps3);
  j["clearance_threshold_m"] = cfg.clearance_m;
  if (c.field != nullptr) {
    j["min_clearance_m"] = rep.min_distance_m;
  } else {
    j["min_clearance_m"] = nullptr;
  }
  bool collision_free = true;
  if (c.checker != nullptr) {
    const mapping::CollisionChecker* checker = c.checker;
    const mapping::TrajectoryCheck chk = checker->check_trajectory(r.trajectory);
    collision_free = !chk.collides();
    j["airframe_radius_m"] = checker->config().radius_m();
    j["fcl_min_clearance_m"] = chk.min_clearance_m;
    j["collision_check_samples"] = chk.samples;
  }
  j["collision_free"] = collision_free && r.status == traj::Status::kSuccess;
  return j;
}

}  // namespace

void add_bench_traj_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* bench = subcommand_group(app, "bench", "Benchmarks and experiments");
  CLI::App* cmd = bench->add_subcommand(
      "traj", "Trajectory optimizer suite: maze corridor, cylinder forests, waypoint problems");
  auto json_path = std::make_shared<std::string>();
  auto repeats = std::make_shared<int>(21);
  auto seeds = std::make_shared<int>(5);
  auto backend = std::make_shared<std::string>("both");
  cmd->add_option("--json", *json_path, "write the results to this JSON file")->required();
  cmd->add_option("--repeats", *repeats, "solves per case (the time is their median)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--forest-seeds", *seeds, "number of seeded forests")->check(CLI::Range(1, 100));
  cmd->add_option("--backend", *backend, "lbfgs, nlopt or both")
      ->check(CLI::IsMember({"lbfgs", "nlopt", "both"}));
  cmd->callback([&runner, json_path, repeats, seeds, backend] {
    runner.run = [json_path, repeats, seeds, backend] {
      Progress progress("bench traj");
      progress.update(0.0, "building the maze ESDF");
      const MazeFixture maze(0.05);
      std::vector<Case> cases;

      // Maze corridor: start bay → through the 12 m corridor → past its end, at 1 m.
      {
        Case c;
        c.name = "maze_corridor";
        c.kind = "maze";
        c.config.clearance_m = 0.45;  // airframe radius (0.333 m) + ESDF resolution + margin
        c.config.search_inflation_m = 0.45;
        c.field = &maze.esdf;
        c.checker = &maze.checker;
        const DistanceField* field = c.field;
        c.solve = [field](const traj::TrajectoryOptimizer& opt) {
          traj::KinematicState start;
          start.p_world = Eigen::Vector3d(1.0, 0.8, 1.0);
          return opt.plan(start, Eigen::Vector3d(15.5, 0.8, 1.0), *field,
                          Eigen::Vector3d(-0.5, -0.5, 0.7), Eigen::Vector3d(17.5, 12.5, 1.3));
        };
        cases.push_back(std::move(c));
      }
      // Forests: 9 pieces with obstacles and v/a/j limits (the 5 ms goal).
      std::vector<std::unique_ptr<ForestFixture>> forests;
      for (int s = 1; s <= *seeds; ++s) {
        forests.push_back(make_forest(static_cast<unsigned>(s)));
        Case c;
        c.name = "forest_seed" + std::to_string(s);
        c.kind = "forest";
        c.config.pieces = 9;
        c.config.clearance_m = 0.45;
        c.config.search_inflation_m = 0.45;
        c.field = &forests.back()->field;
        c.checker = &forests.back()->checker;
        const DistanceField* field = c.field;
        c.solve = [field](const traj::TrajectoryOptimizer& opt) {
          traj::KinematicState start;
          start.p_world = Eigen::Vector3d(0, 0, 1);
          return opt.plan(start, Eigen::Vector3d(18, 0, 1), *field, Eigen::Vector3d(-1, -5, 0.5),
                          Eigen::Vector3d(19, 5, 1.5));
        };
        cases.push_back(std::move(c));
      }
      // Pure waypoint problems: fixed waypoints, durations optimised under v/a/j limits.
      for (int pieces : {3, 9, 30}) {
        Case c;
        c.name = "waypoints_" + std::to_string(pieces);
        c.kind = "waypoints";
        c.solve = [pieces](const traj::TrajectoryOptimizer& opt) {
          Eigen::Matrix3Xd Q;
          Eigen::VectorXd T;
          traj::KinematicState start, goal;
          waypoint_problem(pieces, 100u + static_cast<unsigned>(pieces), Q, T, start, goal);
          return opt.optimize(start, goal, Q, T, nullptr, false);
        };
        cases.push_back(std::move(c));
      }

      std::vector<traj::SolverBackend> backends;
      if (*backend != "nlopt") backends.push_back(traj::SolverBackend::kLbfgs);
      if (*backend != "lbfgs") backends.push_back(traj::SolverBackend::kNlopt);
      nlohmann::json out;
      out["suite"] = "traj";
      out["repeats"] = *repeats;
      out["default_backend"] = traj::to_string(traj::Config{}.backend);
      const traj::Config defaults;
      out["config"] = {{"s", defaults.s},
                       {"max_vel_mps", defaults.max_vel_mps},
                       {"max_acc_mps2", defaults.max_acc_mps2},
                       {"max_jerk_mps3", defaults.max_jerk_mps3},
                       {"samples_per_piece", defaults.samples_per_piece},
                       {"lbfgs_memory", defaults.lbfgs.memory},
                       {"lbfgs_max_iterations", defaults.lbfgs.max_iterations},
                       {"lbfgs_g_epsilon", defaults.lbfgs.g_epsilon},
                       {"lbfgs_past", defaults.lbfgs.past},
                       {"lbfgs_delta", defaults.lbfgs.delta}};
      out["stopping_rule"] =
          "stop when ||g||_inf <= g_epsilon * max(1, ||x||_inf), or when the cost fell by less "
          "than delta * max(1, |f|) over the last `past` iterations, or after max_iterations "
          "(NLopt: ftol_rel = delta, maxeval = 4 * max_iterations)";
      nlohmann::json results = nlohmann::json::array();
      bool all_free = true, all_within = true, all_clear = true;
      double forest_ms_worst = 0.0;
      const double total = static_cast<double>(cases.size() * backends.size());
      int done = 0;
      for (traj::SolverBackend b : backends) {
        for (const Case& c : cases) {
          progress.update(done / total, c.name + " (" + traj::to_string(b) + ")");
          nlohmann::json j = run_case(c, b, *repeats);
          ++done;
          if (b == traj::Config{}.backend) {
            all_free = all_free && j.value("collision_free", false);
            for (const char* key :
                 {"max_vel_excess_ratio", "max_acc_excess_ratio", "max_jerk_excess_ratio"}) {
              all_within = all_within && j.contains(key) && j[key].get<double>() <= 0.01;
            }
            if (c.field != nullptr) {
              all_clear = all_clear && j["min_clearance_m"].is_number() &&
                          j["min_clearance_m"].get<double>() >= c.config.clearance_m - 0.02;
            }
            if (c.kind == "forest") {
              forest_ms_worst = std::max(forest_ms_worst, j["solve_ms_median"].get<double>());
            }
          }
          results.push_back(std::move(j));
        }
      }
      out["cases"] = results;
      out["goals"] = {{"all_collision_free", all_free},
                      {"all_excess_ratios_within_0.01", all_within},
                      {"all_clearances_at_least_D_minus_2cm", all_clear},
                      {"forest_9_piece_solve_ms_median_worst", forest_ms_worst},
                      {"forest_9_piece_within_5ms", forest_ms_worst <= 5.0}};
      write_json(*json_path, out);
      progress.done(*json_path);
      return (all_free && all_within && all_clear) ? kExitOk : kExitFailure;
    };
  });
}

}  // namespace earol::app
