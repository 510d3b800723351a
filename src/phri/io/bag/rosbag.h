// A rosbag2 recording: a bag directory (metadata.yaml, any version from 4 on, plus its storage
// files) or a single storage file, in either storage plugin ROS 2 ships: SQLite (.db3) and
// MCAP (.mcap). rosbag2's compression is undone: per message (each payload a zstd frame) and
// per file (a .zstd storage file, inflated in memory up to BagLimits::kMaxInflatedFileBytes).
// Messages come out as CDR payloads with their topic and receive time; ros_message.h decodes
// them. Every error names the file and the record (MCAP offset, SQLite row id) or the topic.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace phri {

struct TopicInfo {
  std::string name;                  // "/cmd_vel"
  std::string type;                  // "geometry_msgs/msg/Twist"
  std::string serialization_format;  // "cdr"
};

/// Counts and receive-time span of one topic (BagSummary).
struct TopicStats {
  TopicInfo topic;
  uint64_t count = 0;
  int64_t first_ns = 0, last_ns = 0;  // receive times, ns since the epoch
};

struct BagMessage {
  const TopicInfo* topic = nullptr;
  int64_t receive_time_ns = 0;
  std::string_view data;  // the CDR payload, decompressed
  /// "FILE: Message record at offset N" / "FILE: messages row id N", for errors.
  std::function<std::string()> where;
};

class StorageReader;

class Bag {
 public:
  /// Opens `path`: a directory with metadata.yaml, or a .db3 / .mcap storage file (also
  /// recognised by content), possibly compressed as .zstd. Throws std::runtime_error naming
  /// the path and what is wrong.
  static Bag Open(const std::string& path);
  /// Opens storage bytes held in memory (tests, fuzzing): `name` is used in messages.
  static Bag FromMemory(std::string name, std::string bytes);

  Bag(Bag&&) noexcept;
  Bag& operator=(Bag&&) noexcept;
  ~Bag();

  const std::string& path() const { return path_; }
  const std::string& storage() const { return storage_; }  // "sqlite3" or "mcap"
  std::optional<int> metadata_version() const { return metadata_version_; }
  const std::vector<std::string>& files() const { return files_; }
  /// Every topic of every storage file (the storage is authoritative, not metadata.yaml).
  const std::vector<TopicInfo>& topics() const { return topics_; }
  const TopicInfo* FindTopic(std::string_view name) const;
  /// What the reader noticed (metadata counts that differ from the storage, …).
  const std::vector<std::string>& notes() const { return notes_; }

  /// Calls `visit` for each message on one of `topics`, file by file in storage order.
  void ReadMessages(const std::set<std::string>& topics,
                    const std::function<void(const BagMessage&)>& visit);

  /// Per-topic counts and receive-time spans (reads every message's time).
  std::vector<TopicStats> Summary();

 private:
  Bag();
  std::string path_;
  std::string storage_;
  std::optional<int> metadata_version_;
  bool message_compression_ = false;
  std::vector<std::string> files_;
  std::vector<std::unique_ptr<StorageReader>> readers_;
  std::vector<TopicInfo> topics_;
  std::vector<std::pair<std::string, uint64_t>> metadata_counts_;  // from metadata.yaml
  std::vector<std::string> notes_;
};

/// True when `path` is a bag: a directory holding metadata.yaml, or a file that is SQLite or
/// MCAP by its first bytes, or named .db3 / .mcap (optionally + .zstd).
bool LooksLikeBag(const std::string& path);

/// `phri bag info`: storage, files, and per topic its type, count, rate and time span.
std::string DescribeBag(Bag& bag);

}  // namespace phri
