// Sharded bench runs (apps/earol/bench_shard.*): the stable run → shard assignment, the shard
// path (each shard runs its share and writes its manifest; /bin/echo stands in for earol) and
// the merge's checks of a shard set (missing, duplicated, foreign runs; other bench, options, N).
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "bench_shard.hpp"
#include "earol/core/error.hpp"

namespace earol::app {
namespace {

namespace fs = std::filesystem;

/// Run names of the shape `earol bench paper` gives them, for `seeds` seeds.
std::vector<std::string> paper_like_names(int seeds) {
  std::vector<std::string> names;
  for (int s = 1; s <= seeds; ++s) {
    const std::string sd = std::to_string(s);
    for (const std::string n : {"outdoor_s", "track_perception_s", "track_differential_s",
                                "loc_tilted_s", "loc_upright_s"}) {
      names.push_back(n + sd);
    }
  }
  return names;
}

std::vector<Job> jobs_for(const std::vector<std::string>& names, const std::string& runs_dir) {
  std::vector<Job> jobs;
  for (const std::string& n : names) {
    Job j;
    j.name = n;
    j.kind = "test";
    j.dir = runs_dir + "/" + n;
    j.command = quote(n);  // `/bin/echo 'name'`: exit 0, the name in log.txt
    jobs.push_back(j);
  }
  return jobs;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("earol_test_bench_shard_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Runs shard k/n of `names` with /bin/echo into base/shard-k and returns its manifest.
ShardManifest run_shard(const fs::path& base, const std::vector<std::string>& names, int k, int n,
                        const nlohmann::json& options = {{"seeds", {1, 2}}}) {
  const std::string out = (base / ("shard-" + std::to_string(k))).string();
  RunDriver d =
      RunDriver::for_command("paper", options, std::to_string(k) + "/" + std::to_string(n));
  std::vector<Job> jobs = jobs_for(names, out + "/runs");
  EXPECT_FALSE(run_or_collect(d, jobs, out, out + "/runs", "/bin/echo", 2, false, "test"));
  EXPECT_EQ(d.shard_exit_code, 0);
  return read_manifest(out);
}

TEST(BenchShard, Fnv1aMatchesThePublishedTestVectors) {
  // The FNV reference test suite (Fowler/Noll/Vo), 64-bit FNV-1a.
  EXPECT_EQ(fnv1a_64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a_64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a_64("foobar"), 0x85944171f73967e8ULL);
}

TEST(BenchShard, ParseShard) {
  EXPECT_FALSE(parse_shard("").active());
  const Shard s = parse_shard("2/3");
  EXPECT_TRUE(s.active());
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 3);
  for (const char* bad : {"0/3", "4/3", "3", "a/3", "1/", "/3", "-1/3", "1/3/4"}) {
    EXPECT_THROW(parse_shard(bad), Error) << bad;
  }
}

TEST(BenchShard, EveryRunInExactlyOneShardAndIndependentOfTheOtherRuns) {
  const std::vector<std::string> few = paper_like_names(2), many = paper_like_names(40);
  for (int n = 1; n <= 7; ++n) {
    std::vector<int> per_shard(n + 1, 0);
    for (const std::string& name : many) {
      const int k = shard_of("paper", name, n);
      ASSERT_GE(k, 1);
      ASSERT_LE(k, n);
      ++per_shard[k];
    }
    // A hash spreads the 200 runs: no shard gets less than half or more than twice its share.
    for (int k = 1; k <= n; ++k) {
      EXPECT_GT(per_shard[k], 100 / n) << "shard " << k << "/" << n;
      EXPECT_LT(per_shard[k], 400 / n) << "shard " << k << "/" << n;
    }
  }
  // The shard runs: each run of the sweep in the manifest of exactly one shard, and the runs of
  // seeds 1-2 where they are in a sweep of seeds 1-10 (a seed's runs do not move).
  const fs::path base = fresh_dir("exactly_one");
  std::map<std::string, int> owner;
  for (int k = 1; k <= 3; ++k) {
    const ShardManifest m = run_shard(base, few, k, 3);
    EXPECT_EQ(m.shard.index, k);
    for (const nlohmann::json& r : m.runs) {
      const std::string name = r["name"].get<std::string>();
      EXPECT_EQ(owner.count(name), 0u) << name << " in two shards";
      owner[name] = k;
      EXPECT_EQ(r["exit_code"].get<int>(), 0);
      EXPECT_TRUE(fs::exists(base / ("shard-" + std::to_string(k)) / "runs" / name / "log.txt"))
          << name;
    }
  }
  EXPECT_EQ(owner.size(), few.size());
  // The same shards of a 10-seed sweep: seeds 1-2's runs are where they were.
  const std::vector<std::string> ten = paper_like_names(10);
  const fs::path base_many = fresh_dir("exactly_one_many");
  std::size_t many_runs = 0;
  for (int k = 1; k <= 3; ++k) {
    const ShardManifest m = run_shard(base_many, ten, k, 3, {{"seeds", "1-10"}});
    many_runs += m.runs.size();
    for (const nlohmann::json& r : m.runs) {
      const auto it = owner.find(r["name"].get<std::string>());
      if (it != owner.end()) {
        EXPECT_EQ(it->second, k) << it->first << " moved";
      }
    }
  }
  EXPECT_EQ(many_runs, ten.size());
  fs::remove_all(base_many);
  // The runs are spread: with 10 runs over 3 shards, no shard holds them all.
  std::set<int> used;
  for (const auto& [name, k] : owner) used.insert(k);
  EXPECT_GT(used.size(), 1u);
  fs::remove_all(base);
}

TEST(BenchShard, MergeChecksNameMissingDuplicatedAndForeignRuns) {
  const std::vector<std::string> names = paper_like_names(2);
  const fs::path base = fresh_dir("merge_checks");
  std::vector<ShardManifest> all;
  for (int k = 1; k <= 3; ++k) all.push_back(run_shard(base, names, k, 3));
  EXPECT_TRUE(merge_problems(all, names).empty());

  // Shard 2 missing: one problem naming each of its runs and the shard.
  const std::vector<ShardManifest> without_2 = {all[0], all[2]};
  const std::vector<std::string> p = merge_problems(without_2, names);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("shard 2/3 (not given)"), std::string::npos) << p[0];
  ASSERT_FALSE(all[1].runs.empty());
  for (const nlohmann::json& r : all[1].runs)
    EXPECT_NE(p[0].find(r["name"].get<std::string>()), std::string::npos) << p[0];
  for (const nlohmann::json& r : all[0].runs)
    EXPECT_EQ(p[0].find(r["name"].get<std::string>()), std::string::npos) << p[0];

  // The same shard twice (e.g. a copy of its folder): the shard and every run named as duplicated.
  ShardManifest copy = all[0];
  copy.dir = (base / "copy_of_shard_1").string();
  const std::vector<std::string> dup = merge_problems({all[0], all[1], all[2], copy}, names);
  ASSERT_EQ(dup.size(), 1u + all[0].runs.size());
  EXPECT_NE(dup[0].find("shard 1/3 given 2 times"), std::string::npos) << dup[0];
  for (std::size_t i = 1; i < dup.size(); ++i)
    EXPECT_EQ(dup[i].rfind("duplicated run ", 0), 0u) << dup[i];

  // A run the sweep does not have (a manifest of another seed list would differ in options).
  ShardManifest extra = all[0];
  extra.runs.push_back({{"name", "outdoor_s99"}, {"exit_code", 0}});
  const std::vector<std::string> foreign = merge_problems({extra, all[1], all[2]}, names);
  ASSERT_EQ(foreign.size(), 1u);
  EXPECT_NE(foreign[0].find("outdoor_s99"), std::string::npos) << foreign[0];

  // Shards of another sweep, bench or N are refused before any run is compared.
  ShardManifest other_options = all[1];
  other_options.options = {{"seeds", {1, 2}}, {"quick", true}};
  const std::vector<std::string> opt = merge_problems({all[0], other_options, all[2]}, names);
  ASSERT_EQ(opt.size(), 1u);
  EXPECT_NE(opt[0].find("other options"), std::string::npos) << opt[0];
  EXPECT_NE(opt[0].find("quick true vs null"), std::string::npos) << opt[0];
  ShardManifest other_bench = all[1];
  other_bench.bench = "tracking";
  EXPECT_NE(merge_problems({all[0], other_bench}, names).at(0).find("merge shards of one bench"),
            std::string::npos);
  ShardManifest other_n = all[1];
  other_n.shard.count = 4;
  EXPECT_NE(merge_problems({all[0], other_n}, names).at(0).find("merge shards of one N"),
            std::string::npos);
  EXPECT_FALSE(merge_problems({}, names).empty());
  fs::remove_all(base);
}

TEST(BenchShard, MergeCollectsTheShardsRunsOrThrows) {
  const std::vector<std::string> names = paper_like_names(1);
  const fs::path base = fresh_dir("merge_collect");
  std::vector<ShardManifest> all;
  for (int k = 1; k <= 2; ++k) all.push_back(run_shard(base, names, k, 2));

  RunDriver merge;
  merge.mode = RunDriver::Mode::kMerge;
  merge.bench = "paper";
  merge.shards = {all[0]};
  const std::string out = (base / "merged").string();
  std::vector<Job> jobs = jobs_for(names, out + "/runs");
  try {
    run_or_collect(merge, jobs, out, out + "/runs", "/bin/false", 1, false, "test");
    ADD_FAILURE() << "a merge without shard 2 did not throw";
  } catch (const Error& e) {
    for (const nlohmann::json& r : all[1].runs)
      EXPECT_NE(std::string(e.what()).find(r["name"].get<std::string>()), std::string::npos)
          << e.what();
  }

  merge.shards = all;
  std::atomic<int> afters{0};  // the jobs' `after` run on 2 threads
  for (Job& j : jobs) {
    j.after = [&afters, dir = j.dir] {
      EXPECT_TRUE(fs::exists(dir + "/log.txt")) << dir;
      ++afters;
    };
  }
  // /bin/false would fail every job: nothing runs in a merge.
  EXPECT_TRUE(run_or_collect(merge, jobs, out, out + "/runs", "/bin/false", 2, false, "test"));
  EXPECT_EQ(afters.load(), static_cast<int>(jobs.size()));
  for (const Job& j : jobs) {
    EXPECT_EQ(j.exit_code, 0) << j.name;
    EXPECT_TRUE(fs::is_symlink(j.dir)) << j.dir;
  }
  fs::remove_all(base);
}

TEST(BenchShard, ShardRefusesAFolderOfAnotherShardAndMalformedManifests) {
  const std::vector<std::string> names = paper_like_names(1);
  const fs::path base = fresh_dir("refuse");
  run_shard(base, names, 1, 2);
  const std::string out = (base / "shard-1").string();
  RunDriver d = RunDriver::for_command("paper", {{"seeds", {1, 2}}}, "2/2");
  std::vector<Job> jobs = jobs_for(names, out + "/runs");
  EXPECT_THROW(run_or_collect(d, jobs, out, out + "/runs", "/bin/echo", 1, false, "test"), Error);
  EXPECT_TRUE(fs::exists(out + "/shard.json"));  // shard 1's manifest is kept
  EXPECT_THROW(read_manifest((base / "nothing_here").string()), Error);
  fs::create_directories(base / "bad");
  { std::ofstream(base / "bad" / "shard.json") << R"({"bench": "paper", "options": {}})"; }
  try {
    read_manifest((base / "bad").string());
    ADD_FAILURE() << "a manifest without shard/runs was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad/shard.json"), std::string::npos) << e.what();
  }
  fs::remove_all(base);
}

}  // namespace
}  // namespace earol::app
