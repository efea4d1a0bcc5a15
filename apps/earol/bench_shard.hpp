#pragma once
/// \file
/// Sharded `earol bench` runs and their merge (issue 25). A many-run bench (paper, tracking)
/// plans its runs (bench_jobs.hpp's Jobs) and hands them to a RunDriver, which either runs
/// them all here (the plain run), runs only this shard's share and writes a manifest
/// (`--shard K/N --out DIR`), or runs none and takes them from shard folders
/// (`earol bench merge`). The bench then aggregates the same way in the plain and the merge
/// path: one function writes its results.json and report.md in both.
///
/// A run belongs to shard 1 + FNV-1a-64(bench "/" run name) mod N: the same on every machine
/// and independent of the other runs planned (a seed's runs go to the same shard whatever the
/// seed list), so that a failed shard can be rerun alone.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_jobs.hpp"

namespace CLI {
class App;
}

namespace earol::app {

/// FNV-1a, 64 bit, over the bytes of `s`: stable across processes, machines and compilers
/// (std::hash is not).
std::uint64_t fnv1a_64(const std::string& s);

/// Shard K of N (1 ≤ K ≤ N); count 0 = not sharded.
struct Shard {
  int index = 0;
  int count = 0;
  bool active() const { return count > 0; }
  std::string str() const { return std::to_string(index) + "/" + std::to_string(count); }
};

/// "K/N" → Shard; "" → not sharded. Throws earol::Error naming the text otherwise.
Shard parse_shard(const std::string& text);

/// The shard (1..count) that owns the run `run_name` of `bench`.
int shard_of(const std::string& bench, const std::string& run_name, int count);

/// `--shard K/N` on a bench's command line (stored as text, parsed by the run).
void add_shard_option(CLI::App* cmd, std::string& shard_text);

/// A shard's record of its runs: DIR/shard.json.
struct ShardManifest {
  std::string dir;         ///< the shard's --out (absolute)
  std::string bench;       ///< "paper", "tracking"
  nlohmann::json options;  ///< what defines the figures (seeds, world, quick, ...)
  Shard shard;
  std::string runs_dir;  ///< the runs' folders, relative to dir ("runs" or ".")
  /// {name, kind, exit_code, wall_s, cpu_s, max_rss_mb, reused} per run of the shard
  nlohmann::json runs = nlohmann::json::array();
};

inline constexpr const char* kManifestName = "shard.json";

/// DIR/shard.json (throws earol::Error naming the folder when missing or malformed).
ShardManifest read_manifest(const std::string& dir);

/// What is wrong with a set of shards before a merge: shards of another bench, options or
/// shard count; missing, duplicated or unknown runs. Empty when they merge into `planned`.
/// Each entry is one line a user can act on (it names the runs and the folders).
std::vector<std::string> merge_problems(const std::vector<ShardManifest>& shards,
                                        const std::vector<std::string>& planned);

/// How a bench's runs are run.
struct RunDriver {
  enum class Mode { kAll, kShard, kMerge };
  Mode mode = Mode::kAll;
  std::string bench;
  nlohmann::json options;             ///< kShard: written into the manifest
  Shard shard;                        ///< kShard
  std::vector<ShardManifest> shards;  ///< kMerge: the manifests read
  int shard_exit_code = 0;            ///< kShard: 0, or 1 when one of its runs failed
  int merge_jobs = 1;                 ///< kMerge: the jobs' `after` run this many at a time

  /// The plain run, or this shard's share when `shard_text` is "K/N".
  static RunDriver for_command(const std::string& bench, const nlohmann::json& options,
                               const std::string& shard_text);
};

/// Runs or collects `jobs` as the driver says; their folders are under `runs_dir`, and `out`
/// is the bench's --out (the manifest's folder). kAll: run_jobs. kShard: runs its share
/// (without the jobs' `after`, which the merge does), writes out/shard.json and returns false:
/// the bench stops, returning driver.shard_exit_code. kMerge: checks the shards against the
/// planned runs (throws earol::Error listing every problem: exit 2), links the shards' run
/// folders into `runs_dir`, takes each run's exit code and times from its manifest, runs the
/// jobs' `after` (`n_jobs` at a time) and returns true.
bool run_or_collect(RunDriver& driver, std::vector<Job>& jobs, const std::string& out,
                    const std::string& runs_dir, const std::string& exe, int n_jobs, bool reuse,
                    const std::string& label);

/// The merge path of each many-run bench (defined in its cmd_bench_<x>.cpp): rebuilds the
/// bench's options from the manifests' `options`, writes its results into `out` and returns
/// the bench's exit code.
int merge_bench_paper(RunDriver& driver, const std::string& out, bool no_plots);
int merge_bench_tracking(RunDriver& driver, const std::string& out, bool no_plots);

}  // namespace earol::app
