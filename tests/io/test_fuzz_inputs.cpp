// Every seed of the fuzz corpus (tests/fuzz/corpus/<target>/) and every input a fuzzer once
// crashed on (tests/fuzz/regressions/<target>/) through the same entry points as the libFuzzer
// targets: each gives a result or an earol::Error, never another exception or a crash. The
// seeds are well-formed files, so they also read without error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <utility>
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
  EXPECT_NO_THROW(
      earol::io::load_vehicle_config((corpus / "config_yaml" / "platform.yaml").string()));
  for (const char* f : {"mid360_tilted.yaml", "mid360_upright.yaml", "fastlio_baseline.yaml"})
    EXPECT_NO_THROW(earol::io::load_lio_config((corpus / "config_yaml" / f).string(), {})) << f;
#ifdef EAROL_HAVE_ROSBAG
  earol::io::BagSourceConfig config;
  std::size_t imu = 0, scans = 0;
  const auto report = earol::io::read_bag((corpus / "bag" / "imu_livox_pose.bag").string(), config,
                                          [&](const earol::ImuSample&) { ++imu; },
                                          [&](const earol::LidarScan&) { ++scans; });
  EXPECT_EQ(imu, 20u);
  EXPECT_EQ(scans, 2u);
  EXPECT_FALSE(report.truncated) << report.stop_reason;
#endif
}

// The inputs fuzzing found, each with the error it now gives.

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const earol::Error& e) {
    return e.what();
  }
  return "";
}

TEST(FuzzInputs, BagWhoseIndexClaimsAHugeRecordIsReadSequentially) {
#ifdef EAROL_HAVE_ROSBAG
  // The index_pos of the bag header points at a record header claiming ~2.3 GB: librosbag
  // allocated it. The layout check sends the file to the sequential reader instead.
  const std::string path =
      (fuzz_dir() / "regressions" / "bag" / "rosbag_index_header_4gb.bag").string();
  const auto reader = earol::io::open_bag(path);
  EXPECT_NO_THROW(reader->topics());
  EXPECT_FALSE(reader->message_count({"/livox/imu"}).has_value());
  const earol::io::BagReadOutcome out =
      reader->read({"/livox/imu"}, [](const earol::io::BagMessage&) {});
  EXPECT_TRUE(out.truncated);
  EXPECT_NE(out.stop_reason.find("bag damaged"), std::string::npos) << out.stop_reason;
#else
  GTEST_SKIP() << "built without librosbag";
#endif
}

TEST(FuzzInputs, BagWithADamagedIndexIsReadSequentiallyToTheEnd) {
#ifdef EAROL_HAVE_ROSBAG
  // The seed bag with its header's index_pos moved 3 bytes into the first index record: the
  // layout check refuses it to librosbag and the sequential reader delivers every message
  // (it used to drift 4 bytes per record and stop before the last ones).
  std::vector<std::uint8_t> b = bytes_of(fuzz_dir() / "corpus" / "bag" / "imu_livox_pose.bag");
  const std::string key = "index_pos=";
  const auto it = std::search(b.begin(), b.end(), key.begin(), key.end());
  ASSERT_NE(it, b.end());
  std::uint64_t index_pos = 0;
  std::memcpy(&index_pos, &*(it + static_cast<std::ptrdiff_t>(key.size())), 8);
  index_pos += 3;
  std::memcpy(&*(it + static_cast<std::ptrdiff_t>(key.size())), &index_pos, 8);
  const std::string path = earol::fuzz::scratch_file(b.data(), b.size(), ".bag");
  std::size_t imu = 0, scans = 0;
  const auto report = earol::io::read_bag(
      path, earol::io::BagSourceConfig{}, [&](const earol::ImuSample&) { ++imu; },
      [&](const earol::LidarScan&) { ++scans; });
  EXPECT_EQ(imu, 20u);
  EXPECT_EQ(scans, 2u);
  EXPECT_TRUE(report.truncated);
  EXPECT_NE(report.stop_reason.find("is not the start of the index"), std::string::npos)
      << report.stop_reason;
  EXPECT_NE(report.stop_reason.find("read sequentially: to the end of the file"), std::string::npos)
      << report.stop_reason;
#else
  GTEST_SKIP() << "built without librosbag";
#endif
}

TEST(FuzzInputs, YamlKeyThatIsAMappingIsAConfigError) {
  // "? filter_size_map: 0.15" makes a mapping the key of `mapping:`; yaml-cpp threw
  // TypedBadConversion out of load_lio_config.
  const std::string path =
      (fuzz_dir() / "regressions" / "config_yaml" / "mapping_key_is_a_mapping.yaml").string();
  const std::string what = error_of([&] { earol::io::load_lio_config(path, {}); });
  EXPECT_NE(what.find("a key is a mapping, not a name"), std::string::npos) << what;
  EXPECT_NE(what.find(path + ":"), std::string::npos) << what;
  EXPECT_THROW(earol::io::YamlReader::from_string("? [a, b]\n: 1\n", "inline").finish(),
               earol::io::ConfigError);
}

TEST(FuzzInputs, PcdFieldsOfImpossibleSizesAreErrors) {
  // "SIZE 3 ..." for x: PCL copied 4 bytes per coordinate and read past the data; "SIZE 5"
  // with a garbled DATA line crashed PCL's reader. The header is checked before PCL reads.
  const std::pair<const char*, const char*> cases[] = {
      {"x_field_of_3_bytes.pcd", "field x must be a 4-byte float"},
      {"unknown_data_and_5_byte_float.pcd", "has no x, y, z fields"},
      // "POINTS 666660000000000..." with no SIZE: PCL's readHeader allocated 16 PB for it.
      {"points_beyond_the_file.pcd", "more than the"},
      // "POINTS777..." and "COUNT 1 7017777...": a point of 7·10^16 bytes.
      {"count_beyond_the_file.pcd", "more than the"}};
  for (const auto& [name, expected] : cases) {
    const std::string path = (fuzz_dir() / "regressions" / "pcd" / name).string();
    const std::string what = error_of([&] { earol::io::read_pcd_points(path); });
    EXPECT_NE(what.find(expected), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
  }
  // A double-precision cloud is refused by name rather than read as zeros.
  const std::string doubles = (fs::temp_directory_path() / "earol_fuzz_doubles.pcd").string();
  std::ofstream(doubles) << "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\n"
                            "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  const std::string what = error_of([&] { earol::io::read_pcd_points(doubles); });
  EXPECT_NE(what.find("field x must be a 4-byte float"), std::string::npos) << what;
}

}  // namespace
