// `earol bench yaw --json F`: micro-experiments of earol::yaw (issue 8).
//  1. Speed of one receding-horizon step at 10 layers × 72 yaws and 20 layers × 180 yaws:
//     the search alone (layered DP and Dijkstra, pruned and unpruned) and the whole plan with
//     node costs from a real earol::mapping entropy map; nodes expanded with/without pruning.
//  2. A kinematic tracking run (yaw follows the plan exactly, perfect target estimate): the
//     drone flies a 12 m corridor while the UGV drives past it the other way, comparing the
//     planner with the differential and face-target baselines (docs/paper-notes.md
//     "Tracking error").
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "app_common.hpp"
#include "earol/core/error.hpp"
#include "earol/yaw/benchmark_scenario.hpp"
#include "earol/yaw/tracking_metrics.hpp"
#include "earol/yaw/visibility.hpp"
#include "earol/yaw/yaw_planner.hpp"

namespace earol::app {
namespace {

using Clock = std::chrono::steady_clock;

template <typename F>
double median_ms(int repeats, F&& f) {
  std::vector<double> ms;
  ms.reserve(static_cast<std::size_t>(repeats));
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return median(ms);
}

nlohmann::json speed_case(int layers, int yaws, int repeats, const yaw::BenchmarkScenario& scene) {
  const yaw::Config cfg = yaw::benchmark_config(layers, yaws);
  yaw::YawPlanner planner(cfg);
  const yaw::YawRequest req = scene.request();
  yaw::YawPlan plan;
  planner.plan(req, plan);  // warm the buffers
  EAROL_CHECK(plan.status == yaw::YawPlan::Status::kOk,
              "bench yaw: planning failed: " << plan.message);
  const double plan_ms = median_ms(repeats, [&] { planner.plan(req, plan); });

  // The search alone, on the graph the planner just built.
  yaw::LayeredYawGraph graph = planner.last_graph();
  yaw::SearchWorkspace ws;
  yaw::SearchResult dp, dij, dp_full, dij_full;
  const double dp_ms = median_ms(repeats, [&] { yaw::layered_dp(graph, ws, dp); });
  const double dij_ms = median_ms(repeats, [&] { yaw::dijkstra(graph, ws, dij); });
  const int pruned_step = graph.max_step;
  graph.max_step = yaws / 2;
  const double dp_full_ms =
      median_ms(std::max(1, repeats / 4), [&] { yaw::layered_dp(graph, ws, dp_full); });
  const double dij_full_ms =
      median_ms(std::max(1, repeats / 4), [&] { yaw::dijkstra(graph, ws, dij_full); });

  nlohmann::json j;
  j["layers"] = layers;
  j["yaws"] = yaws;
  j["layer_dt_s"] = cfg.layer_dt_s;
  j["max_step_cells"] = pruned_step;
  j["graph_nodes"] = layers * yaws;
  j["plan_ms_median"] = plan_ms;
  // The planner's search (Dijkstra, the default) and the equal layered DP; unpruned, the DP
  // is what the fallback runs.
  j["search_ms_median"] = dij_ms;
  j["search_dp_ms_median"] = dp_ms;
  j["search_unpruned_ms_median"] = dp_full_ms;
  j["search_dijkstra_unpruned_ms_median"] = dij_full_ms;
  j["node_costs_ms_median"] = std::max(0.0, plan_ms - dij_ms);
  j["nodes_expanded_pruned"] = dij.nodes_expanded;
  j["nodes_expanded_unpruned"] = dij_full.nodes_expanded;
  j["edges_relaxed_pruned"] = dij.edges_relaxed;
  j["edges_relaxed_unpruned"] = dij_full.edges_relaxed;
  j["dp_nodes_evaluated_pruned"] = dp.nodes_expanded;
  j["dp_nodes_evaluated_unpruned"] = dp_full.nodes_expanded;
  j["dijkstra_equals_dp"] = std::abs(dp.cost - dij.cost) <= 1e-9 * (1.0 + dp.cost) &&
                            std::abs(dp_full.cost - dij_full.cost) <= 1e-9 * (1.0 + dp_full.cost);
  j["cost_pruned"] = dp.cost;
  j["cost_unpruned"] = dp_full.cost;
  return j;
}

/// Corridor flight along +x at 1 m/s; the UGV drives the other way 1 m to the side and passes.
nlohmann::json tracking_run(yaw::YawMode mode, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double duration_s = 12.0;
  const double drone_speed = 1.0 + 0.1 * u(rng);
  const double lateral_m = 1.0 + 0.3 * u(rng);
  const double ugv_speed = 0.8 + 0.2 * u(rng);
  Trajectory::Coefficients c(3, 2);
  c.col(0) = Eigen::Vector3d(0, 0, 1);
  c.col(1) = Eigen::Vector3d(drone_speed, 0, 0);
  Trajectory traj;
  traj.add_piece(duration_s + 5.0, c);
  const Eigen::Vector3d ugv0(5.0, lateral_m, 0.5), ugv_v(-ugv_speed, 0, 0);

  yaw::Config cfg;  // paper weights 0.3 / 0.6 / 0.1
  cfg.mode = mode;
  yaw::YawPlanner planner(cfg);
  const yaw::MountVisibility vis(LidarParams{});
  yaw::TrackingMetrics metrics;
  yaw::YawPlan plan;
  double yaw = 0.0, yaw_rate = 0.0;
  const double control_dt = 0.02, replan_dt = 0.1;  // 50 Hz control, 10 Hz replanning
  double next_replan = 0.0;
  long plans = 0;
  for (double t = 0.0; t <= duration_s + 1e-9; t += control_dt) {
    const Eigen::Vector3d p_ugv = ugv0 + ugv_v * t;
    if (t >= next_replan - 1e-9) {
      TargetEstimate target;
      target.p_world = p_ugv;
      target.v_world = ugv_v;
      target.stamp_s = t;
      target.tracked = true;
      yaw::YawRequest req;
      req.trajectory = &traj;
      req.t_now_s = t;
      req.yaw_rad = yaw;
      req.yaw_rate_rads = yaw_rate;
      req.target = &target;
      planner.plan(req, plan);
      EAROL_CHECK(plan.usable(), "bench yaw: tracking plan unusable: " << plan.message);
      next_replan += replan_dt;
      ++plans;
    }
    const auto s = plan.sample(t);
    yaw = s.yaw_rad;
    yaw_rate = s.yaw_rate_rads;
    metrics.add(p_ugv - traj.position(t), yaw, &vis);
  }
  nlohmann::json j;
  j["mode"] = yaw::to_string(mode);
  j["control_steps"] = metrics.steps;
  j["plans"] = plans;
  j["cumulative_error_deg"] = rad_to_deg(metrics.cumulative_rad);
  j["mean_error_deg"] = rad_to_deg(metrics.mean_rad());
  j["max_error_deg"] = rad_to_deg(metrics.max_rad);
  j["cumulative_tracking_cost"] = metrics.cumulative_t;
  j["visible_fraction"] = metrics.visible_fraction();
  return j;
}

}  // namespace

void add_bench_yaw_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* bench = subcommand_group(app, "bench", "Benchmarks and experiments");
  CLI::App* cmd = bench->add_subcommand(
      "yaw", "Yaw planner: search and plan speed (10x72, 20x180), pruning, tracking vs baselines");
  auto json_path = std::make_shared<std::string>();
  auto repeats = std::make_shared<int>(201);
  auto seed = std::make_shared<unsigned>(1);
  cmd->add_option("--json", *json_path, "write the results to this JSON file")->required();
  cmd->add_option("--repeats", *repeats, "timed runs per figure (the median is reported)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", *seed, "seed of the tracking run's perturbations");
  cmd->callback([&runner, json_path, repeats, seed] {
    runner.run = [json_path, repeats, seed] {
      Progress progress("bench yaw");
      progress.update(0.0, "building the entropy map");
      const yaw::BenchmarkScenario scene;
      const double table_ms = median_ms(std::max(3, *repeats / 20), [&] {
        const auto table =
            scene.entropy_map.compute_sectors(scene.grid, Eigen::Vector3d(0.01, 0.02, 1.0));
        if (table.sector_count() == 0) throw Error("empty sector table");
      });

      nlohmann::json out;
      out["entropy_source"] =
          "earol::mapping::EntropyMap on a 0.1 m OccupancyGrid (3 scans of the front half), "
          "vehicle sector table";
      out["entropy_table_ms_median"] = table_ms;
      out["repeats"] = *repeats;
      progress.update(0.1, "10 layers x 72 yaws");
      const nlohmann::json small = speed_case(10, 72, *repeats, scene);
      progress.update(0.4, "20 layers x 180 yaws");
      const nlohmann::json large = speed_case(20, 180, *repeats, scene);
      out["cases"] = nlohmann::json::array({small, large});
      // Headline figures of the issue.
      out["plan_ms_median"] = small["plan_ms_median"];
      out["search_ms_median"] = small["search_ms_median"];
      out["plan_ms_median_20x180"] = large["plan_ms_median"];
      out["search_ms_median_20x180"] = large["search_ms_median"];
      out["nodes_expanded_pruned"] = small["nodes_expanded_pruned"];
      out["nodes_expanded_unpruned"] = small["nodes_expanded_unpruned"];
      out["goal_search_10x72_le_0p2_ms"] = small["search_ms_median"].get<double>() <= 0.2;
      out["goal_plan_10x72_le_1_ms"] = small["plan_ms_median"].get<double>() <= 1.0;

      progress.update(0.7, "tracking run");
      nlohmann::json tracking = nlohmann::json::array();
      for (yaw::YawMode m :
           {yaw::YawMode::kPerceptionAware, yaw::YawMode::kDifferential, yaw::YawMode::kFaceTarget})
        tracking.push_back(tracking_run(m, *seed));
      const double ours_cum = tracking[0]["cumulative_error_deg"],
                   diff_cum = tracking[1]["cumulative_error_deg"];
      const double ours_max = tracking[0]["max_error_deg"], diff_max = tracking[1]["max_error_deg"];
      out["tracking"] = {
          {"scenario",
           "12 s corridor flight along +x at ~1 m/s; UGV drives the opposite way ~1 m to the side; "
           "50 Hz control, 10 Hz replanning, perfect target estimate, no entropy map"},
          {"seed", *seed},
          {"runs", tracking},
          {"cumulative_error_reduction_pct",
           diff_cum > 0 ? 100.0 * (1.0 - ours_cum / diff_cum) : 0.0},
          {"max_error_reduction_pct", diff_max > 0 ? 100.0 * (1.0 - ours_max / diff_max) : 0.0}};
      write_json(*json_path, out);
      progress.done();
      std::printf(
          "bench yaw: plan %.3f ms (search %.4f ms) at 10x72, plan %.3f ms at 20x180; "
          "nodes expanded %ld pruned / %ld unpruned; tracking error cumulative -%.0f%%, max "
          "-%.0f%% vs differential\n",
          small["plan_ms_median"].get<double>(), small["search_ms_median"].get<double>(),
          large["plan_ms_median"].get<double>(), small["nodes_expanded_pruned"].get<long>(),
          small["nodes_expanded_unpruned"].get<long>(),
          out["tracking"]["cumulative_error_reduction_pct"].get<double>(),
          out["tracking"]["max_error_reduction_pct"].get<double>());
      return kExitOk;
    };
  });
}

}  // namespace earol::app
