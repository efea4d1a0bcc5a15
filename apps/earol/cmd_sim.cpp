// `earol sim`: the main job — a closed-loop mission on a built-in world with every module in
// the loop (flight_stack.cpp), writing trajectories, the map, summary.json and plots.
#include <csignal>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "app_common.hpp"
#include "earol/io/pcd.hpp"
#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/png.hpp"
#include "earol/io/tum.hpp"
#include "earol/io/vehicle_config.hpp"
#include "flight_stack.hpp"

namespace earol::app {

namespace {

// SIGINT ends the flight early; outputs stay valid. A flag is the one thing a handler may set.
std::atomic<bool> g_stop_requested{false};
extern "C" void on_sigint(int) { g_stop_requested.store(true); }

nlohmann::json summary_json(const FlightStackConfig& cfg, const FlightSummary& s) {
  nlohmann::json j;
  j["world"] = cfg.world;
  j["mission"] = cfg.mission;
  j["seed"] = cfg.seed;
  j["controller"] = cfg.controller;
  j["yaw_mode"] = cfg.yaw_mode;
  j["yaw_fov_occlusion"] = cfg.yaw_fov_occlusion;
  j["yaw_oracle"] = cfg.yaw_oracle;
  j["estimator"] = cfg.estimator;
  j["goal_in_known_free"] = cfg.goal_in_known_free;
  j["success"] = s.success;
  j["interrupted"] = s.interrupted;
  j["end_reason"] = s.end_reason;
  j["collisions"] = s.collisions;
  j["min_clearance_m"] = s.min_clearance_m;
  j["ate_rmse_m"] = s.ate_rmse_m;
  j["z_drift_max_m"] = s.z_drift_max_m;
  j["realtime_factor"] = s.realtime_factor;
  j["sim_time_s"] = s.sim_time_s;
  j["wall_time_s"] = s.wall_time_s;
  j["path_length_m"] = s.path_length_m;
  j["max_body_rate_rads"] = s.max_body_rate_rads;
  j["goals_reached"] = s.goals_reached;
  j["goals_total"] = s.goals_total;
  j["replans"] = s.replans;
  j["degenerate_scans"] = s.degenerate_scans;
  j["final_mode"] = s.final_mode;
  if (cfg.mission == "track") {
    j["tracking_cumulative_deg"] = s.tracking_cumulative_deg;
    j["tracking_max_deg"] = s.tracking_max_deg;
    j["tracking_mean_deg"] = s.tracking_mean_deg;
    j["tracking_t_sum"] = s.tracking_t_sum;
    j["tracking_steps"] = s.tracking_steps;
    j["tracking_visible_pct"] = s.tracking_visible_pct;
    j["tracking_line_of_sight_pct"] = s.tracking_line_of_sight_pct;
    j["ring_detected_pct"] = s.ring_detected_pct;
    j["ring_false_detection_pct"] = s.ring_false_detection_pct;
    j["with_target"] = cfg.with_target;
    j["ring_frames_positive"] = s.ring_frames_positive;
    j["ring_frames_detected"] = s.ring_frames_detected;
    j["ring_detections_true"] = s.ring_detections_true;
    j["ring_detections_total"] = s.ring_detections_total;
    j["detection_precision_pct"] =
        s.ring_detections_total > 0 ? nlohmann::json(100.0 * s.ring_detections_true / s.ring_detections_total) : nlohmann::json();
    j["detection_recall_pct"] =
        s.ring_frames_positive > 0 ? nlohmann::json(100.0 * s.ring_frames_detected / s.ring_frames_positive) : nlohmann::json();
    j["tracks_confirmed"] = s.tracks_confirmed;
    j["phantom_tracks_confirmed"] = s.phantom_tracks_confirmed;
    auto time_or_null = [](double t) { return t >= 0.0 ? nlohmann::json(t) : nlohmann::json(); };
    j["first_line_of_sight_s"] = time_or_null(s.first_line_of_sight_s);
    j["first_true_track_s"] = time_or_null(s.first_true_track_s);
    j["acquire_latency_s"] = time_or_null(s.acquire_latency_s);
  }
  j["fixed_route"] = cfg.fixed_route;
  j["final_global_entropy_bits"] = s.final_global_entropy_bits;
  j["mean_global_entropy_bits"] = s.mean_global_entropy_bits;
  if (cfg.fixed_route) {
    j["entropy_observable_cells"] = s.entropy_observable_cells;
    j["entropy_new_observed_cells"] = s.entropy_new_observed_cells;
    j["final_observable_entropy_bits"] = s.final_observable_entropy_bits;
    j["mean_observable_entropy_bits"] = s.mean_observable_entropy_bits;
  }
  // Injected failures and what the stack saw of them (the reactions are in "events").
  j["failure_injection"] = {
      {"lidar_dropout_at_s", cfg.lidar_dropout_at_s >= 0.0 ? nlohmann::json(cfg.lidar_dropout_at_s) : nlohmann::json()},
      {"lidar_dropout_s", cfg.lidar_dropout_s},
      {"lidar_frames_dropped", s.lidar_frames_dropped},
      {"imu_gap_at_s", cfg.imu_gap_at_s >= 0.0 ? nlohmann::json(cfg.imu_gap_at_s) : nlohmann::json()},
      {"imu_gap_s", cfg.imu_gap_s},
      {"imu_samples_dropped", s.imu_samples_dropped},
      {"scans_dropped_no_imu", s.scans_dropped_no_imu},
      {"odometry_imu_gaps", s.odometry_imu_gaps},
      {"odometry_max_age_s", s.odometry_max_age_s},
      {"lidar_max_age_s", s.lidar_max_age_s}};
  nlohmann::json timing = nlohmann::json::object();
  for (const auto& [name, t] : s.timing) {
    timing[name] = {{"calls", t.calls},
                    {"total_ms", t.total_ms},
                    {"mean_ms", t.calls ? t.total_ms / static_cast<double>(t.calls) : 0.0},
                    {"max_ms", t.max_ms},
                    {"share_of_wall_pct", 100.0 * t.total_ms / std::max(1e-9, 1e3 * s.wall_time_s)}};
  }
  j["time_per_module"] = timing;
  nlohmann::json events = nlohmann::json::array();
  for (const FlightEvent& e : s.events) events.push_back({{"t_s", e.t_s}, {"what", e.what}});
  j["events"] = events;
  return j;
}

void write_series(const std::string& path, const std::vector<double>& t, const std::vector<double>& v,
                  const char* header) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error("cannot write '" + path + "'");
  std::fprintf(f, "%s\n", header);
  for (std::size_t i = 0; i < t.size() && i < v.size(); ++i) std::fprintf(f, "%.3f,%.6f\n", t[i], v[i]);
  std::fclose(f);
}

/// Per control step: the target's angle off the FOV centre, whether it was in line of sight
/// within the detector's modelled range, and whether the reported track was the target.
void write_tracking_series(const std::string& path, const FlightLog& log) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error("cannot write '" + path + "'");
  std::fprintf(f, "t_s,angle_off_center_deg,line_of_sight,true_track\n");
  for (std::size_t i = 0; i < log.tracking_t_s.size(); ++i) {
    std::fprintf(f, "%.3f,%.6f,%d,%d\n", log.tracking_t_s[i], log.tracking_angle_deg[i],
                 static_cast<int>(log.tracking_line_of_sight[i]), static_cast<int>(log.tracking_true_track[i]));
  }
  std::fclose(f);
}

/// Per LiDAR frame of a track mission: the ring detector against the simulator's labels.
void write_ring_frames(const std::string& path, const FlightLog& log) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error("cannot write '" + path + "'");
  std::fprintf(f, "t_s,range_m,ring_returns,required_returns,line_of_sight,positive,true_detections,"
                  "false_detections,tracked,true_track,miss_cluster_points,miss_ring_points,miss_reason\n");
  for (const FlightLog::RingFrame& r : log.ring_frames) {
    std::fprintf(f, "%.3f,%.3f,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,\"%s\"\n", r.t_s, r.range_m, r.ring_returns,
                 r.required_returns, r.line_of_sight ? 1 : 0, r.positive ? 1 : 0, r.true_detections,
                 r.false_detections, r.tracked ? 1 : 0, r.true_track ? 1 : 0, r.miss_cluster_points, r.miss_ring_points,
                 r.miss_reason.c_str());
  }
  std::fclose(f);
}

/// Every detection of the flight with the detector's figures and whether it was the ring.
void write_ring_detections(const std::string& path, const FlightLog& log) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error("cannot write '" + path + "'");
  std::fprintf(f, "t_s,x,y,z,inliers,range_m,true_detection,cluster_points,arc_coverage,hole_points,shell_points,"
                  "hole_free_returns,hole_blocked_returns,see_through_bins,max_arc_gap_deg,aspect_deg,rms_m,gated,plane_points\n");
  for (const FlightLog::RingDetectionLog& d : log.ring_detections) {
    const tracking::RingDetection& r = d.detection;
    std::fprintf(f, "%.3f,%.3f,%.3f,%.3f,%d,%.3f,%d,%d,%.3f,%d,%d,%d,%d,%d,%.0f,%.1f,%.4f,%d,%d\n", d.t_s,
                 r.center_world.x(), r.center_world.y(), r.center_world.z(), r.inliers, r.range_m,
                 d.true_detection ? 1 : 0, r.cluster_points, r.arc_coverage, r.hole_points, r.shell_points,
                 r.hole_free_returns, r.hole_blocked_returns, r.see_through_bins, r.max_arc_gap_deg,
                 r.aspect_rad * 180.0 / M_PI, r.rms_m, r.gated ? 1 : 0, r.plane_points);
  }
  std::fclose(f);
}

/// The paper's Fig. 5 panels: the 2-D global entropy at six task steps evenly spread over the
/// run (entropy_step_<k>.png, one colour scale for all six) and their times (entropy_steps.csv).
void write_entropy_steps(const std::string& dir, const FlightLog& log) {
  const std::size_t n = log.entropy_image_bits.size();
  if (n == 0) return;
  std::FILE* f = std::fopen((dir + "entropy_steps.csv").c_str(), "w");
  if (!f) throw Error("cannot write '" + dir + "entropy_steps.csv'");
  std::fprintf(f, "step,t_s,total_bits,png\n");
  for (int k = 0; k < 6; ++k) {
    const std::size_t i = n == 1 ? 0 : static_cast<std::size_t>(std::lround(k * (n - 1) / 5.0));
    mapping::EntropyImage image;
    image.width = log.entropy_image_width;
    image.height = log.entropy_image_height;
    image.resolution_m = log.entropy_image_resolution_m;
    image.min_corner_world = log.entropy_image_min_world;
    image.max_column_bits = log.entropy_image_max_bits;
    image.bits = log.entropy_image_bits[i];
    const std::string png = "entropy_step_" + std::to_string(k + 1) + ".png";
    mapping::write_entropy_png(image, dir + png, log.entropy_image_max_bits);
    std::fprintf(f, "%d,%.3f,%.3f,%s\n", k + 1, log.entropy_image_t_s[i], image.total_bits(), png.c_str());
  }
  std::fclose(f);
}

}  // namespace

void add_sim_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* cmd = app.add_subcommand("sim", "Closed-loop flight on a built-in world (the main job)");
  auto cfg = std::make_shared<FlightStackConfig>();
  auto out = std::make_shared<std::string>();
  auto platform = std::make_shared<std::string>();
  auto no_plots = std::make_shared<bool>(false);
  cmd->add_option("--world", cfg->world, "maze | outdoor | open_field")->capture_default_str();
  cmd->add_option("--mission", cfg->mission, "explore | track")->capture_default_str();
  cmd->add_option("--seed", cfg->seed, "drives every random choice of the run")->capture_default_str();
  cmd->add_option("--out", *out, "output folder")->required();
  cmd->add_option("--config", *platform, "platform YAML (default: built-in paper platform)");
  cmd->add_option("--controller", cfg->controller, "nmpc | geometric")->capture_default_str();
  cmd->add_option("--yaw", cfg->yaw_mode, "perception | differential | face_target")->capture_default_str();
  cmd->add_flag("--yaw-occlusion", cfg->yaw_fov_occlusion,
                "perception yaw: the FOV entropy counts cells only up to the nearest occupied one");
  cmd->add_flag("--yaw-oracle", cfg->yaw_oracle,
                "perception yaw on a fixed route: score the true expected gain of the observable cells "
                "(an upper bound; it knows the world)");
  cmd->add_option("--estimator", cfg->estimator, "lio | truth (truth: debugging only)")->capture_default_str();
  cmd->add_option("--speed", cfg->cruise_speed_mps, "planner v_max [m/s]")->capture_default_str();
  cmd->add_option("--max-time", cfg->max_time_s, "simulated time limit [s]")->capture_default_str();
  cmd->add_option("--lidar-dropout-at", cfg->lidar_dropout_at_s, "inject a LiDAR dropout at this time [s]");
  cmd->add_option("--imu-gap-at", cfg->imu_gap_at_s, "inject an IMU gap at this time [s]");
  cmd->add_option("--lidar-dropout-s", cfg->lidar_dropout_s, "length of the injected LiDAR dropout [s]")->capture_default_str();
  cmd->add_option("--imu-gap-s", cfg->imu_gap_s, "length of the injected IMU gap [s]")->capture_default_str();
  auto known_free = std::make_shared<std::string>("auto");
  cmd->add_option("--goal-in-known-free", *known_free,
                  "on | off | auto: local goal only in observed space (auto: on except outdoor)")
      ->capture_default_str();
  cmd->add_flag("--fixed-route", cfg->fixed_route,
                "plan the route once on the true world and fly it as a fixed reference (the paper's tracking experiment)");
  cmd->add_option("--route-start", cfg->route_start_s, "with --fixed-route: time the route starts [s]")->capture_default_str();
  auto no_target = std::make_shared<bool>(false);
  cmd->add_flag("--no-target", *no_target, "track mission without the target vehicle (phantom-track count)");
  cmd->add_flag("--no-plots", *no_plots, "skip the PNG plots");
  cmd->callback([&runner, cfg, out, platform, no_plots, known_free, no_target] {
    runner.run = [cfg, out, platform, no_plots, known_free, no_target] {
      {
        // A world file has no mission: say what is missing instead of "unknown world".
        const std::string& w = cfg->world;
        const auto has = [&w](const char* ext) {
          const std::string e(ext);
          return w.size() > e.size() && w.compare(w.size() - e.size(), e.size(), e) == 0;
        };
        if (has(".pcd") || has(".yaml") || has(".yml")) {
          throw Error("earol sim flies the built-in worlds (maze, outdoor, open_field): '" + w +
                      "' has no mission (explore goals, a known-free start region, the tracking "
                      "target's route); fly a path through it with `earol record --world " + w +
                      " --path FILE.tum` and evaluate it with `earol bench localization --world " +
                      w + " --path FILE.tum`");
        }
      }
      cfg->with_target = !*no_target;
      if (!platform->empty()) cfg->vehicle = io::load_vehicle_config(*platform);
      if (cfg->world == "outdoor" && cfg->cruise_speed_mps == FlightStackConfig{}.cruise_speed_mps) {
        cfg->cruise_speed_mps = 2.0;  // per-world default: the 60 m site is flown faster
      }
      if (*known_free != "auto" && *known_free != "on" && *known_free != "off") {
        throw Error("--goal-in-known-free: expected on, off or auto, got '" + *known_free + "'");
      }
      cfg->goal_in_known_free = *known_free == "auto" ? cfg->world != "outdoor" : *known_free == "on";
      cfg->validate();
      std::filesystem::create_directories(*out);
      std::signal(SIGINT, on_sigint);
      Progress progress("earol sim " + cfg->world + "/" + cfg->mission);
      FlightLog log;
      const FlightSummary s = run_flight(*cfg, log,
                                         [&](double f, const std::string& line) { progress.update(f, line); },
                                         g_stop_requested);
      progress.done(s.end_reason);
      const std::string dir = *out + "/";
      io::write_tum(dir + "trajectory_estimated.tum", log.estimated);
      io::write_tum(dir + "trajectory_true.tum", log.ground_truth);
      if (!log.map_points_world.empty()) io::write_pcd(dir + "map.pcd", log.map_points_world);
      write_tracking_series(dir + "tracking_error.csv", log);
      if (!log.ring_frames.empty()) write_ring_frames(dir + "ring_frames.csv", log);
      if (!log.ring_frames.empty()) write_ring_detections(dir + "ring_detections.csv", log);
      write_series(dir + "global_entropy.csv", log.entropy_t_s, log.global_entropy_bits, "t_s,global_entropy_bits");
      if (!log.observable_entropy_bits.empty()) {
        write_series(dir + "observable_entropy.csv", log.entropy_t_s, log.observable_entropy_bits,
                     "t_s,observable_entropy_bits");
      }
      {
        std::FILE* f = std::fopen((dir + "goals.csv").c_str(), "w");
        if (f) {
          std::fprintf(f, "x,y,z\n");
          for (const auto& g : log.goals_world) std::fprintf(f, "%.3f,%.3f,%.3f\n", g.x(), g.y(), g.z());
          std::fclose(f);
        }
      }
      write_entropy_steps(dir, log);
      write_json(dir + "summary.json", summary_json(*cfg, s));
      if (!*no_plots) {
        const char* src = std::getenv("EAROL_SOURCE_DIR");
        const std::string script = std::string(src ? src : EAROL_SOURCE_DIR) + "/scripts/plot_sim.py";
        const std::string command = "/usr/bin/python3 '" + script + "' '" + *out + "' > /dev/null 2>&1";
        if (std::system(command.c_str()) != 0) std::fprintf(stderr, "earol sim: plots skipped (python3-matplotlib missing?)\n");
      }
      std::printf("%s: success=%s collisions=%d min_clearance=%.2f m ate=%.3f m z_drift=%.3f m realtime x%.2f\n",
                  (*out + "/summary.json").c_str(), s.success ? "true" : "false", s.collisions,
                  s.min_clearance_m, s.ate_rmse_m, s.z_drift_max_m, s.realtime_factor);
      return s.success || s.interrupted ? kExitOk : kExitFailure;
    };
  });
}

}  // namespace earol::app
