// `earol bench merge DIR... --out REPORT_DIR [--no-plots] [--jobs N]`: the shards of a sharded
// `earol bench paper|tracking ... --shard K/N --out DIR` sweep, merged into the results.json
// and report.md (paper) an unsharded run of the same options writes, by the bench's own
// aggregation. Missing, duplicated or foreign runs and shards of other benches or options are
// named and exit 2; the merged folder's runs/ links to the shards' run folders.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app_common.hpp"
#include "bench_shard.hpp"
#include "earol/core/error.hpp"

namespace earol::app {

namespace {

struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out;
  bool no_plots = false;
  int jobs = 2;
};

}  // namespace

void add_bench_merge_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* bench = subcommand_group(app, "bench", "Benchmarks and experiments");
  CLI::App* cmd = bench->add_subcommand(
      "merge",
      "Merge the shards of a `bench paper|tracking --shard K/N` sweep into one results.json");
  auto o = std::make_shared<MergeOptions>();
  cmd->add_option("dirs", o->dirs, "the shards' --out folders")->required();
  cmd->add_option("--out", o->out,
                  "merged results (results.json, report.md, runs/ linking the shards' runs)")
      ->required();
  cmd->add_flag("--no-plots", o->no_plots, "skip the figures (bench paper)");
  cmd->add_option("--jobs", o->jobs, "runs whose outputs are read at a time (e.g. map accuracy)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->callback([&runner, o] {
    runner.run = [o] {
      namespace fs = std::filesystem;
      RunDriver driver;
      driver.mode = RunDriver::Mode::kMerge;
      driver.merge_jobs = o->jobs;
      const std::string out = fs::absolute(o->out).lexically_normal().string();
      for (const std::string& d : o->dirs) {
        driver.shards.push_back(read_manifest(d));
        EAROL_CHECK(
            fs::path(driver.shards.back().dir) != fs::path(out).lexically_normal() &&
                fs::path(driver.shards.back().dir + "/") != fs::path(out).lexically_normal(),
            "bench merge: --out '" << o->out
                                   << "' is one of the shard folders: merge into a fresh folder");
      }
      driver.bench = driver.shards.front().bench;
      driver.options = driver.shards.front().options;
      if (driver.bench == "paper") return merge_bench_paper(driver, out, o->no_plots);
      if (driver.bench == "tracking") return merge_bench_tracking(driver, out, o->no_plots);
      throw Error("bench merge: '" + driver.shards.front().dir +
                  "' holds a shard of an unknown bench '" + driver.bench + "'");
    };
  });
}

}  // namespace earol::app
