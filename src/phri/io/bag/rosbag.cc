#include "phri/io/bag/rosbag.h"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "phri/config/document_tree.h"
#include "phri/io/bag/byte_source.h"
#include "phri/io/bag/decompress.h"
#include "phri/io/bag/mcap_reader.h"
#include "phri/util/number_format.h"

namespace phri {

namespace fs = std::filesystem;

// One storage file.
class StorageReader {
 public:
  virtual ~StorageReader() = default;
  virtual const std::string& name() const = 0;
  virtual std::vector<TopicInfo> Topics() = 0;
  /// visit(topic name, receive time, payload, where)
  using Visitor = std::function<void(const std::string&, int64_t, std::string_view,
                                     const std::function<std::string()>&)>;
  virtual void Read(const std::set<std::string>& topics, const Visitor& visit) = 0;
};

namespace {

constexpr char kSqliteMagic[] = "SQLite format 3";  // + NUL: 16 bytes
constexpr char kMcapMagic[] = "\x89MCAP0\r\n";

std::string Prefix(const std::string& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes(n, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(n));
  bytes.resize(static_cast<size_t>(in.gcount()));
  return bytes;
}

bool IsSqlite(std::string_view bytes) {
  return bytes.size() >= 16 && bytes.substr(0, 16) == std::string_view(kSqliteMagic, 16);
}
bool IsMcap(std::string_view bytes) {
  return bytes.size() >= 8 && bytes.substr(0, 8) == std::string_view(kMcapMagic, 8);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// ---------------------------------------------------------------------------------------------
// SQLite storage (rosbag2_storage_sqlite3): tables topics(id, name, type, serialization_format,
// …) and messages(id, topic_id, timestamp, data).

class SqliteReader : public StorageReader {
 public:
  // From a file (opened read-only and immutable: a bag on a read-only disk, no journal written)
  // or from bytes (sqlite3_deserialize).
  SqliteReader(std::string name, const std::string* bytes) : name_(std::move(name)) {
    int rc;
    if (bytes == nullptr) {
      std::string uri = "file:";
      for (unsigned char c : fs::absolute(name_).string()) {
        if (std::isalnum(c) || c == '/' || c == '.' || c == '-' || c == '_') {
          uri += static_cast<char>(c);
        } else {
          char hex[4];
          std::snprintf(hex, sizeof hex, "%%%02X", c);
          uri += hex;
        }
      }
      uri += "?immutable=1";
      rc = sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    } else {
      rc = sqlite3_open_v2(":memory:", &db_, SQLITE_OPEN_READWRITE, nullptr);
      if (rc == SQLITE_OK) {
        auto* copy = static_cast<unsigned char*>(sqlite3_malloc64(bytes->size()));
        if (copy == nullptr) Fail("cannot allocate the database in memory");
        std::copy(bytes->begin(), bytes->end(), copy);
        rc = sqlite3_deserialize(db_, "main", copy, static_cast<sqlite3_int64>(bytes->size()),
                                 static_cast<sqlite3_int64>(bytes->size()),
                                 SQLITE_DESERIALIZE_FREEONCLOSE | SQLITE_DESERIALIZE_READONLY);
      }
    }
    if (rc != SQLITE_OK) Fail("cannot open as SQLite");
    // A blob (one message) may not exceed the message limit; SQLite refuses larger ones.
    sqlite3_limit(db_, SQLITE_LIMIT_LENGTH, static_cast<int>(BagLimits::kMaxMessageBytes));
  }
  ~SqliteReader() override { sqlite3_close(db_); }

  const std::string& name() const override { return name_; }

  std::vector<TopicInfo> Topics() override {
    Statement topics(this, "SELECT id, name, type, serialization_format FROM topics ORDER BY id",
                     "the topics table");
    std::vector<TopicInfo> out;
    ids_.clear();
    while (topics.Step()) {
      TopicInfo topic;
      const int64_t id = sqlite3_column_int64(topics.get(), 0);
      topic.name = topics.Text(1);
      topic.type = topics.Text(2);
      topic.serialization_format = topics.Text(3);
      if (!ids_.emplace(id, topic.name).second) {
        Fail("topics table: id " + std::to_string(id) + " appears twice");
      }
      out.push_back(std::move(topic));
    }
    return out;
  }

  void Read(const std::set<std::string>& wanted, const Visitor& visit) override {
    if (ids_.empty()) Topics();
    Statement messages(this,
                       "SELECT id, topic_id, timestamp, data FROM messages ORDER BY timestamp, id",
                       "the messages table");
    int64_t row = 0;
    const std::function<std::string()> where = [&] {
      return name_ + ": messages row id " + std::to_string(row);
    };
    while (messages.Step(&row)) {
      row = sqlite3_column_int64(messages.get(), 0);
      const int64_t topic_id = sqlite3_column_int64(messages.get(), 1);
      const auto topic = ids_.find(topic_id);
      if (topic == ids_.end()) {
        Fail("messages row id " + std::to_string(row) + " has topic_id " +
             std::to_string(topic_id) + ", which the topics table does not define");
      }
      if (!wanted.count(topic->second)) continue;
      if (sqlite3_column_type(messages.get(), 3) != SQLITE_BLOB &&
          sqlite3_column_type(messages.get(), 3) != SQLITE_NULL) {
        Fail("messages row id " + std::to_string(row) + ": data is not a blob");
      }
      const int64_t timestamp = sqlite3_column_int64(messages.get(), 2);
      const void* blob = sqlite3_column_blob(messages.get(), 3);
      const int bytes = sqlite3_column_bytes(messages.get(), 3);
      visit(topic->second, timestamp,
            std::string_view(static_cast<const char*>(blob), static_cast<size_t>(bytes)), where);
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    std::string message = name_ + ": " + what;
    if (db_ != nullptr && sqlite3_errcode(db_) != SQLITE_OK) {
      message += std::string(" (SQLite: ") + sqlite3_errmsg(db_) + ")";
    }
    throw std::runtime_error(message);
  }

  class Statement {
   public:
    Statement(SqliteReader* reader, const char* sql, const char* what)
        : reader_(reader), what_(what) {
      if (sqlite3_prepare_v2(reader->db_, sql, -1, &statement_, nullptr) != SQLITE_OK) {
        reader->Fail(std::string("cannot read ") + what +
                     " (not a rosbag2 SQLite bag, or a corrupt one)");
      }
    }
    ~Statement() { sqlite3_finalize(statement_); }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;
    sqlite3_stmt* get() const { return statement_; }
    bool Step(const int64_t* last_row = nullptr) {
      const int rc = sqlite3_step(statement_);
      if (rc == SQLITE_ROW) return true;
      if (rc == SQLITE_DONE) return false;
      reader_->Fail(std::string("reading ") + what_ +
                    (last_row != nullptr && *last_row != 0
                         ? " after row id " + std::to_string(*last_row)
                         : std::string()) +
                    " failed");
    }
    std::string Text(int column) const {
      const unsigned char* text = sqlite3_column_text(statement_, column);
      return text == nullptr ? std::string() : reinterpret_cast<const char*>(text);
    }

   private:
    SqliteReader* reader_;
    const char* what_;
    sqlite3_stmt* statement_ = nullptr;
  };

  std::string name_;
  sqlite3* db_ = nullptr;
  std::map<int64_t, std::string> ids_;
};

// ---------------------------------------------------------------------------------------------
// MCAP storage (rosbag2_storage_mcap): one channel per topic, the ROS type as the schema name.

class McapStorage : public StorageReader {
 public:
  explicit McapStorage(std::unique_ptr<ByteSource> source) : reader_(std::move(source)) {}
  const std::string& name() const override { return reader_.name(); }

  std::vector<TopicInfo> Topics() override {
    std::vector<TopicInfo> out;
    std::set<std::string> seen;
    for (const auto& [id, channel] : reader_.channels()) {
      const McapSchema* schema = reader_.SchemaOf(channel);
      TopicInfo topic{channel.topic, schema != nullptr ? schema->name : std::string(),
                      channel.message_encoding};
      if (!seen.insert(topic.name).second) {
        for (const auto& other : out) {
          if (other.name == topic.name && other.type != topic.type) {
            throw std::runtime_error(name() + ": topic " + topic.name +
                                     " has two channels of "
                                     "different types (" +
                                     other.type + ", " + topic.type + ")");
          }
        }
        continue;
      }
      out.push_back(std::move(topic));
    }
    return out;
  }

  void Read(const std::set<std::string>& wanted, const Visitor& visit) override {
    reader_.ReadMessages(
        [&](const McapChannel& channel) { return wanted.count(channel.topic) > 0; },
        [&](const McapChannel& channel, const McapMessage& message) {
          if (message.log_time > static_cast<uint64_t>(INT64_MAX)) {
            throw std::runtime_error(name() + ": " + message.Where() + ": log_time " +
                                     std::to_string(message.log_time) +
                                     " ns is beyond the year 2262");
          }
          visit(channel.topic, static_cast<int64_t>(message.log_time), message.data,
                [&] { return name() + ": " + message.Where(); });
        });
  }

 private:
  McapReader reader_;
};

std::unique_ptr<StorageReader> OpenStorage(const std::string& path, std::string* storage) {
  // rosbag2's file compression: the whole storage file is one zstd stream.
  std::string bytes;
  bool in_memory = false;
  std::string first = Prefix(path, 16);
  if (Lower(fs::path(path).extension().string()) == ".zstd" || LooksLikeZstd(first)) {
    auto source = OpenFileSource(path);
    std::string compressed;
    if (source->size() > BagLimits::kMaxInflatedFileBytes) {
      throw std::runtime_error(path + ": a compressed storage file of " +
                               std::to_string(source->size()) + " bytes, over the limit");
    }
    source->Read(0, source->size(), &compressed, "compressed storage file");
    bytes = ZstdDecompress(compressed, std::nullopt, BagLimits::kMaxInflatedFileBytes,
                           path + ": rosbag2 file compression");
    first = bytes.substr(0, 16);
    in_memory = true;
  }
  if (IsSqlite(first)) {
    *storage = "sqlite3";
    return std::make_unique<SqliteReader>(path, in_memory ? &bytes : nullptr);
  }
  if (IsMcap(first)) {
    *storage = "mcap";
    return std::make_unique<McapStorage>(in_memory ? MemorySource(path, std::move(bytes))
                                                   : OpenFileSource(path));
  }
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error("cannot open " + path + ": no such file");
  if (fs::is_directory(path, ec)) {
    throw std::runtime_error(path + ": a directory without metadata.yaml is not a bag");
  }
  throw std::runtime_error(path +
                           ": neither an SQLite (.db3) nor an MCAP (.mcap) bag: its first "
                           "bytes are neither \"SQLite format 3\" nor the MCAP magic" +
                           std::string(first.size() < 8 ? " (the file is too short)" : ""));
}

}  // namespace

Bag::Bag() = default;
Bag::Bag(Bag&&) noexcept = default;
Bag& Bag::operator=(Bag&&) noexcept = default;
Bag::~Bag() = default;

bool LooksLikeBag(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return fs::exists(fs::path(path) / "metadata.yaml", ec);
  std::string ext = Lower(fs::path(path).extension().string());
  if (ext == ".zstd") ext = Lower(fs::path(path).stem().extension().string());
  if (ext == ".db3" || ext == ".mcap") return true;
  const std::string first = Prefix(path, 16);
  return IsSqlite(first) || IsMcap(first);
}

Bag Bag::Open(const std::string& path) {
  Bag bag;
  bag.path_ = path;
  std::error_code ec;
  const fs::path dir(path);
  if (fs::is_directory(dir, ec)) {
    const fs::path metadata_path = dir / "metadata.yaml";
    if (!fs::exists(metadata_path, ec)) {
      throw std::runtime_error(path +
                               ": a directory without metadata.yaml is not a bag (give "
                               "the bag directory, or one .db3 / .mcap file)");
    }
    std::ifstream in(metadata_path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    if (text.str().size() > (size_t{16} << 20)) {
      throw std::runtime_error(metadata_path.string() + ": over 16 MiB, not a bag's metadata");
    }
    const std::string where = metadata_path.string();
    // Read through the one strict tree of every phri file (aliases, several documents and bytes
    // that are not UTF-8 are refused there, with their lines).
    using internal::RawNode;
    internal::Problems problems(where);
    internal::TreeOptions options;
    options.expected = "a rosbag2 metadata map";
    const RawNode root = internal::ParseYamlTree(text.str(), options, &problems);
    if (!problems.empty()) {
      std::string message;
      for (const std::string& line : problems.lines()) {
        message += (message.empty() ? "" : "\n") + line;
      }
      throw std::runtime_error(message);
    }
    auto find = [](const RawNode& map, const char* key) -> const RawNode* {
      if (map.kind != RawNode::Kind::kMap) return nullptr;
      for (const auto& [name, value] : map.map) {
        if (name == key) return &value;
      }
      return nullptr;
    };
    auto at = [&](const RawNode& node) {
      return where + (node.line > 0 ? ":" + std::to_string(node.line) : std::string());
    };
    // A scalar's text ("" when the key is missing or empty).
    auto text_of = [&](const RawNode* node, const char* key) -> std::string {
      if (node == nullptr || node->kind == RawNode::Kind::kNull) return "";
      if (node->kind == RawNode::Kind::kMap || node->kind == RawNode::Kind::kSeq) {
        throw std::runtime_error(at(*node) + ": " + key + ": expected a scalar, got " +
                                 internal::Describe(*node));
      }
      return node->text;
    };
    auto count_of = [&](const RawNode& node, const char* key) -> std::int64_t {
      if (node.kind != RawNode::Kind::kInt || node.integer < 0) {
        throw std::runtime_error(at(node) + ": " + key + ": expected a count, got " +
                                 internal::Describe(node));
      }
      return node.integer;
    };
    const RawNode* info = find(root, "rosbag2_bagfile_information");
    if (info == nullptr || info->kind != RawNode::Kind::kMap) {
      throw std::runtime_error(where + ": no rosbag2_bagfile_information map");
    }
    const RawNode* version_node = find(*info, "version");
    const int version =
        version_node
            ? static_cast<int>(std::min<std::int64_t>(count_of(*version_node, "version"), 1 << 20))
            : 0;
    if (version < 4) {
      throw std::runtime_error(where + ": metadata version " + std::to_string(version) +
                               ", phri reads bags of version 4 and later (ROS 2 Foxy on)");
    }
    bag.metadata_version_ = version;
    const std::string storage_id = text_of(find(*info, "storage_identifier"), "storage_identifier");
    if (storage_id != "sqlite3" && storage_id != "mcap") {
      throw std::runtime_error(where + ": storage_identifier '" + storage_id +
                               "', expected sqlite3 or mcap");
    }
    const std::string mode = Lower(text_of(find(*info, "compression_mode"), "compression_mode"));
    const std::string format = text_of(find(*info, "compression_format"), "compression_format");
    if (!mode.empty() && mode != "none" && format != "zstd") {
      throw std::runtime_error(where + ": compression_format '" + format +
                               "', phri undoes rosbag2's zstd compression only");
    }
    bag.message_compression_ = mode == "message";
    const RawNode* files = find(*info, "relative_file_paths");
    if (files == nullptr || files->kind != RawNode::Kind::kSeq || files->seq.empty()) {
      throw std::runtime_error(where + ": relative_file_paths lists no storage file");
    }
    for (const RawNode& file : files->seq) {
      bag.files_.push_back((dir / text_of(&file, "relative_file_paths")).string());
    }
    // Per-topic counts, cross-checked with the storage by Summary().
    if (const RawNode* topics = find(*info, "topics_with_message_count");
        topics != nullptr && topics->kind == RawNode::Kind::kSeq) {
      for (const RawNode& entry : topics->seq) {
        const RawNode* topic = find(entry, "topic_metadata");
        const RawNode* name = topic ? find(*topic, "name") : nullptr;
        const RawNode* count = find(entry, "message_count");
        if (name != nullptr && count != nullptr) {
          bag.metadata_counts_.emplace_back(
              text_of(name, "name"), static_cast<uint64_t>(count_of(*count, "message_count")));
        }
      }
    }
  } else {
    bag.files_.push_back(path);
  }
  for (const auto& file : bag.files_) {
    std::string storage;
    bag.readers_.push_back(OpenStorage(file, &storage));
    if (!bag.storage_.empty() && storage != bag.storage_) {
      throw std::runtime_error(file + ": " + storage + " storage in a " + bag.storage_ + " bag");
    }
    bag.storage_ = storage;
  }
  for (auto& reader : bag.readers_) {
    for (auto& topic : reader->Topics()) {
      if (const TopicInfo* known = bag.FindTopic(topic.name)) {
        if (known->type != topic.type) {
          throw std::runtime_error(reader->name() + ": topic " + topic.name + " has type " +
                                   topic.type + ", an earlier file has " + known->type);
        }
        continue;
      }
      bag.topics_.push_back(std::move(topic));
    }
  }
  return bag;
}

Bag Bag::FromMemory(std::string name, std::string bytes) {
  Bag bag;
  bag.path_ = name;
  bag.files_.push_back(name);
  if (IsSqlite(bytes)) {
    bag.storage_ = "sqlite3";
    bag.readers_.push_back(std::make_unique<SqliteReader>(name, &bytes));
  } else if (IsMcap(bytes)) {
    bag.storage_ = "mcap";
    bag.readers_.push_back(std::make_unique<McapStorage>(MemorySource(name, std::move(bytes))));
  } else {
    throw std::runtime_error(name + ": neither an SQLite nor an MCAP bag");
  }
  for (auto& topic : bag.readers_.front()->Topics()) bag.topics_.push_back(std::move(topic));
  return bag;
}

const TopicInfo* Bag::FindTopic(std::string_view name) const {
  for (const auto& topic : topics_) {
    if (topic.name == name) return &topic;
  }
  return nullptr;
}

void Bag::ReadMessages(const std::set<std::string>& topics,
                       const std::function<void(const BagMessage&)>& visit) {
  std::string inflated;
  for (auto& reader : readers_) {
    reader->Read(topics, [&](const std::string& topic, int64_t time, std::string_view data,
                             const std::function<std::string()>& where) {
      BagMessage message;
      message.topic = FindTopic(topic);
      message.receive_time_ns = time;
      message.where = where;
      if (LooksLikeZstd(data)) {
        inflated = ZstdDecompress(data, std::nullopt, BagLimits::kMaxMessageBytes,
                                  where() + " (rosbag2 message compression)");
        message.data = inflated;
      } else if (message_compression_) {
        throw std::runtime_error(where() +
                                 ": metadata.yaml says every message is zstd "
                                 "compressed, this one is not a zstd frame");
      } else {
        message.data = data;
      }
      visit(message);
    });
  }
}

std::vector<TopicStats> Bag::Summary() {
  std::map<std::string, TopicStats> stats;
  std::set<std::string> all;
  for (const auto& topic : topics_) {
    stats[topic.name].topic = topic;
    all.insert(topic.name);
  }
  for (auto& reader : readers_) {
    reader->Read(all, [&](const std::string& topic, int64_t time, std::string_view,
                          const std::function<std::string()>&) {
      TopicStats& s = stats[topic];
      if (s.count == 0 || time < s.first_ns) s.first_ns = time;
      if (s.count == 0 || time > s.last_ns) s.last_ns = time;
      ++s.count;
    });
  }
  std::vector<TopicStats> out;
  for (const auto& topic : topics_) out.push_back(stats[topic.name]);
  // metadata.yaml's counts should agree with the storage; say so when they do not.
  for (const auto& [name, count] : metadata_counts_) {
    const uint64_t held = stats.count(name) ? stats[name].count : 0;
    if (held != count) {
      notes_.push_back("metadata.yaml says " + name + " has " + std::to_string(count) +
                       " messages, the storage holds " + std::to_string(held));
    }
  }
  metadata_counts_.clear();
  return out;
}

std::string DescribeBag(Bag& bag) {
  const std::vector<TopicStats> stats = bag.Summary();
  std::ostringstream out;
  out << "bag:      " << bag.path() << "\n";
  out << "storage:  " << bag.storage();
  if (bag.metadata_version()) out << " (metadata version " << *bag.metadata_version() << ")";
  out << "\nfiles:    ";
  for (size_t i = 0; i < bag.files().size(); ++i) out << (i ? ", " : "") << bag.files()[i];
  int64_t first = INT64_MAX, last = INT64_MIN;
  uint64_t total = 0;
  for (const auto& s : stats) {
    if (s.count == 0) continue;
    first = std::min(first, s.first_ns);
    last = std::max(last, s.last_ns);
    total += s.count;
  }
  out << "\nmessages: " << total;
  if (total > 0) {
    out << "\nspan:     " << FormatSignificant(static_cast<double>(last - first) * 1e-9, 6)
        << " s (receive time " << first << " .. " << last << " ns since the epoch)";
  }
  out << "\ntopics:\n";
  size_t width = 5;
  for (const auto& s : stats) width = std::max(width, s.topic.name.size());
  for (const auto& s : stats) {
    std::string line = "  " + s.topic.name + std::string(width - s.topic.name.size() + 2, ' ') +
                       s.topic.type + "  count " + std::to_string(s.count);
    if (s.count >= 2) {
      const double span = static_cast<double>(s.last_ns - s.first_ns) * 1e-9;
      line += "  rate " +
              (span > 0 ? FormatSignificant(static_cast<double>(s.count - 1) / span, 4) + " Hz"
                        : std::string("-")) +
              "  span " + FormatSignificant(span, 6) + " s";
    }
    out << line << "\n";
  }
  for (const auto& note : bag.notes()) out << "note: " << note << "\n";
  return out.str();
}

}  // namespace phri
