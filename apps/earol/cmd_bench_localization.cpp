// `earol bench localization --world NAME --mount tilted|upright --mode earol|baseline --seed N
//  [--crop-above-m X] [--mount-error-deg X] [--out DIR [--no-bag]] [--laps N] --json F`:
// record a flight in memory with the simulator, run the odometry over it and evaluate against
// ground truth (io's trajectory_eval). `--mode earol,baseline` runs each mode in turn over the
// ONE recording (the same data for both, recorded once); --json and --out then name the mode
// with `{mode}`.
// With --laps N the built-in path is flown N times back to back and streamed scan by scan into
// the odometry (nothing held but the ground truth), sampling the process's RSS over sim time:
// the long-run memory benchmark of issue 5.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "app_common.hpp"
#include "eval_json.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/io/lio_yaml.hpp"
#include "earol/io/rosbag.hpp"
#include "earol/io/trajectory_eval.hpp"
#include "earol/io/tum.hpp"
#include "earol/lio/odometry.hpp"
#include "earol/lio/run_recorder.hpp"
#include "earol/sim/recording.hpp"
#include "lio_run.hpp"
#include "run_status.hpp"
#include "world_loading.hpp"

namespace earol::app {

namespace {

/// Switches one of the paper's additions off (the ablation rows of issue 5).
void disable_part(lio::Config& c, const std::string& part) {
  if (part == "tilt") {
    c.tilt_calibration = false;
    c.tilt_online_refine = false;
  } else if (part == "bezier") {
    c.bezier_deskew = false;
  } else if (part == "mahalanobis") {
    c.mahalanobis_residuals = false;
  } else if (part == "degeneracy") {
    c.degeneracy_damping = false;
  } else if (part == "adaptive_voxel") {
    c.adaptive_voxel = false;
  } else if (part == "dual_layer") {
    c.dual_layer_map = false;
  } else if (part == "robust") {
    c.robust_kernel = false;
  } else if (part == "view") {
    c.view_consistent_map = false;
  } else {
    throw Error("--disable: unknown part '" + part +
                "' (tilt, bezier, mahalanobis, degeneracy, adaptive_voxel, dual_layer, robust, view)");
  }
}

/// --laps: the flight streamed into the odometry (sim::stream_flight), memory sampled over
/// sim time. Fills the JSON's memory fields and returns the evaluation.
io::EvalResult run_laps(const sim::World& world, const sim::FlightPath& lap, int laps,
                        const VehicleConfig& vehicle, const sim::RecordConfig& rcfg_in,
                        lio::Odometry& odom, lio::RunRecorder& rec, double rss_every_s,
                        nlohmann::json& j) {
  constexpr double kTransferS = 6.0;  // on the ground from the landing to the take-off pose
  const sim::FlightPath path = sim::FlightPath::repeated(lap, laps, kTransferS);
  sim::RecordConfig rcfg = rcfg_in;
  Progress progress("record+lio");
  rcfg.progress = [&](double f) { progress.update(f); };
  // Lap k ends (lands) at rest_s + k (T + transfer) + T since the start of the recording.
  std::vector<double> lap_end_s;
  for (int k = 0; k < laps; ++k) {
    lap_end_s.push_back(rcfg.rest_s + k * (lap.duration_s() + kTransferS) + lap.duration_s());
  }
  nlohmann::json rss_over_time = nlohmann::json::array();
  nlohmann::json voxels_over_time = nlohmann::json::array();
  std::vector<double> rss_at_lap_end, buffers_at_lap_end;
  // The ground truth streams at 100 Hz; only the poses the evaluation pairs with a scan pose
  // are kept (the same evaluation as with all of them, io::ReferenceSelector).
  io::ReferenceSelector ref;
  std::size_t stamps_given = 0;
  double gt_first_s = 0.0, gt_last_s = 0.0;  // span of the ground truth stream [s]
  bool gt_seen = false;
  // What this run keeps for the evaluation and grows linearly with time by design: the
  // selected ground truth and the recorder's per-scan logs (pose + 4 numbers per scan) [MB].
  const auto run_buffers_mb = [&] {
    const double bytes = static_cast<double>(ref.memory_bytes()) +
                         static_cast<double>(rec.trajectory().size()) *
                             (sizeof(lio::StampedBodyPose) + 4 * sizeof(double));
    return bytes / (1024.0 * 1024.0);
  };
  nlohmann::json buffers_over_time = nlohmann::json::array();
  double next_sample_s = 0.0, peak_sampled = 0.0, points = 0.0;
  std::size_t scans = 0;
  sim::RecordingSink sink;
  sink.imu = [&](const ImuSample& s) {
    odom.push_imu(s);
    const double t = s.stamp_s - rcfg.start_stamp_s;
    const bool lap_end = rss_at_lap_end.size() < lap_end_s.size() && t >= lap_end_s[rss_at_lap_end.size()];
    if (t >= next_sample_s || lap_end) {
      const double rss = current_rss_mb();
      peak_sampled = std::max(peak_sampled, rss);
      if (t >= next_sample_s) {
        rss_over_time.push_back({t, rss});
        voxels_over_time.push_back({t, odom.matching_map().num_voxels()});
        buffers_over_time.push_back({t, run_buffers_mb()});
        next_sample_s += rss_every_s;
      }
      if (lap_end) {
        rss_at_lap_end.push_back(rss);
        buffers_at_lap_end.push_back(run_buffers_mb());
      }
    }
  };
  sink.scan = [&](LidarScan&& s) {
    points += static_cast<double>(s.points.size());
    ++scans;
    odom.push_scan(s);
    for (; stamps_given < rec.trajectory().size(); ++stamps_given) {
      ref.add_estimate_stamp(rec.trajectory()[stamps_given].stamp_s);
    }
  };
  sink.ground_truth = [&](const sim::GroundTruthPose& g) {
    if (!gt_seen) gt_first_s = g.stamp_s;
    gt_seen = true;
    gt_last_s = g.stamp_s;
    ref.add_reference({g.stamp_s, g.T_world_body});
  };
  sim::stream_flight(world, path, vehicle, rcfg, sink);
  progress.done(std::to_string(odom.stats().scans_processed) + " scans");

  const std::vector<io::TumPose> est = tum_poses(rec);
  EAROL_CHECK(est.size() >= 2, "the odometry produced " << est.size() << " poses: nothing to evaluate");
  io::EvalConfig eval_config;
  eval_config.rest_s = rcfg.rest_s;
  eval_config.reference_start_s = gt_first_s;
  const io::EvalResult ev = evaluate_lio_run(rec, ref.finish(), eval_config);
  j = lio_stats_json(odom, rec);
  j.update(nees_json(rec, ref.kept(), eval_config));
  j["laps"] = laps;
  j["lap_duration_s"] = lap.duration_s();
  j["transfer_s"] = kTransferS;
  j["sim_duration_s"] = gt_last_s - gt_first_s;
  j["laps_completed"] = rss_at_lap_end.size();
  j["rss_mb_over_time"] = rss_over_time;
  j["matching_map_voxels_over_time"] = voxels_over_time;
  j["rss_mb_sampled_max"] = peak_sampled;
  j["rss_mb_first_lap_end"] = rss_at_lap_end.empty() ? nlohmann::json() : nlohmann::json(rss_at_lap_end.front());
  j["rss_mb_last_lap_end"] = rss_at_lap_end.empty() ? nlohmann::json() : nlohmann::json(rss_at_lap_end.back());
  j["rss_mb_at_lap_ends"] = rss_at_lap_end;
  j["run_buffers_mb_over_time"] = buffers_over_time;
  j["run_buffers_mb_at_lap_ends"] = buffers_at_lap_end;
  j["global_map_kept"] = odom.config().keep_global_map;
  j["points_per_scan_mean"] = scans == 0 ? 0.0 : points / static_cast<double>(scans);
  return ev;
}

constexpr const char* kModePlaceholder = "{mode}";

/// `text` with every `{mode}` replaced by `mode`.
std::string with_mode(std::string text, const std::string& mode) {
  const std::string key = kModePlaceholder;
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + mode.size())) {
    text.replace(at, key.size(), mode);
  }
  return text;
}

/// "earol", "baseline" or "earol,baseline" → the modes, checked, without duplicates.
std::vector<std::string> parse_modes(const std::string& text) {
  std::vector<std::string> modes;
  std::stringstream list(text);
  std::string mode;
  while (std::getline(list, mode, ',')) {
    EAROL_CHECK(mode == "earol" || mode == "baseline",
                "--mode: '" << mode << "' in '" << text << "' is not earol or baseline");
    EAROL_CHECK(std::find(modes.begin(), modes.end(), mode) == modes.end(),
                "--mode: '" << mode << "' twice in '" << text << "'");
    modes.push_back(mode);
  }
  EAROL_CHECK(!modes.empty(), "--mode: no mode in '" << text << "'");
  return modes;
}

double wall_clock_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// CPU time of this process (all threads) [s]: the cost of a stage whatever the machine's load.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// The recording as a ROS bag (/livox/lidar, /livox/imu, /ground_truth), scans by start stamp.
void write_bag(const std::string& path, const sim::Recording& recording) {
  io::BagWriter bag(path);
  std::size_t k = 0;
  for (const ImuSample& s : recording.imu) {
    while (k < recording.scans.size() && recording.scans[k].stamp_s <= s.stamp_s) {
      bag.write_livox("/livox/lidar", recording.scans[k++]);
    }
    bag.write_imu("/livox/imu", s, recording.vehicle.imu.acc_in_g);
  }
  for (const sim::GroundTruthPose& g : recording.ground_truth) bag.write_pose("/ground_truth", g.stamp_s, g.T_world_body);
  bag.close();
}

}  // namespace

void add_bench_localization_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* bench = subcommand_group(app, "bench", "Benchmarks and experiments");
  CLI::App* cmd = bench->add_subcommand(
      "localization", "Record a simulated flight, run the LIO and evaluate it against ground truth");
  struct Options {
    std::string mount = "tilted", mode = "earol", out, json, disable, config;
    WorldOptions world_options;
    std::string path, path_anchor = "none";
    std::uint64_t seed = 1;
    double crop_above_m = std::numeric_limits<double>::quiet_NaN();
    double duration_s = 0.0;
    double mount_error_deg = 0.0;
    int laps = 0;
    double rss_every_s = 10.0;
    bool no_bag = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--world", o->world_options.world,
                  "maze | outdoor | open_field | FILE.yaml | FILE.pcd");
  add_world_file_options(cmd, o->world_options);
  cmd->add_option("--path", o->path,
                  "flight path: a built-in name or a TUM file (default: the world's own path)");
  cmd->add_option("--path-anchor", o->path_anchor, "TUM paths: none (where they are) | start")
      ->check(CLI::IsMember({"none", "start"}));
  cmd->add_option("--mount", o->mount, "LiDAR mount")->check(CLI::IsMember({"tilted", "upright"}));
  cmd->add_option("--mode", o->mode,
                  "earol (all additions) or baseline (FAST-LIO2-equivalent); a comma list "
                  "(earol,baseline) runs each over the same recording, --json/--out naming it {mode}")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of noise, biases, scan pattern and path perturbation");
  cmd->add_option("--mount-error-deg", o->mount_error_deg,
                  "record with the LiDAR this much further tilted than the odometry's config says "
                  "[deg, |X| <= 10]; the JSON's tilt_error_deg is the calibration's estimate minus it");
  cmd->add_option("--crop-above-m", o->crop_above_m,
                  "remove returns above this height (default: the world's; 0 = off)");
  cmd->add_option("--disable", o->disable,
                  "comma list of additions to switch off (tilt, bezier, mahalanobis, degeneracy, "
                  "adaptive_voxel, dual_layer, robust, view): ablation");
  cmd->add_option("--config", o->config, "LIO YAML applied on top of the mode (config/lio/*.yaml)");
  cmd->add_option("--duration-s", o->duration_s, "stop the recording after this long (0 = whole path)");
  cmd->add_option("--laps", o->laps,
                  "fly the built-in path N times back to back, streamed into the odometry, and "
                  "report memory over time (rss_mb_over_time, ...); 0 = one in-memory recording")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--rss-every-s", o->rss_every_s, "--laps: RSS sample interval in sim time [s]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out, "also write the bag, both TUM files and the map here");
  cmd->add_flag("--no-bag", o->no_bag, "--out without the bag (only the TUM files and the map)");
  cmd->add_option("--json", o->json, "result JSON")->required();
  cmd->callback([&runner, o] {
    runner.run = [o] {
      // Bad --disable parts fail before the recording, not after it.
      std::vector<std::string> disabled;
      if (!o->disable.empty()) {
        std::stringstream parts(o->disable);
        std::string part;
        lio::Config probe;
        while (std::getline(parts, part, ',')) {
          disable_part(probe, part);
          disabled.push_back(part);
        }
      }
      EAROL_CHECK(std::isfinite(o->mount_error_deg) && std::abs(o->mount_error_deg) <= 10.0,
                  "--mount-error-deg must be finite and within [-10, 10] deg, got " << o->mount_error_deg);
      EAROL_CHECK(o->laps == 0 || o->out.empty(),
                  "--out cannot be used with --laps (the streamed flight is not kept)");
      const std::vector<std::string> modes = parse_modes(o->mode);
      EAROL_CHECK(o->laps == 0 || modes.size() == 1, "--laps runs one --mode, got '" << o->mode << "'");
      if (modes.size() > 1) {
        EAROL_CHECK(o->json.find(kModePlaceholder) != std::string::npos,
                    "--json '" << o->json << "' must contain " << kModePlaceholder << " with several modes");
        EAROL_CHECK(o->out.empty() || o->out.find(kModePlaceholder) != std::string::npos,
                    "--out '" << o->out << "' must contain " << kModePlaceholder << " with several modes");
      }
      VehicleConfig vehicle;
      vehicle.lidar.mount = lidar_mount_from_string(o->mount);
      const io::LoadedWorld loaded = load_user_world(o->world_options);
      const sim::World& world = loaded.world;
      // Built-in worlds keep their seeded built-in path exactly as before.
      const sim::FlightPath path =
          loaded.builtin && o->path.empty()
              ? sim::FlightPath::builtin(o->world_options.world, o->seed)
              : flight_path_for(loaded, o->world_options.world, o->path, o->path_anchor, o->seed,
                                vehicle);
      sim::RecordConfig rcfg;
      rcfg.seed = o->seed;
      rcfg.crop_above_m = o->crop_above_m;
      rcfg.max_duration_s = o->duration_s;
      rcfg.mount_error_deg = o->mount_error_deg;
      // The mount as recorded (the IMU has the LiDAR's axes) against the odometry's estimate:
      // tilt_error_deg is the estimate's further turn about body y, the tilt axis (positive =
      // tilted further than the truth), mount_rotation_error_deg the whole rotation between them.
      const Eigen::Matrix3d R_body_imu_true =
          sim::mount_error_rotation(o->mount_error_deg) * vehicle.lidar.T_body_imu().linear();
      const auto describe_mount = [&](nlohmann::json& j, const lio::Odometry& odom) {
        const Eigen::Vector3d d_body =
            so3::log(odom.T_body_imu().linear() * R_body_imu_true.transpose());
        j["mount_error_deg"] = o->mount_error_deg;
        j["tilt_error_deg"] = -d_body.y() * 180.0 / kPi;
        j["mount_rotation_error_deg"] = d_body.norm() * 180.0 / kPi;
      };
      const auto make_config = [&](const VehicleConfig& v, const std::string& mode) {
        lio::Config config = lio_config_for_mode(v, mode);
        if (!o->config.empty()) {
          io::LioRunConfig rc;
          rc.lio = config;
          config = io::load_lio_config(o->config, rc).lio;
        }
        for (const std::string& part : disabled) disable_part(config, part);
        return config;
      };
      // What every result carries: the run's identity and the trajectory accuracy.
      const auto describe_run = [&](nlohmann::json& j, const io::EvalResult& ev, const std::string& mode) {
        j["world"] = o->world_options.world;
        j["mount"] = o->mount;
        j["mode"] = mode;
        j["seed"] = o->seed;
        j["disabled"] = o->disable;
        j.update(eval_json(ev));
      };
      if (o->laps > 0) {
        lio::Odometry odom(make_config(vehicle, modes.front()));
        lio::RunRecorder rec;
        rec.attach(odom);
        nlohmann::json j;
        const io::EvalResult ev =
            run_laps(world, path, o->laps, vehicle, rcfg, odom, rec, o->rss_every_s, j);
        describe_run(j, ev, modes.front());
        describe_mount(j, odom);
        write_json(with_mode(o->json, modes.front()), j);
        const auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : 0.0; };
        std::printf("%s %s %s seed %llu, %d laps (%.0f s): ate_rmse %.3f m, z_drift_max %.3f m, "
                    "z_drift_max_m_levelled %.3f m (last gravity %.3f m), rss first/last lap end %.1f/%.1f MB, peak %.1f MB\n",
                    o->world_options.world.c_str(), o->mount.c_str(), modes.front().c_str(),
                    static_cast<unsigned long long>(o->seed), o->laps,
                    j["sim_duration_s"].get<double>(), ev.ate_rmse_m, ev.z_drift_max_m,
                    ev.z_drift_max_m_levelled, ev.z_drift_max_m_levelled_final,
                    num(j["rss_mb_first_lap_end"]), num(j["rss_mb_last_lap_end"]),
                    j["peak_rss_mb"].get<double>());
        return kExitOk;
      }
      // One recording, the odometry once per mode over it (the same data for every mode).
      const double record_wall0 = wall_clock_s(), record_cpu0 = process_cpu_s();
      Progress rec_progress("record");
      rcfg.progress = [&](double f) { rec_progress.update(f); };
      const sim::Recording recording = sim::record_flight(world, path, vehicle, rcfg);
      rec_progress.done(std::to_string(recording.scans.size()) + " scans");
      const double record_wall_s = wall_clock_s() - record_wall0;
      const double record_cpu_s = process_cpu_s() - record_cpu0;
      double points = 0.0;
      for (const LidarScan& s : recording.scans) points += static_cast<double>(s.points.size());
      std::vector<io::TumPose> ref;
      ref.reserve(recording.ground_truth.size());
      for (const sim::GroundTruthPose& g : recording.ground_truth) ref.push_back({g.stamp_s, g.T_world_body});

      for (const std::string& mode : modes) {
        const double lio_wall0 = wall_clock_s(), lio_cpu0 = process_cpu_s();
        lio::Odometry odom(make_config(recording.vehicle, mode));
        lio::RunRecorder rec;
        RunStatus status;  // the same divergence rules as `earol lio`
        odom.set_scan_callback([&rec, &status, &odom](const lio::ScanResult& r, const OdometryState& s) {
          rec.record(r, s, odom.T_world_map(), odom.T_body_imu());
          status.record(r, s);
        });
        // A driver publishes a scan after its last point: interleave by scan end time.
        Progress progress("lio " + mode);
        std::size_t next_scan = 0;
        const std::size_t n_imu = recording.imu.size();
        for (std::size_t i = 0; i < n_imu; ++i) {
          const ImuSample& s = recording.imu[i];
          while (next_scan < recording.scans.size() &&
                 recording.scans[next_scan].end_stamp_s() <= s.stamp_s) {
            odom.push_scan(recording.scans[next_scan++]);
          }
          odom.push_imu(s);
          if (i % 200 == 0) progress.update(static_cast<double>(i) / n_imu);
        }
        progress.done(std::to_string(odom.stats().scans_processed) + " scans");
        status.finish(recording.imu.empty() ? 0.0 : recording.imu.back().stamp_s);

        const std::vector<io::TumPose> est = tum_poses(rec);
        EAROL_CHECK(est.size() >= 2, "the odometry (" << mode << ") produced " << est.size()
                                                      << " poses: nothing to evaluate");
        io::EvalConfig eval_config;
        eval_config.rest_s = rcfg.rest_s;
        const io::EvalResult ev = evaluate_lio_run(rec, ref, eval_config);

        nlohmann::json j = lio_stats_json(odom, rec);
        j["diverged"] = status.diverged() || rec.diverged();
        j["stop_reason"] = run_stop_reason("", status);
        j["scans_updated"] = status.scans_updated();
        j["longest_time_without_update_s"] = status.longest_time_without_update_s();
        describe_run(j, ev, mode);
        j.update(nees_json(rec, ref, eval_config));
        describe_mount(j, odom);
        j["points_per_scan_mean"] = recording.scans.empty() ? 0.0 : points / recording.scans.size();
        j["modes_on_recording"] = modes;
        j["record_wall_s"] = record_wall_s;
        j["record_cpu_s"] = record_cpu_s;
        j["lio_wall_s"] = wall_clock_s() - lio_wall0;
        j["lio_cpu_s"] = process_cpu_s() - lio_cpu0;

        const std::string out_dir = with_mode(o->out, mode);
        if (!out_dir.empty()) {
          std::filesystem::create_directories(out_dir);
          write_lio_outputs(out_dir, odom, rec);
          io::write_tum(out_dir + "/ground_truth.tum", ref);
          if (!o->no_bag && io::bag_support_available()) write_bag(out_dir + "/recording.bag", recording);
        }
        const std::string json_path = with_mode(o->json, mode);
        const std::filesystem::path json_dir = std::filesystem::path(json_path).parent_path();
        if (!json_dir.empty()) std::filesystem::create_directories(json_dir);
        write_json(json_path, j);
        std::printf("%s %s %s seed %llu: ate_rmse %.3f m, z_drift_max %.3f m, levelled %.3f m (by the last gravity %.3f m), "
                    "rpe %.2f %%, "
                    "%.2f ms/scan median, %d degenerate scans, tilt error %+.2f deg\n",
                    o->world_options.world.c_str(), o->mount.c_str(), mode.c_str(),
                    static_cast<unsigned long long>(o->seed), ev.ate_rmse_m, ev.z_drift_max_m,
                    ev.z_drift_max_m_levelled, ev.z_drift_max_m_levelled_final, ev.rpe_trans_pct, rec.ms_per_scan_median(), odom.stats().degenerate_scans,
                    j["tilt_error_deg"].get<double>());
      }
      return kExitOk;
    };
  });
}

}  // namespace earol::app
