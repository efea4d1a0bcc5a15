// Shared machinery of the many-flight `earol bench` experiments (see bench_jobs.hpp).
#include "bench_jobs.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <errno.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "app_common.hpp"
#include "earol/core/error.hpp"

extern char** environ;  // posix_spawn's environment: this process's

namespace earol::app {

namespace fs = std::filesystem;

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

namespace {

/// Runs `command` as /bin/sh -c with stdout and stderr into `log`; fills exit code, wall and
/// CPU time (wait4's resource usage of the child) of the job.
void spawn_and_wait(Job& job, const std::string& exe) {
  const std::string shell_command = "exec " + quote(exe) + " " + job.command;
  const std::string log = job.dir + "/log.txt";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv = {const_cast<char*>("sh"), const_cast<char*>("-c"),
                             const_cast<char*>(shell_command.c_str()), nullptr};
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, "/bin/sh", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  job.exit_code = -1;
  if (spawned == 0) {
    int status = 0;
    rusage usage{};
    pid_t waited = -1;
    do {
      waited = wait4(pid, &status, 0, &usage);
    } while (waited == -1 && errno == EINTR);
    if (waited == pid) {
      job.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      auto seconds = [](const timeval& tv) { return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec); };
      job.cpu_s = seconds(usage.ru_utime) + seconds(usage.ru_stime);
      job.max_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
    }
  }
  job.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

/// Runs the jobs, `jobs` at a time, longest expected first (so that the workers finish
/// together), each as `command > dir/log.txt 2>&1`. A job whose folder holds a `done` file with
/// the same command is reused when `reuse` is set. Each job's `after` runs once it is done.
void run_jobs(std::vector<Job>& all, const std::string& exe, int jobs, bool reuse, const std::string& label) {
  std::vector<std::size_t> order(all.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return all[a].cost > all[b].cost; });
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{0};
  std::mutex print_mutex;
  std::vector<std::string> after_errors;
  Progress progress(label + ": " + std::to_string(all.size()) + " runs");
  auto worker = [&] {
    for (std::size_t k = next++; k < order.size(); k = next++) {
      Job& job = all[order[k]];
      fs::create_directories(job.dir);
      const std::string done = job.dir + "/done";
      if (reuse && fs::exists(done)) {
        // done: command, wall [s], CPU [s], exit code, max RSS [MB] of the original run.
        std::ifstream f(done);
        std::string line;
        std::getline(f, line);
        if (line == job.command) {
          job.reused = true;
          job.exit_code = 0;
          f >> job.wall_s >> job.cpu_s >> job.exit_code >> job.max_rss_mb;
        }
      }
      if (!job.reused) {
        fs::remove(done);
        spawn_and_wait(job, exe);
        // 0: success, 1: the run completed but e.g. the mission failed — both are results.
        if (job.exit_code == 0 || job.exit_code == 1) {
          std::ofstream(done) << job.command << "\n" << job.wall_s << "\n" << job.cpu_s << "\n"
                              << job.exit_code << "\n" << job.max_rss_mb << "\n";
        }
      }
      if (job.after && (job.exit_code == 0 || job.exit_code == 1)) {
        try {
          job.after();
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(print_mutex);
          after_errors.push_back(job.name + ": " + e.what());
        }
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
  EAROL_CHECK(after_errors.empty(), "reading the runs' outputs failed: " << after_errors.front());
}

/// The 1-minute load average of the machine (/proc/loadavg; NaN when unknown).
double load_average_1min() {
  std::ifstream f("/proc/loadavg");
  double load = std::numeric_limits<double>::quiet_NaN();
  f >> load;
  return load;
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

}  // namespace earol::app
