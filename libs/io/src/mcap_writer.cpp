// MCAP writing (https://mcap.dev/spec): magic, Header, Schema and Channel records at the top of
// the data section as channels appear, Message records gathered into Chunks (each followed by
// its Message Index records), DataEnd, a summary section (Schemas, Channels, Statistics, Chunk
// Indexes) with Summary Offsets, the Footer and the closing magic.
#include "earol/io/mcap.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <vector>

#include "cdr_messages.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "mcap_records.hpp"

namespace earol::io {

void McapWriterOptions::validate() const {
  EAROL_CHECK(compression.empty() || compression == "zstd" || compression == "lz4",
              "MCAP compression must be \"\", zstd or lz4, got '" << compression << "'");
  EAROL_CHECK(chunk_size >= 1024,
              "MCAP chunk_size must be at least 1024 bytes, got " << chunk_size);
}

namespace {

/// Little-endian record content.
class Bytes {
 public:
  template <typename T>
  Bytes& put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    data.insert(data.end(), p, p + sizeof(T));
    return *this;
  }
  Bytes& put_string(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    data.insert(data.end(), s.begin(), s.end());
    return *this;
  }
  Bytes& put_bytes(const std::uint8_t* p, std::size_t n) {
    data.insert(data.end(), p, p + n);
    return *this;
  }
  std::vector<std::uint8_t> data;
};

/// opcode, uint64 length, content.
void append_record(std::vector<std::uint8_t>& out, std::uint8_t op, const std::uint8_t* content,
                   std::size_t n) {
  out.push_back(op);
  const auto len = static_cast<std::uint64_t>(n);
  const auto* p = reinterpret_cast<const std::uint8_t*>(&len);
  out.insert(out.end(), p, p + 8);
  out.insert(out.end(), content, content + n);
}
void append_record(std::vector<std::uint8_t>& out, std::uint8_t op, const Bytes& content) {
  append_record(out, op, content.data.data(), content.data.size());
}

std::int64_t checked_stamp_ns(double stamp_s, const char* what) {
  // builtin_interfaces/Time has int32 seconds.
  EAROL_CHECK(std::isfinite(stamp_s) && stamp_s >= 0.0 && stamp_s < 2.1e9,
              what << " stamp must be finite, ≥ 0 and < 2.1e9 s for ROS 2, got " << stamp_s);
  return ns_from_seconds(stamp_s);
}

}  // namespace

struct McapWriter::Impl {
  std::string path;
  McapWriterOptions options;
  std::ofstream out;
  std::uint64_t pos = 0;  // bytes written so far
  bool open = false;

  struct Channel {
    std::uint16_t id;
    std::uint16_t schema_id;
    std::string topic, encoding, schema_name;
    std::uint64_t messages = 0;
  };
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, text;
  };
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::map<std::string, std::uint16_t> channel_of_topic;
  std::map<std::string, std::uint16_t> sensor_channel;  // write_imu & co, by topic

  // The open chunk.
  std::vector<std::uint8_t> chunk;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index;
  std::uint64_t chunk_start = 0, chunk_end = 0;
  // Summary.
  std::vector<std::uint8_t> chunk_indexes;  // ChunkIndex records
  std::uint32_t chunk_count = 0;
  std::uint64_t message_count = 0, first_time = 0, last_time = 0;

  void emit(const std::uint8_t* p, std::size_t n) {
    out.write(reinterpret_cast<const char*>(p), static_cast<std::streamsize>(n));
    if (!out) throw Error("writing '" + path + "' failed");
    pos += n;
  }
  void emit(const std::vector<std::uint8_t>& v) { emit(v.data(), v.size()); }

  Bytes schema_record(const Schema& s) const {
    Bytes b;
    b.put<std::uint16_t>(s.id).put_string(s.name).put_string(s.encoding);
    b.put<std::uint32_t>(static_cast<std::uint32_t>(s.text.size()));
    b.put_bytes(reinterpret_cast<const std::uint8_t*>(s.text.data()), s.text.size());
    return b;
  }
  Bytes channel_record(const Channel& c) const {
    Bytes b;
    b.put<std::uint16_t>(c.id)
        .put<std::uint16_t>(c.schema_id)
        .put_string(c.topic)
        .put_string(c.encoding);
    b.put<std::uint32_t>(0);  // metadata: an empty map
    return b;
  }

  void flush_chunk() {
    if (chunk.empty()) return;
    std::vector<std::uint8_t> compressed;
    const std::uint8_t* records = chunk.data();
    std::size_t records_size = chunk.size();
    if (options.compression == "zstd") {
      compressed.resize(ZSTD_compressBound(chunk.size()));
      const std::size_t n =
          ZSTD_compress(compressed.data(), compressed.size(), chunk.data(), chunk.size(), 3);
      EAROL_CHECK(!ZSTD_isError(n), "zstd compression failed: " << ZSTD_getErrorName(n));
      compressed.resize(n);
    } else if (options.compression == "lz4") {
      compressed.resize(LZ4F_compressFrameBound(chunk.size(), nullptr));
      const std::size_t n = LZ4F_compressFrame(compressed.data(), compressed.size(), chunk.data(),
                                               chunk.size(), nullptr);
      EAROL_CHECK(!LZ4F_isError(n), "lz4 compression failed: " << LZ4F_getErrorName(n));
      compressed.resize(n);
    }
    if (!options.compression.empty()) {
      records = compressed.data();
      records_size = compressed.size();
    }
    Bytes head;
    head.put<std::uint64_t>(chunk_start).put<std::uint64_t>(chunk_end);
    head.put<std::uint64_t>(chunk.size());
    head.put<std::uint32_t>(detail::crc32(chunk.data(), chunk.size()));
    head.put_string(options.compression);
    head.put<std::uint64_t>(records_size);
    const std::uint64_t chunk_pos = pos;
    std::vector<std::uint8_t> frame;
    frame.push_back(detail::kOpChunk);
    const std::uint64_t len = head.data.size() + records_size;
    frame.insert(frame.end(), reinterpret_cast<const std::uint8_t*>(&len),
                 reinterpret_cast<const std::uint8_t*>(&len) + 8);
    emit(frame);
    emit(head.data);
    emit(records, records_size);
    const std::uint64_t chunk_length = pos - chunk_pos;
    // Message Index records, one per channel of the chunk.
    const std::uint64_t index_pos = pos;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> index_offsets;
    for (const auto& [channel, entries] : chunk_index) {
      Bytes b;
      b.put<std::uint16_t>(channel);
      b.put<std::uint32_t>(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [t, offset] : entries) b.put<std::uint64_t>(t).put<std::uint64_t>(offset);
      std::vector<std::uint8_t> rec;
      append_record(rec, detail::kOpMessageIndex, b);
      index_offsets.push_back({channel, pos});
      emit(rec);
    }
    Bytes ci;
    ci.put<std::uint64_t>(chunk_start).put<std::uint64_t>(chunk_end);
    ci.put<std::uint64_t>(chunk_pos).put<std::uint64_t>(chunk_length);
    ci.put<std::uint32_t>(static_cast<std::uint32_t>(index_offsets.size() * 10));
    for (const auto& [channel, offset] : index_offsets) {
      ci.put<std::uint16_t>(channel).put<std::uint64_t>(offset);
    }
    ci.put<std::uint64_t>(pos - index_pos);
    ci.put_string(options.compression);
    ci.put<std::uint64_t>(records_size).put<std::uint64_t>(chunk.size());
    append_record(chunk_indexes, detail::kOpChunkIndex, ci);
    ++chunk_count;
    chunk.clear();
    chunk_index.clear();
  }

  void write(std::uint16_t channel, std::int64_t log_time_ns, const std::uint8_t* data,
             std::size_t size) {
    EAROL_CHECK(open, "MCAP file '" << path << "' is closed");
    EAROL_CHECK(channel < channels.size(), "MCAP channel " << channel << " was not added");
    EAROL_CHECK(log_time_ns >= 0, "MCAP log time must be ≥ 0, got " << log_time_ns << " ns");
    Channel& c = channels[channel];
    const auto t = static_cast<std::uint64_t>(log_time_ns);
    if (chunk.empty()) chunk_start = chunk_end = t;
    chunk_start = std::min(chunk_start, t);
    chunk_end = std::max(chunk_end, t);
    chunk_index[channel].push_back({t, chunk.size()});
    Bytes head;
    head.put<std::uint16_t>(channel).put<std::uint32_t>(static_cast<std::uint32_t>(c.messages));
    head.put<std::uint64_t>(t).put<std::uint64_t>(t);  // log time, publish time
    chunk.push_back(detail::kOpMessage);
    const std::uint64_t len = head.data.size() + size;
    chunk.insert(chunk.end(), reinterpret_cast<const std::uint8_t*>(&len),
                 reinterpret_cast<const std::uint8_t*>(&len) + 8);
    chunk.insert(chunk.end(), head.data.begin(), head.data.end());
    chunk.insert(chunk.end(), data, data + size);
    ++c.messages;
    if (message_count == 0) first_time = last_time = t;
    first_time = std::min(first_time, t);
    last_time = std::max(last_time, t);
    ++message_count;
    if (chunk.size() >= options.chunk_size) flush_chunk();
  }

  std::uint16_t sensor(const std::string& topic, const char* type, const char* text) {
    const auto it = sensor_channel.find(topic);
    if (it != sensor_channel.end()) return it->second;
    const std::uint16_t id = add_channel(topic, type, text, "cdr", "ros2msg");
    sensor_channel[topic] = id;
    return id;
  }

  std::uint16_t add_channel(const std::string& topic, const std::string& schema_name,
                            const std::string& schema_text, const std::string& message_encoding,
                            const std::string& schema_encoding) {
    EAROL_CHECK(open, "MCAP file '" << path << "' is closed");
    EAROL_CHECK(!topic.empty() && topic[0] == '/',
                "MCAP topic must start with '/', got '" << topic << "'");
    const auto existing = channel_of_topic.find(topic);
    if (existing != channel_of_topic.end()) {
      const Channel& c = channels[existing->second];
      EAROL_CHECK(c.schema_name == schema_name && c.encoding == message_encoding,
                  "MCAP topic '" << topic << "' already has type " << c.schema_name);
      return c.id;
    }
    EAROL_CHECK(channels.size() < 65535, "too many MCAP channels");
    std::uint16_t schema_id = 0;
    for (const Schema& s : schemas) {
      if (s.name == schema_name && s.encoding == schema_encoding && s.text == schema_text) {
        schema_id = s.id;
      }
    }
    if (schema_id == 0) {
      // Schema ids start at 1 (0 means "no schema").
      schemas.push_back({static_cast<std::uint16_t>(schemas.size() + 1), schema_name,
                         schema_encoding, schema_text});
      schema_id = schemas.back().id;
      std::vector<std::uint8_t> rec;
      append_record(rec, detail::kOpSchema, schema_record(schemas.back()));
      // Before the open chunk on disk; the chunk's messages refer only to earlier channels.
      emit(rec);
    }
    channels.push_back({static_cast<std::uint16_t>(channels.size()), schema_id, topic,
                        message_encoding, schema_name, 0});
    std::vector<std::uint8_t> rec;
    append_record(rec, detail::kOpChannel, channel_record(channels.back()));
    emit(rec);
    channel_of_topic[topic] = channels.back().id;
    return channels.back().id;
  }

  void finish() {
    flush_chunk();
    std::vector<std::uint8_t> rec;
    Bytes data_end;
    data_end.put<std::uint32_t>(0);  // data section CRC not computed
    append_record(rec, detail::kOpDataEnd, data_end);
    emit(rec);
    // Summary, grouped by opcode, each group remembered for the Summary Offsets.
    const std::uint64_t summary_start = pos;
    std::vector<std::uint8_t> summary;
    std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
    auto group = [&](std::uint8_t op, const std::vector<std::uint8_t>& records) {
      if (records.empty()) return;
      groups.emplace_back(op, summary_start + summary.size(), records.size());
      summary.insert(summary.end(), records.begin(), records.end());
    };
    std::vector<std::uint8_t> records;
    for (const Schema& s : schemas) append_record(records, detail::kOpSchema, schema_record(s));
    group(detail::kOpSchema, records);
    records.clear();
    for (const Channel& c : channels) append_record(records, detail::kOpChannel, channel_record(c));
    group(detail::kOpChannel, records);
    records.clear();
    Bytes stats;
    stats.put<std::uint64_t>(message_count);
    stats.put<std::uint16_t>(static_cast<std::uint16_t>(schemas.size()));
    stats.put<std::uint32_t>(static_cast<std::uint32_t>(channels.size()));
    stats.put<std::uint32_t>(0).put<std::uint32_t>(0);  // attachments, metadata
    stats.put<std::uint32_t>(chunk_count);
    stats.put<std::uint64_t>(first_time).put<std::uint64_t>(last_time);
    stats.put<std::uint32_t>(static_cast<std::uint32_t>(channels.size() * 10));
    for (const Channel& c : channels) stats.put<std::uint16_t>(c.id).put<std::uint64_t>(c.messages);
    append_record(records, detail::kOpStatistics, stats);
    group(detail::kOpStatistics, records);
    group(detail::kOpChunkIndex, chunk_indexes);
    const std::uint64_t offsets_start = summary_start + summary.size();
    for (const auto& [op, start, length] : groups) {
      Bytes b;
      b.put<std::uint8_t>(op).put<std::uint64_t>(start).put<std::uint64_t>(length);
      append_record(summary, detail::kOpSummaryOffset, b);
    }
    // Footer; its CRC covers the summary sections and the footer up to summary_crc.
    std::vector<std::uint8_t> footer;
    footer.push_back(detail::kOpFooter);
    Bytes f;
    f.put<std::uint64_t>(20).put<std::uint64_t>(summary_start).put<std::uint64_t>(offsets_start);
    footer.insert(footer.end(), f.data.begin(), f.data.end());
    std::uint32_t crc = detail::crc32(summary.data(), summary.size());
    crc = detail::crc32(footer.data(), footer.size(), crc);
    Bytes c;
    c.put<std::uint32_t>(crc);
    footer.insert(footer.end(), c.data.begin(), c.data.end());
    emit(summary);
    emit(footer);
    emit(reinterpret_cast<const std::uint8_t*>(detail::kMcapMagic), detail::kMcapMagicSize);
    out.flush();
    if (!out) throw Error("writing '" + path + "' failed");
    out.close();
  }
};

McapWriter::McapWriter(const std::string& path, const McapWriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->path = path;
  impl_->options = options;
  impl_->out.open(path, std::ios::binary | std::ios::trunc);
  EAROL_CHECK(impl_->out, "cannot create MCAP file '" << path << "'");
  impl_->open = true;
  impl_->emit(reinterpret_cast<const std::uint8_t*>(detail::kMcapMagic), detail::kMcapMagicSize);
  Bytes header;
  header.put_string("ros2").put_string("earol");
  std::vector<std::uint8_t> rec;
  append_record(rec, detail::kOpHeader, header);
  impl_->emit(rec);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() explicitly to see errors
  }
}
McapWriter::McapWriter(McapWriter&&) noexcept = default;
McapWriter& McapWriter::operator=(McapWriter&&) noexcept = default;

std::uint16_t McapWriter::add_channel(const std::string& topic, const std::string& schema_name,
                                      const std::string& schema_text,
                                      const std::string& message_encoding,
                                      const std::string& schema_encoding) {
  return impl_->add_channel(topic, schema_name, schema_text, message_encoding, schema_encoding);
}

void McapWriter::write(std::uint16_t channel, std::int64_t log_time_ns, const std::uint8_t* data,
                       std::size_t size) {
  impl_->write(channel, log_time_ns, data, size);
}

void McapWriter::write_imu(const std::string& topic, const ImuSample& s, bool acc_in_g,
                           const std::string& frame_id) {
  EAROL_CHECK(s.gyro_imu.allFinite() && s.acc_imu.allFinite(),
              "IMU sample at " << s.stamp_s << " s is not finite");
  const detail::RosHeader h{0, checked_stamp_ns(s.stamp_s, "IMU"), frame_id};
  const std::uint16_t ch = impl_->sensor(topic, detail::kImuType2, detail::kImuDefinition2);
  const std::vector<std::uint8_t> bytes = detail::encode_imu_cdr(h, s, acc_in_g);
  impl_->write(ch, h.stamp_ns, bytes.data(), bytes.size());
}

void McapWriter::write_livox(const std::string& topic, const LidarScan& scan,
                             const std::string& frame_id) {
  const detail::RosHeader h{0, checked_stamp_ns(scan.stamp_s, "LiDAR scan"), frame_id};
  const std::uint16_t ch =
      impl_->sensor(topic, detail::kLivoxCustomMsgType2, detail::kLivoxCustomMsgDefinition2);
  const std::vector<std::uint8_t> bytes = detail::encode_livox_cdr(h, scan);
  impl_->write(ch, h.stamp_ns, bytes.data(), bytes.size());
}

void McapWriter::write_pose(const std::string& topic, double stamp_s,
                            const Eigen::Isometry3d& T_world_body, const std::string& frame_id) {
  EAROL_CHECK(T_world_body.matrix().allFinite(), "pose at " << stamp_s << " s is not finite");
  const detail::RosHeader h{0, checked_stamp_ns(stamp_s, "pose"), frame_id};
  const std::uint16_t ch =
      impl_->sensor(topic, detail::kPoseStampedType2, detail::kPoseStampedDefinition2);
  const std::vector<std::uint8_t> bytes = detail::encode_pose_cdr(h, T_world_body);
  impl_->write(ch, h.stamp_ns, bytes.data(), bytes.size());
}

void McapWriter::close() {
  if (!impl_ || !impl_->open) return;
  impl_->open = false;
  impl_->finish();
}

}  // namespace earol::io
