// MCAP reading (https://mcap.dev/spec, major version 0): records are read one after another
// from the leading magic, so that a file that was never closed or was cut off is read as far as
// it goes. Chunks may be uncompressed, zstd or lz4 (frame format); a chunk's CRC is checked when
// it is non-zero. Topics come from the summary section when the footer points to one, or else
// from a pass over the data section.
#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "bag_formats.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "mcap_records.hpp"

namespace earol::io::detail {

namespace {

/// Bounds-checked little-endian reads over one record's content.
class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  template <typename T>
  bool get(T& out) {
    if (sizeof(T) > size_ - pos_) return fail();
    std::memcpy(&out, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool get_string(std::string& out) {
    std::uint32_t n = 0;
    if (!get(n) || n > size_ - pos_) return fail();
    out.assign(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return true;
  }
  /// `n` bytes in place.
  bool take(std::uint64_t n, const std::uint8_t*& out) {
    if (n > size_ - pos_) return fail();
    out = data_ + pos_;
    pos_ += static_cast<std::size_t>(n);
    return true;
  }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }

 private:
  bool fail() {
    pos_ = size_;
    return false;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

struct Schema {
  std::string name, encoding;
};

std::string at_byte(std::uint64_t offset) { return "at byte " + std::to_string(offset); }

std::string format_time(std::int64_t ns) {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed << seconds_from_ns(ns) << " s";
  return out.str();
}

/// Decompress a chunk's records; returns an empty string on success, else why not.
std::string decompress(const std::string& compression, const std::uint8_t* in, std::size_t n,
                       std::uint64_t uncompressed_size, std::vector<std::uint8_t>& out) {
  // A corrupt size field must not allocate the machine away (records are ≤ 4 GiB here).
  if (uncompressed_size > (std::uint64_t{1} << 32)) {
    return "declares " + std::to_string(uncompressed_size) + " uncompressed bytes";
  }
  out.resize(static_cast<std::size_t>(uncompressed_size));
  if (compression == "zstd") {
    const std::size_t got = ZSTD_decompress(out.data(), out.size(), in, n);
    if (ZSTD_isError(got))
      return std::string("does not decompress (zstd: ") + ZSTD_getErrorName(got) + ")";
    if (got != out.size()) {
      return "decompresses to " + std::to_string(got) + " bytes, not the declared " +
             std::to_string(out.size());
    }
    return {};
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
      return "cannot be decompressed (no lz4 context)";
    }
    std::size_t in_pos = 0, out_pos = 0;
    std::size_t hint = 1;
    std::string error;
    while (hint != 0) {
      std::size_t src = n - in_pos, dst = out.size() - out_pos;
      hint = LZ4F_decompress(ctx, out.data() + out_pos, &dst, in + in_pos, &src, nullptr);
      if (LZ4F_isError(hint)) {
        error = std::string("does not decompress (lz4: ") + LZ4F_getErrorName(hint) + ")";
        break;
      }
      in_pos += src;
      out_pos += dst;
      if (hint != 0 && src == 0 && dst == 0) {
        error = "ends inside its lz4 frame";
        break;
      }
    }
    LZ4F_freeDecompressionContext(ctx);
    if (!error.empty()) return error;
    if (out_pos != out.size()) {
      return "decompresses to " + std::to_string(out_pos) + " bytes, not the declared " +
             std::to_string(out.size());
    }
    return {};
  }
  return "uses compression '" + compression + "' (earol reads \"\", zstd and lz4)";
}

class McapReader final : public BagReader {
 public:
  explicit McapReader(const std::string& path) : path_(path) {
    std::ifstream in(path, std::ios::binary);
    EAROL_CHECK(in, "cannot open bag '" << path << "': no such file or not readable");
    in.seekg(0, std::ios::end);
    file_size_ = static_cast<std::uint64_t>(in.tellg());
    char magic[kMcapMagicSize] = {};
    in.seekg(0);
    in.read(magic, kMcapMagicSize);
    EAROL_CHECK(in && std::memcmp(magic, kMcapMagic, kMcapMagicSize) == 0,
                "'" << path << "' is not an MCAP file (no magic bytes at its start)");
  }

  BagFormat format() const override { return BagFormat::kMcap; }

  const std::vector<BagTopic>& topics() override {
    if (loaded_) return topics_;
    loaded_ = true;
    if (!topics_from_summary()) {
      // No (valid) summary: every channel record of the data section, chunks included.
      Pass pass(*this, nullptr, nullptr);
      pass.run();
      for (const auto& [id, t] : pass.channels) topics_.push_back(t);
    }
    return topics_;
  }

  BagReadOutcome read(const std::set<std::string>& topics,
                      const std::function<void(const BagMessage&)>& on_message) override {
    Pass pass(*this, &topics, &on_message);
    return pass.run();
  }

 private:
  /// One walk over the records of the data section.
  struct Pass {
    Pass(McapReader& r, const std::set<std::string>* wanted,
         const std::function<void(const BagMessage&)>* on_message)
        : reader(r), wanted(wanted), on_message(on_message) {}

    McapReader& reader;
    const std::set<std::string>* wanted;
    const std::function<void(const BagMessage&)>* on_message;
    std::map<std::uint16_t, Schema> schemas;
    std::map<std::uint16_t, BagTopic> channels;
    std::map<std::uint16_t, bool> channel_wanted;
    std::size_t chunks = 0;
    std::int64_t last_time_ns = -1;
    BagReadOutcome out;

    BagReadOutcome run() {
      std::ifstream in(reader.path_, std::ios::binary);
      EAROL_CHECK(in, "cannot open bag '" << reader.path_ << "'");
      const std::uint64_t size = reader.file_size_;
      std::uint64_t pos = kMcapMagicSize;
      in.seekg(static_cast<std::streamoff>(pos));
      std::vector<std::uint8_t> content;
      while (true) {
        if (pos == size) return stop("the file ends " + at_byte(pos) + " without a footer");
        std::uint8_t header[9];
        if (size - pos < 9 || !in.read(reinterpret_cast<char*>(header), 9)) {
          return stop("record header cut off " + at_byte(pos));
        }
        const std::uint8_t op = header[0];
        std::uint64_t length = 0;
        std::memcpy(&length, header + 1, 8);
        const std::uint64_t available = size - pos - 9;
        const bool complete = length <= available;
        if (op == kOpDataEnd || op == kOpFooter) return out;  // the summary is not needed here
        const bool needed = op == kOpSchema || op == kOpChannel || op == kOpChunk ||
                            (op == kOpMessage && on_message);
        if (!needed) {
          if (!complete) return stop(record_name(op) + " record cut off " + at_byte(pos));
          in.seekg(static_cast<std::streamoff>(length), std::ios::cur);
          pos += 9 + length;
          continue;
        }
        if (!complete && op != kOpChunk) {
          return stop(record_name(op) + " record cut off " + at_byte(pos));
        }
        content.resize(static_cast<std::size_t>(complete ? length : available));
        in.read(reinterpret_cast<char*>(content.data()),
                static_cast<std::streamsize>(content.size()));
        if (!in) return stop("read error " + at_byte(pos));
        std::string problem;
        if (op == kOpChunk) {
          problem = chunk(content.data(), content.size(), complete, pos);
          if (problem.empty()) ++chunks;
        } else if (!record(op, content.data(), content.size(), pos, nullptr)) {
          problem = "malformed " + record_name(op) + " record " + at_byte(pos);
        }
        if (!problem.empty()) return stop(problem);
        pos += 9 + length;
      }
    }

    BagReadOutcome& stop(const std::string& reason) {
      out.truncated = true;
      out.stop_reason = reason + " after " + std::to_string(chunks) + " complete chunks";
      if (last_time_ns >= 0)
        out.stop_reason += ", last message at log time " + format_time(last_time_ns);
      return out;
    }

    struct Pending {
      std::uint64_t time_ns;
      std::uint16_t channel;
      const std::uint8_t* data;
      std::size_t size;
    };

    /// Schema, Channel and Message records (at top level or inside a chunk). Messages are
    /// delivered right away, or collected into `pending` inside a chunk. False: malformed.
    bool record(std::uint8_t op, const std::uint8_t* data, std::size_t size, std::uint64_t,
                std::vector<Pending>* pending) {
      Cursor c(data, size);
      if (op == kOpSchema) {
        std::uint16_t id = 0;
        Schema s;
        std::uint32_t n = 0;
        const std::uint8_t* text = nullptr;
        if (!c.get(id) || !c.get_string(s.name) || !c.get_string(s.encoding) || !c.get(n) ||
            !c.take(n, text))
          return false;
        schemas[id] = s;
      } else if (op == kOpChannel) {
        std::uint16_t id = 0, schema_id = 0;
        BagTopic t;
        if (!c.get(id) || !c.get(schema_id) || !c.get_string(t.topic) || !c.get_string(t.encoding))
          return false;
        const auto s = schemas.find(schema_id);
        if (s != schemas.end()) t.type = s->second.name;
        channels[id] = t;
        channel_wanted[id] = wanted && wanted->count(t.topic);
      } else if (op == kOpMessage && on_message) {
        std::uint16_t channel = 0;
        std::uint32_t sequence = 0;
        std::uint64_t log_time = 0, publish_time = 0;
        if (!c.get(channel) || !c.get(sequence) || !c.get(log_time) || !c.get(publish_time))
          return false;
        const auto w = channel_wanted.find(channel);
        if (w == channel_wanted.end() || !w->second) return true;  // unknown channels: skipped
        const std::uint8_t* payload = data + c.pos();
        if (pending) {
          pending->push_back({log_time, channel, payload, c.remaining()});
        } else {
          deliver({log_time, channel, payload, c.remaining()});
        }
      }
      return true;
    }

    void deliver(const Pending& m) {
      const auto t = static_cast<std::int64_t>(m.time_ns);
      (*on_message)(BagMessage{&channels.at(m.channel), t, m.data, m.size});
      last_time_ns = t;
    }

    /// A chunk's records; returns why reading must stop (empty: go on).
    std::string chunk(const std::uint8_t* data, std::size_t size, bool complete,
                      std::uint64_t pos) {
      Cursor c(data, size);
      std::uint64_t start = 0, end = 0, uncompressed_size = 0, records_size = 0;
      std::uint32_t crc = 0;
      std::string compression;
      if (!c.get(start) || !c.get(end) || !c.get(uncompressed_size) || !c.get(crc) ||
          !c.get_string(compression) || !c.get(records_size)) {
        return complete ? "malformed chunk " + at_byte(pos) : "chunk cut off " + at_byte(pos);
      }
      const std::size_t have = std::min<std::uint64_t>(records_size, c.remaining());
      const bool whole = complete && have == records_size;
      const std::uint8_t* records = nullptr;
      c.take(have, records);
      std::vector<std::uint8_t> inflated;
      if (!compression.empty()) {
        if (!whole) return compression + " chunk " + at_byte(pos) + " cut off";
        const std::string problem =
            decompress(compression, records, have, uncompressed_size, inflated);
        if (!problem.empty()) return "chunk " + at_byte(pos) + " " + problem;
        records = inflated.data();
      } else if (whole && uncompressed_size != records_size) {
        return "uncompressed chunk " + at_byte(pos) + " declares " +
               std::to_string(uncompressed_size) + " bytes but holds " +
               std::to_string(records_size);
      }
      const std::size_t n = compression.empty() ? have : inflated.size();
      if (whole && crc != 0) {
        const std::uint32_t computed = crc32(records, n);
        if (computed != crc) {
          std::ostringstream msg;
          msg << "chunk " << at_byte(pos) << " fails its CRC (stored " << std::hex << crc
              << ", computed " << computed << ")";
          return msg.str();
        }
      }
      // Records inside the chunk; an uncompressed chunk cut off gives what is complete.
      std::vector<Pending> pending;
      std::size_t at = 0;
      std::string problem;
      while (at < n) {
        if (n - at < 9) {
          problem = "chunk " + at_byte(pos) + " cut off inside a record";
          break;
        }
        const std::uint8_t op = records[at];
        std::uint64_t length = 0;
        std::memcpy(&length, records + at + 1, 8);
        if (length > n - at - 9) {
          problem = "chunk " + at_byte(pos) + " cut off inside a record";
          break;
        }
        if (!record(op, records + at + 9, static_cast<std::size_t>(length), pos,
                    on_message ? &pending : nullptr)) {
          problem = "malformed " + record_name(op) + " record in the chunk " + at_byte(pos);
          break;
        }
        at += 9 + static_cast<std::size_t>(length);
      }
      // In log time order within the chunk, as the ROS 1 reader does (recorders write in
      // arrival order, which need not be monotonic across topics).
      std::stable_sort(pending.begin(), pending.end(),
                       [](const Pending& a, const Pending& b) { return a.time_ns < b.time_ns; });
      for (const Pending& m : pending) deliver(m);
      if (problem.empty() && !whole) problem = "chunk " + at_byte(pos) + " cut off";
      return problem;
    }
  };

  bool topics_from_summary() {
    // Footer: opcode, length 20, summary_start, summary_offset_start, summary_crc; then magic.
    constexpr std::uint64_t kFooterRecord = 1 + 8 + 20;
    if (file_size_ < kMcapMagicSize * 2 + kFooterRecord) return false;
    const std::uint64_t footer_pos = file_size_ - kMcapMagicSize - kFooterRecord;
    std::ifstream in(path_, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(footer_pos));
    std::uint8_t footer[kFooterRecord + kMcapMagicSize];
    if (!in.read(reinterpret_cast<char*>(footer), sizeof footer)) return false;
    std::uint64_t length = 0, summary_start = 0;
    std::uint32_t summary_crc = 0;
    std::memcpy(&length, footer + 1, 8);
    std::memcpy(&summary_start, footer + 9, 8);
    std::memcpy(&summary_crc, footer + 25, 4);
    if (footer[0] != kOpFooter || length != 20 ||
        std::memcmp(footer + kFooterRecord, kMcapMagic, kMcapMagicSize) != 0 ||
        summary_start < kMcapMagicSize || summary_start >= footer_pos)
      return false;
    std::vector<std::uint8_t> summary(static_cast<std::size_t>(footer_pos - summary_start));
    in.seekg(static_cast<std::streamoff>(summary_start));
    if (!in.read(reinterpret_cast<char*>(summary.data()),
                 static_cast<std::streamsize>(summary.size())))
      return false;
    if (summary_crc != 0) {
      // CRC of the summary section and the footer up to its summary_crc field.
      std::uint32_t crc = crc32(summary.data(), summary.size());
      crc = crc32(footer, 1 + 8 + 16, crc);
      if (crc != summary_crc) return false;
    }
    Pass pass(*this, nullptr, nullptr);
    std::size_t at = 0;
    while (at < summary.size()) {
      if (summary.size() - at < 9) return false;
      std::uint64_t len = 0;
      std::memcpy(&len, summary.data() + at + 1, 8);
      if (len > summary.size() - at - 9) return false;
      if (summary[at] == kOpStatistics) {
        statistics(summary.data() + at + 9, static_cast<std::size_t>(len));
      } else if (!pass.record(summary[at], summary.data() + at + 9, static_cast<std::size_t>(len),
                              0, nullptr)) {
        return false;
      }
      at += 9 + static_cast<std::size_t>(len);
    }
    if (pass.channels.empty()) return false;
    for (const auto& [id, t] : pass.channels) {
      topics_.push_back(t);
      channel_topic_[id] = t.topic;
    }
    return true;
  }

  /// channel_message_counts of the summary's Statistics record.
  void statistics(const std::uint8_t* data, std::size_t size) {
    // message_count u64, schema_count u16, channel, attachment, metadata, chunk counts u32,
    // start and end time u64, then the map.
    constexpr std::size_t kMapAt = 8 + 2 + 4 * 4 + 8 + 8;
    Cursor c(data, size);
    const std::uint8_t* skipped = nullptr;
    std::uint32_t map_size = 0;
    if (!c.take(kMapAt, skipped) || !c.get(map_size) || map_size > c.remaining()) return;
    for (std::uint32_t i = 0; i + 10 <= map_size; i += 10) {
      std::uint16_t id = 0;
      std::uint64_t n = 0;
      c.get(id);
      c.get(n);
      counts_[id] = n;
    }
  }

 public:
  std::optional<std::size_t> message_count(const std::set<std::string>& topics) override {
    if (!loaded_) {
      // Only the summary counts cheaply; without one the answer would cost a pass.
      if (!topics_from_summary()) return std::nullopt;
      loaded_ = true;
    }
    if (counts_.empty()) return std::nullopt;
    std::size_t n = 0;
    for (const auto& [id, count] : counts_) {
      const auto t = channel_topic_.find(id);
      if (t != channel_topic_.end() && topics.count(t->second)) n += count;
    }
    return n;
  }

 private:
  std::string path_;
  std::uint64_t file_size_ = 0;
  std::vector<BagTopic> topics_;
  std::map<std::uint16_t, std::string> channel_topic_;  // from the summary
  std::map<std::uint16_t, std::uint64_t> counts_;       // from the summary's statistics
  bool loaded_ = false;
};

}  // namespace

std::unique_ptr<BagReader> open_mcap_bag(const std::string& path) {
  return std::make_unique<McapReader>(path);
}

}  // namespace earol::io::detail
