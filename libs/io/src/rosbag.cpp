// ROS 1 bag storage through Debian's librosbag (writing; indexed reading) and a sequential
// chunk scanner of our own for bags that librosbag refuses (truncated or never closed).
// Message bytes are encoded and decoded in rosbag_messages.cpp; turning them into samples is
// common to every format (bag_reader.cpp).
#include "earol/io/rosbag.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "bag_formats.hpp"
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
}  // namespace earol::io
namespace earol::io::detail {
std::unique_ptr<BagReader> open_ros1_bag(const std::string& path) {
  throw Error("cannot read ROS 1 bag '" + path + "': earol was built without librosbag");
}
}  // namespace earol::io::detail
namespace earol::io {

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

using Connection = BagTopic;
using ScanOutcome = BagReadOutcome;
using OnMessage = std::function<void(const Connection&, std::int64_t time_ns,
                                     const std::uint8_t* data, std::size_t size)>;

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
      pos = data_pos + data_len;  // data_pos is past both length fields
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
    c.type = conn["type"];
    c.md5sum = conn["md5sum"];
    c.encoding = "ros1";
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

// ---- the layout check before librosbag --------------------------------------------------------

// librosbag trusts every length and offset it reads: one damaged byte can make it allocate
// gigabytes or read a record from the middle of another. Before it opens a bag, every record
// from the bag header to the end must fit in the file, the header's index_pos and each chunk
// info's chunk_pos must name a record of the right kind, and a chunk's uncompressed size must
// be plausible. Returns where and why the layout is damaged, or "" when librosbag may read it.
std::string damaged_layout(const std::string& path) {
  constexpr std::uint8_t kOpBagHeader = 0x03, kOpChunkInfo = 0x06;
  constexpr std::uint32_t kMaxChunkSize = 1u << 30;
  std::ifstream in(path, std::ios::binary);
  if (!in) return "cannot open the file";
  in.seekg(0, std::ios::end);
  const std::uint64_t file_size = static_cast<std::uint64_t>(in.tellg());
  std::map<std::uint64_t, std::uint8_t> op_at;  // record start -> op
  std::vector<std::uint64_t> chunk_positions;
  std::uint64_t index_pos = 0;
  bool have_bag_header = false;
  std::vector<std::uint8_t> header;
  Fields fields;
  // A bag cut off while recording has no index yet: librosbag says so itself.
  const auto cut_off = [&](const std::string& why) {
    return have_bag_header && index_pos == 0 ? std::string() : why;
  };
  std::uint64_t pos = kMagicSize;
  while (pos < file_size) {
    const std::string at = " at byte " + std::to_string(pos);
    std::uint32_t header_len = 0, data_len = 0;
    in.seekg(static_cast<std::streamoff>(pos));
    if (file_size - pos < 4 || !in.read(reinterpret_cast<char*>(&header_len), 4) ||
        header_len > file_size - pos - 4) {
      return cut_off("record header" + at + " runs past the end of the file");
    }
    header.resize(header_len);
    in.read(reinterpret_cast<char*>(header.data()), header_len);
    if (!in || !parse_fields(header.data(), header_len, fields)) {
      return "malformed record header" + at;
    }
    const std::uint64_t data_pos = pos + 8 + header_len;  // after both length fields
    if (data_pos > file_size || !in.read(reinterpret_cast<char*>(&data_len), 4) ||
        data_len > file_size - data_pos) {
      return cut_off("record data" + at + " runs past the end of the file");
    }
    std::uint8_t op = 0;
    if (!field_as(fields, "op", op)) return "record" + at + " has no op";
    op_at[pos] = op;
    if (op == kOpBagHeader) {
      if (have_bag_header || !field_as(fields, "index_pos", index_pos)) {
        return "bad bag header record" + at;
      }
      have_bag_header = true;
    } else if (op == kOpChunk) {
      std::uint32_t size = 0;
      const auto compression = fields.find("compression");
      if (!field_as(fields, "size", size) || compression == fields.end()) {
        return "chunk" + at + " without size or compression";
      }
      if ((compression->second == "none" && size != data_len) || size > kMaxChunkSize) {
        return "chunk" + at + " claims " + std::to_string(size) + " bytes uncompressed for " +
               std::to_string(data_len) + " stored";
      }
    } else if (op == kOpChunkInfo) {
      std::uint64_t chunk_pos = 0;
      if (!field_as(fields, "chunk_pos", chunk_pos)) return "chunk info" + at + " has no chunk_pos";
      chunk_positions.push_back(chunk_pos);
    }
    pos = data_pos + data_len;
  }
  if (!have_bag_header) return "no bag header record";
  if (index_pos == 0) return "";  // not indexed: librosbag says so itself
  const auto index = op_at.find(index_pos);
  if (index == op_at.end() || index->second == kOpBagHeader || index->second == kOpChunk) {
    return "index_pos " + std::to_string(index_pos) + " is not the start of the index";
  }
  for (const std::uint64_t chunk_pos : chunk_positions) {
    const auto chunk = op_at.find(chunk_pos);
    if (chunk == op_at.end() || chunk->second != kOpChunk) {
      return "chunk_pos " + std::to_string(chunk_pos) + " of the index is not a chunk";
    }
  }
  return "";
}

// ---- the reader ------------------------------------------------------------------------------

class Ros1BagReader final : public BagReader {
 public:
  explicit Ros1BagReader(const std::string& path) : path_(path) {
    {
      std::ifstream probe(path, std::ios::binary);
      EAROL_CHECK(probe, "cannot open bag '" << path << "': no such file or not readable");
    }
    if (const std::string damage = damaged_layout(path); !damage.empty()) {
      open_error_ = "bag damaged (" + damage + ")";
      return;
    }
    try {
      bag_.open(path, rosbag::bagmode::Read);
    } catch (const rosbag::BagUnindexedException&) {
      open_error_ = "bag is not indexed (recording not closed)";
    } catch (const std::exception& e) {
      open_error_ = std::string("bag index unreadable (") + e.what() + ")";
    }
  }

  BagFormat format() const override { return BagFormat::kRos1; }

  std::optional<std::size_t> message_count(const std::set<std::string>& topics) override {
    if (!open_error_.empty()) return std::nullopt;
    try {
      const std::vector<std::string> topic_list(topics.begin(), topics.end());
      return static_cast<std::size_t>(rosbag::View(bag_, rosbag::TopicQuery(topic_list)).size());
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }

  const std::vector<BagTopic>& topics() override {
    if (topics_loaded_) return topics_;
    topics_loaded_ = true;
    if (!open_error_.empty()) {
      // librosbag needs the index at the end of the file: walk the chunks instead.
      SequentialScanner connections_pass(path_, {}, nullptr);
      connections_pass.run();
      topics_ = connections_pass.connections();
    } else {
      rosbag::View all(bag_);
      for (const rosbag::ConnectionInfo* c : all.getConnections()) {
        topics_.push_back({c->topic, c->datatype, "ros1", c->md5sum});
      }
    }
    return topics_;
  }

  BagReadOutcome read(const std::set<std::string>& topics,
                      const std::function<void(const BagMessage&)>& on_message) override {
    if (!open_error_.empty()) {
      const OnMessage forward = [&](const Connection& c, std::int64_t t, const std::uint8_t* d,
                                    std::size_t n) {
        on_message(BagMessage{&c, t, d, n});
      };
      SequentialScanner messages_pass(path_, topics, &forward);
      ScanOutcome out = messages_pass.run();
      out.truncated = true;
      out.stop_reason = open_error_ + "; read sequentially: " +
                        (out.stop_reason.empty() ? "to the end of the file" : out.stop_reason);
      return out;
    }
    ScanOutcome out;
    if (topics.empty()) return out;
    const std::vector<std::string> topic_list(topics.begin(), topics.end());
    rosbag::View view(bag_, rosbag::TopicQuery(topic_list));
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
        ros::serialization::OStream stream(buffer.data(),
                                           static_cast<std::uint32_t>(buffer.size()));
        m.write(stream);
        c = {m.getTopic(), m.getDataType(), "ros1", m.getMD5Sum()};
        time_ns = static_cast<std::int64_t>(m.getTime().toNSec());
      } catch (const std::exception& e) {
        out.truncated = true;
        out.stop_reason = std::string("unreadable message after bag time ") + format_time(last_ns) +
                          ": " + e.what();
        break;
      }
      on_message(BagMessage{&c, time_ns, buffer.data(), buffer.size()});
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

 private:
  std::string path_;
  rosbag::Bag bag_;
  std::string open_error_;
  std::vector<BagTopic> topics_;
  bool topics_loaded_ = false;
};

}  // namespace

}  // namespace earol::io

namespace earol::io::detail {
std::unique_ptr<BagReader> open_ros1_bag(const std::string& path) {
  return std::make_unique<Ros1BagReader>(path);
}
}  // namespace earol::io::detail

namespace earol::io {

#endif  // EAROL_HAVE_ROSBAG

}  // namespace earol::io
