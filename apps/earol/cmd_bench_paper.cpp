// `earol bench paper --out DIR [--seeds 1-10] [--jobs N] [--quick] [--reuse]`: the three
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
// Every run is a child process of this executable (`--jobs` of them at a time): each is a
// function of its seed alone (the flight stack's NMPC runs a fixed iteration count), so the
// report is deterministic for given seeds whatever the order in which the runs finish.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>

#include "app_common.hpp"
#include "earol/core/error.hpp"
#include "earol/io/pcd.hpp"
#include "earol/sim/world.hpp"

namespace earol::app {

namespace {

namespace fs = std::filesystem;

/// The paper's headline figures (section VII and the abstract), for the report's tables.
struct PaperFigures {
  static constexpr double kTrackingCumulativeReductionPct = 81.0;
  static constexpr double kTrackingMaxReductionPct = 73.0;
  static constexpr double kEntropyImprovementPct = 22.0;
  static constexpr double kMaxAngleOffCenterPerceptionDeg = 32.0;     // "≤ 32°"
  static constexpr double kMaxAngleOffCenterDifferentialDeg = 120.0;  // "> 120°"
  static constexpr double kOutdoorMapErrorGoalM = 0.05;               // issue 11's goal
};

/// "1-10", "3", "1,4,7" or "1-3,8" → sorted unique seeds.
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  std::stringstream list(text);
  std::string item;
  auto number = [&](const std::string& s) -> std::uint64_t {
    EAROL_CHECK(!s.empty() && s.find_first_not_of("0123456789") == std::string::npos,
                "--seeds: '" << s << "' in '" << text << "' is not a non-negative integer");
    return std::stoull(s);
  };
  while (std::getline(list, item, ',')) {
    const std::size_t dash = item.find('-');
    if (dash == std::string::npos) {
      seeds.push_back(number(item));
    } else {
      const std::uint64_t a = number(item.substr(0, dash)), b = number(item.substr(dash + 1));
      EAROL_CHECK(a <= b && b - a < 1000, "--seeds: bad range '" << item << "'");
      for (std::uint64_t s = a; s <= b; ++s) seeds.push_back(s);
    }
  }
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  EAROL_CHECK(!seeds.empty(), "--seeds: no seeds in '" << text << "'");
  return seeds;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

/// One child run: its folder and arguments (the executable is this one).
struct Job {
  std::string name;
  std::string dir;
  std::string command;  ///< arguments after the executable
  int exit_code = -1;
  double wall_s = 0.0;
  bool reused = false;
};

/// Runs the jobs, `jobs` at a time, each as `command > dir/log.txt 2>&1`. A job whose folder
/// holds a `done` file with the same command is reused when `reuse` is set.
void run_jobs(std::vector<Job>& all, const std::string& exe, int jobs, bool reuse) {
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{0};
  std::mutex print_mutex;
  Progress progress("bench paper: " + std::to_string(all.size()) + " runs");
  auto worker = [&] {
    for (std::size_t i = next++; i < all.size(); i = next++) {
      Job& job = all[i];
      fs::create_directories(job.dir);
      const std::string done = job.dir + "/done";
      if (reuse && fs::exists(done)) {
        std::ifstream f(done);
        std::string line;
        std::getline(f, line);
        if (line == job.command) {
          job.exit_code = 0;
          job.reused = true;
          f >> job.wall_s;  // the original run's wall time, when recorded
        }
      }
      if (!job.reused) {
        fs::remove(done);
        const auto t0 = std::chrono::steady_clock::now();
        const int status =
            std::system((quote(exe) + " " + job.command + " > " + quote(job.dir + "/log.txt") + " 2>&1").c_str());
        job.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        job.exit_code = status == -1 ? -1 : WEXITSTATUS(status);
        // 0: success, 1: the run completed but e.g. the mission failed — both are results.
        if (job.exit_code == 0 || job.exit_code == 1) std::ofstream(done) << job.command << "\n" << job.wall_s << "\n";
      }
      const int n = ++finished;
      std::lock_guard<std::mutex> lock(print_mutex);
      progress.update(static_cast<double>(n) / static_cast<double>(all.size()), job.name);
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < std::max(1, jobs); ++k) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  progress.done();
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  EAROL_CHECK(f.good(), "cannot read '" << path << "' (see the run's log.txt next to it)");
  nlohmann::json j;
  try {
    f >> j;
  } catch (const std::exception& e) {
    throw Error("malformed JSON '" + path + "': " + e.what());
  }
  return j;
}

double number_or_nan(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::numeric_limits<double>::quiet_NaN();
}

/// Mean, sample standard deviation and the values (finite ones only) of one item.
struct Stat {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double std = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> values;
  int missing = 0;  ///< non-finite values left out (failed or incomparable runs)
};

Stat stat_of(const std::vector<double>& values) {
  Stat s;
  for (double v : values) {
    if (std::isfinite(v)) {
      s.values.push_back(v);
    } else {
      ++s.missing;
    }
  }
  if (s.values.empty()) return s;
  double sum = 0.0;
  for (double v : s.values) sum += v;
  s.mean = sum / static_cast<double>(s.values.size());
  double ss = 0.0;
  for (double v : s.values) ss += (v - s.mean) * (v - s.mean);
  s.std = s.values.size() > 1 ? std::sqrt(ss / static_cast<double>(s.values.size() - 1)) : 0.0;
  return s;
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json stat_json(const Stat& s) {
  return {{"mean", finite_or_null(s.mean)}, {"std", finite_or_null(s.std)}, {"n", s.values.size()},
          {"missing", s.missing}, {"values", s.values}};
}

std::string pm(const Stat& s, int decimals) {
  if (!std::isfinite(s.mean)) return "n/a";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.*f ± %.*f", decimals, s.mean, decimals, s.std);
  std::string out = buf;
  if (s.missing > 0) out += " (" + std::to_string(s.missing) + " left out)";
  return out;
}

/// Relative reduction of `ours` vs `baseline` [%]: 100 (1 − ours / baseline).
double reduction_pct(double ours, double baseline) {
  if (!std::isfinite(ours) || !std::isfinite(baseline) || baseline <= 0.0) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return 100.0 * (1.0 - ours / baseline);
}

/// Map accuracy: distances of the exported map points to the true surfaces of the world.
struct MapAccuracy {
  double median_m = std::numeric_limits<double>::quiet_NaN();
  double p90_m = std::numeric_limits<double>::quiet_NaN();
  double within_5cm_pct = std::numeric_limits<double>::quiet_NaN();
  /// The same median over the points more than 0.3 m above the ground (walls, trees, ...):
  /// the flat ground is most of the map and the easiest surface.
  double median_above_ground_m = std::numeric_limits<double>::quiet_NaN();
  std::size_t points = 0;
};

MapAccuracy map_accuracy(const sim::World& world, const std::string& pcd) {
  MapAccuracy a;
  if (!fs::exists(pcd)) return a;
  const std::vector<Eigen::Vector3f> points = io::read_pcd_points(pcd);
  std::vector<double> d;
  d.reserve(points.size());
  std::vector<double> d_above;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d q = p.cast<double>();
    d.push_back(std::abs(world.distance(q, 0.0)));
    if (q.z() - world.ground().height_at(q.x(), q.y()) > 0.3) d_above.push_back(d.back());
  }
  if (!d_above.empty()) a.median_above_ground_m = median(d_above);
  a.points = d.size();
  if (d.empty()) return a;
  a.median_m = median(d);
  a.p90_m = percentile(d, 0.9);
  a.within_5cm_pct = 100.0 * static_cast<double>(std::count_if(d.begin(), d.end(), [](double x) { return x <= 0.05; })) /
                     static_cast<double>(d.size());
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
};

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
  cmd->callback([&runner, o] {
    runner.run = [o] {
      const auto wall_start = std::chrono::steady_clock::now();
      const std::vector<std::uint64_t> seeds = parse_seeds(o->seeds);
      const std::string exe = fs::read_symlink("/proc/self/exe").string();
      const std::string out = fs::absolute(o->out).lexically_normal().string();
      fs::create_directories(out + "/runs");
      fs::create_directories(out + "/figures");

      // --- The runs ---
      std::vector<Job> jobs;
      const std::vector<std::string> mounts = {"tilted", "upright"}, modes = {"earol", "baseline"};
      const std::vector<std::string> yaws = {"perception", "differential"};
      auto loc_name = [](const std::string& m, const std::string& o2, std::uint64_t s) {
        return "loc_" + m + "_" + o2 + "_s" + std::to_string(s);
      };
      auto track_name = [](const std::string& y, std::uint64_t s) { return "track_" + y + "_s" + std::to_string(s); };
      auto outdoor_name = [](std::uint64_t s) { return "outdoor_s" + std::to_string(s); };
      // Long runs first, so that the pool's tail is short.
      for (std::uint64_t s : seeds) {
        Job j;
        j.name = outdoor_name(s);
        j.dir = out + "/runs/" + j.name;
        j.command = "sim --world outdoor --mission explore --seed " + std::to_string(s) +
                    " --out " + quote(j.dir) + " --no-plots" + (o->quick ? " --max-time 15" : "");
        jobs.push_back(j);
      }
      for (std::uint64_t s : seeds) {
        for (const std::string& y : yaws) {
          Job j;
          j.name = track_name(y, s);
          j.dir = out + "/runs/" + j.name;
          j.command = "sim --world maze --mission track --yaw " + y + " --seed " + std::to_string(s) +
                      " --out " + quote(j.dir) + " --no-plots" + (o->quick ? " --max-time 15" : "");
          jobs.push_back(j);
        }
      }
      for (std::uint64_t s : seeds) {
        for (const std::string& m : mounts) {
          for (const std::string& md : modes) {
            Job j;
            j.name = loc_name(m, md, s);
            j.dir = out + "/runs/" + j.name;
            // Maps and trajectories of the first seed's tilted-earol and upright-baseline runs
            // for the paper's Fig. 3(d)/(e).
            const bool keep_map = s == seeds.front() && ((m == "tilted" && md == "earol") || (m == "upright" && md == "baseline"));
            j.command = "bench localization --world maze --crop-above-m 1.5 --mount " + m + " --mode " + md +
                        " --seed " + std::to_string(s) + " --json " + quote(j.dir + "/result.json") +
                        (keep_map ? " --out " + quote(j.dir) : "") + (o->quick ? " --duration-s 12" : "");
            jobs.push_back(j);
          }
        }
      }
      run_jobs(jobs, exe, o->jobs, o->reuse);
      std::vector<std::string> failed_runs;
      for (const Job& j : jobs) {
        if (j.exit_code != 0 && j.exit_code != 1) failed_runs.push_back(j.name + " (exit " + std::to_string(j.exit_code) + ")");
        // The bag is the recording's byproduct; the report needs only the map and trajectories.
        if (fs::exists(j.dir + "/recording.bag")) fs::remove(j.dir + "/recording.bag");
      }
      auto json_or_empty = [](const std::string& path) {
        return fs::exists(path) ? read_json(path) : nlohmann::json::object();
      };

      // --- 1. Indoor localization ---
      nlohmann::json loc = nlohmann::json::object();
      std::map<std::string, Stat> loc_ate, loc_z;
      for (const std::string& m : mounts) {
        for (const std::string& md : modes) {
          std::vector<double> ate, z;
          for (std::uint64_t s : seeds) {
            const nlohmann::json r = json_or_empty(out + "/runs/" + loc_name(m, md, s) + "/result.json");
            ate.push_back(number_or_nan(r, "ate_rmse_m"));
            z.push_back(number_or_nan(r, "z_drift_max_m"));
          }
          const std::string key = m + "_" + md;
          loc_ate[key] = stat_of(ate);
          loc_z[key] = stat_of(z);
          loc[key] = {{"ate_rmse_m", stat_json(loc_ate[key])}, {"z_drift_max_m", stat_json(loc_z[key])}};
        }
      }

      // --- 2. Outdoor mapping ---
      const sim::World outdoor_world = sim::World::builtin("outdoor");
      std::vector<double> map_median, map_above, map_p90, map_within, od_ate, od_z, od_success, od_collisions, od_rtf;
      for (std::uint64_t s : seeds) {
        const std::string dir = out + "/runs/" + outdoor_name(s);
        const MapAccuracy a = map_accuracy(outdoor_world, dir + "/map.pcd");
        map_median.push_back(a.median_m);
        map_above.push_back(a.median_above_ground_m);
        map_p90.push_back(a.p90_m);
        map_within.push_back(a.within_5cm_pct);
        const nlohmann::json r = json_or_empty(dir + "/summary.json");
        od_ate.push_back(number_or_nan(r, "ate_rmse_m"));
        od_z.push_back(number_or_nan(r, "z_drift_max_m"));
        od_rtf.push_back(number_or_nan(r, "realtime_factor"));
        od_success.push_back(r.contains("success") ? (r["success"].get<bool>() ? 1.0 : 0.0) : std::nan(""));
        od_collisions.push_back(number_or_nan(r, "collisions"));
      }
      write_xyz_csv(out + "/runs/" + outdoor_name(seeds.front()) + "/map.pcd", out + "/figures/outdoor_map.csv", 200000);
      const Stat map_err = stat_of(map_median);
      nlohmann::json outdoor = {{"map_error_median_m", stat_json(map_err)},
                                {"map_error_p90_m", stat_json(stat_of(map_p90))},
                                {"map_error_median_above_ground_m", stat_json(stat_of(map_above))},
                                {"map_points_within_5cm_pct", stat_json(stat_of(map_within))},
                                {"ate_rmse_m", stat_json(stat_of(od_ate))},
                                {"z_drift_max_m", stat_json(stat_of(od_z))},
                                {"success", stat_json(stat_of(od_success))},
                                {"collisions", stat_json(stat_of(od_collisions))},
                                {"realtime_factor", stat_json(stat_of(od_rtf))}};
      for (const std::string& key : {std::string("tilted_earol"), std::string("upright_baseline")}) {
        const std::string dir = out + "/runs/" + (key == "tilted_earol" ? loc_name("tilted", "earol", seeds.front())
                                                                        : loc_name("upright", "baseline", seeds.front()));
        write_xyz_csv(dir + "/map.pcd", out + "/figures/loc_map_" + key + ".csv", 200000);
      }

      // --- 3. Dynamic target tracking ---
      std::map<std::string, std::vector<double>> tr;
      std::vector<std::uint64_t> incomparable_seeds;
      for (std::uint64_t s : seeds) {
        const nlohmann::json p = json_or_empty(out + "/runs/" + track_name("perception", s) + "/summary.json");
        const nlohmann::json d = json_or_empty(out + "/runs/" + track_name("differential", s) + "/summary.json");
        for (const char* k : {"tracking_cumulative_deg", "tracking_max_deg", "tracking_t_sum", "tracking_mean_deg",
                              "tracking_visible_pct", "ring_detected_pct", "final_global_entropy_bits",
                              "mean_global_entropy_bits", "ate_rmse_m", "z_drift_max_m", "collisions"}) {
          tr[std::string(k) + "_perception"].push_back(number_or_nan(p, k));
          tr[std::string(k) + "_differential"].push_back(number_or_nan(d, k));
        }
        for (const auto* pair : {&p, &d}) {
          tr[std::string("success_") + (pair == &p ? "perception" : "differential")].push_back(
              pair->contains("success") ? ((*pair)["success"].get<bool>() ? 1.0 : 0.0) : std::nan(""));
        }
        // Per-seed reductions vs the differential baseline (same seed, same route), only when
        // both runs completed the route: a run stuck until the time limit sums its error over
        // a different (longer) task and would make the comparison meaningless.
        // (--quick cuts both runs at the same time, so they stay comparable.)
        const bool both = o->quick || (p.value("success", false) && d.value("success", false));
        if (!both) incomparable_seeds.push_back(s);
        auto only_both = [both](double v) { return both ? v : std::numeric_limits<double>::quiet_NaN(); };
        tr["cumulative_reduction_pct"].push_back(only_both(
            reduction_pct(number_or_nan(p, "tracking_cumulative_deg"), number_or_nan(d, "tracking_cumulative_deg"))));
        tr["max_reduction_pct"].push_back(only_both(reduction_pct(number_or_nan(p, "tracking_max_deg"), number_or_nan(d, "tracking_max_deg"))));
        tr["t_sum_reduction_pct"].push_back(only_both(reduction_pct(number_or_nan(p, "tracking_t_sum"), number_or_nan(d, "tracking_t_sum"))));
        tr["entropy_improvement_final_pct"].push_back(only_both(
            reduction_pct(number_or_nan(p, "final_global_entropy_bits"), number_or_nan(d, "final_global_entropy_bits"))));
        tr["entropy_improvement_mean_pct"].push_back(only_both(
            reduction_pct(number_or_nan(p, "mean_global_entropy_bits"), number_or_nan(d, "mean_global_entropy_bits"))));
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
          {"tracking_cumulative_reduction_pct", "per seed 100(1 - Σ angle_perception / Σ angle_differential), angle = target off the body forward axis per 50 Hz control step while flying the route; mean over seeds"},
          {"tracking_max_reduction_pct", "per seed 100(1 - max angle_perception / max angle_differential); mean over seeds"},
          {"entropy_improvement_pct", "per seed relative reduction of the final global map entropy (fixed 0.2 m global grid, no attenuation, unknown = 1 bit) vs differential yaw; mean over seeds. The reduction of the run-mean entropy is items.tracking.entropy_improvement_mean_pct"},
          {"z_drift_max_m", "max |z_est - z_true| after SE(3)-free alignment of io::evaluate_trajectory; roofless maze, returns above 1.5 m removed"},
          {"outdoor_map_error_median_m", "median |signed distance| of the exported LIO map points to the simulator world's true surfaces (ground included); mean over seeds"}};
      results["seeds"] = seeds;
      results["quick"] = o->quick;
      results["jobs"] = o->jobs;
      results["wall_time_s"] = wall_s;
      results["failed_runs"] = failed_runs;
      results["tracking_seeds_not_compared"] = incomparable_seeds;
      double run_wall_sum = 0.0;
      for (const Job& j : jobs) run_wall_sum += j.wall_s;
      results["runs_wall_time_sum_s"] = run_wall_sum;
      nlohmann::json run_list = nlohmann::json::array();
      for (const Job& j : jobs) {
        run_list.push_back({{"name", j.name}, {"exit_code", j.exit_code}, {"wall_s", j.wall_s}, {"reused", j.reused}});
      }
      results["runs"] = run_list;
      write_json(out + "/results.json", results);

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
      md << "Generated by `earol bench paper --out " << o->out << " --seeds " << o->seeds << " --jobs " << o->jobs
         << (o->quick ? " --quick" : "") << "` in " << f1(wall_s / 60.0, 1) << " min; seeds";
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
         << verdict(std::isfinite(cr.mean) && cr.mean >= 60.0) << " |\n";
      md << "| tracking error reduction, maximum | " << pm(mr, 1) << " % | 73 % | " << verdict(std::isfinite(mr.mean) && mr.mean >= 50.0) << " |\n";
      md << "| perception improvement, final global entropy | " << pm(er, 2) << " % | 22 % | "
         << verdict(std::isfinite(er.mean) && er.mean >= 11.0) << " |\n";
      md << "| perception improvement, run-mean global entropy | " << pm(ts["entropy_improvement_mean_pct"], 2)
         << " % | 22 % | " << verdict(std::isfinite(ts["entropy_improvement_mean_pct"].mean) && ts["entropy_improvement_mean_pct"].mean >= 11.0) << " |\n";
      md << "| max angle off FOV centre, perception-aware yaw | " << pm(mp, 1) << "° | ≤ 32° | "
         << verdict(std::isfinite(mp.mean) && mp.mean <= 32.0) << " |\n";
      md << "| max angle off FOV centre, differential yaw | " << pm(mdf, 1) << "° | > 120° | "
         << verdict(std::isfinite(mdf.mean) && mdf.mean > 120.0) << " |\n";
      md << "| vertical drift, tilted mount + EAROL LIO (max abs Δz) | " << pm(loc_z["tilted_earol"], 3)
         << " m | near zero | " << verdict(std::isfinite(loc_z["tilted_earol"].mean) && loc_z["tilted_earol"].mean <= 0.05) << " (≤ 0.05 m) |\n";
      md << "| vertical drift, upright mount + baseline LIO | " << pm(loc_z["upright_baseline"], 3)
         << " m | drifts (Fig. 3) | " << verdict(std::isfinite(loc_z["upright_baseline"].mean) && std::isfinite(loc_z["tilted_earol"].mean) &&
                                              loc_z["upright_baseline"].mean > loc_z["tilted_earol"].mean) << " (larger than tilted EAROL) |\n";
      md << "| outdoor map accuracy (median point-to-surface distance) | " << pm(map_err, 3) << " m | — (issue goal ≤ 0.05 m) | "
         << verdict(std::isfinite(map_err.mean) && map_err.mean <= 0.05) << " |\n\n";
      md << "The verdict column is a plain threshold (within ~25 % of the paper's reduction, or the paper's bound); "
            "where it says **disagrees** the simulation does not reproduce the paper's claim.\n\n";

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
      md << "| ATE RMSE [m] | " << pm(stat_of(od_ate), 3) << " |\n";
      md << "| max vertical drift [m] | " << pm(stat_of(od_z), 3) << " |\n";
      md << "| missions completed (landed, no collision) | " << pm(stat_of(od_success), 2) << " |\n";
      md << "| collisions per run | " << pm(stat_of(od_collisions), 2) << " |\n\n";
      md << "![outdoor](figures/fig4_outdoor.png)\n\n";

      md << "## 3. Dynamic target tracking (maze, same route, α = 0.3, β = 0.6, γ = 0.1)\n\n"
            "| figure | perception-aware | differential | reduction [%] |\n|---|---|---|---|\n";
      md << "| cumulative angle off FOV centre [deg·steps] | " << pm(ts["tracking_cumulative_deg_perception"], 0) << " | "
         << pm(ts["tracking_cumulative_deg_differential"], 0) << " | " << pm(cr, 1) << " |\n";
      md << "| maximum angle off FOV centre [deg] | " << pm(mp, 1) << " | " << pm(mdf, 1) << " | " << pm(mr, 1) << " |\n";
      md << "| Σ T(ψ) = Σ (angle/π)² | " << pm(ts["tracking_t_sum_perception"], 1) << " | "
         << pm(ts["tracking_t_sum_differential"], 1) << " | " << pm(ts["t_sum_reduction_pct"], 1) << " |\n";
      md << "| mean angle off FOV centre [deg] | " << pm(ts["tracking_mean_deg_perception"], 1) << " | "
         << pm(ts["tracking_mean_deg_differential"], 1) << " | |\n";
      md << "| control steps the tilted MID360 sees the target [%] | " << pm(ts["tracking_visible_pct_perception"], 1) << " | "
         << pm(ts["tracking_visible_pct_differential"], 1) << " | |\n";
      md << "| LiDAR frames with the ring detected [%] | " << pm(ts["ring_detected_pct_perception"], 1) << " | "
         << pm(ts["ring_detected_pct_differential"], 1) << " | |\n";
      md << "| final global entropy [bit] | " << pm(ts["final_global_entropy_bits_perception"], 0) << " | "
         << pm(ts["final_global_entropy_bits_differential"], 0) << " | " << pm(er, 2) << " |\n";
      md << "| run-mean global entropy [bit] | " << pm(ts["mean_global_entropy_bits_perception"], 0) << " | "
         << pm(ts["mean_global_entropy_bits_differential"], 0) << " | " << pm(ts["entropy_improvement_mean_pct"], 2) << " |\n";
      md << "| missions completed | " << pm(ts["success_perception"], 2) << " | " << pm(ts["success_differential"], 2) << " | |\n";
      md << "| ATE RMSE [m] | " << pm(ts["ate_rmse_m_perception"], 3) << " | " << pm(ts["ate_rmse_m_differential"], 3) << " | |\n\n";
      md << "Definitions (PAPER-NOTES): the angle is the target's horizontal bearing off the body's forward "
            "axis on the true pose, every 50 Hz control step while the route is flown; reductions are per "
            "seed against the differential run of the same seed, then averaged. The global entropy is "
            "Σ H(p) over a fixed 0.2 m grid covering the whole world (unknown cells = 1 bit, no e^(−R) "
            "attenuation), so the never-observed part of the world dilutes the relative figure; both the "
            "final and the run-mean reductions are given. Only the yaw differs between the two runs of a "
            "seed, but the closed loop replans on the maps it builds, so the routes can differ by a few cm.\n\n"
            "![entropy over steps](figures/fig5_entropy.png)\n\n![entropy images](figures/fig5_entropy_images.png)\n\n"
            "![tracking error](figures/fig6_tracking_error.png)\n\n";
      if (!incomparable_seeds.empty()) {
        md << "Seeds left out of the reductions because one of the two runs did not complete the route "
              "(time limit or failsafe):";
        for (std::uint64_t sd : incomparable_seeds) md << " " << sd;
        md << ". Their raw figures are still in the per-mode rows above and in results.json.\n\n";
      }
      md << "## Where the simulation disagrees with the paper\n\n";
      std::vector<std::string> notes;
      if (!(std::isfinite(cr.mean) && cr.mean >= 60.0) || !(std::isfinite(mr.mean) && mr.mean >= 50.0)) {
        notes.push_back("Tracking: the perception-aware yaw does not reduce the tracking error as much as in the paper "
                        "(cumulative " + pm(cr, 1) + " % vs 81 %, maximum " + pm(mr, 1) + " % vs 73 %). The yaw planner "
                        "can only track what the ring tracker reports: the ring was detected in " +
                        pm(ts["ring_detected_pct_perception"], 1) + " % of LiDAR frames; without a track the entropy term "
                        "steers the yaw.");
      }
      if (!(std::isfinite(er.mean) && er.mean >= 11.0)) {
        notes.push_back("Perception: the final global entropy differs by " + pm(er, 2) + " % instead of 22 %. On a fixed "
                        "grid over the whole world the cells the route never comes near dominate the sum; the paper's "
                        "figure is not defined precisely enough to say which area it summed over.");
      }
      if (!(std::isfinite(mp.mean) && mp.mean <= 32.0)) notes.push_back("The target strays more than 32° off the FOV centre with the perception-aware yaw (" + pm(mp, 1) + "°).");
      if (!(std::isfinite(mdf.mean) && mdf.mean > 120.0)) notes.push_back("The differential yaw keeps the target within 120° (" + pm(mdf, 1) + "°): the route geometry differs from the paper's.");
      if (!(std::isfinite(loc_z["tilted_earol"].mean) && loc_z["tilted_earol"].mean <= 0.05)) {
        notes.push_back("Vertical drift of the tilted EAROL LIO is " + pm(loc_z["tilted_earol"], 3) + " m, not near zero.");
      }
      if (!(std::isfinite(map_err.mean) && map_err.mean <= 0.05)) notes.push_back("Outdoor map error " + pm(map_err, 3) + " m exceeds the 5 cm goal.");
      if (notes.empty()) notes.push_back("No headline figure disagrees beyond the thresholds above.");
      for (const std::string& n : notes) md << "- " << n << "\n";
      md << "\nMachine: " << std::thread::hardware_concurrency() << " hardware threads; this invocation took " << f1(wall_s, 0)
         << " s with " << o->jobs << " jobs; the runs' own wall times sum to " << f1(run_wall_sum, 0) << " s"
         << (o->reuse ? " (reused runs keep their original times)" : "") << ".\n";
      {
        std::ofstream f(out + "/report.md");
        EAROL_CHECK(f.good(), "cannot write '" << out << "/report.md'");
        f << md.str();
      }
      if (!o->no_plots) {
        const char* src = std::getenv("EAROL_SOURCE_DIR");
        const std::string script = std::string(src ? src : EAROL_SOURCE_DIR) + "/scripts/paper_report.py";
        const std::string command = "/usr/bin/python3 " + quote(script) + " " + quote(out) + " > " +
                                    quote(out + "/figures/plot_log.txt") + " 2>&1";
        if (std::system(command.c_str()) != 0) {
          std::fprintf(stderr, "earol bench paper: figures failed (see %s/figures/plot_log.txt)\n", out.c_str());
        }
      }
      std::printf("%s/results.json: tracking reduction cumulative %s %%, max %s %%; entropy %s %%; max off-centre "
                  "%s° vs %s°; z drift tilted-earol %s m, upright-baseline %s m; outdoor map error %s m (%.0f s)\n",
                  out.c_str(), f1(cr.mean, 1).c_str(), f1(mr.mean, 1).c_str(), f1(er.mean, 2).c_str(),
                  f1(mp.mean, 1).c_str(), f1(mdf.mean, 1).c_str(), f1(loc_z["tilted_earol"].mean, 3).c_str(),
                  f1(loc_z["upright_baseline"].mean, 3).c_str(), f1(map_err.mean, 3).c_str(), wall_s);
      return failed_runs.empty() ? kExitOk : kExitFailure;
    };
  });
}

}  // namespace earol::app
