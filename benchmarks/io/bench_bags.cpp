// Reading and writing one recording in each format, side by side: a 60 s synthetic MID360
// recording (600 livox CustomMsg scans of 20,000 points, 12,000 sensor_msgs/Imu samples in g),
// as a ROS 1 bag, as MCAP with uncompressed, zstd and lz4 chunks, and as a rosbag2 .db3 (its
// CDR messages copied from the MCAP file into the rosbag2 tables). The files are written once
// into the temporary folder; each read benchmark streams every scan and IMU sample through
// read_bag() as `earol lio` does.
#include <benchmark/benchmark.h>
#include <sqlite3.h>

#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "earol/core/math.hpp"
#include "earol/io/bag_reader.hpp"
#include "earol/io/mcap.hpp"
#include "earol/io/rosbag.hpp"

namespace {

namespace fs = std::filesystem;
constexpr int kScans = 600;
constexpr int kPoints = 20000;

struct Recording {
  std::vector<earol::ImuSample> imu;
  std::vector<earol::LidarScan> scans;
};

const Recording& recording() {
  static const Recording rec = [] {
    Recording r;
    std::mt19937 rng(7);
    std::normal_distribution<double> g(0.0, 0.1);
    std::uniform_real_distribution<float> u(-30.0f, 30.0f);
    for (int i = 0; i < 20 * kScans; ++i) {
      earol::ImuSample s;
      s.stamp_s = 1700000000.0 + 0.005 * i;
      s.gyro_imu = Eigen::Vector3d(g(rng), g(rng), g(rng));
      s.acc_imu = Eigen::Vector3d(g(rng), g(rng), earol::kGravity + g(rng));
      r.imu.push_back(s);
    }
    for (int k = 0; k < kScans; ++k) {
      earol::LidarScan scan;
      scan.stamp_s = 1700000000.0 + 0.1 * k;
      scan.points.resize(kPoints);
      for (int i = 0; i < kPoints; ++i) {
        earol::LidarPoint& p = scan.points[i];
        p.x = u(rng);
        p.y = u(rng);
        p.z = u(rng);
        p.intensity = static_cast<float>(i % 200);
        p.time_offset_s = static_cast<float>(std::llround(0.1 * i / kPoints * 1e9) * 1e-9);
        p.line = static_cast<std::uint8_t>(i % 4);
      }
      scan.duration_s = scan.points.back().time_offset_s;
      r.scans.push_back(std::move(scan));
    }
    return r;
  }();
  return rec;
}

template <typename Writer>
void write_all(Writer& w) {
  const Recording& r = recording();
  for (int k = 0; k < kScans; ++k) {
    for (int i = 0; i < 20; ++i) w.write_imu("/livox/imu", r.imu[20 * k + i], true);
    w.write_livox("/livox/lidar", r.scans[k]);
  }
  w.close();
}

std::string path_for(const std::string& name) {
  return (fs::temp_directory_path() / ("earol_bench_io_" + name)).string();
}

/// The raw messages of an MCAP file in rosbag2's SQLite tables.
void mcap_to_db3(const std::string& mcap, const std::string& db3) {
  fs::remove(db3);
  sqlite3* db = nullptr;
  sqlite3_open(db3.c_str(), &db);
  sqlite3_exec(db,
               "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
               " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
               "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,"
               " timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
               "CREATE INDEX timestamp_idx ON messages (timestamp ASC); BEGIN;",
               nullptr, nullptr, nullptr);
  const std::unique_ptr<earol::io::BagReader> bag = earol::io::open_bag(mcap);
  std::set<std::string> names;
  sqlite3_stmt* topic = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", -1, &topic, nullptr);
  int id = 0;
  std::map<std::string, int> ids;
  for (const earol::io::BagTopic& t : bag->topics()) {
    ids[t.topic] = ++id;
    names.insert(t.topic);
    sqlite3_bind_int(topic, 1, id);
    sqlite3_bind_text(topic, 2, t.topic.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(topic, 3, t.type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_step(topic);
    sqlite3_reset(topic);
  }
  sqlite3_finalize(topic);
  sqlite3_stmt* msg = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)", -1,
                     &msg, nullptr);
  bag->read(names, [&](const earol::io::BagMessage& m) {
    sqlite3_bind_int(msg, 1, ids[m.topic->topic]);
    sqlite3_bind_int64(msg, 2, m.time_ns);
    sqlite3_bind_blob(msg, 3, m.data, static_cast<int>(m.size), SQLITE_STATIC);
    sqlite3_step(msg);
    sqlite3_reset(msg);
  });
  sqlite3_finalize(msg);
  sqlite3_exec(db, "COMMIT;", nullptr, nullptr, nullptr);
  sqlite3_close(db);
}

/// "ros1", "mcap", "mcap_zstd", "mcap_lz4" or "db3": written once, then reused.
const std::string& file(const std::string& kind) {
  static std::vector<std::pair<std::string, std::string>> made;
  for (const auto& [k, p] : made) {
    if (k == kind) return p;
  }
  const std::string path = path_for(kind + (kind == "ros1"  ? ".bag"
                                            : kind == "db3" ? ".db3"
                                                            : ".mcap"));
  if (kind == "db3") {
    mcap_to_db3(file("mcap"), path);
  } else if (kind == "ros1") {
    earol::io::BagWriter w(path);
    write_all(w);
  } else {
    earol::io::McapWriterOptions o;
    o.compression = kind == "mcap" ? "" : kind.substr(5);
    earol::io::McapWriter w(path, o);
    write_all(w);
  }
  made.emplace_back(kind, path);
  return made.back().second;
}

void BM_ReadBag(benchmark::State& state, const std::string& kind) {
  const std::string& path = file(kind);
  std::size_t points = 0;
  for (auto _ : state) {
    points = 0;
    const earol::io::BagReadReport report = earol::io::read_bag(
        path, {}, [](const earol::ImuSample&) {},
        [&](const earol::LidarScan& s) { points += s.points.size(); });
    if (report.lidar_messages != kScans) state.SkipWithError("not every scan was read");
  }
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["realtime_x"] = benchmark::Counter(
      0.1 * kScans, benchmark::Counter::kIsIterationInvariantRate);  // recorded seconds per second
  state.counters["file_MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
}

void BM_WriteBag(benchmark::State& state, const std::string& kind) {
  recording();
  const std::string path = path_for("write_" + kind + (kind == "ros1" ? ".bag" : ".mcap"));
  for (auto _ : state) {
    if (kind == "ros1") {
      earol::io::BagWriter w(path);
      write_all(w);
    } else {
      earol::io::McapWriterOptions o;
      o.compression = kind == "mcap" ? "" : kind.substr(5);
      earol::io::McapWriter w(path, o);
      write_all(w);
    }
  }
  state.counters["realtime_x"] =
      benchmark::Counter(0.1 * kScans, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["file_MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
  fs::remove(path);
}

}  // namespace

BENCHMARK_CAPTURE(BM_ReadBag, ros1, std::string("ros1"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadBag, mcap, std::string("mcap"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadBag, mcap_zstd, std::string("mcap_zstd"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadBag, mcap_lz4, std::string("mcap_lz4"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadBag, db3, std::string("db3"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteBag, ros1, std::string("ros1"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteBag, mcap, std::string("mcap"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteBag, mcap_zstd, std::string("mcap_zstd"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteBag, mcap_lz4, std::string("mcap_lz4"))->Unit(benchmark::kMillisecond);
