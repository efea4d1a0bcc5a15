// What is common to every recording format: telling the format by content, opening the reader
// of that format, and turning raw messages (ROS 1 or CDR) into earol samples in time order.
#include "earol/io/bag_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "bag_formats.hpp"
#include "cdr_messages.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "rosbag_messages.hpp"

namespace earol::io {

namespace fs = std::filesystem;

const char* to_string(BagFormat format) {
  switch (format) {
    case BagFormat::kRos1:
      return "ros1";
    case BagFormat::kRos2Sqlite:
      return "sqlite3";
    case BagFormat::kMcap:
      return "mcap";
  }
  return "unknown";
}

namespace {

constexpr char kRos1Magic[] = "#ROSBAG V2.0\n";
constexpr char kMcapMagic[] = "\x89MCAP0\r\n";
constexpr char kSqliteMagic[] = "SQLite format 3";  // followed by a NUL

BagFormat detect_file_format(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EAROL_CHECK(in, "cannot open bag '" << path << "': no such file or not readable");
  char head[16] = {};
  in.read(head, sizeof head);
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got >= 13 && std::memcmp(head, kRos1Magic, 13) == 0) return BagFormat::kRos1;
  if (got >= 8 && std::memcmp(head, kMcapMagic, 8) == 0) return BagFormat::kMcap;
  if (got >= 16 && std::memcmp(head, kSqliteMagic, 16) == 0) return BagFormat::kRos2Sqlite;
  if (got >= 4 && std::memcmp(head, "\x28\xB5\x2F\xFD", 4) == 0) {
    throw Error("'" + path +
                "' is zstd-compressed as a whole (rosbag2 file compression): decompress it "
                "first (zstd -d) and read the file inside");
  }
  if (got >= 8 && std::memcmp(head, "#ROSBAG ", 8) == 0) {
    throw Error("'" + path + "' is a ROS 1 bag of an older format (" + std::string(head, 12) +
                "); earol reads format 2.0 (rosbag fix converts)");
  }
  throw Error("'" + path +
              "' is not a recording earol reads: neither a ROS 1 bag (format 2.0), an MCAP file, "
              "a rosbag2 SQLite .db3 file nor a rosbag2 folder");
}

}  // namespace

BagFormat detect_bag_format(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return detail::inspect_ros2_folder(path).format;
  return detect_file_format(path);
}

std::unique_ptr<BagReader> open_bag(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return detail::open_ros2_folder(path);
  switch (detect_file_format(path)) {
    case BagFormat::kRos1:
      return detail::open_ros1_bag(path);
    case BagFormat::kMcap:
      return detail::open_mcap_bag(path);
    case BagFormat::kRos2Sqlite:
      return detail::open_sqlite_bag(path);
  }
  throw Error("'" + path + "': unknown recording format");
}

// ---- several files of one recording -----------------------------------------------------------

namespace {

class ConcatenatedBag final : public BagReader {
 public:
  ConcatenatedBag(BagFormat format, std::vector<std::unique_ptr<BagReader>> parts,
                  std::vector<std::string> names, std::string unopened)
      : format_(format),
        parts_(std::move(parts)),
        names_(std::move(names)),
        unopened_(std::move(unopened)) {}

  BagFormat format() const override { return format_; }

  std::optional<std::size_t> message_count(const std::set<std::string>& topics) override {
    std::size_t n = 0;
    for (auto& part : parts_) {
      const std::optional<std::size_t> m = part->message_count(topics);
      if (!m) return std::nullopt;
      n += *m;
    }
    return n;
  }

  const std::vector<BagTopic>& topics() override {
    if (!loaded_) {
      loaded_ = true;
      std::set<std::pair<std::string, std::string>> seen;
      for (auto& part : parts_) {
        for (const BagTopic& t : part->topics()) {
          if (seen.insert({t.topic, t.type}).second) topics_.push_back(t);
        }
      }
    }
    return topics_;
  }

  BagReadOutcome read(const std::set<std::string>& topics,
                      const std::function<void(const BagMessage&)>& on_message) override {
    for (std::size_t i = 0; i < parts_.size(); ++i) {
      BagReadOutcome out = parts_[i]->read(topics, on_message);
      if (out.truncated) {
        // A damaged part ends the recording: later parts would leave a gap in time.
        out.stop_reason = names_[i] + ": " + out.stop_reason;
        if (i + 1 < parts_.size()) {
          out.stop_reason +=
              "; " + std::to_string(parts_.size() - i - 1) + " later storage file(s) not read";
        }
        return out;
      }
    }
    BagReadOutcome out;
    if (!unopened_.empty()) {
      out.truncated = true;
      out.stop_reason = unopened_;
    }
    return out;
  }

 private:
  BagFormat format_;
  std::vector<std::unique_ptr<BagReader>> parts_;
  std::vector<std::string> names_;
  std::string unopened_;
  std::vector<BagTopic> topics_;
  bool loaded_ = false;
};

}  // namespace

std::unique_ptr<BagReader> detail::concatenate_bags(BagFormat format,
                                                    std::vector<std::unique_ptr<BagReader>> parts,
                                                    std::vector<std::string> names,
                                                    std::string unopened) {
  if (parts.size() == 1 && unopened.empty()) return std::move(parts.front());
  return std::make_unique<ConcatenatedBag>(format, std::move(parts), std::move(names),
                                           std::move(unopened));
}

// ---- samples --------------------------------------------------------------------------------

void BagSourceConfig::validate() const {
  EAROL_CHECK(!lidar_topic.empty(), "bag source: lidar_topic must not be empty");
  EAROL_CHECK(!imu_topic.empty(), "bag source: imu_topic must not be empty");
  EAROL_CHECK(lidar_topic != imu_topic,
              "bag source: lidar_topic and imu_topic are both '" << lidar_topic << "'");
  EAROL_CHECK(std::isfinite(lidar_time_offset_s) && std::abs(lidar_time_offset_s) < 1e6,
              "bag source: lidar_time_offset_s must be finite, got " << lidar_time_offset_s);
}

namespace {

/// What a topic's messages are, from its type and encoding (ROS 1: the MD5 identifies the
/// Livox messages of both drivers; ROS 2 has no MD5, the type name does).
enum class Kind { kUnknown, kImu, kLivox, kLivoxNoTag, kPointCloud2, kPose };

bool is_ros1(const BagTopic& t) { return t.encoding == "ros1"; }
bool is_cdr(const BagTopic& t) { return t.encoding == "cdr"; }

Kind kind_of(const BagTopic& t) {
  if (is_ros1(t)) {
    if (t.md5sum == detail::kLivoxCustomMsgMd5) return Kind::kLivox;
    if (t.md5sum == detail::kLivoxCustomMsgNoTagMd5) return Kind::kLivoxNoTag;
    if (t.type == detail::kImuType) return Kind::kImu;
    if (t.type == detail::kPointCloud2Type) return Kind::kPointCloud2;
    if (t.type == detail::kPoseStampedType) return Kind::kPose;
    // ROS 1 messages in MCAP carry no MD5: the current drivers' CustomMsg (with tag).
    if (t.md5sum.empty() &&
        (t.type == "livox_ros_driver2/CustomMsg" || t.type == "livox_ros_driver/CustomMsg"))
      return Kind::kLivox;
  } else if (is_cdr(t)) {
    if (t.type == detail::kImuType2) return Kind::kImu;
    if (t.type == detail::kPointCloud2Type2) return Kind::kPointCloud2;
    if (t.type == detail::kPoseStampedType2) return Kind::kPose;
    // livox_ros_driver2 and livox_ros2_driver (livox_interfaces): the same CustomPoint with tag.
    if (t.type == detail::kLivoxCustomMsgType2 || t.type == "livox_ros_driver/msg/CustomMsg" ||
        t.type == "livox_interfaces/msg/CustomMsg")
      return Kind::kLivox;
  }
  return Kind::kUnknown;
}

std::string describe(const std::vector<BagTopic>& topics) {
  std::set<std::string> names;
  for (const BagTopic& c : topics) names.insert(c.topic + " (" + c.type + ")");
  if (names.empty()) return "no topics";
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

const BagTopic* find_topic(const std::vector<BagTopic>& topics, const std::string& topic) {
  for (const BagTopic& c : topics) {
    if (c.topic == topic) return &c;
  }
  return nullptr;
}

std::string encoding_note(const BagTopic& t) {
  return is_ros1(t) || is_cdr(t) ? "" : " in encoding '" + t.encoding + "'";
}

/// Turns raw messages into earol samples: unit of acceleration, clock offset, order.
class SensorDispatcher {
 public:
  SensorDispatcher(const BagSourceConfig& config,
                   const std::function<void(const ImuSample&)>& on_imu,
                   const std::function<void(const LidarScan&)>& on_scan, BagReadReport& report)
      : config_(config), on_imu_(on_imu), on_scan_(on_scan), report_(report) {
    switch (config.acc_unit) {
      case BagSourceConfig::AccUnit::kG:
        decide(true);
        break;
      case BagSourceConfig::AccUnit::kMetersPerSecond2:
        decide(false);
        break;
      case BagSourceConfig::AccUnit::kAuto:
        break;
    }
  }

  void on_message(const BagMessage& m) {
    const BagTopic& c = *m.topic;
    Event e;
    try {
      if (c.topic == config_.imu_topic) {
        if (kind_of(c) != Kind::kImu) return;
        const detail::DecodedImu d =
            is_cdr(c) ? detail::decode_imu_cdr(m.data, m.size) : detail::decode_imu(m.data, m.size);
        e.is_imu = true;
        e.imu.stamp_s = seconds_from_ns(d.header.stamp_ns);  // as FAST-LIO: the header stamp
        e.imu.gyro_imu = d.gyro;
        e.imu.acc_imu = d.acc;
      } else if (c.topic == config_.lidar_topic) {
        switch (kind_of(c)) {
          case Kind::kLivox:
            e.scan = is_cdr(c) ? detail::decode_livox_cdr(m.data, m.size)
                               : detail::decode_livox(m.data, m.size, true);
            if (config_.livox_tag_filter) {
              // FAST-LIO keeps (tag & 0x30) == 0x00 or 0x10: first return, or a second one
              // not flagged as noise; 0x20 and 0x30 are dropped.
              auto& pts = e.scan.points;
              const std::size_t before = pts.size();
              pts.erase(std::remove_if(pts.begin(), pts.end(),
                                       [](const LidarPoint& p) { return (p.tag & 0x30) >= 0x20; }),
                        pts.end());
              report_.tag_filtered_points += before - pts.size();
            }
            break;
          case Kind::kLivoxNoTag:
            e.scan = detail::decode_livox(m.data, m.size, false);
            break;
          case Kind::kPointCloud2:
            e.scan =
                is_cdr(c)
                    ? detail::decode_pointcloud2_cdr(m.data, m.size, config_.require_point_time)
                    : detail::decode_pointcloud2(m.data, m.size, config_.require_point_time);
            break;
          default:
            return;
        }
        e.scan.stamp_s += config_.lidar_time_offset_s;
      } else {
        return;
      }
    } catch (const detail::FormatError&) {
      throw;  // a layout we cannot use: every message of the topic would fail the same way
    } catch (const Error&) {
      ++report_.skipped_messages;
      return;
    }
    if (!decided_) {
      pending_.push_back(std::move(e));
      if (pending_.back().is_imu && ++pending_imu_ >= kAutoSamples) decide_from_pending();
      return;
    }
    deliver(e);
  }

  void finish() {
    if (!decided_) decide_from_pending();
  }

 private:
  struct Event {
    bool is_imu = false;
    ImuSample imu;
    LidarScan scan;
  };
  static constexpr std::size_t kAutoSamples = 20;

  void decide(bool in_g) {
    decided_ = true;
    report_.acc_in_g = in_g;
    acc_scale_ = in_g ? kGravity : 1.0;
  }

  void decide_from_pending() {
    double norm_sum = 0.0;
    std::size_t n = 0;
    for (const Event& e : pending_) {
      if (e.is_imu && e.imu.acc_imu.allFinite()) {
        norm_sum += e.imu.acc_imu.norm();
        ++n;
      }
    }
    // At rest or in ordinary flight the specific force is about 1 g: 1.0 in g, 9.8 in m/s².
    decide(n > 0 && norm_sum / static_cast<double>(n) < 0.5 * kGravity);
    for (Event& e : pending_) deliver(e);
    pending_.clear();
  }

  void deliver(Event& e) {
    const double stamp = e.is_imu ? e.imu.stamp_s : e.scan.stamp_s;
    if (report_.imu_messages + report_.lidar_messages == 0) report_.first_stamp_s = stamp;
    report_.last_stamp_s = stamp;
    if (e.is_imu) {
      e.imu.acc_imu *= acc_scale_;
      ++report_.imu_messages;
      if (on_imu_) on_imu_(e.imu);
    } else {
      ++report_.lidar_messages;
      if (on_scan_) on_scan_(e.scan);
    }
  }

  const BagSourceConfig& config_;
  const std::function<void(const ImuSample&)>& on_imu_;
  const std::function<void(const LidarScan&)>& on_scan_;
  BagReadReport& report_;
  bool decided_ = false;
  double acc_scale_ = 1.0;
  std::vector<Event> pending_;
  std::size_t pending_imu_ = 0;
};

}  // namespace

BagReadReport read_bag(const std::string& path, const BagSourceConfig& config,
                       const std::function<void(const ImuSample&)>& on_imu,
                       const std::function<void(const LidarScan&)>& on_scan) {
  config.validate();
  std::unique_ptr<BagReader> bag = open_bag(path);
  BagReadReport report;
  report.format = to_string(bag->format());
  const std::vector<BagTopic>& topics = bag->topics();
  std::set<std::string> listed;
  for (const BagTopic& c : topics) {
    if (listed.insert(c.topic + " (" + c.type + ")").second) {
      report.available_topics.push_back(c.topic + " (" + c.type + ")");
    }
  }
  std::sort(report.available_topics.begin(), report.available_topics.end());
  const BagTopic* lidar = find_topic(topics, config.lidar_topic);
  const BagTopic* imu = find_topic(topics, config.imu_topic);
  EAROL_CHECK(lidar && imu, "bag '" << path << "' has no topic "
                                    << (lidar ? "" : "'" + config.lidar_topic + "' (lidar_topic)")
                                    << (!lidar && !imu ? " and no topic " : "")
                                    << (imu ? "" : "'" + config.imu_topic + "' (imu_topic)")
                                    << "; it has: " << describe(topics));
  EAROL_CHECK(kind_of(*imu) == Kind::kImu, "bag '" << path << "': imu_topic '" << config.imu_topic
                                                   << "' is " << imu->type << encoding_note(*imu)
                                                   << ", expected sensor_msgs/Imu");
  const Kind lidar_kind = kind_of(*lidar);
  EAROL_CHECK(lidar_kind == Kind::kLivox || lidar_kind == Kind::kLivoxNoTag ||
                  lidar_kind == Kind::kPointCloud2,
              "bag '" << path << "': lidar_topic '" << config.lidar_topic << "' is " << lidar->type
                      << encoding_note(*lidar)
                      << (lidar->md5sum.empty() ? "" : " (md5 " + lidar->md5sum + ")")
                      << ", expected livox_ros_driver(2)/CustomMsg or sensor_msgs/PointCloud2");
  report.lidar_type = lidar->type;

  SensorDispatcher dispatcher(config, on_imu, on_scan, report);
  const BagReadOutcome outcome = bag->read({config.lidar_topic, config.imu_topic},
                                           [&](const BagMessage& m) { dispatcher.on_message(m); });
  dispatcher.finish();
  report.truncated = outcome.truncated;
  report.stop_reason = outcome.stop_reason;
  return report;
}

std::vector<TumPose> read_bag_poses(const std::string& path, const std::string& topic) {
  std::unique_ptr<BagReader> bag = open_bag(path);
  const BagTopic* c = find_topic(bag->topics(), topic);
  EAROL_CHECK(c, "bag '" << path << "' has no topic '" << topic
                         << "'; it has: " << describe(bag->topics()));
  EAROL_CHECK(kind_of(*c) == Kind::kPose, "bag '" << path << "': topic '" << topic << "' is "
                                                  << c->type << encoding_note(*c)
                                                  << ", expected geometry_msgs/PoseStamped");
  std::vector<TumPose> poses;
  bag->read({topic}, [&](const BagMessage& m) {
    if (kind_of(*m.topic) != Kind::kPose) return;
    poses.push_back(is_cdr(*m.topic) ? detail::decode_pose_cdr(m.data, m.size)
                                     : detail::decode_pose(m.data, m.size));
  });
  std::stable_sort(poses.begin(), poses.end(),
                   [](const TumPose& a, const TumPose& b) { return a.stamp_s < b.stamp_s; });
  return poses;
}

std::vector<std::pair<std::string, std::string>> bag_topics(const std::string& path) {
  std::unique_ptr<BagReader> bag = open_bag(path);
  std::set<std::pair<std::string, std::string>> topics;
  for (const BagTopic& c : bag->topics()) topics.insert({c.topic, c.type});
  return {topics.begin(), topics.end()};
}

}  // namespace earol::io
