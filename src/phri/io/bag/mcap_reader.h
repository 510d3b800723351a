// An MCAP reader written from the specification (https://mcap.dev/spec, format version 0, the
// storage rosbag2 uses by default since Iron): magic at both ends, records framed as opcode +
// uint64 length, chunks compressed with zstd or lz4. When the file has a summary section, its
// schemas, channels, statistics and chunk indexes are used (only the chunks that hold a wanted
// channel are read, and the message counts are checked against the statistics); otherwise the
// data section is scanned record by record. Every length is checked against what holds it and
// every CRC that the writer filled in is verified; a violation throws std::runtime_error
// naming the file, the record (its opcode and offset) and what was expected.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "phri/io/bag/byte_source.h"

namespace phri {

struct McapSchema {
  uint16_t id = 0;
  std::string name;      // the ROS type, "geometry_msgs/msg/Twist"
  std::string encoding;  // "ros2msg", "ros2idl"
  std::string data;
};

struct McapChannel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;  // "cdr" for ROS 2
};

struct McapMessage {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      // [ns], when the recorder received it
  uint64_t publish_time = 0;  // [ns]
  std::string_view data;
  /// Where it is: the offset of the Message record, in the file or (chunk_offset set) in the
  /// decompressed records of the Chunk record at chunk_offset.
  uint64_t offset = 0;
  std::optional<uint64_t> chunk_offset;
  std::string Where() const;
};

struct McapStatistics {
  uint64_t message_count = 0;
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

class McapReader {
 public:
  /// Checks the magic at both ends and the footer; reads the summary section if there is one.
  explicit McapReader(std::unique_ptr<ByteSource> source);

  const std::string& name() const { return source_->name(); }
  bool has_summary() const { return has_summary_; }
  /// The profile from the Header record ("ros2" for rosbag2).
  const std::string& profile() const { return profile_; }
  const std::optional<McapStatistics>& statistics() const { return statistics_; }

  /// Schemas and channels: from the summary, or from a scan of the whole file the first time
  /// they are asked for when there is none.
  const std::map<uint16_t, McapSchema>& schemas();
  const std::map<uint16_t, McapChannel>& channels();
  /// The schema of `channel`, or nullptr when it has none.
  const McapSchema* SchemaOf(const McapChannel& channel) const;

  using Visitor = std::function<void(const McapChannel&, const McapMessage&)>;
  /// Calls `visit` for every message on a channel that `want` selects, in file order.
  void ReadMessages(const std::function<bool(const McapChannel&)>& want, const Visitor& visit);

 private:
  struct ChunkIndex {
    uint64_t chunk_start_offset = 0;
    uint64_t chunk_length = 0;
    std::vector<uint16_t> channels;  // from message_index_offsets; empty: unknown
  };
  // Parses the records in `data` (at absolute `base`, or inside the chunk at chunk_offset).
  void ParseRecords(std::string_view data, uint64_t base, std::optional<uint64_t> chunk_offset,
                    const std::function<bool(const McapChannel&)>* want, const Visitor* visit,
                    std::map<uint16_t, uint64_t>* counts, bool summary);
  void ReadChunk(std::string_view content, uint64_t offset,
                 const std::function<bool(const McapChannel&)>* want, const Visitor* visit,
                 std::map<uint16_t, uint64_t>* counts);
  void AddSchema(McapSchema schema, const std::string& where);
  void AddChannel(McapChannel channel, const std::string& where);
  // Scans the data section from the first record after the Header; `data_end` is where the
  // data section must stop (the summary start, or the footer).
  void ScanData(const std::function<bool(const McapChannel&)>* want, const Visitor* visit,
                std::map<uint16_t, uint64_t>* counts);
  std::string At(uint8_t opcode, uint64_t offset) const;

  std::unique_ptr<ByteSource> source_;
  std::string profile_;
  bool has_summary_ = false;
  bool scanned_ = false;
  uint64_t data_start_ = 0;  // first record after the Header
  uint64_t data_end_ = 0;    // summary start or footer offset
  std::map<uint16_t, McapSchema> schemas_;
  std::map<uint16_t, McapChannel> channels_;
  std::optional<McapStatistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
};

}  // namespace phri
