// ROS 1 bag storage through Debian's librosbag (writing; indexed reading) and a sequential
// chunk scanner of our own for bags that librosbag refuses (truncated or never closed).
// Message bytes are encoded and decoded in rosbag_messages.cpp.
#include "earol/io/rosbag.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "rosbag_messages.hpp"

#ifdef EAROL_HAVE_ROSBAG
#include <geometry_msgs/PoseStamped.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <roslz4/lz4s.h>
#include <sensor_msgs/Imu.h>
#endif

namespace earol::io {

void BagSourceConfig::validate() const {
  EAROL_CHECK(!lidar_topic.empty(), "bag source: lidar_topic must not be empty");
  EAROL_CHECK(!imu_topic.empty(), "bag source: imu_topic must not be empty");
  EAROL_CHECK(lidar_topic != imu_topic,
              "bag source: lidar_topic and imu_topic are both '" << lidar_topic << "'");
  EAROL_CHECK(std::isfinite(lidar_time_offset_s) && std::abs(lidar_time_offset_s) < 1e6,
              "bag source: lidar_time_offset_s must be finite, got " << lidar_time_offset_s);
}

#ifndef EAROL_HAVE_ROSBAG

bool bag_support_available() { return false; }
struct BagWriter::Impl {};
BagWriter::BagWriter(const std::string& path) {
  throw Error("cannot write '" + path + "': earol was built without ROS bag support");
}
BagWriter::~BagWriter() = default;
BagWriter::BagWriter(BagWriter&&) noexcept = default;
BagWriter& BagWriter::operator=(BagWriter&&) noexcept = default;
void BagWriter::write_imu(const std::string&, const ImuSample&, bool, const std::string&) {}
void BagWriter::write_livox(const std::string&, const LidarScan&, const std::string&) {}
void BagWriter::write_pose(const std::string&, double, const Eigen::Isometry3d&,
                           const std::string&) {}
void BagWriter::close() {}
BagReadReport read_bag(const std::string& path, const BagSourceConfig&,
                       const std::function<void(const ImuSample&)>&,
                       const std::function<void(const LidarScan&)>&) {
  throw Error("cannot read '" + path + "': earol was built without ROS bag support");
}
std::vector<TumPose> read_bag_poses(const std::string& path, const std::string&) {
  throw Error("cannot read '" + path + "': earol was built without ROS bag support");
}
std::vector<std::pair<std::string, std::string>> bag_topics(const std::string& path) {
  throw Error("cannot read '" + path + "': earol was built without ROS bag support");
}

#else

}  // namespace earol::io

namespace earol::io::detail {
/// Already-serialized message bytes with the type information bag.write() needs.
struct RawMessage {
  const char* datatype = nullptr;
  const char* md5sum = nullptr;
  const char* definition = nullptr;
  const std::vector<std::uint8_t>* bytes = nullptr;
};
}  // namespace earol::io::detail

namespace ros {
namespace message_traits {
template <>
struct MD5Sum<earol::io::detail::RawMessage> {
  static const char* value(const earol::io::detail::RawMessage& m) { return m.md5sum; }
};
template <>
struct DataType<earol::io::detail::RawMessage> {
  static const char* value(const earol::io::detail::RawMessage& m) { return m.datatype; }
};
template <>
struct Definition<earol::io::detail::RawMessage> {
  static const char* value(const earol::io::detail::RawMessage& m) { return m.definition; }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<earol::io::detail::RawMessage> {
  template <typename Stream>
  static void write(Stream& stream, const earol::io::detail::RawMessage& m) {
    const auto n = static_cast<std::uint32_t>(m.bytes->size());
    if (n > 0) std::memcpy(stream.advance(n), m.bytes->data(), n);
  }
  static std::uint32_t serializedLength(const earol::io::detail::RawMessage& m) {
    return static_cast<std::uint32_t>(m.bytes->size());
  }
};
}  // namespace serialization
}  // namespace ros

namespace earol::io {

bool bag_support_available() { return true; }

// ---------------------------------------------------------------------------------------------
// Writing

struct BagWriter::Impl {
  std::string path;
  rosbag::Bag bag;
  std::map<std::string, std::uint32_t> seq;  // per topic
  bool open = false;

  std::uint32_t next_seq(const std::string& topic) { return seq[topic]++; }

  void write(const std::string& topic, std::int64_t stamp_ns, const char* datatype, const char* md5,
             const char* definition, const std::vector<std::uint8_t>& bytes) {
    EAROL_CHECK(open, "bag '" << path << "' is closed");
    EAROL_CHECK(!topic.empty() && topic[0] == '/',
                "bag topic must start with '/', got '" << topic << "'");
    detail::RawMessage msg{datatype, md5, definition, &bytes};
    // ROS 1 bag time must be ≥ 1 ns (ros::TIME_MIN); the header keeps the true stamp.
    ros::Time t;
    t.fromNSec(static_cast<std::uint64_t>(std::max<std::int64_t>(stamp_ns, 1)));
    try {
      bag.write(topic, t, msg);
    } catch (const std::exception& e) {
      throw Error("writing '" + path + "' failed: " + e.what());
    }
  }
};

namespace {
std::int64_t checked_stamp_ns(double stamp_s, const char* what) {
  EAROL_CHECK(std::isfinite(stamp_s) && stamp_s >= 0.0 && stamp_s < 4.0e9,
              what << " stamp must be finite, ≥ 0 and < 4e9 s for a ROS 1 bag, got " << stamp_s);
  return ns_from_seconds(stamp_s);
}
}  // namespace

BagWriter::BagWriter(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    throw Error("cannot create bag '" + path + "': " + e.what());
  }
  impl_->open = true;
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() explicitly to see errors
  }
}
BagWriter::BagWriter(BagWriter&&) noexcept = default;
BagWriter& BagWriter::operator=(BagWriter&&) noexcept = default;

void BagWriter::write_imu(const std::string& topic, const ImuSample& s, bool acc_in_g,
                          const std::string& frame_id) {
  EAROL_CHECK(s.gyro_imu.allFinite() && s.acc_imu.allFinite(),
              "IMU sample at " << s.stamp_s << " s is not finite");
  detail::RosHeader h{impl_->next_seq(topic), checked_stamp_ns(s.stamp_s, "IMU"), frame_id};
  using Traits = ros::message_traits::MD5Sum<sensor_msgs::Imu>;
  impl_->write(topic, h.stamp_ns, detail::kImuType, Traits::value(),
               ros::message_traits::Definition<sensor_msgs::Imu>::value(),
               detail::encode_imu(h, s, acc_in_g));
}

void BagWriter::write_livox(const std::string& topic, const LidarScan& scan,
                            const std::string& frame_id) {
  detail::RosHeader h{impl_->next_seq(topic), checked_stamp_ns(scan.stamp_s, "LiDAR scan"),
                      frame_id};
  impl_->write(topic, h.stamp_ns, detail::kLivoxCustomMsgType, detail::kLivoxCustomMsgMd5,
               detail::kLivoxCustomMsgDefinition, detail::encode_livox(h, scan));
}

void BagWriter::write_pose(const std::string& topic, double stamp_s,
                           const Eigen::Isometry3d& T_world_body, const std::string& frame_id) {
  EAROL_CHECK(T_world_body.matrix().allFinite(), "pose at " << stamp_s << " s is not finite");
  detail::RosHeader h{impl_->next_seq(topic), checked_stamp_ns(stamp_s, "pose"), frame_id};
  impl_->write(topic, h.stamp_ns, detail::kPoseStampedType,
               ros::message_traits::MD5Sum<geometry_msgs::PoseStamped>::value(),
               ros::message_traits::Definition<geometry_msgs::PoseStamped>::value(),
               detail::encode_pose(h, T_world_body));
}

void BagWriter::close() {
  if (!impl_ || !impl_->open) return;
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw Error("closing bag '" + impl_->path + "' failed: " + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Reading: one message loop over either librosbag's index or our sequential scan.

namespace {

struct Connection {
  std::string topic;
  std::string datatype;
  std::string md5sum;
};

struct ScanOutcome {
  bool truncated = false;
  std::string stop_reason;
};

using OnConnections = std::function<void(const std::vector<Connection>&)>;
using OnMessage = std::function<void(const Connection&, std::int64_t time_ns,
                                     const std::uint8_t* data, std::size_t size)>;

std::string describe(const std::vector<Connection>& connections) {
  std::set<std::string> names;
  for (const Connection& c : connections) names.insert(c.topic + " (" + c.datatype + ")");
  if (names.empty()) return "no topics";
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string format_time(std::int64_t ns) {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed << seconds_from_ns(ns) << " s";
  return out.str();
}

// ---- the sequential scanner (bag format 2.0) -------------------------------------------------

constexpr std::uint8_t kOpMsgData = 0x02;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpConnection = 0x07;
constexpr std::size_t kMagicSize = 13;  // "#ROSBAG V2.0\n"

using Fields = std::map<std::string, std::string>;

bool parse_fields(const std::uint8_t* p, std::size_t n, Fields& out) {
  out.clear();
  std::size_t pos = 0;
  while (pos < n) {
    if (n - pos < 4) return false;
    std::uint32_t len;
    std::memcpy(&len, p + pos, 4);
    pos += 4;
    if (len > n - pos) return false;
    const std::string field(reinterpret_cast<const char*>(p + pos), len);
    pos += len;
    const auto eq = field.find('=');
    if (eq == std::string::npos) return false;
    out[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return true;
}

template <typename T>
bool field_as(const Fields& f, const char* name, T& out) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != sizeof(T)) return false;
  std::memcpy(&out, it->second.data(), sizeof(T));
  return true;
}

std::int64_t field_time_ns(const Fields& f) {
  std::uint32_t both[2] = {0, 0};
  const auto it = f.find("time");
  if (it == f.end() || it->second.size() != 8) return 0;
  std::memcpy(both, it->second.data(), 8);
  return static_cast<std::int64_t>(both[0]) * 1000000000LL + both[1];
}

class SequentialScanner {
 public:
  SequentialScanner(const std::string& path, const std::set<std::string>& topics,
                    const OnMessage* on_message)
      : path_(path), topics_(topics), on_message_(on_message) {}

  /// Walk the file; returns how it ended. Connections found are in connections().
  ScanOutcome run() {
    ScanOutcome out;
    std::ifstream in(path_, std::ios::binary);
    EAROL_CHECK(in, "cannot open bag '" << path_ << "'");
    in.seekg(0, std::ios::end);
    const std::uint64_t file_size = static_cast<std::uint64_t>(in.tellg());
    in.seekg(0);
    char magic[kMagicSize];
    if (!in.read(magic, kMagicSize) || std::memcmp(magic, "#ROSBAG V2.0\n", kMagicSize) != 0) {
      throw Error("'" + path_ + "' is not a ROS 1 bag (format 2.0)");
    }
    std::uint64_t pos = kMagicSize;
    std::vector<std::uint8_t> header, data;
    Fields fields;
    while (pos < file_size) {
      std::uint32_t header_len = 0, data_len = 0;
      if (file_size - pos < 4 || !read_u32(in, header_len) || header_len > file_size - pos - 4) {
        return stop(out, "record header cut off at byte " + std::to_string(pos));
      }
      header.resize(header_len);
      in.read(reinterpret_cast<char*>(header.data()), header_len);
      if (!parse_fields(header.data(), header_len, fields)) {
        return stop(out, "malformed record header at byte " + std::to_string(pos));
      }
      const std::uint64_t data_pos = pos + 8 + header_len;
      if (file_size < data_pos || !read_u32(in, data_len)) {
        return stop(out, "record cut off at byte " + std::to_string(pos));
      }
      std::uint8_t op = 0;
      field_as(fields, "op", op);
      const std::uint64_t available = file_size - data_pos;
      const bool complete = data_len <= available;
      if (op == kOpChunk) {
        data.resize(complete ? data_len : available);
        in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size()));
        std::string reason;
        const bool chunk_ok = process_chunk(fields, data, complete, pos, reason);
        if (!chunk_ok || !complete) {
          return stop(
              out, reason.empty() ? "chunk at byte " + std::to_string(pos) + " cut off" : reason);
        }
        ++chunks_;
      } else {
        if (!complete) return stop(out, "record cut off at byte " + std::to_string(pos));
        if (op == kOpConnection) {
          data.resize(data_len);
          in.read(reinterpret_cast<char*>(data.data()), data_len);
          add_connection(fields, data.data(), data.size());
        } else {
          in.seekg(static_cast<std::streamoff>(data_len), std::ios::cur);
        }
      }
      pos = data_pos + 4 + data_len;
    }
    return out;
  }

  const std::vector<Connection>& connections() const { return connections_list_; }
  std::size_t chunks() const { return chunks_; }

 private:
  ScanOutcome& stop(ScanOutcome& out, const std::string& reason) {
    out.truncated = true;
    out.stop_reason = reason + " after " + std::to_string(chunks_) + " complete chunks";
    if (last_time_ns_ > 0)
      out.stop_reason += ", last message at bag time " + format_time(last_time_ns_);
    return out;
  }

  static bool read_u32(std::ifstream& in, std::uint32_t& v) {
    return static_cast<bool>(in.read(reinterpret_cast<char*>(&v), 4));
  }

  void add_connection(const Fields& record, const std::uint8_t* data, std::size_t size) {
    std::uint32_t id = 0;
    if (!field_as(record, "conn", id) || connections_.count(id)) return;
    Fields conn;
    if (!parse_fields(data, size, conn)) return;
    Connection c;
    c.topic = record.count("topic") ? record.at("topic") : conn["topic"];
    c.datatype = conn["type"];
    c.md5sum = conn["md5sum"];
    connections_[id] = c;
    connections_list_.push_back(c);
  }

  // Parses the records of one chunk as far as they are complete and delivers its messages on
  // the wanted topics in time order. Returns false when the rest of the file is unusable.
  bool process_chunk(const Fields& chunk_fields, const std::vector<std::uint8_t>& raw,
                     bool complete, std::uint64_t chunk_pos, std::string& reason) {
    const std::string compression =
        chunk_fields.count("compression") ? chunk_fields.at("compression") : "none";
    std::uint32_t size = 0;
    field_as(chunk_fields, "size", size);
    std::vector<std::uint8_t> inflated;
    const std::vector<std::uint8_t>* records = &raw;
    if (compression == "lz4") {
      if (!complete) {
        reason = "lz4 chunk at byte " + std::to_string(chunk_pos) + " cut off";
        return false;
      }
      inflated.resize(size);
      unsigned int out_size = size;
      std::vector<std::uint8_t> in_copy(raw);
      const int rc = roslz4_buffToBuffDecompress(
          reinterpret_cast<char*>(in_copy.data()), static_cast<unsigned int>(in_copy.size()),
          reinterpret_cast<char*>(inflated.data()), &out_size);
      if (rc != ROSLZ4_OK || out_size != size) {
        reason = "lz4 chunk at byte " + std::to_string(chunk_pos) + " does not decompress";
        return false;
      }
      records = &inflated;
    } else if (compression != "none") {
      reason = "cannot recover a '" + compression + "'-compressed chunk at byte " +
               std::to_string(chunk_pos) + " without the bag index";
      return false;
    }
    struct Pending {
      std::int64_t time_ns;
      std::uint32_t conn;
      std::size_t offset, size;
    };
    std::vector<Pending> pending;
    const std::uint8_t* base = records->data();
    const std::size_t n = records->size();
    std::size_t pos = 0;
    Fields fields;
    while (pos + 4 <= n) {
      std::uint32_t header_len = 0, data_len = 0;
      std::memcpy(&header_len, base + pos, 4);
      if (header_len > n - pos - 4 || n - pos - 4 - header_len < 4) break;
      if (!parse_fields(base + pos + 4, header_len, fields)) break;
      std::memcpy(&data_len, base + pos + 4 + header_len, 4);
      const std::size_t data_off = pos + 8 + header_len;
      if (data_len > n - data_off) break;
      std::uint8_t op = 0;
      field_as(fields, "op", op);
      if (op == kOpConnection) {
        add_connection(fields, base + data_off, data_len);
      } else if (op == kOpMsgData && on_message_) {
        std::uint32_t conn = 0;
        if (field_as(fields, "conn", conn) && connections_.count(conn) &&
            topics_.count(connections_.at(conn).topic)) {
          pending.push_back({field_time_ns(fields), conn, data_off, data_len});
        }
      }
      pos = data_off + data_len;
    }
    std::stable_sort(pending.begin(), pending.end(),
                     [](const Pending& a, const Pending& b) { return a.time_ns < b.time_ns; });
    for (const Pending& m : pending) {
      (*on_message_)(connections_.at(m.conn), m.time_ns, base + m.offset, m.size);
      last_time_ns_ = m.time_ns;
    }
    if (pos != n) {
      reason = "chunk at byte " + std::to_string(chunk_pos) + " cut off inside a record";
      return false;
    }
    return true;
  }

  std::string path_;
  std::set<std::string> topics_;
  const OnMessage* on_message_;
  std::map<std::uint32_t, Connection> connections_;
  std::vector<Connection> connections_list_;
  std::size_t chunks_ = 0;
  std::int64_t last_time_ns_ = 0;
};

// ---- the common loop -------------------------------------------------------------------------

ScanOutcome for_each_message(const std::string& path, const std::set<std::string>& topics,
                             const OnConnections& on_connections, const OnMessage& on_message) {
  {
    std::ifstream probe(path, std::ios::binary);
    EAROL_CHECK(probe, "cannot open bag '" << path << "': no such file or not readable");
  }
  rosbag::Bag bag;
  std::string open_error;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    open_error = "bag is not indexed (recording not closed)";
  } catch (const std::exception& e) {
    open_error = std::string("bag index unreadable (") + e.what() + ")";
  }
  if (!open_error.empty()) {
    // librosbag needs the index at the end of the file: walk the chunks instead.
    SequentialScanner connections_pass(path, topics, nullptr);
    ScanOutcome first = connections_pass.run();
    on_connections(connections_pass.connections());
    SequentialScanner messages_pass(path, topics, &on_message);
    ScanOutcome out = messages_pass.run();
    out.truncated = true;
    out.stop_reason = open_error + "; read sequentially: " +
                      (out.stop_reason.empty() ? "to the end of the file" : out.stop_reason);
    (void)first;
    return out;
  }
  std::vector<Connection> connections;
  {
    rosbag::View all(bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      connections.push_back({c->topic, c->datatype, c->md5sum});
    }
  }
  on_connections(connections);
  ScanOutcome out;
  if (topics.empty()) return out;
  const std::vector<std::string> topic_list(topics.begin(), topics.end());
  rosbag::View view(bag, rosbag::TopicQuery(topic_list));
  std::vector<std::uint8_t> buffer;
  std::int64_t last_ns = 0;
  auto it = view.begin();
  while (true) {
    Connection c;
    std::int64_t time_ns = 0;
    try {
      if (it == view.end()) break;
      const rosbag::MessageInstance& m = *it;
      buffer.resize(m.size());
      ros::serialization::OStream stream(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
      m.write(stream);
      c = {m.getTopic(), m.getDataType(), m.getMD5Sum()};
      time_ns = static_cast<std::int64_t>(m.getTime().toNSec());
    } catch (const std::exception& e) {
      out.truncated = true;
      out.stop_reason = std::string("unreadable message after bag time ") + format_time(last_ns) +
                        ": " + e.what();
      break;
    }
    on_message(c, time_ns, buffer.data(), buffer.size());
    last_ns = time_ns;
    try {
      ++it;
    } catch (const std::exception& e) {
      out.truncated = true;
      out.stop_reason =
          std::string("unreadable data after bag time ") + format_time(last_ns) + ": " + e.what();
      break;
    }
  }
  return out;
}

const Connection* find_topic(const std::vector<Connection>& connections, const std::string& topic) {
  for (const Connection& c : connections) {
    if (c.topic == topic) return &c;
  }
  return nullptr;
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

  void on_message(const Connection& c, std::int64_t time_ns, const std::uint8_t* data,
                  std::size_t size) {
    Event e;
    try {
      if (c.topic == config_.imu_topic) {
        if (c.datatype != detail::kImuType) return;
        const detail::DecodedImu m = detail::decode_imu(data, size);
        e.is_imu = true;
        e.imu.stamp_s = seconds_from_ns(m.header.stamp_ns);  // as FAST-LIO: the header stamp
        e.imu.gyro_imu = m.gyro;
        e.imu.acc_imu = m.acc;
      } else if (c.topic == config_.lidar_topic) {
        if (c.md5sum == detail::kLivoxCustomMsgMd5) {
          e.scan = detail::decode_livox(data, size, true);
        } else if (c.md5sum == detail::kLivoxCustomMsgNoTagMd5) {
          e.scan = detail::decode_livox(data, size, false);
        } else if (c.datatype == detail::kPointCloud2Type) {
          e.scan = detail::decode_pointcloud2(data, size, config_.require_point_time);
        } else {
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
    deliver(e, time_ns);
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
    for (Event& e : pending_) deliver(e, 0);
    pending_.clear();
  }

  void deliver(Event& e, std::int64_t) {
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
  BagReadReport report;
  SensorDispatcher dispatcher(config, on_imu, on_scan, report);
  auto check_connections = [&](const std::vector<Connection>& connections) {
    std::set<std::string> listed;
    for (const Connection& c : connections) {
      if (listed.insert(c.topic + " (" + c.datatype + ")").second) {
        report.available_topics.push_back(c.topic + " (" + c.datatype + ")");
      }
    }
    std::sort(report.available_topics.begin(), report.available_topics.end());
    const Connection* lidar = find_topic(connections, config.lidar_topic);
    const Connection* imu = find_topic(connections, config.imu_topic);
    EAROL_CHECK(lidar && imu, "bag '" << path << "' has no topic "
                                      << (lidar ? "" : "'" + config.lidar_topic + "' (lidar_topic)")
                                      << (!lidar && !imu ? " and no topic " : "")
                                      << (imu ? "" : "'" + config.imu_topic + "' (imu_topic)")
                                      << "; it has: " << describe(connections));
    EAROL_CHECK(imu->datatype == detail::kImuType,
                "bag '" << path << "': imu_topic '" << config.imu_topic << "' is " << imu->datatype
                        << ", expected sensor_msgs/Imu");
    const bool lidar_ok = lidar->md5sum == detail::kLivoxCustomMsgMd5 ||
                          lidar->md5sum == detail::kLivoxCustomMsgNoTagMd5 ||
                          lidar->datatype == detail::kPointCloud2Type;
    EAROL_CHECK(lidar_ok, "bag '" << path << "': lidar_topic '" << config.lidar_topic << "' is "
                                  << lidar->datatype << " (md5 " << lidar->md5sum
                                  << "), expected livox_ros_driver(2)/CustomMsg or "
                                     "sensor_msgs/PointCloud2");
    report.lidar_type = lidar->datatype;
  };
  const ScanOutcome outcome =
      for_each_message(path, {config.lidar_topic, config.imu_topic}, check_connections,
                       [&](const Connection& c, std::int64_t t, const std::uint8_t* d,
                           std::size_t n) { dispatcher.on_message(c, t, d, n); });
  dispatcher.finish();
  report.truncated = outcome.truncated;
  report.stop_reason = outcome.stop_reason;
  return report;
}

std::vector<TumPose> read_bag_poses(const std::string& path, const std::string& topic) {
  std::vector<TumPose> poses;
  for_each_message(
      path, {topic},
      [&](const std::vector<Connection>& connections) {
        const Connection* c = find_topic(connections, topic);
        EAROL_CHECK(c, "bag '" << path << "' has no topic '" << topic
                               << "'; it has: " << describe(connections));
        EAROL_CHECK(c->datatype == detail::kPoseStampedType,
                    "bag '" << path << "': topic '" << topic << "' is " << c->datatype
                            << ", expected geometry_msgs/PoseStamped");
      },
      [&](const Connection& c, std::int64_t, const std::uint8_t* d, std::size_t n) {
        if (c.datatype == detail::kPoseStampedType) poses.push_back(detail::decode_pose(d, n));
      });
  std::stable_sort(poses.begin(), poses.end(),
                   [](const TumPose& a, const TumPose& b) { return a.stamp_s < b.stamp_s; });
  return poses;
}

std::vector<std::pair<std::string, std::string>> bag_topics(const std::string& path) {
  std::set<std::pair<std::string, std::string>> topics;
  for_each_message(
      path, {},
      [&](const std::vector<Connection>& connections) {
        for (const Connection& c : connections) topics.insert({c.topic, c.datatype});
      },
      [](const Connection&, std::int64_t, const std::uint8_t*, std::size_t) {});
  return {topics.begin(), topics.end()};
}

#endif  // EAROL_HAVE_ROSBAG

}  // namespace earol::io
