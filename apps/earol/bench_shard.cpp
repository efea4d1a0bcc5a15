// Sharded `earol bench` runs and their merge (see bench_shard.hpp).
#include "bench_shard.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "app_common.hpp"
#include "earol/core/error.hpp"

namespace earol::app {

namespace fs = std::filesystem;

std::uint64_t fnv1a_64(const std::string& s) {
  // FNV-1a: offset basis and prime of the 64-bit variant (Fowler, Noll, Vo).
  std::uint64_t h = 14695981039346656037ULL;
  for (const char c : s) {
    h ^= static_cast<std::uint64_t>(static_cast<unsigned char>(c));
    h *= 1099511628211ULL;
  }
  return h;
}

Shard parse_shard(const std::string& text) {
  Shard s;
  if (text.empty()) return s;
  const std::size_t slash = text.find('/');
  auto number = [&](const std::string& part) {
    EAROL_CHECK(!part.empty() && part.size() <= 6 &&
                    part.find_first_not_of("0123456789") == std::string::npos,
                "--shard: '" << text << "' is not K/N (e.g. 2/3)");
    return std::stoi(part);
  };
  EAROL_CHECK(slash != std::string::npos, "--shard: '" << text << "' is not K/N (e.g. 2/3)");
  s.index = number(text.substr(0, slash));
  s.count = number(text.substr(slash + 1));
  EAROL_CHECK(s.count >= 1 && s.index >= 1 && s.index <= s.count,
              "--shard: '" << text << "' needs 1 <= K <= N");
  return s;
}

int shard_of(const std::string& bench, const std::string& run_name, int count) {
  EAROL_CHECK(count >= 1, "shard_of: shard count " << count << " < 1");
  return 1 + static_cast<int>(fnv1a_64(bench + "/" + run_name) % static_cast<std::uint64_t>(count));
}

void add_shard_option(CLI::App* cmd, std::string& shard_text) {
  cmd->add_option("--shard", shard_text,
                  "K/N: run only shard K of N of the runs (by a stable hash of each run's name) "
                  "into --out with a manifest (shard.json) for `earol bench merge`");
}

ShardManifest read_manifest(const std::string& dir) {
  const std::string path = (fs::path(dir) / kManifestName).string();
  EAROL_CHECK(
      fs::exists(path), "bench merge: '"
                            << dir << "' holds no " << kManifestName
                            << " (not the --out of a finished `earol bench ... --shard K/N` run)");
  const nlohmann::json j = read_json(path);
  ShardManifest m;
  m.dir = fs::absolute(dir).lexically_normal().string();
  while (m.dir.size() > 1 && m.dir.back() == '/') m.dir.pop_back();
  try {
    m.bench = j.at("bench").get<std::string>();
    m.options = j.at("options");
    m.shard.index = j.at("shard").at("index").get<int>();
    m.shard.count = j.at("shard").at("count").get<int>();
    m.runs_dir = j.at("runs_dir").get<std::string>();
    m.runs = j.at("runs");
    for (const nlohmann::json& r : m.runs) {
      (void)r.at("name").get<std::string>();
      (void)r.at("exit_code").get<int>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error("malformed manifest '" + path + "': " + e.what());
  }
  EAROL_CHECK(m.shard.count >= 1 && m.shard.index >= 1 && m.shard.index <= m.shard.count,
              "malformed manifest '" << path << "': shard " << m.shard.str());
  return m;
}

namespace {

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

/// The option keys whose values differ between a and b.
std::vector<std::string> differing_keys(const nlohmann::json& a, const nlohmann::json& b) {
  std::set<std::string> keys;
  for (const auto& [k, v] : a.items()) keys.insert(k);
  for (const auto& [k, v] : b.items()) keys.insert(k);
  std::vector<std::string> out;
  for (const std::string& k : keys) {
    const nlohmann::json va = a.contains(k) ? a[k] : nlohmann::json(),
                         vb = b.contains(k) ? b[k] : nlohmann::json();
    if (va != vb) out.push_back(k + " " + va.dump() + " vs " + vb.dump());
  }
  return out;
}

void write_manifest(const ShardManifest& m, const std::string& path) {
  const nlohmann::json j = {{"bench", m.bench},
                            {"options", m.options},
                            {"shard", {{"index", m.shard.index}, {"count", m.shard.count}}},
                            {"runs_dir", m.runs_dir},
                            {"runs", m.runs}};
  // Written whole, then renamed: a shard killed while writing leaves no manifest to merge.
  const std::string tmp = path + ".tmp";
  write_json(tmp, j);
  fs::rename(tmp, path);
}

}  // namespace

std::vector<std::string> merge_problems(const std::vector<ShardManifest>& shards,
                                        const std::vector<std::string>& planned) {
  std::vector<std::string> problems;
  if (shards.empty()) return {"no shard folders given"};
  const ShardManifest& first = shards.front();
  for (const ShardManifest& m : shards) {
    if (m.bench != first.bench) {
      problems.push_back("'" + m.dir + "' holds a shard of `bench " + m.bench + "`, '" + first.dir +
                         "' one of `bench " + first.bench + "`: merge shards of one bench");
    } else if (m.options != first.options) {
      problems.push_back("'" + m.dir + "' was run with other options than '" + first.dir + "' (" +
                         join(differing_keys(m.options, first.options), ", ") +
                         "): merge shards of one sweep");
    } else if (m.shard.count != first.shard.count) {
      problems.push_back("'" + m.dir + "' is shard " + m.shard.str() + ", '" + first.dir +
                         "' shard " + first.shard.str() + ": merge shards of one N");
    }
  }
  if (!problems.empty()) return problems;  // runs of different sweeps are not comparable

  std::map<int, std::vector<std::string>> dirs_of_shard;
  for (const ShardManifest& m : shards) dirs_of_shard[m.shard.index].push_back(m.dir);
  for (const auto& [index, dirs] : dirs_of_shard) {
    if (dirs.size() > 1) {
      problems.push_back("shard " + std::to_string(index) + "/" +
                         std::to_string(first.shard.count) + " given " +
                         std::to_string(dirs.size()) + " times: " + join(dirs, ", "));
    }
  }
  std::map<std::string, std::vector<std::string>> dirs_of_run;
  for (const ShardManifest& m : shards) {
    for (const nlohmann::json& r : m.runs)
      dirs_of_run[r["name"].get<std::string>()].push_back(m.dir);
  }
  const std::set<std::string> planned_set(planned.begin(), planned.end());
  std::map<int, std::vector<std::string>> missing_by_shard;
  for (const std::string& name : planned) {
    if (dirs_of_run.count(name) == 0)
      missing_by_shard[shard_of(first.bench, name, first.shard.count)].push_back(name);
  }
  for (const auto& [index, names] : missing_by_shard) {
    const bool given = dirs_of_shard.count(index) > 0;
    problems.push_back(
        "missing runs of shard " + std::to_string(index) + "/" + std::to_string(first.shard.count) +
        (given ? " (its manifest lacks them)" : " (not given)") + ": " + join(names, ", "));
  }
  for (const auto& [name, dirs] : dirs_of_run) {
    if (planned_set.count(name) == 0) {
      problems.push_back("run " + name + " in " + join(dirs, ", ") + " is not a run of this sweep");
    } else if (dirs.size() > 1) {
      problems.push_back("duplicated run " + name + " in " + join(dirs, ", "));
    }
  }
  for (const ShardManifest& m : shards) {
    for (const nlohmann::json& r : m.runs) {
      const std::string name = r["name"].get<std::string>();
      const int owner = shard_of(m.bench, name, m.shard.count);
      if (planned_set.count(name) > 0 && owner != m.shard.index) {
        problems.push_back("run " + name + " in '" + m.dir + "' (shard " + m.shard.str() +
                           ") belongs to shard " + std::to_string(owner) + "/" +
                           std::to_string(m.shard.count));
      }
    }
  }
  return problems;
}

RunDriver RunDriver::for_command(const std::string& bench, const nlohmann::json& options,
                                 const std::string& shard_text) {
  RunDriver d;
  d.bench = bench;
  d.options = options;
  d.shard = parse_shard(shard_text);
  d.mode = d.shard.active() ? Mode::kShard : Mode::kAll;
  return d;
}

bool run_or_collect(RunDriver& driver, std::vector<Job>& jobs, const std::string& out,
                    const std::string& runs_dir, const std::string& exe, int n_jobs, bool reuse,
                    const std::string& label) {
  if (driver.mode == RunDriver::Mode::kAll) {
    run_jobs(jobs, exe, n_jobs, reuse, label);
    return true;
  }
  if (driver.mode == RunDriver::Mode::kShard) {
    const std::string manifest_path = (fs::path(out) / kManifestName).string();
    if (fs::exists(manifest_path)) {
      const ShardManifest old = read_manifest(out);
      EAROL_CHECK(old.bench == driver.bench && old.options == driver.options &&
                      old.shard.index == driver.shard.index &&
                      old.shard.count == driver.shard.count,
                  "--out '" << out << "' holds shard " << old.shard.str() << " of `bench "
                            << old.bench << "` with other options: give each shard its own --out");
      fs::remove(manifest_path);  // a rerun that fails leaves no manifest claiming its runs
    }
    std::vector<Job> mine;
    for (const Job& j : jobs) {
      if (shard_of(driver.bench, j.name, driver.shard.count) == driver.shard.index) {
        mine.push_back(j);
        mine.back().after = nullptr;  // in-process work on the outputs: the merge does it
      }
    }
    run_jobs(mine, exe, n_jobs, reuse, label + " shard " + driver.shard.str());
    ShardManifest m;
    m.bench = driver.bench;
    m.options = driver.options;
    m.shard = driver.shard;
    m.runs_dir = fs::relative(runs_dir, out).lexically_normal().string();
    driver.shard_exit_code = kExitOk;
    for (const Job& j : mine) {
      m.runs.push_back({{"name", j.name},
                        {"kind", j.kind},
                        {"exit_code", j.exit_code},
                        {"wall_s", j.wall_s},
                        {"cpu_s", j.cpu_s},
                        {"max_rss_mb", j.max_rss_mb},
                        {"reused", j.reused}});
      if (j.exit_code != 0 && j.exit_code != 1) driver.shard_exit_code = kExitFailure;
    }
    write_manifest(m, manifest_path);
    std::printf("%s: shard %s, %zu of %zu runs\n", manifest_path.c_str(),
                driver.shard.str().c_str(), mine.size(), jobs.size());
    return false;
  }

  // kMerge
  std::vector<std::string> planned;
  for (const Job& j : jobs) planned.push_back(j.name);
  const std::vector<std::string> problems = merge_problems(driver.shards, planned);
  EAROL_CHECK(problems.empty(), "bench merge: " << join(problems, "; "));
  fs::create_directories(runs_dir);
  std::map<std::string, std::string> linked;  // entry of runs_dir → the shard folder it came from
  for (const ShardManifest& m : driver.shards) {
    const fs::path source = fs::path(m.dir) / m.runs_dir;
    if (!fs::is_directory(source)) continue;  // a shard without runs
    for (const fs::directory_entry& e : fs::directory_iterator(source)) {
      const std::string name = e.path().filename().string();
      if (name == kManifestName || !e.is_directory()) continue;
      const fs::path target = fs::path(runs_dir) / name;
      EAROL_CHECK(linked.count(name) == 0, "bench merge: runs/" << name << " is in both '"
                                                                << linked[name] << "' and '"
                                                                << m.dir << "'");
      if (fs::is_symlink(target)) {
        fs::remove(target);
      } else {
        EAROL_CHECK(!fs::exists(target),
                    "bench merge: '" << target.string() << "' exists: merge into a fresh --out");
      }
      fs::create_directory_symlink(fs::absolute(e.path()), target);
      linked[name] = m.dir;
    }
  }
  std::map<std::string, const nlohmann::json*> record;
  for (const ShardManifest& m : driver.shards) {
    for (const nlohmann::json& r : m.runs) record[r["name"].get<std::string>()] = &r;
  }
  for (Job& j : jobs) {
    const nlohmann::json& r = *record.at(j.name);
    j.exit_code = r["exit_code"].get<int>();
    j.wall_s = r.value("wall_s", 0.0);
    j.cpu_s = r.value("cpu_s", 0.0);
    j.max_rss_mb = r.value("max_rss_mb", 0.0);
    j.reused = r.value("reused", false);
  }
  // The jobs' `after` (e.g. an outdoor map's accuracy), `n_jobs` at a time as in run_jobs.
  Progress progress(label + ": merging " + std::to_string(jobs.size()) + " runs");
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{0};
  std::mutex mutex;
  std::vector<std::string> after_errors;
  auto worker = [&] {
    for (std::size_t k = next++; k < jobs.size(); k = next++) {
      Job& j = jobs[k];
      if (j.after && (j.exit_code == 0 || j.exit_code == 1)) {
        try {
          j.after();
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          after_errors.push_back(j.name + ": " + e.what());
        }
      }
      const int n = ++finished;
      std::lock_guard<std::mutex> lock(mutex);
      progress.update(static_cast<double>(n) / static_cast<double>(jobs.size()), j.name);
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < std::max(1, n_jobs); ++k) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  progress.done();
  EAROL_CHECK(after_errors.empty(), "reading the runs' outputs failed: " << after_errors.front());
  return true;
}

}  // namespace earol::app
