// Every seed of the fuzz corpus (tests/fuzz/corpus/<target>/) and every input a fuzzer once
// crashed on (tests/fuzz/regressions/<target>/) through the same entry points as the libFuzzer
// targets: each gives a result or an earol::Error, never another exception or a crash. The
// seeds are well-formed files, so they also read without error.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "common/data_dir.hpp"
#include "fuzz/fuzz_entries.hpp"

namespace {

namespace fs = std::filesystem;
using Entry = void (*)(const std::uint8_t*, std::size_t);

std::vector<std::uint8_t> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path());
  return out;
}

struct Target {
  const char* name;
  Entry entry;
};

const Target kTargets[] = {{"bag", earol::fuzz::bag},
                           {"pcd", earol::fuzz::pcd},
                           {"world_yaml", earol::fuzz::world_yaml},
                           {"config_yaml", earol::fuzz::config_yaml},
                           {"tum", earol::fuzz::tum}};

fs::path fuzz_dir() { return fs::path(earol::testing::source_dir()) / "tests" / "fuzz"; }

TEST(FuzzInputs, SeedsAndFoundCrashesGiveAResultOrAnError) {
  for (const Target& t : kTargets) {
    const std::vector<fs::path> seeds = files_in(fuzz_dir() / "corpus" / t.name);
    EXPECT_GE(seeds.size(), 2u) << "seed corpus of " << t.name;
    std::vector<fs::path> inputs = seeds;
    for (const fs::path& p : files_in(fuzz_dir() / "regressions" / t.name)) inputs.push_back(p);
    for (const fs::path& p : inputs) {
      const std::vector<std::uint8_t> b = bytes_of(p);
      EXPECT_NO_THROW(t.entry(b.data(), b.size())) << p;
    }
  }
}

TEST(FuzzInputs, SeedsAreValidFiles) {
  const fs::path corpus = fuzz_dir() / "corpus";
  for (const fs::path& p : files_in(corpus / "pcd"))
    EXPECT_EQ(earol::io::read_pcd_points(p.string()).size(), 4u) << p;
  for (const fs::path& p : files_in(corpus / "tum"))
    EXPECT_EQ(earol::io::read_tum(p.string()).size(), 5u) << p;
  for (const fs::path& p : files_in(corpus / "world_yaml"))
    EXPECT_NO_THROW(earol::io::load_world_yaml(p.string())) << p;
  EXPECT_NO_THROW(earol::io::load_vehicle_config((corpus / "config_yaml" / "platform.yaml").string()));
  for (const char* f : {"mid360_tilted.yaml", "mid360_upright.yaml", "fastlio_baseline.yaml"})
    EXPECT_NO_THROW(earol::io::load_lio_config((corpus / "config_yaml" / f).string(), {})) << f;
#ifdef EAROL_HAVE_ROSBAG
  earol::io::BagSourceConfig config;
  std::size_t imu = 0, scans = 0;
  const auto report = earol::io::read_bag(
      (corpus / "bag" / "imu_livox_pose.bag").string(), config,
      [&](const earol::ImuSample&) { ++imu; }, [&](const earol::LidarScan&) { ++scans; });
  EXPECT_EQ(imu, 20u);
  EXPECT_EQ(scans, 2u);
  EXPECT_FALSE(report.truncated) << report.stop_reason;
#endif
}

}  // namespace
