// rosbag2 recordings: SQLite storage files (.db3: tables `topics` and `messages`) and the
// folders rosbag2 writes (metadata.yaml naming the storage files in order). A folder without
// metadata.yaml (the recorder was killed before writing it) is read from its .db3/.mcap files.
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "bag_formats.hpp"
#include "earol/core/error.hpp"

namespace earol::io::detail {

namespace fs = std::filesystem;

namespace {

/// Owns one prepared statement.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) {
    rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return rc_ == SQLITE_OK; }
  sqlite3_stmt* get() const { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int rc_ = SQLITE_ERROR;
};

std::string text_column(sqlite3_stmt* s, int i) {
  const unsigned char* t = sqlite3_column_text(s, i);
  return t ? reinterpret_cast<const char*>(t) : "";
}

/// "file:" URI of a path (so that the database can be opened immutable when it must).
std::string file_uri(const std::string& path) {
  std::string uri = "file:";
  for (char c : path) {
    if (c == '%' || c == '?' || c == '#') {
      static const char* hex = "0123456789ABCDEF";
      uri += '%';
      uri += hex[(static_cast<unsigned char>(c) >> 4) & 0xF];
      uri += hex[static_cast<unsigned char>(c) & 0xF];
    } else {
      uri += c;
    }
  }
  return uri;
}

class SqliteBag final : public BagReader {
 public:
  explicit SqliteBag(const std::string& path) : path_(path) {
    EAROL_CHECK(fs::is_regular_file(path), "cannot open bag '" << path << "': no such file");
    // Read-only; if the topics cannot be read that way (a file cut short, which SQLite calls
    // malformed, or a write-ahead log that cannot be opened), the file is read as it is on
    // disk, up to where it ends.
    std::string error;
    if (!open(false, error) && !open(true, error)) {
      throw Error("bag '" + path +
                  "' is an SQLite file but not a readable rosbag2 database: " + error);
    }
  }
  ~SqliteBag() override { sqlite3_close(db_); }
  SqliteBag(const SqliteBag&) = delete;
  SqliteBag& operator=(const SqliteBag&) = delete;

  BagFormat format() const override { return BagFormat::kRos2Sqlite; }
  const std::vector<BagTopic>& topics() override { return topics_; }

  std::optional<std::size_t> message_count(const std::set<std::string>& topics) override {
    if (!short_note_.empty()) return std::nullopt;  // a cut file: counting may fail midway
    std::size_t n = 0;
    Statement s(db_, "SELECT COUNT(*) FROM messages WHERE topic_id = ?");
    if (!s.ok()) return std::nullopt;
    for (std::size_t i = 0; i < topics_.size(); ++i) {
      if (!topics.count(topics_[i].topic)) continue;
      sqlite3_reset(s.get());
      sqlite3_bind_int64(s.get(), 1, topic_ids_[i]);
      if (sqlite3_step(s.get()) != SQLITE_ROW) return std::nullopt;
      n += static_cast<std::size_t>(sqlite3_column_int64(s.get(), 0));
    }
    return n;
  }

  BagReadOutcome read(const std::set<std::string>& topics,
                      const std::function<void(const BagMessage&)>& on_message) override {
    BagReadOutcome out;
    if (!short_note_.empty()) {
      out.truncated = true;
      out.stop_reason = short_note_;
    }
    std::map<std::int64_t, const BagTopic*> wanted;
    for (std::size_t i = 0; i < topics_.size(); ++i) {
      if (topics.count(topics_[i].topic)) wanted[topic_ids_[i]] = &topics_[i];
    }
    if (wanted.empty()) return out;
    // The index first (rowid order, a table scan that stops where a damaged file does), then
    // the payloads one by one in time order: memory stays at one message.
    struct Row {
      std::int64_t id, time_ns;
      const BagTopic* topic;
    };
    std::vector<Row> rows;
    {
      Statement s(db_, "SELECT id, topic_id, timestamp FROM messages");
      if (!s.ok()) throw Error("bag '" + path_ + "': no messages table: " + sqlite3_errmsg(db_));
      int rc;
      while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
        const auto it = wanted.find(sqlite3_column_int64(s.get(), 1));
        if (it == wanted.end()) continue;
        rows.push_back(
            {sqlite3_column_int64(s.get(), 0), sqlite3_column_int64(s.get(), 2), it->second});
      }
      if (rc != SQLITE_DONE) {
        out.truncated = true;
        out.stop_reason =
            join(out.stop_reason, "messages table unreadable after " + std::to_string(rows.size()) +
                                      " messages on the topics (" + sqlite3_errmsg(db_) + ")");
      }
    }
    std::stable_sort(rows.begin(), rows.end(),
                     [](const Row& a, const Row& b) { return a.time_ns < b.time_ns; });
    Statement data(db_, "SELECT data FROM messages WHERE id = ?");
    if (!data.ok()) throw Error("bag '" + path_ + "': " + sqlite3_errmsg(db_));
    std::size_t delivered = 0;
    for (const Row& r : rows) {
      sqlite3_reset(data.get());
      sqlite3_bind_int64(data.get(), 1, r.id);
      if (sqlite3_step(data.get()) != SQLITE_ROW) {
        out.truncated = true;
        out.stop_reason =
            join(out.stop_reason, "message id " + std::to_string(r.id) + " unreadable after " +
                                      std::to_string(delivered) + " messages (" +
                                      sqlite3_errmsg(db_) + ")");
        return out;
      }
      const void* blob = sqlite3_column_blob(data.get(), 0);
      const auto size = static_cast<std::size_t>(sqlite3_column_bytes(data.get(), 0));
      on_message(BagMessage{r.topic, r.time_ns, static_cast<const std::uint8_t*>(blob), size});
      ++delivered;
    }
    return out;
  }

 private:
  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "; " + b;
  }

  /// "" when the file is as long as its header says, else how much of it there is.
  std::string shortness() const {
    std::ifstream in(path_, std::ios::binary);
    unsigned char h[32] = {};
    if (!in.read(reinterpret_cast<char*>(h), sizeof h)) return "the file ends inside its header";
    // Big-endian page size at 16 (1 means 65536) and page count at 28 (SQLite file format).
    std::uint64_t page = (std::uint64_t{h[16]} << 8) | h[17];
    if (page == 1) page = 65536;
    const std::uint64_t pages = (std::uint64_t{h[28]} << 24) | (std::uint64_t{h[29]} << 16) |
                                (std::uint64_t{h[30]} << 8) | h[31];
    const std::uint64_t size = fs::file_size(path_);
    if (page == 0 || size >= page * pages) return "";
    return "the file ends at byte " + std::to_string(size) + " of the " +
           std::to_string(page * pages) + " its header declares (cut off)";
  }

  bool open(bool tolerant, std::string& error) {
    sqlite3_close(db_);
    db_ = nullptr;
    topics_.clear();
    topic_ids_.clear();
    const std::string uri = file_uri(path_) + (tolerant ? "?immutable=1" : "");
    if (sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) !=
        SQLITE_OK) {
      error = db_ ? sqlite3_errmsg(db_) : "cannot open";
      return false;
    }
    if (tolerant) {
      // SQLite refuses a file shorter than its header's page count unless the schema is
      // "writable"; on a read-only connection that only lets it read the pages that exist.
      sqlite3_exec(db_, "PRAGMA writable_schema=ON", nullptr, nullptr, nullptr);
      short_note_ = shortness();
    }
    Statement s(db_, "SELECT id, name, type, serialization_format FROM topics ORDER BY id");
    if (!s.ok()) {
      error = std::string("no rosbag2 topics table (") + sqlite3_errmsg(db_) + ")";
      return false;
    }
    int rc;
    while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
      topic_ids_.push_back(sqlite3_column_int64(s.get(), 0));
      topics_.push_back(
          {text_column(s.get(), 1), text_column(s.get(), 2), text_column(s.get(), 3), ""});
    }
    if (rc != SQLITE_DONE) {
      error = std::string("topics table unreadable (") + sqlite3_errmsg(db_) + ")";
      return false;
    }
    return true;
  }

  std::string path_;
  sqlite3* db_ = nullptr;
  std::vector<BagTopic> topics_;
  std::vector<std::int64_t> topic_ids_;
  std::string short_note_;
};

}  // namespace

std::unique_ptr<BagReader> open_sqlite_bag(const std::string& path) {
  return std::make_unique<SqliteBag>(path);
}

Ros2Folder inspect_ros2_folder(const std::string& dir) {
  Ros2Folder folder;
  const fs::path root(dir);
  const fs::path metadata = root / "metadata.yaml";
  std::string storage;
  if (fs::exists(metadata)) {
    try {
      const YAML::Node info = YAML::LoadFile(metadata.string())["rosbag2_bagfile_information"];
      if (!info) {
        throw Error(metadata.string() + ": no rosbag2_bagfile_information (not a rosbag2 bag)");
      }
      if (info["storage_identifier"]) storage = info["storage_identifier"].as<std::string>();
      // rosbag2's own compression: of whole files (.db3.zstd) or of every message payload.
      const std::string mode =
          info["compression_mode"] ? info["compression_mode"].as<std::string>() : "";
      if (mode == "MESSAGE" || mode == "message") {
        throw Error("rosbag2 folder '" + dir +
                    "' compresses every message (compression_mode: message), which earol does "
                    "not read: `ros2 bag convert` it without compression, or record to MCAP "
                    "with chunk compression instead");
      }
      for (const YAML::Node& f : info["relative_file_paths"]) {
        folder.files.push_back((root / f.as<std::string>()).string());
      }
    } catch (const YAML::Exception& e) {
      throw Error(metadata.string() + ": not a rosbag2 metadata file (" + e.what() + ")");
    }
    EAROL_CHECK(!folder.files.empty(), metadata.string() << ": relative_file_paths is empty");
    for (const std::string& f : folder.files) {
      EAROL_CHECK(fs::is_regular_file(f), "rosbag2 folder '"
                                              << dir << "': storage file '" << f
                                              << "' named in metadata.yaml is missing");
    }
  } else {
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(root, ec)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".db3" || ext == ".mcap")) {
        folder.files.push_back(e.path().string());
      }
    }
    std::sort(folder.files.begin(), folder.files.end());
    EAROL_CHECK(!folder.files.empty(),
                "folder '" << dir
                           << "' is not a rosbag2 bag: no metadata.yaml and no .db3 or "
                              ".mcap file");
  }
  // Content decides; metadata.yaml's storage_identifier must agree with it.
  folder.format = detect_bag_format(folder.files.front());
  EAROL_CHECK(folder.format != BagFormat::kRos1,
              "rosbag2 folder '" << dir << "' holds a ROS 1 bag: " << folder.files.front());
  if (!storage.empty()) {
    EAROL_CHECK(storage == to_string(folder.format),
                "rosbag2 folder '" << dir << "': metadata.yaml says storage '" << storage
                                   << "' but " << folder.files.front() << " is "
                                   << to_string(folder.format));
  }
  return folder;
}

std::unique_ptr<BagReader> open_ros2_folder(const std::string& dir) {
  const Ros2Folder folder = inspect_ros2_folder(dir);
  std::vector<std::unique_ptr<BagReader>> parts;
  std::vector<std::string> names;
  std::string unopened;
  for (std::size_t i = 0; i < folder.files.size(); ++i) {
    const std::string& f = folder.files[i];
    try {
      EAROL_CHECK(detect_bag_format(f) == folder.format,
                  "rosbag2 folder '" << dir << "' mixes storage formats (" << f << ")");
      parts.push_back(folder.format == BagFormat::kMcap ? open_mcap_bag(f) : open_sqlite_bag(f));
      names.push_back(fs::path(f).filename().string());
    } catch (const Error& e) {
      // A later storage file the recorder left unreadable ends the recording there; the
      // files before it are still read. The first one must open.
      if (i == 0) throw;
      unopened = "storage file " + fs::path(f).filename().string() + " (" + std::to_string(i + 1) +
                 " of " + std::to_string(folder.files.size()) + ") cannot be read: " + e.what();
      break;
    }
  }
  return concatenate_bags(folder.format, std::move(parts), std::move(names), std::move(unopened));
}

}  // namespace earol::io::detail
