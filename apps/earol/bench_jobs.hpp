#pragma once
/// \file
/// What the `earol bench` experiments that run many flights share: seed lists, child runs of
/// this executable (`--jobs` at a time, longest first, reusable), JSON reading and per-item
/// statistics over seeds.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace earol::app {

/// "1-10", "3", "1,4,7" or "1-3,8" → sorted unique seeds (throws earol::Error naming the item).
std::vector<std::uint64_t> parse_seeds(const std::string& text);

/// Single-quoted for /bin/sh.
std::string quote(const std::string& s);

/// One child run: its folder and arguments (the executable is this one).
struct Job {
  std::string name;
  std::string kind;     ///< the timing breakdown's rows (outdoor, track, localization, ...)
  std::string dir;      ///< log.txt and the `done` marker
  std::string command;  ///< arguments after the executable
  double cost = 0.0;    ///< expected CPU time [s], for the longest-first order
  /// Work of this process on the run's outputs (e.g. the map accuracy), done by the worker
  /// that ran it, right after it, so that it overlaps the other workers' runs.
  std::function<void()> after;
  int exit_code = -1;
  double wall_s = 0.0;
  double cpu_s = 0.0;  ///< user + system time of the child [s]
  double max_rss_mb = 0.0;
  bool reused = false;
};

/// Runs the jobs, `jobs` at a time, longest expected first (so that the workers finish
/// together), each as `exe command > dir/log.txt 2>&1`. A job whose folder holds a `done` file
/// with the same command is reused when `reuse` is set. Each job's `after` runs once it is
/// done. `label` heads the progress line.
void run_jobs(std::vector<Job>& all, const std::string& exe, int jobs, bool reuse, const std::string& label);

/// The 1-minute load average of the machine (/proc/loadavg; NaN when unknown).
double load_average_1min();

/// The JSON file at `path` (throws earol::Error naming the file when missing or malformed).
nlohmann::json read_json(const std::string& path);
/// j[key] when it is a number, else NaN.
double number_or_nan(const nlohmann::json& j, const char* key);

/// Mean, sample standard deviation and the values (finite ones only) of one item.
struct Stat {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double std = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> values;
  int missing = 0;  ///< non-finite values left out (failed or incomparable runs)
};
Stat stat_of(const std::vector<double>& values);
nlohmann::json finite_or_null(double v);
nlohmann::json stat_json(const Stat& s);
/// "mean ± std" with `decimals`, "n/a" when there is no value, and how many were left out.
std::string pm(const Stat& s, int decimals);
/// Relative reduction of `ours` vs `baseline` [%]: 100 (1 − ours / baseline).
double reduction_pct(double ours, double baseline);

}  // namespace earol::app
