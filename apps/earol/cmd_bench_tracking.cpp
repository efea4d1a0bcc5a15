// `earol bench tracking --world maze|outdoor --seeds A-B --json F [--out DIR] [--jobs N]`
// (or `--shard K/N --out DIR`, merged by `earol bench merge`):
// the ring detector and the target tracker over closed-loop track flights, measured against
// the simulator's labels. Per seed two flights: with the target vehicle and without it (the
// same mission, nothing to find). The maze flights fly the paper's tracking experiment (the
// fixed route of `earol sim --fixed-route`, perception-aware yaw); outdoor flies its track
// mission in the closed loop.
//
//   detection_precision_pct   detections within 0.5 m of the true ring / all detections, over
//                             every flight (in a target-free flight every detection is false)
//   detection_recall_pct      positive frames with a true detection / positive frames; a frame
//                             is positive when the ring is in line of sight of the sensor (ray
//                             cast against the true world), within the detector's modelled
//                             range and got the returns its sensor model requires
//   phantom_tracks_confirmed  confirmed tracks over the target-free flights, total
//   acquire_latency_s_median  first positive frame → first confirmed track on the target
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app_common.hpp"
#include "bench_jobs.hpp"
#include "bench_shard.hpp"
#include "earol/core/error.hpp"

namespace earol::app {

namespace {

namespace fs = std::filesystem;

struct TrackingOptions {
  std::string world = "maze";
  std::string seeds = "1-10";
  std::string json;
  std::string out;
  int jobs = 2;
  bool reuse = false;
  std::string shard;  ///< --shard K/N
};

/// The flights run (or this shard's, or collected from shards by `earol bench merge`, as
/// `driver` says), then the JSON file from their summaries.
int bench_tracking(const TrackingOptions& options, RunDriver& driver) {
  const TrackingOptions* o = &options;
  EAROL_CHECK(o->world == "maze" || o->world == "outdoor",
              "bench tracking: --world must be maze or outdoor, got '" << o->world << "'");
  EAROL_CHECK(driver.mode == RunDriver::Mode::kShard ? !o->out.empty() : !o->json.empty(),
              (driver.mode == RunDriver::Mode::kShard ? "bench tracking: --shard needs --out DIR" : "bench tracking: --json is required"));
  const std::vector<std::uint64_t> seeds = parse_seeds(o->seeds);
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const fs::path json_path = o->json.empty() ? fs::path() : fs::absolute(o->json);  // none in a shard
  const std::string out = o->out.empty() ? (json_path.parent_path() / ("tracking_" + o->world)).string()
                                         : fs::absolute(o->out).lexically_normal().string();
  fs::create_directories(out);
  const std::string route = o->world == "maze" ? " --fixed-route" : "";
  std::vector<Job> jobs;
  for (std::uint64_t s : seeds) {
    for (const bool with_target : {true, false}) {
      Job j;
      j.name = std::string(with_target ? "target" : "no_target") + "_s" + std::to_string(s);
      j.kind = with_target ? "with target" : "target-free";
      j.cost = o->world == "outdoor" ? 60.0 : 15.0;
      j.dir = out + "/" + j.name;
      j.command = "sim --world " + o->world + " --mission track" + route + " --seed " + std::to_string(s) +
                  (with_target ? "" : " --no-target") + " --out " + quote(j.dir) + " --no-plots";
      jobs.push_back(j);
    }
  }
  if (!run_or_collect(driver, jobs, out, out, exe, o->jobs, o->reuse, "bench tracking " + o->world)) {
    return driver.shard_exit_code;
  }

  long true_det = 0, all_det = 0, positive = 0, detected = 0;
  long phantoms_free = 0, phantoms_with = 0, failed = 0;
  std::vector<double> latencies;
  nlohmann::json per_seed = nlohmann::json::array();
  for (const Job& j : jobs) {
    const std::string path = j.dir + "/summary.json";
    if (!fs::exists(path)) {
      ++failed;
      per_seed.push_back({{"run", j.name}, {"exit_code", j.exit_code}, {"summary", nullptr}});
      continue;
    }
    const nlohmann::json s = read_json(path);
    const bool with_target = s.value("with_target", true);
    true_det += s.value("ring_detections_true", 0L);
    all_det += s.value("ring_detections_total", 0L);
    if (with_target) {
      positive += s.value("ring_frames_positive", 0L);
      detected += s.value("ring_frames_detected", 0L);
      phantoms_with += s.value("phantom_tracks_confirmed", 0L);
      const double latency = number_or_nan(s, "acquire_latency_s");
      // A flight in which the ring came into view but was never tracked has no latency;
      // it is counted as never acquired (acquired_flights below), not as a number.
      if (std::isfinite(latency)) latencies.push_back(latency);
    } else {
      phantoms_free += s.value("tracks_confirmed", 0L);
    }
    per_seed.push_back({{"run", j.name},
                        {"exit_code", j.exit_code},
                        {"with_target", with_target},
                        {"detection_precision_pct", s.contains("detection_precision_pct") ? s["detection_precision_pct"] : nlohmann::json()},
                        {"detection_recall_pct", s.contains("detection_recall_pct") ? s["detection_recall_pct"] : nlohmann::json()},
                        {"ring_frames_positive", s.value("ring_frames_positive", 0L)},
                        {"ring_detections_total", s.value("ring_detections_total", 0L)},
                        {"tracks_confirmed", s.value("tracks_confirmed", 0L)},
                        {"phantom_tracks_confirmed", s.value("phantom_tracks_confirmed", 0L)},
                        {"acquire_latency_s", s.contains("acquire_latency_s") ? s["acquire_latency_s"] : nlohmann::json()},
                        {"success", s.value("success", false)},
                        {"collisions", s.value("collisions", 0)}});
  }
  long flights_in_sight = 0;
  for (const nlohmann::json& r : per_seed) {
    if (r.value("with_target", false) && r.value("ring_frames_positive", 0L) > 0) ++flights_in_sight;
  }
  nlohmann::json results;
  results["world"] = o->world;
  results["seeds"] = seeds;
  results["detection_precision_pct"] = all_det > 0 ? nlohmann::json(100.0 * true_det / all_det) : nlohmann::json();
  results["detection_recall_pct"] = positive > 0 ? nlohmann::json(100.0 * detected / positive) : nlohmann::json();
  results["phantom_tracks_confirmed"] = phantoms_free;
  results["phantom_tracks_confirmed_with_target"] = phantoms_with;
  results["acquire_latency_s_median"] = latencies.empty() ? nlohmann::json() : nlohmann::json(percentile(latencies, 0.5));
  results["acquire_latency_s_max"] = latencies.empty() ? nlohmann::json() : nlohmann::json(percentile(latencies, 1.0));
  results["acquired_flights"] = latencies.size();
  results["flights_with_target_in_sight"] = flights_in_sight;
  results["detections_total"] = all_det;
  results["positive_frames"] = positive;
  results["failed_runs"] = failed;
  results["definitions"] = {
      {"detection_precision_pct", "detections within 0.5 m of the true ring centre / all detections (every candidate of every frame), over the flights with and without the target"},
      {"detection_recall_pct", "positive frames with a true detection / positive frames (ring in line of sight of the sensor by a ray cast against the true world, within the detector's modelled range, with at least the returns its sensor model requires at that range, from the simulator's labels)"},
      {"phantom_tracks_confirmed", "tracks the tracker confirmed over the target-free flights, total"},
      {"acquire_latency_s_median", "first positive frame to the first confirmed track within 1 m of the true ring, median over the flights that acquired it"}};
  results["runs"] = per_seed;
  write_json(json_path.string(), results);
  std::printf("%s: precision %s %%, recall %s %%, phantom tracks %ld, latency median %s s (%zu of %ld flights in sight acquired)\n",
              json_path.string().c_str(), results["detection_precision_pct"].dump().c_str(),
              results["detection_recall_pct"].dump().c_str(), phantoms_free,
              results["acquire_latency_s_median"].dump().c_str(), latencies.size(), flights_in_sight);
  return failed == 0 ? kExitOk : kExitFailure;
}

/// What defines the figures of a sweep: the options its shards must share.
nlohmann::json tracking_options_json(const TrackingOptions& o) {
  return {{"world", o.world}, {"seeds", parse_seeds(o.seeds)}};
}

}  // namespace

void add_bench_tracking_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* bench = subcommand_group(app, "bench", "Benchmarks and experiments");
  CLI::App* cmd = bench->add_subcommand(
      "tracking", "Ring detection precision/recall, phantom tracks and acquisition latency over track flights");
  auto o = std::make_shared<TrackingOptions>();
  cmd->add_option("--world", o->world, "maze | outdoor")->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "seeds, e.g. 1-10 or 1,3,5")->capture_default_str();
  cmd->add_option("--json", o->json, "results file (required unless --shard)");
  cmd->add_option("--out", o->out, "folder of the flights (default: next to the JSON file)");
  cmd->add_option("--jobs", o->jobs, "flights at a time (child processes)")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_flag("--reuse", o->reuse, "reuse flights already completed in the folder with the same command");
  add_shard_option(cmd, o->shard);
  cmd->callback([&runner, o] {
    runner.run = [o] {
      RunDriver driver = RunDriver::for_command("tracking", tracking_options_json(*o), o->shard);
      return bench_tracking(*o, driver);
    };
  });
}

int merge_bench_tracking(RunDriver& driver, const std::string& out, bool /*no_plots*/) {
  TrackingOptions o;
  o.world = driver.options.at("world").get<std::string>();
  o.seeds.clear();
  for (const auto& s : driver.options.at("seeds")) o.seeds += (o.seeds.empty() ? "" : ",") + std::to_string(s.get<std::uint64_t>());
  o.json = out + "/results.json";
  o.out = out + "/runs";
  o.jobs = driver.merge_jobs;
  return bench_tracking(o, driver);
}

}  // namespace earol::app
