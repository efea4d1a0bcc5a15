// ROS 2 recordings: rosbag2 .db3 files and folders and MCAP files written independently of earol
// (tests/io/ros2_bag_tool.py: Python's sqlite3, struct and zlib from the published formats)
// decode to the values that tool put in; zstd and lz4 chunks made here with Debian's libraries
// read like uncompressed ones; a damaged file delivers what it could and says where it stopped;
// earol's MCAP writer gives what the independent reader expects (records, CRCs, summary) and the
// same samples as the ROS 1 writer.
#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>

#include "common/data_dir.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/io/bag_reader.hpp"
#include "earol/io/mcap.hpp"
#include "earol/io/mcap_results.hpp"
#include "earol/io/rosbag.hpp"

namespace {

namespace fs = std::filesystem;
using earol::ImuSample;
using earol::LidarPoint;
using earol::LidarScan;
using earol::io::BagFormat;
using earol::io::BagSourceConfig;

constexpr std::int64_t kT0Ns = 1700000000250000000LL;  // as in ros2_bag_tool.py

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("earol_test_ros2_" + name)).string();
}

std::string run_command(const std::string& cmd, int* status = nullptr) {
  std::string out;
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  if (!pipe) return out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int rc = pclose(pipe);
  if (status) *status = rc;
  return out;
}

bool have_python() { return fs::exists("/usr/bin/python3"); }

/// Runs the test-side tool; fails the test with its output when it fails.
void tool(const std::string& args) {
  const std::string script = earol::testing::source_dir() + "/tests/io/ros2_bag_tool.py";
  int status = 0;
  const std::string out = run_command("/usr/bin/python3 " + script + " " + args, &status);
  ASSERT_EQ(status, 0) << args << ":\n" << out;
}

std::string tool_output(const std::string& args) {
  const std::string script = earol::testing::source_dir() + "/tests/io/ros2_bag_tool.py";
  return run_command("/usr/bin/python3 " + script + " " + args);
}

struct ReadBack {
  std::vector<ImuSample> imu;
  std::vector<LidarScan> scans;
  earol::io::BagReadReport report;
};

ReadBack read_back(const std::string& path, const BagSourceConfig& cfg = {}) {
  ReadBack out;
  out.report = earol::io::read_bag(
      path, cfg, [&](const ImuSample& s) { out.imu.push_back(s); },
      [&](const LidarScan& s) { out.scans.push_back(s); });
  return out;
}

// ---- the values ros2_bag_tool.py synth writes (same formulas, same IEEE operations) ----------

void expect_synth_imu(const std::vector<ImuSample>& imu) {
  ASSERT_EQ(imu.size(), 60u);
  for (int i = 0; i < 60; ++i) {
    const ImuSample& s = imu[i];
    EXPECT_EQ(s.stamp_s, earol::seconds_from_ns(kT0Ns + 5000000LL * i)) << i;
    EXPECT_EQ(s.gyro_imu.x(), 0.01 * i);
    EXPECT_EQ(s.gyro_imu.y(), -0.02);
    EXPECT_EQ(s.gyro_imu.z(), 0.5 + 0.001 * i);
    // Written in g; the reader's unit detection must find g and convert.
    EXPECT_EQ(s.acc_imu.x(), 0.01 * earol::kGravity);
    EXPECT_EQ(s.acc_imu.y(), -0.02 * i / 60.0 * earol::kGravity);
    EXPECT_EQ(s.acc_imu.z(), (1.0 + 0.0001 * i) * earol::kGravity);
  }
}

void expect_synth_livox(const std::vector<LidarScan>& scans) {
  ASSERT_EQ(scans.size(), 3u);
  for (int s = 0; s < 3; ++s) {
    const LidarScan& scan = scans[s];
    EXPECT_EQ(scan.stamp_s, earol::seconds_from_ns(kT0Ns + 100000000LL * s + 500000));
    ASSERT_EQ(scan.points.size(), 50u);
    for (int k = 0; k < 50; ++k) {
      const LidarPoint& p = scan.points[k];
      const auto offset_ns = static_cast<std::uint32_t>(1000 * k * (s + 1));
      EXPECT_EQ(p.time_offset_s, static_cast<float>(offset_ns * 1e-9));
      EXPECT_EQ(p.x, 0.5f * k);
      EXPECT_EQ(p.y, -1.0f - 0.25f * s);
      EXPECT_EQ(p.z, 2.0f);
      EXPECT_EQ(p.intensity, static_cast<float>((7 * k + s) % 256));
      EXPECT_EQ(p.tag, 0x10 | (k % 3));
      EXPECT_EQ(p.line, k % 4);
    }
    EXPECT_EQ(scan.duration_s, static_cast<float>(1000u * 49 * (s + 1) * 1e-9));
  }
}

void expect_synth_recording(const std::string& path, BagFormat format) {
  SCOPED_TRACE(path);
  EXPECT_EQ(earol::io::detect_bag_format(path), format);
  const ReadBack livox = read_back(path);
  EXPECT_FALSE(livox.report.truncated) << livox.report.stop_reason;
  EXPECT_EQ(livox.report.format, earol::io::to_string(format));
  EXPECT_EQ(livox.report.skipped_messages, 0u);
  EXPECT_TRUE(livox.report.acc_in_g);
  EXPECT_EQ(livox.report.lidar_type, "livox_ros_driver2/msg/CustomMsg");
  expect_synth_imu(livox.imu);
  expect_synth_livox(livox.scans);

  // The Ouster PointCloud2 layout goes through the same layout decoding as ROS 1.
  BagSourceConfig cfg;
  cfg.lidar_topic = "/points";
  const ReadBack ouster = read_back(path, cfg);
  ASSERT_EQ(ouster.scans.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    const LidarScan& scan = ouster.scans[c];
    EXPECT_NEAR(scan.stamp_s, earol::seconds_from_ns(kT0Ns + 100000000LL * c + 20000000), 1e-9);
    ASSERT_EQ(scan.points.size(), 40u);
    for (int k = 0; k < 40; ++k) {
      EXPECT_EQ(scan.points[k].x, 0.5f * k);
      EXPECT_EQ(scan.points[k].intensity, static_cast<float>(k % 50));
      EXPECT_EQ(scan.points[k].line, k % 16);
      EXPECT_NEAR(scan.points[k].time_offset_s, 1e-4 * k, 1e-7);
    }
  }

  const auto poses = earol::io::read_bag_poses(path, "/ground_truth");
  ASSERT_EQ(poses.size(), 3u);
  const Eigen::Quaterniond q(0.8, 0.0, 0.0, 0.6);
  for (int p = 0; p < 3; ++p) {
    EXPECT_EQ(poses[p].stamp_s, earol::seconds_from_ns(kT0Ns + 100000000LL * p));
    EXPECT_TRUE(poses[p].T.translation().isApprox(Eigen::Vector3d(1.0 * p, 2.0 * p, 0.5)));
    EXPECT_TRUE(poses[p].T.linear().isApprox(q.toRotationMatrix(), 1e-12));
  }
  // The counts without reading: SQLite counts; the tool's MCAP files have no summary.
  const std::optional<std::size_t> count =
      earol::io::open_bag(path)->message_count({"/livox/imu", "/livox/lidar"});
  if (format == BagFormat::kRos2Sqlite) {
    EXPECT_EQ(count, std::optional<std::size_t>(63));
  } else {
    EXPECT_FALSE(count.has_value());
  }
  const auto topics = earol::io::bag_topics(path);
  ASSERT_EQ(topics.size(), 4u);
  EXPECT_EQ(topics[0], std::make_pair(std::string("/ground_truth"),
                                      std::string("geometry_msgs/msg/PoseStamped")));
  EXPECT_EQ(topics[1],
            std::make_pair(std::string("/livox/imu"), std::string("sensor_msgs/msg/Imu")));
}

TEST(Ros2Bag, IndependentlyWrittenDb3McapAndFoldersDecodeToTheirValues) {
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 absent: the test-side writer needs it";
  const std::string chunked = temp_path("synth_chunked.mcap");
  const std::string unchunked = temp_path("synth_unchunked.mcap");
  const std::string db3 = temp_path("synth.db3");
  const std::string folder = temp_path("synth_folder");
  fs::remove_all(folder);
  tool("synth " + chunked + " --mcap --chunk-bytes 3000");
  tool("synth " + unchunked + " --mcap --unchunked");
  tool("synth " + db3 + " --db3");
  tool("mcap2db3 " + chunked + " " + folder);
  expect_synth_recording(chunked, BagFormat::kMcap);
  expect_synth_recording(unchunked, BagFormat::kMcap);
  expect_synth_recording(db3, BagFormat::kRos2Sqlite);
  expect_synth_recording(folder, BagFormat::kRos2Sqlite);
  // A folder whose recorder died before writing metadata.yaml: its storage file is read.
  fs::remove(fs::path(folder) / "metadata.yaml");
  expect_synth_recording(folder, BagFormat::kRos2Sqlite);
}

// ---- MCAP records by hand: chunks recompressed with Debian's zstd and lz4 ---------------------

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

template <typename T>
T get(const std::vector<std::uint8_t>& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}

template <typename T>
void put(std::vector<std::uint8_t>& b, T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}

struct ChunkInfo {
  std::size_t record_pos, records_pos, records_size;
};

/// Top-level Chunk records of an MCAP file (spec: opcode 0x06; start, end, uncompressed_size
/// u64, uncompressed_crc u32, compression string, records u64-prefixed).
std::vector<ChunkInfo> chunks_of(const std::vector<std::uint8_t>& f) {
  std::vector<ChunkInfo> out;
  std::size_t pos = 8;
  while (pos + 9 <= f.size() - 8) {
    const std::uint8_t op = f[pos];
    const auto len = get<std::uint64_t>(f, pos + 1);
    if (op == 0x06) {
      const std::size_t c = pos + 9;
      const auto name_len = get<std::uint32_t>(f, c + 28);
      const std::size_t size_at = c + 32 + name_len;
      out.push_back({pos, size_at + 8, static_cast<std::size_t>(get<std::uint64_t>(f, size_at))});
    }
    if (op == 0x02) break;
    pos += 9 + static_cast<std::size_t>(len);
  }
  return out;
}

/// The same file with every chunk's records compressed by `compression`.
std::vector<std::uint8_t> recompress(const std::vector<std::uint8_t>& f,
                                     const std::string& compression) {
  std::vector<std::uint8_t> out(f.begin(), f.begin() + 8);
  std::size_t pos = 8;
  while (pos < f.size() - 8) {
    const std::uint8_t op = f[pos];
    const auto len = static_cast<std::size_t>(get<std::uint64_t>(f, pos + 1));
    if (op != 0x06) {
      out.insert(out.end(), f.begin() + pos, f.begin() + pos + 9 + len);
      pos += 9 + len;
      continue;
    }
    const std::size_t c = pos + 9;
    const auto name_len = get<std::uint32_t>(f, c + 28);
    EXPECT_EQ(name_len, 0u) << "the tool writes uncompressed chunks";
    const auto records_size = static_cast<std::size_t>(get<std::uint64_t>(f, c + 32));
    const std::uint8_t* records = f.data() + c + 40;
    std::vector<std::uint8_t> packed;
    if (compression == "zstd") {
      packed.resize(ZSTD_compressBound(records_size));
      packed.resize(ZSTD_compress(packed.data(), packed.size(), records, records_size, 5));
    } else {
      packed.resize(LZ4F_compressFrameBound(records_size, nullptr));
      packed.resize(
          LZ4F_compressFrame(packed.data(), packed.size(), records, records_size, nullptr));
    }
    std::vector<std::uint8_t> body(f.begin() + c, f.begin() + c + 28);  // times, size, CRC
    put<std::uint32_t>(body, static_cast<std::uint32_t>(compression.size()));
    body.insert(body.end(), compression.begin(), compression.end());
    put<std::uint64_t>(body, packed.size());
    body.insert(body.end(), packed.begin(), packed.end());
    out.push_back(0x06);
    put<std::uint64_t>(out, body.size());
    out.insert(out.end(), body.begin(), body.end());
    pos += 9 + len;
  }
  out.insert(out.end(), f.end() - 8, f.end());
  return out;
}

TEST(Ros2Bag, ZstdAndLz4ChunksReadLikeUncompressedOnes) {
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 absent: the test-side writer needs it";
  const std::string plain = temp_path("plain.mcap");
  tool("synth " + plain + " --mcap --chunk-bytes 3000");
  const std::vector<std::uint8_t> bytes = read_file(plain);
  ASSERT_GT(chunks_of(bytes).size(), 2u);
  for (const std::string compression : {"zstd", "lz4"}) {
    const std::string path = temp_path("packed_" + compression + ".mcap");
    const std::vector<std::uint8_t> packed = recompress(bytes, compression);
    write_file(path, packed);
    ASSERT_LT(packed.size(), bytes.size()) << compression;
    expect_synth_recording(path, BagFormat::kMcap);
  }
}

TEST(Ros2Bag, AChunkFailingItsCrcStopsTheReadAndSaysWhere) {
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 absent: the test-side writer needs it";
  const std::string plain = temp_path("crc_plain.mcap");
  tool("synth " + plain + " --mcap --chunk-bytes 3000");
  std::vector<std::uint8_t> bytes = read_file(plain);
  const std::vector<ChunkInfo> chunks = chunks_of(bytes);
  ASSERT_GT(chunks.size(), 3u);
  const ReadBack whole = read_back(plain);
  const ChunkInfo& bad = chunks[2];
  bytes[bad.records_pos + bad.records_size / 2] ^= 0x40;  // one bit inside a payload
  const std::string path = temp_path("crc_bad.mcap");
  write_file(path, bytes);
  ReadBack part;
  ASSERT_NO_THROW(part = read_back(path));
  EXPECT_TRUE(part.report.truncated);
  EXPECT_NE(part.report.stop_reason.find("CRC"), std::string::npos) << part.report.stop_reason;
  EXPECT_NE(part.report.stop_reason.find("byte " + std::to_string(bad.record_pos)),
            std::string::npos)
      << part.report.stop_reason;
  EXPECT_NE(part.report.stop_reason.find("after 2 complete chunks"), std::string::npos)
      << part.report.stop_reason;
  // Exactly the messages of the first two chunks, as they were.
  ASSERT_LT(part.imu.size(), whole.imu.size());
  ASSERT_GT(part.imu.size(), 0u);
  for (std::size_t i = 0; i < part.imu.size(); ++i) {
    EXPECT_EQ(part.imu[i].acc_imu, whole.imu[i].acc_imu);
  }
  // With the CRC zeroed ("not available") the damaged chunk is not checked and is read.
  std::memset(bytes.data() + bad.record_pos + 9 + 24, 0, 4);
  write_file(path, bytes);
  EXPECT_FALSE(read_back(path).report.truncated);
}

TEST(Ros2Bag, ASplitRosbag2FolderIsReadFileAfterFileAndAnUnreadableLastFileEndsIt) {
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 absent: the test-side writer needs it";
  const std::string folder = temp_path("split");
  fs::remove_all(folder);
  fs::create_directories(folder);
  tool("synth " + folder + "/split_0.db3 --db3");
  tool("synth " + folder + "/split_1.db3 --db3");
  std::ofstream(folder + "/metadata.yaml")
      << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
         "  relative_file_paths:\n    - split_0.db3\n    - split_1.db3\n";
  const ReadBack both = read_back(folder);
  EXPECT_FALSE(both.report.truncated) << both.report.stop_reason;
  ASSERT_EQ(both.imu.size(), 120u);
  ASSERT_EQ(both.scans.size(), 6u);
  EXPECT_EQ(both.imu[60].stamp_s, both.imu[0].stamp_s);  // the second file, from its start
  std::vector<ImuSample> first(both.imu.begin(), both.imu.begin() + 60);
  expect_synth_imu(first);
  // The recorder died while writing the second file: the first one is still delivered.
  std::ofstream(folder + "/split_1.db3", std::ios::trunc) << "SQLite format 3";
  const ReadBack part = read_back(folder);
  EXPECT_TRUE(part.report.truncated);
  EXPECT_NE(part.report.stop_reason.find("split_1.db3 (2 of 2)"), std::string::npos)
      << part.report.stop_reason;
  expect_synth_imu(part.imu);
  expect_synth_livox(part.scans);
}

TEST(Ros2Bag, EncodingsEarolDoesNotReadAreNamed) {
  // Big-endian CDR (representation 0,0) and a JSON channel, written as raw channels.
  const std::string path = temp_path("encodings.mcap");
  {
    earol::io::McapWriter w(path);
    const std::uint16_t imu = w.add_channel("/livox/imu", "sensor_msgs/msg/Imu", "");
    const std::uint16_t json =
        w.add_channel("/imu_json", "sensor_msgs/msg/Imu", "", "json", "jsonschema");
    const std::uint16_t lidar =
        w.add_channel("/livox/lidar", "livox_ros_driver2/msg/CustomMsg", "");
    std::vector<std::uint8_t> big(400, 0);  // encapsulation 0,0: CDR big-endian
    w.write(imu, 1000000000, big.data(), big.size());
    const std::string text = "{}";
    w.write(json, 1000000000, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    w.write(lidar, 1000000000, big.data(), big.size());
    w.close();
  }
  try {
    read_back(path);
    ADD_FAILURE() << "big-endian CDR must be refused";
  } catch (const earol::Error& e) {
    EXPECT_NE(std::string(e.what()).find("encapsulation 0,0"), std::string::npos) << e.what();
  }
  BagSourceConfig cfg;
  cfg.imu_topic = "/imu_json";
  try {
    read_back(path, cfg);
    ADD_FAILURE() << "a JSON channel must be refused";
  } catch (const earol::Error& e) {
    EXPECT_NE(std::string(e.what()).find("in encoding 'json'"), std::string::npos) << e.what();
  }
}

TEST(Ros2Bag, Ros1EncodedMcapIsReadWithTheRos1Decoders) {
  // `mcap convert` of a ROS 1 bag keeps ROS 1 serialization (message_encoding "ros1", no MD5):
  // the ROS 1 wire format is written here by hand (u32 seq, u32 sec, u32 nsec, u32-prefixed
  // frame_id, then the fields packed).
  auto header = [](std::vector<std::uint8_t>& b, std::uint32_t sec, std::uint32_t nsec) {
    put<std::uint32_t>(b, 0);
    put<std::uint32_t>(b, sec);
    put<std::uint32_t>(b, nsec);
    put<std::uint32_t>(b, 5);
    b.insert(b.end(), {'f', 'r', 'a', 'm', 'e'});
  };
  const std::string path = temp_path("ros1_encoded.mcap");
  {
    earol::io::McapWriter w(path);
    const std::uint16_t imu = w.add_channel("/livox/imu", "sensor_msgs/Imu", "", "ros1", "ros1msg");
    const std::uint16_t lidar =
        w.add_channel("/livox/lidar", "livox_ros_driver2/CustomMsg", "", "ros1", "ros1msg");
    for (std::uint32_t i = 0; i < 30; ++i) {
      std::vector<std::uint8_t> b;
      header(b, 100, 5000000 * i);
      for (int k = 0; k < 4 + 9; ++k) put<double>(b, 0.0);
      for (double v : {0.1, 0.2, 0.3}) put<double>(b, v * i);
      for (int k = 0; k < 9; ++k) put<double>(b, 0.0);
      for (double v : {0.0, 0.0, 1.0}) put<double>(b, v);  // in g
      for (int k = 0; k < 9; ++k) put<double>(b, 0.0);
      w.write(imu, 100000000000LL + 5000000LL * i, b.data(), b.size());
    }
    std::vector<std::uint8_t> b;
    header(b, 100, 500);
    put<std::uint64_t>(b, 100000000500ULL);
    put<std::uint32_t>(b, 3);
    b.insert(b.end(), 4, 0);  // lidar_id, rsvd
    put<std::uint32_t>(b, 3);
    for (std::uint32_t k = 0; k < 3; ++k) {  // 19 packed bytes per point
      put<std::uint32_t>(b, 1000 * k);
      put<float>(b, 1.0f + k);
      put<float>(b, 2.0f);
      put<float>(b, 3.0f);
      b.insert(b.end(), {static_cast<std::uint8_t>(10 + k), 0x10, static_cast<std::uint8_t>(k)});
    }
    w.write(lidar, 100000000500LL, b.data(), b.size());
    w.close();
  }
  const ReadBack back = read_back(path);
  EXPECT_TRUE(back.report.acc_in_g);
  ASSERT_EQ(back.imu.size(), 30u);
  EXPECT_EQ(back.imu[7].gyro_imu.y(), 0.2 * 7);
  EXPECT_EQ(back.imu[7].acc_imu.z(), earol::kGravity);
  EXPECT_EQ(back.imu[7].stamp_s, earol::seconds_from_ns(100000000000LL + 35000000LL));
  ASSERT_EQ(back.scans.size(), 1u);
  ASSERT_EQ(back.scans[0].points.size(), 3u);
  EXPECT_EQ(back.scans[0].points[2].x, 3.0f);
  EXPECT_EQ(back.scans[0].points[2].intensity, 12.0f);
  EXPECT_EQ(back.scans[0].points[2].tag, 0x10);
  EXPECT_EQ(back.scans[0].points[2].line, 2);
  EXPECT_EQ(back.scans[0].stamp_s, earol::seconds_from_ns(100000000500LL));
}

// ---- earol's own MCAP writer -------------------------------------------------------------------

std::vector<ImuSample> make_imu(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 0.1);
  std::vector<ImuSample> out(n);
  for (int i = 0; i < n; ++i) {
    out[i].stamp_s = 1700000000.25 + 0.005 * i;
    out[i].gyro_imu = Eigen::Vector3d(g(rng), g(rng), g(rng));
    out[i].acc_imu = Eigen::Vector3d(g(rng), g(rng), earol::kGravity + g(rng));
  }
  return out;
}

std::vector<LidarScan> make_scans(int n, int points, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  std::vector<LidarScan> out(n);
  for (int s = 0; s < n; ++s) {
    LidarScan& scan = out[s];
    scan.stamp_s = 1700000000.25 + 0.1 * s + 0.0005;
    scan.points.resize(points);
    for (int i = 0; i < points; ++i) {
      LidarPoint& p = scan.points[i];
      p.x = u(rng);
      p.y = u(rng);
      p.z = u(rng);
      p.intensity = static_cast<float>((i * 7 + s) % 256);
      p.time_offset_s = static_cast<float>(std::llround(0.1 * i / points * 1e9) * 1e-9);
      p.line = static_cast<std::uint8_t>(i % 4);
      p.tag = static_cast<std::uint8_t>(0x10 | (i % 3));
    }
    scan.duration_s = scan.points.back().time_offset_s;
  }
  return out;
}

struct Recording {
  std::vector<ImuSample> imu;
  std::vector<LidarScan> scans;
};

/// The same calls on a BagWriter or an McapWriter.
template <typename Writer>
Recording write_recording(Writer& w, bool acc_in_g, int scans, int points) {
  Recording rec;
  rec.imu = make_imu(20 * scans, 1);
  rec.scans = make_scans(scans, points, 2);
  for (int s = 0; s < scans; ++s) {
    for (int k = 0; k < 20; ++k) w.write_imu("/livox/imu", rec.imu[20 * s + k], acc_in_g);
    w.write_livox("/livox/lidar", rec.scans[s]);
    const Eigen::Isometry3d T = Eigen::Translation3d(s, 2.0 * s, 0.5) *
                                Eigen::AngleAxisd(0.1 * s, Eigen::Vector3d(1, 2, 3).normalized());
    w.write_pose("/ground_truth", rec.scans[s].stamp_s, T);
  }
  w.close();
  return rec;
}

Recording write_mcap(const std::string& path, const std::string& compression, int scans, int points,
                     bool acc_in_g = true) {
  earol::io::McapWriterOptions options;
  options.compression = compression;
  options.chunk_size = 1 << 16;
  earol::io::McapWriter w(path, options);
  return write_recording(w, acc_in_g, scans, points);
}

void expect_same(const ReadBack& back, const Recording& rec, std::size_t scans) {
  ASSERT_EQ(back.scans.size(), scans);
  for (std::size_t s = 0; s < scans; ++s) {
    const LidarScan& a = back.scans[s];
    const LidarScan& b = rec.scans[s];
    EXPECT_NEAR(a.stamp_s, b.stamp_s, 1e-6);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) {
      EXPECT_EQ(a.points[i].x, b.points[i].x);
      EXPECT_EQ(a.points[i].z, b.points[i].z);
      EXPECT_EQ(a.points[i].intensity, b.points[i].intensity);
      EXPECT_NEAR(a.points[i].time_offset_s, b.points[i].time_offset_s, 1e-9);
      EXPECT_EQ(a.points[i].tag, b.points[i].tag);
      EXPECT_EQ(a.points[i].line, b.points[i].line);
    }
  }
  for (std::size_t i = 0; i < back.imu.size(); ++i) {
    EXPECT_LT((back.imu[i].acc_imu - rec.imu[i].acc_imu).norm(), 1e-12);
    EXPECT_EQ(back.imu[i].gyro_imu, rec.imu[i].gyro_imu);
  }
}

TEST(Ros2Bag, McapWriterIsReadBackAndPassesTheIndependentReader) {
  for (const std::string compression : {"", "zstd", "lz4"}) {
    SCOPED_TRACE("compression '" + compression + "'");
    const std::string path = temp_path("writer_" + compression + ".mcap");
    const Recording rec = write_mcap(path, compression, 6, 3000);
    const ReadBack back = read_back(path);
    EXPECT_FALSE(back.report.truncated) << back.report.stop_reason;
    EXPECT_TRUE(back.report.acc_in_g);
    ASSERT_EQ(back.imu.size(), rec.imu.size());
    expect_same(back, rec, rec.scans.size());
    const auto poses = earol::io::read_bag_poses(path, "/ground_truth");
    ASSERT_EQ(poses.size(), 6u);
    EXPECT_NEAR(poses[3].T.translation().y(), 6.0, 1e-12);
  }
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 absent: the independent reader needs it";
  const std::string path = temp_path("writer_.mcap");
  const Recording rec = write_mcap(path, "", 6, 3000);
  const std::string out = tool_output("dump " + path);
  EXPECT_NE(out.find("channel /livox/imu sensor_msgs/msg/Imu cdr 120\n"), std::string::npos) << out;
  EXPECT_NE(out.find("channel /livox/lidar livox_ros_driver2/msg/CustomMsg cdr 6\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("channel /ground_truth geometry_msgs/msg/PoseStamped cdr 6\n"),
            std::string::npos)
      << out;
  // Every chunk's CRC and the summary's CRC agree with zlib's CRC-32.
  int messages = 0, chunks = 0, checked = 0;
  const auto m = out.find("messages ");
  ASSERT_NE(m, std::string::npos) << out;
  ASSERT_EQ(std::sscanf(out.c_str() + m, "messages %d chunks %d crc_checked %d", &messages, &chunks,
                        &checked),
            3);
  EXPECT_EQ(messages, 132);
  EXPECT_GT(chunks, 1);
  EXPECT_EQ(checked, chunks);
  EXPECT_NE(out.find("summary True footer_crc_ok True stats (132, " + std::to_string(chunks) + ")"),
            std::string::npos)
      << out;
  // Field by field: the first IMU message and the second point of the first scan.
  const auto ipos = out.find("\nimu ");
  ASSERT_NE(ipos, std::string::npos) << out;
  long long sec = 0, nsec = 0;
  char frame[64] = {};
  double g[3], a[3];
  ASSERT_EQ(std::sscanf(out.c_str() + ipos + 1, "imu %lld %lld %63s %lf %lf %lf %lf %lf %lf", &sec,
                        &nsec, frame, &g[0], &g[1], &g[2], &a[0], &a[1], &a[2]),
            9);
  EXPECT_EQ(sec * 1000000000LL + nsec, earol::ns_from_seconds(rec.imu[0].stamp_s));
  EXPECT_STREQ(frame, "livox_frame");
  EXPECT_EQ(g[1], rec.imu[0].gyro_imu.y());
  EXPECT_DOUBLE_EQ(a[2], rec.imu[0].acc_imu.z() / earol::kGravity);
  const auto lpos = out.find("\nlivox ");
  ASSERT_NE(lpos, std::string::npos) << out;
  long long timebase = 0, offset = 0;
  unsigned point_num = 0, len = 0;
  double x = 0.0, y = 0.0, z = 0.0;
  int refl = 0, tag = 0, line = 0;
  ASSERT_EQ(
      std::sscanf(out.c_str() + lpos + 1,
                  "livox %lld %lld %63s %lld %u %u %lld %lf %lf %lf %d %d %d", &sec, &nsec, frame,
                  &timebase, &point_num, &len, &offset, &x, &y, &z, &refl, &tag, &line),
      13)
      << out;
  const LidarPoint& p = rec.scans[0].points[1];
  EXPECT_EQ(timebase, earol::ns_from_seconds(rec.scans[0].stamp_s));
  EXPECT_EQ(point_num, 3000u);
  EXPECT_EQ(len, 3000u);
  EXPECT_EQ(offset, std::llround(p.time_offset_s * 1e9));
  EXPECT_EQ(static_cast<float>(x), p.x);
  EXPECT_EQ(static_cast<float>(y), p.y);
  EXPECT_EQ(refl, static_cast<int>(p.intensity));
  EXPECT_EQ(tag, p.tag);
  EXPECT_EQ(line, p.line);
}

TEST(Ros2Bag, Ros1AndMcapWritersGiveTheSameSamples) {
  if (!earol::io::bag_support_available()) GTEST_SKIP() << "built without librosbag";
  const std::string ros1 = temp_path("same.bag"), mcap = temp_path("same.mcap");
  for (bool in_g : {true, false}) {
    {
      earol::io::BagWriter w(ros1);
      write_recording(w, in_g, 5, 2000);
    }
    write_mcap(mcap, "zstd", 5, 2000, in_g);
    const ReadBack a = read_back(ros1), b = read_back(mcap);
    // Both indexes (librosbag's, the MCAP summary's statistics) count what is delivered.
    for (const std::string& path : {ros1, mcap}) {
      EXPECT_EQ(earol::io::open_bag(path)->message_count({"/livox/imu", "/ground_truth"}),
                std::optional<std::size_t>(100 + 5))
          << path;
    }
    EXPECT_EQ(a.report.acc_in_g, in_g);
    EXPECT_EQ(b.report.acc_in_g, in_g);
    ASSERT_EQ(a.imu.size(), b.imu.size());
    for (std::size_t i = 0; i < a.imu.size(); ++i) {
      EXPECT_EQ(a.imu[i].stamp_s, b.imu[i].stamp_s);
      EXPECT_EQ(a.imu[i].gyro_imu, b.imu[i].gyro_imu);
      EXPECT_EQ(a.imu[i].acc_imu, b.imu[i].acc_imu);
    }
    ASSERT_EQ(a.scans.size(), b.scans.size());
    for (std::size_t s = 0; s < a.scans.size(); ++s) {
      EXPECT_EQ(a.scans[s].stamp_s, b.scans[s].stamp_s);
      EXPECT_EQ(a.scans[s].duration_s, b.scans[s].duration_s);
      ASSERT_EQ(a.scans[s].points.size(), b.scans[s].points.size());
      EXPECT_EQ(0, std::memcmp(a.scans[s].points.data(), b.scans[s].points.data(),
                               a.scans[s].points.size() * sizeof(LidarPoint)));
    }
    const auto pa = earol::io::read_bag_poses(ros1, "/ground_truth");
    const auto pb = earol::io::read_bag_poses(mcap, "/ground_truth");
    ASSERT_EQ(pa.size(), pb.size());
    for (std::size_t i = 0; i < pa.size(); ++i) {
      EXPECT_EQ(pa[i].stamp_s, pb[i].stamp_s);
      EXPECT_TRUE(pa[i].T.matrix() == pb[i].T.matrix());
    }
  }
}

TEST(Ros2Bag, TruncatedMcapAndDb3DeliverAPrefixAndSayWhereTheyStopped) {
  const std::string full = temp_path("full.mcap");
  // 20,000-point scans (~400 kB each) span many 64 kB chunks.
  const Recording rec = write_mcap(full, "", 12, 20000);
  std::vector<std::string> files = {full};
  std::string db3;
  if (have_python()) {
    const std::string folder = temp_path("full_db3");
    fs::remove_all(folder);
    tool("mcap2db3 " + full + " " + folder);
    db3 = folder + "/" + fs::path(folder).filename().string() + "_0.db3";
    ASSERT_EQ(read_back(db3).scans.size(), 12u);
    files.push_back(db3);
  }
  for (const std::string& source : files) {
    for (double fraction : {0.5, 0.83}) {
      SCOPED_TRACE(source + " cut at " + std::to_string(fraction));
      const std::string cut = temp_path("cut") + fs::path(source).extension().string();
      fs::copy_file(source, cut, fs::copy_options::overwrite_existing);
      fs::resize_file(cut, static_cast<std::uintmax_t>(fraction * fs::file_size(source)));
      ReadBack part;
      ASSERT_NO_THROW(part = read_back(cut));
      EXPECT_TRUE(part.report.truncated);
      EXPECT_FALSE(part.report.stop_reason.empty());
      EXPECT_GT(part.scans.size(), 2u) << part.report.stop_reason;
      EXPECT_LT(part.scans.size(), 12u) << part.report.stop_reason;
      EXPECT_GT(part.imu.size(), 20u);
      expect_same(part, rec, part.scans.size());
      EXPECT_EQ(earol::io::bag_topics(cut).size(), 3u);
      if (source == full) {
        EXPECT_NE(part.report.stop_reason.find("byte"), std::string::npos)
            << part.report.stop_reason;
      }
    }
  }
  // A file that was never closed (no DataEnd, no summary, no footer) is read to its end.
  const std::vector<std::uint8_t> bytes = read_file(full);
  const std::vector<ChunkInfo> chunks = chunks_of(bytes);
  ASSERT_GT(chunks.size(), 3u);
  std::size_t end = chunks.back().records_pos + chunks.back().records_size;
  while (end < bytes.size() && bytes[end] == 0x07) end += 9 + get<std::uint64_t>(bytes, end + 1);
  const std::string open = temp_path("unclosed.mcap");
  write_file(open, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + end));
  const ReadBack back = read_back(open);
  EXPECT_TRUE(back.report.truncated);
  EXPECT_NE(back.report.stop_reason.find("without a footer"), std::string::npos)
      << back.report.stop_reason;
  expect_same(back, rec, 12);
  EXPECT_EQ(back.imu.size(), rec.imu.size());
}

TEST(Ros2Bag, DamagedMcapBytesGiveAnErrorOrAPrefixNeverACrash) {
  // Every byte position class: record headers, chunk fields, compressed data, CDR payloads.
  for (const std::string compression : {"", "zstd", "lz4"}) {
    const std::string source = temp_path("damage_src.mcap");
    const Recording rec = write_mcap(source, compression, 3, 300);
    const std::vector<std::uint8_t> clean = read_file(source);
    std::mt19937 rng(11);
    std::uniform_int_distribution<std::size_t> at(0, clean.size() - 1);
    std::uniform_int_distribution<int> value(0, 255);
    const std::string path = temp_path("damaged.mcap");
    int errors = 0, prefixes = 0;
    for (int trial = 0; trial < 150; ++trial) {
      std::vector<std::uint8_t> bytes = clean;
      for (int k = 0; k < 1 + trial % 4; ++k)
        bytes[at(rng)] = static_cast<std::uint8_t>(value(rng));
      write_file(path, bytes);
      try {
        const ReadBack back = read_back(path);
        ++prefixes;
        EXPECT_LE(back.scans.size(), rec.scans.size());
        EXPECT_LE(back.imu.size(), rec.imu.size());
      } catch (const earol::Error&) {
        ++errors;  // anything else (std::bad_alloc, std::out_of_range, a crash) fails the test
      }
    }
    EXPECT_EQ(errors + prefixes, 150) << compression;
  }
}

// ---- the odometry result for viewers -------------------------------------------------------

TEST(Ros2Bag, LioResultMcapHoldsTheTopicsTypesAndCountsViewersExpect) {
  std::vector<earol::io::TumPose> poses(25);
  for (int i = 0; i < 25; ++i) {
    poses[i].stamp_s = 1700000000.0 + 0.1 * i;
    poses[i].T = Eigen::Translation3d(0.3 * i, -0.1 * i, 1.0 + 0.01 * i) *
                 Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d(0.2, 0.1, 1.0).normalized());
  }
  std::vector<Eigen::Vector3f> map(1000);
  for (int i = 0; i < 1000; ++i) map[i] = Eigen::Vector3f(0.5f * i, -2.0f, 0.25f);
  const Eigen::Isometry3d T_body_lidar =
      Eigen::Translation3d(0.1, 0.0, -0.05) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  const std::string path = temp_path("result.mcap");
  earol::io::write_lio_result_mcap(path, poses, T_body_lidar, map);
  EXPECT_THROW(earol::io::write_lio_result_mcap(path, {}, T_body_lidar, map), earol::Error);
  std::vector<earol::io::TumPose> unsorted = poses;
  std::swap(unsorted[3], unsorted[4]);
  EXPECT_THROW(
      earol::io::write_lio_result_mcap(temp_path("bad_result.mcap"), unsorted, T_body_lidar, map),
      earol::Error);
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 absent: the independent reader needs it";
  const std::string out = tool_output("dump " + path);
  for (const char* line :
       {"channel /tf_static tf2_msgs/msg/TFMessage cdr 1\n",
        "channel /tf tf2_msgs/msg/TFMessage cdr 25\n",
        "channel /odometry nav_msgs/msg/Odometry cdr 25\n",
        "channel /path nav_msgs/msg/Path cdr 1\n",
        "channel /map sensor_msgs/msg/PointCloud2 cdr 1\n",
        "summary True footer_crc_ok True stats (53, ", "time_ordered True\n",
        "tf /tf_static 2 map>odom:0.0,0.0,0.0,0.0,0.0,0.0,1.0 base_link>livox_frame:",
        "tf /tf 1 odom>base_link:",
        "cloud /map map 1 1000 x@0:7,y@4:7,z@8:7 0 12 12000 12000 1 0.0 -2.0 0.25 "
        "rest 0\n"}) {
    EXPECT_NE(out.find(line), std::string::npos) << line << " not in:\n" << out;
  }
  // Every message decodes to its last byte ("rest 0") and holds the poses it was given.
  const auto o = out.find("\nodometry ");
  ASSERT_NE(o, std::string::npos) << out;
  long long sec = 0, nsec = 0;
  char frame[32] = {}, child[32] = {};
  double v[7];
  int rest = -1;
  ASSERT_EQ(std::sscanf(
                out.c_str() + o + 1,
                "odometry /odometry %lld %lld %31s %31s %lf %lf %lf %lf %lf %lf %lf rest %d", &sec,
                &nsec, frame, child, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &rest),
            12)
      << out;
  EXPECT_STREQ(frame, "odom");
  EXPECT_STREQ(child, "base_link");
  EXPECT_EQ(rest, 0);
  EXPECT_EQ(sec * 1000000000LL + nsec, earol::ns_from_seconds(poses[0].stamp_s));
  const auto p = out.find("\npath ");
  ASSERT_NE(p, std::string::npos) << out;
  int n = 0;
  ASSERT_EQ(std::sscanf(out.c_str() + p + 1,
                        "path /path map %d %lld %lld %31s %lf %lf %lf %lf %lf %lf %lf rest %d", &n,
                        &sec, &nsec, frame, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &rest),
            12)
      << out;
  EXPECT_EQ(n, 25);
  EXPECT_EQ(rest, 0);
  EXPECT_STREQ(frame, "map");
  const Eigen::Quaterniond q_last(poses.back().T.rotation());
  EXPECT_EQ(v[0], poses.back().T.translation().x());
  EXPECT_EQ(v[2], poses.back().T.translation().z());
  EXPECT_EQ(v[5], q_last.z());
  EXPECT_EQ(v[6], q_last.w());
  int decoded = 0;
  for (auto at = out.find(" rest "); at != std::string::npos; at = out.find(" rest ", at + 1)) {
    EXPECT_EQ(std::atoi(out.c_str() + at + 6), 0) << out.substr(out.rfind('\n', at) + 1, 60);
    ++decoded;
  }
  EXPECT_EQ(decoded, 5);  // /tf_static, /tf, /odometry, /path and /map
}

// ---- what the format is and what is refused ----------------------------------------------------

TEST(Ros2Bag, TheFormatIsToldByContentAndBadInputIsNamed) {
  const std::string mcap = temp_path("content.mcap");
  write_mcap(mcap, "lz4", 2, 100);
  const std::string misnamed = temp_path("really_mcap.bag");
  fs::copy_file(mcap, misnamed, fs::copy_options::overwrite_existing);
  EXPECT_EQ(earol::io::detect_bag_format(misnamed), BagFormat::kMcap);
  EXPECT_EQ(read_back(misnamed).scans.size(), 2u);
  if (earol::io::bag_support_available()) {
    const std::string ros1 = temp_path("really_ros1.mcap");
    {
      earol::io::BagWriter w(ros1);
      write_recording(w, true, 2, 100);
    }
    EXPECT_EQ(earol::io::detect_bag_format(ros1), BagFormat::kRos1);
    EXPECT_EQ(read_back(ros1).scans.size(), 2u);
  }

  auto error_of = [](const std::string& path, const BagSourceConfig& cfg = {}) -> std::string {
    try {
      read_back(path, cfg);
    } catch (const earol::Error& e) {
      return e.what();
    }
    return "";
  };
  const std::string text = temp_path("text.mcap");
  std::ofstream(text) << "hello\n";
  EXPECT_NE(error_of(text).find("not a recording earol reads"), std::string::npos)
      << error_of(text);
  const std::string empty_dir = temp_path("empty_dir");
  fs::remove_all(empty_dir);
  fs::create_directories(empty_dir);
  EXPECT_NE(error_of(empty_dir).find("no metadata.yaml"), std::string::npos) << error_of(empty_dir);
  std::ofstream(empty_dir + "/metadata.yaml")
      << "rosbag2_bagfile_information:\n  storage_identifier: mcap\n"
         "  relative_file_paths:\n    - gone_0.mcap\n";
  EXPECT_NE(error_of(empty_dir).find("gone_0.mcap"), std::string::npos) << error_of(empty_dir);
  EXPECT_NE(error_of(temp_path("no_such.db3")).find("no_such.db3"), std::string::npos);
  std::ofstream(empty_dir + "/metadata.yaml")
      << "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n"
         "  compression_mode: MESSAGE\n  compression_format: zstd\n"
         "  relative_file_paths:\n    - gone_0.db3\n";
  EXPECT_NE(error_of(empty_dir).find("compression_mode: message"), std::string::npos)
      << error_of(empty_dir);
  const std::string zst = temp_path("file.db3.zstd");
  std::ofstream(zst) << "\x28\xB5\x2F\xFD rest";
  EXPECT_NE(error_of(zst).find("zstd -d"), std::string::npos) << error_of(zst);

  BagSourceConfig cfg;
  cfg.lidar_topic = "/velodyne_points";
  const std::string msg = error_of(mcap, cfg);
  EXPECT_NE(msg.find("'/velodyne_points'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/livox/lidar (livox_ros_driver2/msg/CustomMsg)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/livox/imu (sensor_msgs/msg/Imu)"), std::string::npos) << msg;
  cfg.lidar_topic = "/ground_truth";  // wrong type
  EXPECT_NE(error_of(mcap, cfg).find("expected livox_ros_driver(2)/CustomMsg"), std::string::npos);
  EXPECT_THROW(earol::io::read_bag_poses(mcap, "/livox/imu"), earol::Error);

  earol::io::McapWriter w(temp_path("bad_input.mcap"));
  ImuSample s;
  s.stamp_s = -1.0;
  EXPECT_THROW(w.write_imu("/imu", s, false), earol::Error);
  s.stamp_s = 3e9;  // beyond int32 seconds
  EXPECT_THROW(w.write_imu("/imu", s, false), earol::Error);
  EXPECT_THROW(w.write_pose("no_slash", 1.0, Eigen::Isometry3d::Identity()), earol::Error);
  w.close();
  EXPECT_THROW(w.write_pose("/gt", 1.0, Eigen::Isometry3d::Identity()), earol::Error);
  EXPECT_THROW(earol::io::McapWriter("/nonexistent_dir/x.mcap"), earol::Error);
  earol::io::McapWriterOptions bad;
  bad.compression = "bz2";
  EXPECT_THROW(earol::io::McapWriter(temp_path("bz2.mcap"), bad), earol::Error);
}

}  // namespace
