// `earol bench paper --out DIR [--seeds 1-10] [--jobs N] [--quick] [--reuse] [--shard K/N]`: the three
// experiments of the paper's section VII over seeds, written as DIR/results.json and
// DIR/report.md (figures: scripts/paper_report.py with python3-matplotlib).
//
//   1. Indoor localization: roofless maze, returns above 1.5 m removed, 2 × 2 of mount
//      (tilted / upright) × odometry (earol / baseline) — `earol bench localization` runs.
//   2. Outdoor mapping: `earol sim --world outdoor --mission explore`; map accuracy = median
//      distance of the exported map points to the true surfaces of the simulator's world.
//   3. Dynamic target tracking: `earol sim --world maze --mission track` with the
//      perception-aware yaw (α = 0.3, β = 0.6, γ = 0.1, yaw::Config's defaults) and with the
//      differential yaw, same seed and route.
//
// Every run is a child process of this executable (`--jobs` of them at a time, longest
// first): each is a function of its seed alone (the flight stack's NMPC runs a fixed iteration
// count), so results.json is the same for given seeds whatever the load, --jobs or the order in
// which the runs finish; wall and CPU times go to DIR/timing.json. The four localization
// cells of a seed are two runs (one recording per mount, both odometry modes over it).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>


#include <Eigen/Geometry>

#include "app_common.hpp"
#include "bench_jobs.hpp"
#include "bench_shard.hpp"
#include "earol/core/error.hpp"
#include "earol/io/pcd.hpp"
#include "earol/sim/world.hpp"
#include "earol/yaw/tracking_metrics.hpp"

namespace earol::app {

namespace {

namespace fs = std::filesystem;

/// The paper's headline figures (section VII and the abstract), for the report's tables.
/// ψ_th of EAROL Eq. (T) (yaw::Config's default), for Σ T(ψ) of the report [deg].
constexpr double kTrackingDeadZoneDeg = 10.0;

struct PaperFigures {
  static constexpr double kTrackingCumulativeReductionPct = 81.0;
  static constexpr double kTrackingMaxReductionPct = 73.0;
  static constexpr double kEntropyImprovementPct = 22.0;
  static constexpr double kMaxAngleOffCenterPerceptionDeg = 32.0;     // "≤ 32°"
  static constexpr double kMaxAngleOffCenterDifferentialDeg = 120.0;  // "> 120°"
  static constexpr double kOutdoorMapErrorGoalM = 0.05;               // issue 11's goal
};

/// The steps of a track run's tracking_error.csv (written by `earol sim`); empty when the file
/// is missing (a failed run). Throws on a malformed line, naming the file and the line.
std::vector<yaw::TrackingStep> read_tracking_steps(const std::string& path) {
  std::vector<yaw::TrackingStep> steps;
  std::ifstream f(path);
  if (!f) return steps;
  std::string line;
  std::getline(f, line);  // header
  int n = 1;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty()) continue;
    yaw::TrackingStep s;
    int sight = 0, track = 0;
    if (std::sscanf(line.c_str(), "%lf,%lf,%d,%d", &s.t_s, &s.angle_deg, &sight, &track) != 4) {
      throw Error(path + ":" + std::to_string(n) + ": expected t_s,angle_off_center_deg,line_of_sight,true_track");
    }
    s.line_of_sight = sight != 0;
    s.true_track = track != 0;
    steps.push_back(s);
  }
  return steps;
}

/// Map accuracy: distances of the exported map points to the true surfaces of the world.
struct MapAccuracy {
  /// Median |signed distance| of the map points to the world's static surfaces (ground,
  /// primitives): what a map of the site should hold. Points left by the moving target count
  /// with their distance to the static surfaces, i.e. as map errors.
  double median_m = std::numeric_limits<double>::quiet_NaN();
  double p90_m = std::numeric_limits<double>::quiet_NaN();
  double within_5cm_pct = std::numeric_limits<double>::quiet_NaN();
  /// The same median over the points more than 0.3 m above the ground (walls, trees, ...):
  /// the flat ground is most of the map and the easiest surface.
  double median_above_ground_m = std::numeric_limits<double>::quiet_NaN();
  /// Points farther than 5 cm from every static surface but within 5 cm of a moving object
  /// at some time of the flight: the moving target's trail in the map [%].
  double moving_target_pct = std::numeric_limits<double>::quiet_NaN();
  /// The median with the moving objects' surfaces over the whole flight counted as true
  /// surfaces too (min over static and swept distances): what the trail changes.
  double median_incl_moving_m = std::numeric_limits<double>::quiet_NaN();
  std::size_t points = 0;
};

/// The static part of `world`: its ground and primitives, without the moving objects.
sim::World static_part(const sim::World& world) {
  EAROL_CHECK(world.voxel_count() == 0, "map accuracy: point-cloud worlds are not supported");
  sim::World s;
  s.info() = world.info();
  s.set_ground(world.ground());
  s.add(world.shapes());
  return s;
}

/// The moving objects of `world` placed every dt_s over [0, duration_s], with a bounding
/// radius each (|p − centre| − radius ≤ the shape's distance at p).
struct SweptShapes {
  std::vector<sim::Shape> shapes;
  std::vector<double> radius_m;
  Eigen::AlignedBox3d bounds;  ///< of all placed shapes' bounding spheres
  double lower_bound(const Eigen::Vector3d& p) const { return bounds.exteriorDistance(p); }
};

SweptShapes sweep_dynamics(const sim::World& world, double duration_s, double dt_s) {
  SweptShapes sw;
  for (std::size_t k = 0; k < world.dynamic_count(); ++k) {
    for (double t = 0.0; t <= duration_s + 1e-9; t += dt_s) {
      sim::Shape shape = world.dynamic_shape_at(k, t);
      const double r = shape.dims.norm();  // ≥ the farthest surface point from the frame origin
      const Eigen::Vector3d c = shape.T_world_shape.translation();
      sw.bounds.extend(Eigen::AlignedBox3d(c - Eigen::Vector3d::Constant(r), c + Eigen::Vector3d::Constant(r)));
      sw.shapes.push_back(shape);
      sw.radius_m.push_back(r);
    }
  }
  return sw;
}

/// Distance of p to the nearest swept shape, exact when below `cap` (else ≥ cap).
double swept_distance(const SweptShapes& sw, const Eigen::Vector3d& p, double cap) {
  double best = cap;
  if (sw.shapes.empty() || sw.lower_bound(p) >= best) return best;
  for (std::size_t i = 0; i < sw.shapes.size(); ++i) {
    if ((p - sw.shapes[i].T_world_shape.translation()).norm() - sw.radius_m[i] >= best) continue;
    best = std::min(best, std::abs(sim::shape_distance(sw.shapes[i], p)));
  }
  return best;
}

MapAccuracy map_accuracy(const sim::World& world, const std::string& pcd, double flight_duration_s) {
  MapAccuracy a;
  if (!fs::exists(pcd)) return a;
  const sim::World fixed = static_part(world);
  // The target moves at about 1 m/s: 0.02 s steps place it every 2 cm along its route.
  const SweptShapes swept = sweep_dynamics(world, std::max(0.0, flight_duration_s), 0.02);
  const std::vector<Eigen::Vector3f> points = io::read_pcd_points(pcd);
  std::vector<double> d, d_above, d_incl;
  d.reserve(points.size());
  d_incl.reserve(points.size());
  std::size_t on_target = 0;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d q = p.cast<double>();
    const double ds = std::abs(fixed.distance(q));
    d.push_back(ds);
    const double dm = swept_distance(swept, q, ds);
    d_incl.push_back(std::min(ds, dm));
    if (ds > 0.05 && dm <= 0.05) ++on_target;
    if (q.z() - world.ground().height_at(q.x(), q.y()) > 0.3) d_above.push_back(ds);
  }
  if (!d_above.empty()) a.median_above_ground_m = median(d_above);
  a.points = d.size();
  if (d.empty()) return a;
  a.median_m = median(d);
  a.median_incl_moving_m = median(d_incl);
  a.p90_m = percentile(d, 0.9);
  a.within_5cm_pct = 100.0 * static_cast<double>(std::count_if(d.begin(), d.end(), [](double x) { return x <= 0.05; })) /
                     static_cast<double>(d.size());
  a.moving_target_pct = 100.0 * static_cast<double>(on_target) / static_cast<double>(d.size());
  return a;
}

/// A map as x,y,z CSV for the figures (every k-th point, at most max_points).
void write_xyz_csv(const std::string& pcd, const std::string& csv, std::size_t max_points) {
  if (!fs::exists(pcd)) return;
  const std::vector<Eigen::Vector3f> points = io::read_pcd_points(pcd);
  const std::size_t stride = std::max<std::size_t>(1, (points.size() + max_points - 1) / max_points);
  std::FILE* f = std::fopen(csv.c_str(), "w");
  if (!f) throw Error("cannot write '" + csv + "'");
  std::fprintf(f, "x,y,z\n");
  for (std::size_t i = 0; i < points.size(); i += stride) {
    std::fprintf(f, "%.3f,%.3f,%.3f\n", points[i].x(), points[i].y(), points[i].z());
  }
  std::fclose(f);
}

struct Options {
  std::string out;
  std::string seeds = "1-10";
  int jobs = 2;
  bool quick = false;
  bool reuse = false;
  bool no_plots = false;
  std::string shard;  ///< --shard K/N
};

/// The experiments, their runs run (or this shard's, or collected from shards by `earol bench
/// merge`, as `driver` says), then results.json, timing.json and report.md from the runs' outputs.
int bench_paper(const Options& options, RunDriver& driver) {
  const Options* o = &options;
  const auto wall_start = std::chrono::steady_clock::now();
  const std::vector<std::uint64_t> seeds = parse_seeds(o->seeds);
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const std::string out = fs::absolute(o->out).lexically_normal().string();
  fs::create_directories(out + "/runs");
  fs::create_directories(out + "/figures");

  // --- The runs ---
  // Expected CPU time per run [s] (measured on the 2-core VM, seeds 1-2): only the order.
  constexpr double kCostOutdoor = 60.0, kCostTrack = 15.0, kCostLocalization = 12.0;
  const double load_at_start = load_average_1min();
  std::vector<Job> jobs;
  const std::vector<std::string> mounts = {"tilted", "upright"}, modes = {"earol", "baseline"};
  const std::vector<std::string> yaws = {"perception", "differential"};
  const std::size_t n_seeds = seeds.size();
  auto loc_name = [](const std::string& m, const std::string& o2, std::uint64_t s) {
    return "loc_" + m + "_" + o2 + "_s" + std::to_string(s);
  };
  auto track_name = [](const std::string& y, std::uint64_t s) { return "track_" + y + "_s" + std::to_string(s); };
  auto outdoor_name = [](std::uint64_t s) { return "outdoor_s" + std::to_string(s); };
  auto json_or_empty = [](const std::string& path) {
    return fs::exists(path) ? read_json(path) : nlohmann::json::object();
  };
  // Map accuracy of each outdoor run, computed by the worker that ran it.
  const sim::World outdoor_world = sim::World::builtin("outdoor");
  std::vector<MapAccuracy> map_acc(n_seeds);
  for (std::size_t i = 0; i < n_seeds; ++i) {
    const std::uint64_t s = seeds[i];
    Job j;
    j.name = outdoor_name(s);
    j.kind = "outdoor";
    j.cost = kCostOutdoor;
    j.dir = out + "/runs/" + j.name;
    j.command = "sim --world outdoor --mission explore --seed " + std::to_string(s) +
                " --out " + quote(j.dir) + " --no-plots" + (o->quick ? " --max-time 15" : "");
    const std::string dir = j.dir;
    const bool first = i == 0;
    j.after = [&outdoor_world, &map_acc, &json_or_empty, &out, dir, i, first] {
      const nlohmann::json summary = json_or_empty(dir + "/summary.json");
      map_acc[i] = map_accuracy(outdoor_world, dir + "/map.pcd", number_or_nan(summary, "sim_time_s"));
      if (first) write_xyz_csv(dir + "/map.pcd", out + "/figures/outdoor_map.csv", 200000);
    };
    jobs.push_back(j);
  }
  for (std::uint64_t s : seeds) {
    for (const std::string& y : yaws) {
      Job j;
      j.name = track_name(y, s);
      j.kind = "track";
      j.cost = kCostTrack;
      j.dir = out + "/runs/" + j.name;
      j.command = "sim --world maze --mission track --fixed-route --yaw " + y + " --seed " + std::to_string(s) +
                  " --out " + quote(j.dir) + " --no-plots" + (o->quick ? " --max-time 15" : "");
      jobs.push_back(j);
    }
  }
  // One recording per (mount, seed), both odometry modes over it: the same data for EAROL
  // and the baseline (as the separate runs of a seed recorded, bit for bit), recorded once.
  for (std::uint64_t s : seeds) {
    for (const std::string& m : mounts) {
      Job j;
      j.name = "loc_" + m + "_s" + std::to_string(s);
      j.kind = "localization";
      j.cost = kCostLocalization;
      j.dir = out + "/runs/" + j.name;
      const std::string mode_dir = out + "/runs/" + loc_name(m, "{mode}", s);
      // Maps and trajectories of the first seed for the paper's Fig. 3(d)/(e).
      const bool keep_map = s == seeds.front();
      j.command = "bench localization --world maze --crop-above-m 1.5 --mount " + m + " --mode earol,baseline" +
                  " --seed " + std::to_string(s) + " --json " + quote(mode_dir + "/result.json") +
                  (keep_map ? " --out " + quote(mode_dir) + " --no-bag" : "") + (o->quick ? " --duration-s 12" : "");
      if (keep_map) {
        const std::string key = m == "tilted" ? "tilted_earol" : "upright_baseline";
        const std::string dir = out + "/runs/" + loc_name(m, m == "tilted" ? "earol" : "baseline", s);
        j.after = [&out, key, dir] { write_xyz_csv(dir + "/map.pcd", out + "/figures/loc_map_" + key + ".csv", 200000); };
      }
      jobs.push_back(j);
    }
  }
  if (!run_or_collect(driver, jobs, out, out + "/runs", exe, o->jobs, o->reuse, "bench paper")) {
    return driver.shard_exit_code;
  }
  const double runs_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::vector<std::string> failed_runs;
  for (const Job& j : jobs) {
    if (j.exit_code != 0 && j.exit_code != 1) failed_runs.push_back(j.name + " (exit " + std::to_string(j.exit_code) + ")");
  }

  // --- 1. Indoor localization ---
  nlohmann::json loc = nlohmann::json::object();
  std::map<std::string, Stat> loc_ate, loc_z;
  double loc_record_cpu_s = 0.0, loc_lio_cpu_s = 0.0;
  for (const std::string& m : mounts) {
    for (const std::string& md : modes) {
      std::vector<double> ate, z;
      for (std::uint64_t s : seeds) {
        const nlohmann::json r = json_or_empty(out + "/runs/" + loc_name(m, md, s) + "/result.json");
        ate.push_back(number_or_nan(r, "ate_rmse_m"));
        z.push_back(number_or_nan(r, "z_drift_max_m"));
        const double rec_cpu = number_or_nan(r, "record_cpu_s"), lio_cpu = number_or_nan(r, "lio_cpu_s");
        if (md == modes.front() && std::isfinite(rec_cpu)) loc_record_cpu_s += rec_cpu;
        if (std::isfinite(lio_cpu)) loc_lio_cpu_s += lio_cpu;
      }
      const std::string key = m + "_" + md;
      loc_ate[key] = stat_of(ate);
      loc_z[key] = stat_of(z);
      loc[key] = {{"ate_rmse_m", stat_json(loc_ate[key])}, {"z_drift_max_m", stat_json(loc_z[key])}};
    }
  }

  // --- 2. Outdoor mapping ---
  std::vector<double> map_median, map_above, map_p90, map_within, map_moving, map_incl, od_ate, od_z,
      od_success, od_collisions, od_rtf;
  for (std::size_t i = 0; i < n_seeds; ++i) {
    const std::string dir = out + "/runs/" + outdoor_name(seeds[i]);
    const MapAccuracy& a = map_acc[i];
    map_median.push_back(a.median_m);
    map_above.push_back(a.median_above_ground_m);
    map_p90.push_back(a.p90_m);
    map_within.push_back(a.within_5cm_pct);
    map_moving.push_back(a.moving_target_pct);
    map_incl.push_back(a.median_incl_moving_m);
    const nlohmann::json r = json_or_empty(dir + "/summary.json");
    od_ate.push_back(number_or_nan(r, "ate_rmse_m"));
    od_z.push_back(number_or_nan(r, "z_drift_max_m"));
    od_rtf.push_back(number_or_nan(r, "realtime_factor"));
    od_success.push_back(r.contains("success") ? (r["success"].get<bool>() ? 1.0 : 0.0) : std::nan(""));
    od_collisions.push_back(number_or_nan(r, "collisions"));
  }
  const Stat map_err = stat_of(map_median);
  nlohmann::json outdoor = {{"map_error_median_m", stat_json(map_err)},
                            {"map_error_p90_m", stat_json(stat_of(map_p90))},
                            {"map_error_median_above_ground_m", stat_json(stat_of(map_above))},
                            {"map_points_within_5cm_pct", stat_json(stat_of(map_within))},
                            {"map_points_moving_target_pct", stat_json(stat_of(map_moving))},
                            {"map_error_median_incl_moving_target_m", stat_json(stat_of(map_incl))},
                            {"ate_rmse_m", stat_json(stat_of(od_ate))},
                            {"z_drift_max_m", stat_json(stat_of(od_z))},
                            {"success", stat_json(stat_of(od_success))},
                            {"collisions", stat_json(stat_of(od_collisions))}};

  // --- 3. Dynamic target tracking ---
  std::map<std::string, std::vector<double>> tr;
  std::vector<std::uint64_t> incomparable_seeds;
  for (std::uint64_t s : seeds) {
    const nlohmann::json p = json_or_empty(out + "/runs/" + track_name("perception", s) + "/summary.json");
    const nlohmann::json d = json_or_empty(out + "/runs/" + track_name("differential", s) + "/summary.json");
    for (const char* k : {"tracking_visible_pct", "ring_detected_pct", "detection_precision_pct",
                          "detection_recall_pct", "phantom_tracks_confirmed", "acquire_latency_s",
                          "final_global_entropy_bits", "mean_global_entropy_bits", "final_observable_entropy_bits",
                          "mean_observable_entropy_bits", "entropy_observable_cells", "entropy_new_observed_cells",
                          "ate_rmse_m", "z_drift_max_m", "collisions"}) {
      tr[std::string(k) + "_perception"].push_back(number_or_nan(p, k));
      tr[std::string(k) + "_differential"].push_back(number_or_nan(d, k));
    }
    for (const auto* pair : {&p, &d}) {
      tr[std::string("success_") + (pair == &p ? "perception" : "differential")].push_back(
          pair->contains("success") ? ((*pair)["success"].get<bool>() ? 1.0 : 0.0) : std::nan(""));
    }
    // Both runs fly the same fixed route at the same times with the target moving the same
    // way, so they are counted over the same steps: from the first true acquisition of
    // either run, where both runs have the ring in line of sight within the modelled range.
    std::vector<yaw::TrackingStep> sp = read_tracking_steps(out + "/runs/" + track_name("perception", s) + "/tracking_error.csv");
    std::vector<yaw::TrackingStep> sd = read_tracking_steps(out + "/runs/" + track_name("differential", s) + "/tracking_error.csv");
    const double t_acq = std::fmin(yaw::first_true_track_s(sp), yaw::first_true_track_s(sd));  // fmin ignores one NaN
    yaw::share_line_of_sight(sp, sd);
    const yaw::WindowedTracking wp = yaw::windowed_tracking(sp, t_acq, kTrackingDeadZoneDeg);
    const yaw::WindowedTracking wd = yaw::windowed_tracking(sd, t_acq, kTrackingDeadZoneDeg);
    const bool acquired = std::isfinite(t_acq);
    auto windowed = [acquired](double v) { return acquired ? v : std::numeric_limits<double>::quiet_NaN(); };
    tr["first_true_acquisition_s"].push_back(windowed(t_acq));
    for (const auto& [mode, w] : {std::pair<const char*, const yaw::WindowedTracking*>{"perception", &wp},
                                  std::pair<const char*, const yaw::WindowedTracking*>{"differential", &wd}}) {
      tr[std::string("tracking_cumulative_deg_") + mode].push_back(windowed(w->cumulative_deg));
      tr[std::string("tracking_max_deg_") + mode].push_back(windowed(w->max_deg));
      tr[std::string("tracking_t_sum_") + mode].push_back(windowed(w->t_sum));
      tr[std::string("tracking_mean_deg_") + mode].push_back(windowed(w->mean_deg));
      tr[std::string("tracking_line_of_sight_pct_") + mode].push_back(windowed(w->line_of_sight_pct));
      tr[std::string("tracking_counted_steps_") + mode].push_back(windowed(static_cast<double>(w->counted_steps)));
    }
    // Per-seed reductions vs the differential baseline, only when both runs completed the
    // route and the target was acquired (--quick cuts both runs at the same time).
    const bool both = acquired && (o->quick || (p.value("success", false) && d.value("success", false)));
    if (!both) incomparable_seeds.push_back(s);
    auto only_both = [both](double v) { return both ? v : std::numeric_limits<double>::quiet_NaN(); };
    tr["cumulative_reduction_pct"].push_back(only_both(reduction_pct(wp.cumulative_deg, wd.cumulative_deg)));
    tr["max_reduction_pct"].push_back(only_both(reduction_pct(wp.max_deg, wd.max_deg)));
    tr["t_sum_reduction_pct"].push_back(only_both(reduction_pct(wp.t_sum, wd.t_sum)));
    tr["entropy_improvement_final_pct"].push_back(only_both(reduction_pct(
        number_or_nan(p, "final_observable_entropy_bits"), number_or_nan(d, "final_observable_entropy_bits"))));
    tr["entropy_improvement_mean_pct"].push_back(only_both(reduction_pct(
        number_or_nan(p, "mean_observable_entropy_bits"), number_or_nan(d, "mean_observable_entropy_bits"))));
    tr["entropy_improvement_whole_grid_final_pct"].push_back(only_both(reduction_pct(
        number_or_nan(p, "final_global_entropy_bits"), number_or_nan(d, "final_global_entropy_bits"))));
  }
  std::map<std::string, Stat> ts;
  nlohmann::json tracking = nlohmann::json::object();
  for (const auto& [k, v] : tr) {
    ts[k] = stat_of(v);
    tracking[k] = stat_json(ts[k]);
  }

  // --- results.json: the headline fields (means over seeds), then every item ---
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  nlohmann::json results;
  results["tracking_cumulative_reduction_pct"] = finite_or_null(ts["cumulative_reduction_pct"].mean);
  results["tracking_max_reduction_pct"] = finite_or_null(ts["max_reduction_pct"].mean);
  results["entropy_improvement_pct"] = finite_or_null(ts["entropy_improvement_final_pct"].mean);
  results["max_angle_off_center_deg_perception"] = finite_or_null(ts["tracking_max_deg_perception"].mean);
  results["max_angle_off_center_deg_differential"] = finite_or_null(ts["tracking_max_deg_differential"].mean);
  results["tracking_line_of_sight_pct"] = finite_or_null(ts["tracking_line_of_sight_pct_perception"].mean);
  results["entropy_observable_cells"] = finite_or_null(ts["entropy_observable_cells_perception"].mean);
  {
    long positive = 0, seeds_compared = 0;
    for (double v : tr["cumulative_reduction_pct"]) {
      if (std::isfinite(v)) ++seeds_compared;
      if (std::isfinite(v) && v > 0.0) ++positive;
    }
    results["tracking_seeds_positive_reduction"] = positive;
    results["tracking_seeds_compared"] = seeds_compared;
  }
  results["z_drift_max_m_tilted_earol"] = finite_or_null(loc_z["tilted_earol"].mean);
  results["z_drift_max_m_upright_baseline"] = finite_or_null(loc_z["upright_baseline"].mean);
  results["outdoor_map_error_median_m"] = finite_or_null(map_err.mean);
  results["items"] = {{"localization", loc}, {"outdoor", outdoor}, {"tracking", tracking}};
  results["paper"] = {{"tracking_cumulative_reduction_pct", PaperFigures::kTrackingCumulativeReductionPct},
                      {"tracking_max_reduction_pct", PaperFigures::kTrackingMaxReductionPct},
                      {"entropy_improvement_pct", PaperFigures::kEntropyImprovementPct},
                      {"max_angle_off_center_deg_perception_at_most", PaperFigures::kMaxAngleOffCenterPerceptionDeg},
                      {"max_angle_off_center_deg_differential_above", PaperFigures::kMaxAngleOffCenterDifferentialDeg},
                      {"z_drift", "near zero (tilted EAROL)"},
                      {"outdoor_map_error_median_m_goal", PaperFigures::kOutdoorMapErrorGoalM}};
  results["definitions"] = {
      {"tracking_cumulative_reduction_pct", "per seed 100(1 - Σ angle_perception / Σ angle_differential), angle = horizontal bearing of the true ring off the body forward axis (true pose) per 50 Hz control step; both runs fly the same fixed route at the same times and are counted over the same steps: from the first true acquisition of either run (reported track within 1 m of the ring), over the steps at which both runs have the ring in line of sight of the sensor (ray cast against the true static world) and within the detector's modelled range; mean over seeds"},
      {"tracking_max_reduction_pct", "per seed 100(1 - max angle_perception / max angle_differential) over the same window; mean over seeds"},
      {"max_angle_off_center_deg_perception", "mean over seeds of the largest angle over the window"},
      {"tracking_line_of_sight_pct", "steps counted / steps from the first true acquisition on, perception runs; mean over seeds"},
      {"entropy_improvement_pct", "per seed relative reduction of the final entropy Σ H(p) (unknown = 1 bit, no attenuation) over the cells of the fixed 0.2 m global grid that some yaw could observe along the route (above the ground, below the crop, within the LiDAR's range and in line of sight of a route point in the true world) vs differential yaw; mean over seeds. Run-mean: items.tracking.entropy_improvement_mean_pct; over the whole grid: items.tracking.entropy_improvement_whole_grid_final_pct"},
      {"entropy_observable_cells", "number of those cells (mean over seeds; the route is the same for every seed)"},
      {"z_drift_max_m", "max |z_est - z_true| after SE(3)-free alignment of io::evaluate_trajectory; roofless maze, returns above 1.5 m removed"},
      {"outdoor_map_error_median_m", "median |signed distance| of the exported LIO map points to the simulator world's static true surfaces (ground and primitives, exact closed-form distances); the moving target is not a surface of the map, so points of its trail count with their distance to the static surfaces (items.outdoor.map_points_moving_target_pct, and map_error_median_incl_moving_target_m with the target's surfaces over the whole flight as true surfaces too); mean over seeds"}};
  // Nothing here depends on the machine, its load or --jobs: the same seeds give the same
  // file. Times are in timing.json.
  results["seeds"] = seeds;
  results["quick"] = o->quick;
  results["failed_runs"] = failed_runs;
  results["tracking_seeds_not_compared"] = incomparable_seeds;
  nlohmann::json run_list = nlohmann::json::array();
  for (const Job& j : jobs) run_list.push_back({{"name", j.name}, {"exit_code", j.exit_code}});
  results["runs"] = run_list;
  write_json(out + "/results.json", results);

  // --- timing.json: where the time went (wall and CPU per kind of run) ---
  nlohmann::json timing;
  double run_wall_sum = 0.0, run_cpu_sum = 0.0;
  {
    std::map<std::string, std::vector<const Job*>> by_kind;
    for (const Job& j : jobs) by_kind[j.kind].push_back(&j);
    nlohmann::json kinds = nlohmann::json::object();
    for (const auto& [kind, list] : by_kind) {
      double wall = 0.0, cpu = 0.0, wall_max = 0.0, rss_max = 0.0;
      for (const Job* j : list) {
        wall += j->wall_s;
        cpu += j->cpu_s;
        wall_max = std::max(wall_max, j->wall_s);
        rss_max = std::max(rss_max, j->max_rss_mb);
      }
      run_wall_sum += wall;
      run_cpu_sum += cpu;
      kinds[kind] = {{"runs", list.size()}, {"wall_s_sum", wall}, {"cpu_s_sum", cpu},
                     {"cpu_s_mean", cpu / static_cast<double>(list.size())}, {"wall_s_max", wall_max},
                     {"max_rss_mb", rss_max}};
    }
    kinds["localization"]["record_cpu_s_sum"] = loc_record_cpu_s;
    kinds["localization"]["lio_cpu_s_sum"] = loc_lio_cpu_s;
    timing["by_kind"] = kinds;
    nlohmann::json runs = nlohmann::json::array();
    for (const Job& j : jobs) {
      runs.push_back({{"name", j.name}, {"kind", j.kind}, {"wall_s", j.wall_s}, {"cpu_s", j.cpu_s},
                      {"max_rss_mb", j.max_rss_mb}, {"reused", j.reused}});
    }
    timing["runs"] = runs;
  }
  timing["jobs"] = o->jobs;
  timing["hardware_threads"] = std::thread::hardware_concurrency();
  timing["load_average_1min_start"] = finite_or_null(load_at_start);
  timing["load_average_1min_after_runs"] = finite_or_null(load_average_1min());
  timing["runs_wall_s"] = runs_wall_s;
  timing["aggregation_wall_s"] = wall_s - runs_wall_s;
  timing["runs_wall_s_sum"] = run_wall_sum;
  timing["runs_cpu_s_sum"] = run_cpu_sum;
  timing["outdoor_realtime_factor"] = stat_json(stat_of(od_rtf));
  timing["reused_runs_keep_their_original_times"] = o->reuse;
  timing["wall_time_s"] = wall_s;
  write_json(out + "/timing.json", timing);

  // --- report.md ---
  std::ostringstream md;
  auto f1 = [](double v, int d) {
    if (!std::isfinite(v)) return std::string("n/a");
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", d, v);
    return std::string(b);
  };
  md << "# EAROL paper experiments, reproduced in simulation\n\n";
  if (o->quick) {
    md << "> **QUICK MODE — shortened runs (12 s localization, 15 s tracking, 15 s outdoor). These are "
          "smoke-test numbers, NOT the paper's experiments; do not compare them with the paper.**\n\n";
  }
  if (driver.mode == RunDriver::Mode::kMerge) {
    md << "Merged by `earol bench merge` from " << driver.shards.size() << " shards of `earol bench paper --seeds "
       << o->seeds << (o->quick ? " --quick" : "") << " --shard K/" << driver.shards.front().shard.count << "`; seeds";
  } else {
    md << "Generated by `earol bench paper --out " << o->out << " --seeds " << o->seeds << " --jobs " << o->jobs
       << (o->quick ? " --quick" : "") << "` in " << f1(wall_s / 60.0, 1) << " min; seeds";
  }
  for (std::uint64_t s : seeds) md << " " << s;
  md << ". Every figure is mean ± sample std over the seeds (per-seed values in results.json). "
        "No parameter was tuned to match the paper.\n\n";
  if (!failed_runs.empty()) {
    md << "**Runs that did not complete** (left out of the means):";
    for (const std::string& f : failed_runs) md << " " << f;
    md << "\n\n";
  }
  auto verdict = [](bool ok) { return ok ? "agrees" : "**disagrees**"; };
  const Stat& cr = ts["cumulative_reduction_pct"];
  const Stat& mr = ts["max_reduction_pct"];
  const Stat& er = ts["entropy_improvement_final_pct"];
  const Stat& mp = ts["tracking_max_deg_perception"];
  const Stat& mdf = ts["tracking_max_deg_differential"];
  md << "## Headline comparisons\n\n| figure | simulation | paper | verdict |\n|---|---|---|---|\n";
  md << "| tracking error reduction, cumulative (Σ angle off FOV centre) | " << pm(cr, 1) << " % | 81 % | "
     << verdict(std::isfinite(cr.mean) && cr.mean >= 60.0) << " (≥ 60 %) |\n";
  md << "| tracking error reduction, maximum | " << pm(mr, 1) << " % | 73 % | "
     << verdict(std::isfinite(mr.mean) && mr.mean >= 50.0) << " (≥ 50 %) |\n";
  md << "| perception improvement, final global entropy | " << pm(er, 2) << " % | 22 % | "
     << verdict(std::isfinite(er.mean) && er.mean >= 11.0) << " (≥ 11 %) |\n";
  md << "| perception improvement, run-mean global entropy | " << pm(ts["entropy_improvement_mean_pct"], 2)
     << " % | 22 % | " << verdict(std::isfinite(ts["entropy_improvement_mean_pct"].mean) && ts["entropy_improvement_mean_pct"].mean >= 11.0)
     << " (≥ 11 %) |\n";
  md << "| max angle off FOV centre, perception-aware yaw | " << pm(mp, 1) << "° | ≤ 32° | "
     << verdict(std::isfinite(mp.mean) && mp.mean <= 32.0) << " (≤ 32°) |\n";
  md << "| max angle off FOV centre, differential yaw | " << pm(mdf, 1) << "° | > 120° | "
     << verdict(std::isfinite(mdf.mean) && mdf.mean > 120.0) << " (> 120°) |\n";
  md << "| vertical drift, tilted mount + EAROL LIO (max abs Δz) | " << pm(loc_z["tilted_earol"], 3)
     << " m | near zero | " << verdict(std::isfinite(loc_z["tilted_earol"].mean) && loc_z["tilted_earol"].mean <= 0.05) << " (≤ 0.05 m) |\n";
  md << "| vertical drift, upright mount + baseline LIO | " << pm(loc_z["upright_baseline"], 3)
     << " m | drifts (Fig. 3) | " << verdict(std::isfinite(loc_z["upright_baseline"].mean) && std::isfinite(loc_z["tilted_earol"].mean) &&
                                          loc_z["upright_baseline"].mean > loc_z["tilted_earol"].mean) << " (larger than tilted EAROL) |\n";
  md << "| outdoor map accuracy (median point-to-surface distance) | " << pm(map_err, 3) << " m | — (issue goal ≤ 0.05 m) | "
     << verdict(std::isfinite(map_err.mean) && map_err.mean <= 0.05) << " (≤ 0.05 m) |\n\n";
  md << "The verdict is the plain threshold in brackets on the mean over seeds (the paper's bound, or about "
        "three quarters of its reduction, half for the entropy); where it says **disagrees** the simulation "
        "does not reproduce the paper's claim.\n\n";

  md << "## 1. Indoor localization (roofless maze, returns above 1.5 m removed)\n\n"
        "| mount | odometry | ATE RMSE [m] | max vertical drift [m] |\n|---|---|---|---|\n";
  for (const std::string& m : mounts) {
    for (const std::string& mdd : modes) {
      md << "| " << m << " | " << mdd << " | " << pm(loc_ate[m + "_" + mdd], 3) << " | " << pm(loc_z[m + "_" + mdd], 3) << " |\n";
    }
  }
  md << "\nThe recorded flight is `sim::FlightPath::builtin(\"maze\", seed)` flown kinematically "
        "(`earol bench localization`); the odometry never controls the vehicle here.\n\n"
        "![maps](figures/fig3_maps.png)\n\n";

  md << "## 2. Outdoor mapping (60 m `outdoor` world, closed loop)\n\n| figure | value |\n|---|---|\n";
  md << "| map error, median point-to-surface [m] | " << pm(map_err, 3) << " |\n";
  md << "| map error, 90th percentile [m] | " << pm(stat_of(map_p90), 3) << " |\n";
  md << "| map error, median over points > 0.3 m above the ground [m] | " << pm(stat_of(map_above), 3) << " |\n";
  md << "| map points within 5 cm [%] | " << pm(stat_of(map_within), 1) << " |\n";
  md << "| map points on the moving target's trail [%] | " << pm(stat_of(map_moving), 2) << " |\n";
  md << "| map error, median with the moving target's surfaces counted as true [m] | " << pm(stat_of(map_incl), 3) << " |\n";
  md << "| ATE RMSE [m] | " << pm(stat_of(od_ate), 3) << " |\n";
  md << "| max vertical drift [m] | " << pm(stat_of(od_z), 3) << " |\n";
  md << "| missions completed (landed, no collision) | " << pm(stat_of(od_success), 2) << " |\n";
  md << "| collisions per run | " << pm(stat_of(od_collisions), 2) << " |\n\n";
  md << "The map error is the distance of each exported map point to the nearest static true surface of "
        "the simulator's world (ground, containers, walls, trees, rings; closed-form, exact) — the world's "
        "own `distance()` without its moving objects: the target vehicle is not part of the site, so the "
        "points it leaves in the map count as errors (the trail row gives their share).\n\n";
  md << "![outdoor](figures/fig4_outdoor.png)\n\n";

  md << "## 3. Dynamic target tracking (maze, one fixed route, α = 0.3, β = 0.6, γ = 0.1)\n\n"
        "| figure | perception-aware | differential | reduction [%] |\n|---|---|---|---|\n";
  md << "| cumulative angle off FOV centre [deg·steps] | " << pm(ts["tracking_cumulative_deg_perception"], 0) << " | "
     << pm(ts["tracking_cumulative_deg_differential"], 0) << " | " << pm(cr, 1) << " |\n";
  md << "| maximum angle off FOV centre [deg] | " << pm(mp, 1) << " | " << pm(mdf, 1) << " | " << pm(mr, 1) << " |\n";
  md << "| Σ T(ψ) with the 10° dead zone | " << pm(ts["tracking_t_sum_perception"], 1) << " | "
     << pm(ts["tracking_t_sum_differential"], 1) << " | " << pm(ts["t_sum_reduction_pct"], 1) << " |\n";
  md << "| mean angle off FOV centre [deg] | " << pm(ts["tracking_mean_deg_perception"], 1) << " | "
     << pm(ts["tracking_mean_deg_differential"], 1) << " | |\n";
  md << "| steps counted (line of sight, in range) | " << pm(ts["tracking_counted_steps_perception"], 0) << " | "
     << pm(ts["tracking_counted_steps_differential"], 0) << " | |\n";
  md << "| line-of-sight share after acquisition [%] | " << pm(ts["tracking_line_of_sight_pct_perception"], 1) << " | "
     << pm(ts["tracking_line_of_sight_pct_differential"], 1) << " | |\n";
  md << "| of those steps, the tilted MID360 sees the target [%] | " << pm(ts["tracking_visible_pct_perception"], 1) << " | "
     << pm(ts["tracking_visible_pct_differential"], 1) << " | |\n";
  md << "| first true acquisition (either run) [s] | " << pm(ts["first_true_acquisition_s"], 2) << " | | |\n";
  md << "| detection precision [%] | " << pm(ts["detection_precision_pct_perception"], 1) << " | "
     << pm(ts["detection_precision_pct_differential"], 1) << " | |\n";
  md << "| detection recall [%] | " << pm(ts["detection_recall_pct_perception"], 1) << " | "
     << pm(ts["detection_recall_pct_differential"], 1) << " | |\n";
  md << "| phantom tracks confirmed | " << pm(ts["phantom_tracks_confirmed_perception"], 2) << " | "
     << pm(ts["phantom_tracks_confirmed_differential"], 2) << " | |\n";
  md << "| final entropy of the observable cells [bit] | " << pm(ts["final_observable_entropy_bits_perception"], 0) << " | "
     << pm(ts["final_observable_entropy_bits_differential"], 0) << " | " << pm(er, 2) << " |\n";
  md << "| run-mean entropy of the observable cells [bit] | " << pm(ts["mean_observable_entropy_bits_perception"], 0) << " | "
     << pm(ts["mean_observable_entropy_bits_differential"], 0) << " | " << pm(ts["entropy_improvement_mean_pct"], 2) << " |\n";
  md << "| observable cells / newly observed | " << pm(ts["entropy_observable_cells_perception"], 0) << " / "
     << pm(ts["entropy_new_observed_cells_perception"], 0) << " | " << pm(ts["entropy_observable_cells_differential"], 0)
     << " / " << pm(ts["entropy_new_observed_cells_differential"], 0) << " | |\n";
  md << "| final entropy of the whole grid [bit] | " << pm(ts["final_global_entropy_bits_perception"], 0) << " | "
     << pm(ts["final_global_entropy_bits_differential"], 0) << " | " << pm(ts["entropy_improvement_whole_grid_final_pct"], 2) << " |\n";
  md << "| missions completed | " << pm(ts["success_perception"], 2) << " | " << pm(ts["success_differential"], 2) << " | |\n";
  md << "| ATE RMSE [m] | " << pm(ts["ate_rmse_m_perception"], 3) << " | " << pm(ts["ate_rmse_m_differential"], 3) << " | |\n\n";
  md << "Definitions (docs/paper-notes.md): the route through the mission goals is planned once on the true world "
        "and flown as the same position reference at the same times in both runs (odometry in the loop); "
        "only the yaw source differs, and the target vehicle moves the same way in time. The angle is the "
        "true ring's horizontal bearing off the body's forward axis on the true pose, every 50 Hz control "
        "step; both runs of a seed are counted over the same steps: from the first true acquisition of "
        "either run, where both runs have the ring in line of sight of the sensor (a ray cast against the true world) "
        "and within the detector's modelled range. Reductions are per seed, then averaged. The entropy is "
        "Σ H(p) over the cells of the fixed 0.2 m global grid that some yaw could observe along the route "
        "(unknown = 1 bit, no e^(−R) attenuation); the whole grid's figure is given for comparison.\n\n"
        "![entropy over steps](figures/fig5_entropy.png)\n\n![entropy images](figures/fig5_entropy_images.png)\n\n"
        "![tracking error](figures/fig6_tracking_error.png)\n\n";
  if (!incomparable_seeds.empty()) {
    md << "Seeds left out of the reductions because one of the two runs did not complete the route "
          "(time limit or failsafe) or neither run acquired the target:";
    for (std::uint64_t sd : incomparable_seeds) md << " " << sd;
    md << ". Their raw figures are still in the per-mode rows above and in results.json.\n\n";
  }
  md << "## Where the simulation disagrees with the paper\n\n";
  std::vector<std::string> notes;
  if (!(std::isfinite(cr.mean) && cr.mean >= 60.0) || !(std::isfinite(mr.mean) && mr.mean >= 50.0)) {
    notes.push_back("Tracking: the perception-aware yaw does not reduce the tracking error as much as in the paper "
                    "(cumulative " + pm(cr, 1) + " % vs 81 %, maximum " + pm(mr, 1) + " % vs 73 %). Detection "
                    "recall on the perception runs was " + pm(ts["detection_recall_pct_perception"], 1) +
                    " % with " + pm(ts["detection_precision_pct_perception"], 1) + " % precision; without a "
                    "confirmed track the entropy term steers the yaw.");
  }
  if (!(std::isfinite(er.mean) && er.mean >= 11.0)) {
    notes.push_back("Perception: the final entropy of the observable cells differs by " + pm(er, 2) +
                    " % instead of 22 % (benchmarks/RESULTS.md discusses why).");
  }
  if (!(std::isfinite(mp.mean) && mp.mean <= 32.0)) notes.push_back("The target strays more than 32° off the FOV centre with the perception-aware yaw (" + pm(mp, 1) + "°).");
  if (!(std::isfinite(mdf.mean) && mdf.mean > 120.0)) notes.push_back("The differential yaw keeps the target within 120° (" + pm(mdf, 1) + "°): the route geometry differs from the paper's.");
  if (!(std::isfinite(loc_z["tilted_earol"].mean) && loc_z["tilted_earol"].mean <= 0.05)) {
    notes.push_back("Vertical drift of the tilted EAROL LIO is " + pm(loc_z["tilted_earol"], 3) + " m, not near zero.");
  }
  if (!(std::isfinite(map_err.mean) && map_err.mean <= 0.05)) notes.push_back("Outdoor map error " + pm(map_err, 3) + " m exceeds the 5 cm goal.");
  if (notes.empty()) notes.push_back("No headline figure disagrees beyond the thresholds above.");
  for (const std::string& n : notes) md << "- " << n << "\n";
  md << "\n## Time (timing.json; the only part of this report that depends on the machine)\n\n"
     << std::thread::hardware_concurrency() << " hardware threads, " << o->jobs << " jobs, load average "
     << f1(load_at_start, 1) << " at the start; " << f1(wall_s, 0) << " s wall before the figures, of which "
     << f1(runs_wall_s, 0) << " s for the runs; the runs' own CPU times sum to " << f1(run_cpu_sum, 0)
     << " s and their wall times to " << f1(run_wall_sum, 0) << " s"
     << (o->reuse ? " (reused runs keep their original times)" : "") << ".\n\n| runs | count | CPU [s] | wall [s] |\n|---|---|---|---|\n";
  for (const auto& [kind, t] : timing["by_kind"].items()) {
    md << "| " << kind << " | " << t["runs"].get<int>() << " | " << f1(t["cpu_s_sum"].get<double>(), 0) << " | "
       << f1(t["wall_s_sum"].get<double>(), 0) << " |\n";
  }
  {
    std::ofstream f(out + "/report.md");
    EAROL_CHECK(f.good(), "cannot write '" << out << "/report.md'");
    f << md.str();
  }
  if (!o->no_plots) {
    const auto plots_start = std::chrono::steady_clock::now();
    const char* src = std::getenv("EAROL_SOURCE_DIR");
    const std::string script = std::string(src ? src : EAROL_SOURCE_DIR) + "/scripts/paper_report.py";
    const std::string command = "/usr/bin/python3 " + quote(script) + " " + quote(out) + " > " +
                                quote(out + "/figures/plot_log.txt") + " 2>&1";
    if (std::system(command.c_str()) != 0) {
      std::fprintf(stderr, "earol bench paper: figures failed (see %s/figures/plot_log.txt)\n", out.c_str());
    }
    timing["figures_wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - plots_start).count();
    timing["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    write_json(out + "/timing.json", timing);
  }
  std::printf("%s/results.json: tracking reduction cumulative %s %%, max %s %%; entropy %s %%; max off-centre "
              "%s° vs %s°; z drift tilted-earol %s m, upright-baseline %s m; outdoor map error %s m (%.0f s)\n",
              out.c_str(), f1(cr.mean, 1).c_str(), f1(mr.mean, 1).c_str(), f1(er.mean, 2).c_str(),
              f1(mp.mean, 1).c_str(), f1(mdf.mean, 1).c_str(), f1(loc_z["tilted_earol"].mean, 3).c_str(),
              f1(loc_z["upright_baseline"].mean, 3).c_str(), f1(map_err.mean, 3).c_str(), wall_s);
  return failed_runs.empty() ? kExitOk : kExitFailure;
}

/// What defines the figures of a sweep: the options its shards must share.
nlohmann::json paper_options_json(const Options& o) {
  return {{"seeds", parse_seeds(o.seeds)}, {"quick", o.quick}};
}

}  // namespace

void add_bench_paper_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* bench = subcommand_group(app, "bench", "Benchmarks and experiments");
  CLI::App* cmd = bench->add_subcommand("paper", "The paper's three experiments over seeds: results.json + report.md");
  auto o = std::make_shared<Options>();
  cmd->add_option("--out", o->out, "output folder (report.md, results.json, figures/, runs/)")->required();
  cmd->add_option("--seeds", o->seeds, "seeds, e.g. 1-10 or 1,3,5")->capture_default_str();
  cmd->add_option("--jobs", o->jobs, "runs at a time (child processes)")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_flag("--quick", o->quick,
                "shortened runs (12 s localization, 15 s tracking, 15 s outdoor): a smoke test, "
                "labelled as such in the report — not the paper's experiments");
  cmd->add_flag("--reuse", o->reuse, "reuse runs already completed in DIR/runs with the same command");
  cmd->add_flag("--no-plots", o->no_plots, "skip the figures (scripts/paper_report.py)");
  add_shard_option(cmd, o->shard);
  cmd->callback([&runner, o] {
    runner.run = [o] {
      RunDriver driver = RunDriver::for_command("paper", paper_options_json(*o), o->shard);
      return bench_paper(*o, driver);
    };
  });
}

int merge_bench_paper(RunDriver& driver, const std::string& out, bool no_plots) {
  Options o;
  o.out = out;
  o.seeds.clear();
  for (const auto& s : driver.options.at("seeds")) o.seeds += (o.seeds.empty() ? "" : ",") + std::to_string(s.get<std::uint64_t>());
  o.quick = driver.options.at("quick").get<bool>();
  o.jobs = driver.merge_jobs;
  o.no_plots = no_plots;
  return bench_paper(o, driver);
}

}  // namespace earol::app
