// Small ROS 2 bags written by the tests themselves, to recover known answers: CDR payloads
// (with Fast CDR), MCAP files written from the specification (chunked or not, compressed with
// zstd or lz4, with or without a summary section) and SQLite bags with rosbag2's tables.
#pragma once

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <lz4frame.h>
#include <sqlite3.h>
#include <zlib.h>
#include <zstd.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace phri::test {

// --- CDR -------------------------------------------------------------------------------------

class CdrWriter {
 public:
  CdrWriter()
      : buffer_(storage_, sizeof storage_),
        cdr_(buffer_, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR) {
    cdr_.serialize_encapsulation();
  }
  CdrWriter& F64(double v) {
    cdr_ << v;
    return *this;
  }
  CdrWriter& F32(float v) {
    cdr_ << v;
    return *this;
  }
  CdrWriter& I32(int32_t v) {
    cdr_ << v;
    return *this;
  }
  CdrWriter& U32(uint32_t v) {
    cdr_ << v;
    return *this;
  }
  CdrWriter& Str(const std::string& s) {
    cdr_ << s;
    return *this;
  }
  CdrWriter& Stamp(int64_t ns) {
    return I32(static_cast<int32_t>(ns / 1'000'000'000))
        .U32(static_cast<uint32_t>(ns % 1'000'000'000));
  }
  std::string Bytes() const { return std::string(storage_, cdr_.getSerializedDataLength()); }

 private:
  char storage_[8192];
  eprosima::fastcdr::FastBuffer buffer_;
  eprosima::fastcdr::Cdr cdr_;
};

inline std::string CdrTwist(double linear_x, double angular_z) {
  return CdrWriter().F64(linear_x).F64(0).F64(0).F64(0).F64(0).F64(angular_z).Bytes();
}

inline std::string CdrOdometry(int64_t stamp_ns, double x, double y, double yaw, double u,
                               double omega) {
  CdrWriter w;
  w.Stamp(stamp_ns).Str("odom").Str("base_link");
  w.F64(x).F64(y).F64(0).F64(0).F64(0).F64(std::sin(yaw / 2)).F64(std::cos(yaw / 2));
  for (int i = 0; i < 36; ++i) w.F64(0);
  w.F64(u).F64(0).F64(0).F64(0).F64(0).F64(omega);
  for (int i = 0; i < 36; ++i) w.F64(0);
  return w.Bytes();
}

inline std::string CdrString(const std::string& s) { return CdrWriter().Str(s).Bytes(); }
inline std::string CdrFloat64(double v) { return CdrWriter().F64(v).Bytes(); }

// --- MCAP ------------------------------------------------------------------------------------

struct BagMsg {
  std::string topic;
  int64_t log_time;
  std::string data;
};

struct McapOptions {
  bool chunked = true;
  std::string compression;  // "", "zstd", "lz4"
  bool summary = true;
  bool crcs = true;
};

namespace detail {
inline void Put(std::string* out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
inline void PutStr(std::string* out, const std::string& s) {
  Put(out, s.size(), 4);
  *out += s;
}
inline std::string Record(uint8_t op, const std::string& content) {
  std::string r(1, static_cast<char>(op));
  Put(&r, content.size(), 8);
  return r + content;
}
inline uint32_t Crc(const std::string& s) {
  return static_cast<uint32_t>(
      ::crc32(0, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size())));
}
}  // namespace detail

/// An MCAP file with one channel per topic; `types` gives each topic's ROS type.
inline std::string WriteMcap(const std::map<std::string, std::string>& types,
                             const std::vector<BagMsg>& messages, const McapOptions& o = {}) {
  using detail::Put;
  using detail::PutStr;
  using detail::Record;
  std::string file = "\x89MCAP0\r\n";
  std::string header;
  PutStr(&header, "ros2");
  PutStr(&header, "phri tests");
  file += Record(0x01, header);
  std::string defs;  // schema + channel records
  std::map<std::string, uint16_t> ids;
  uint16_t next = 1;
  for (const auto& [topic, type] : types) {
    const uint16_t id = next++;
    ids[topic] = id;
    std::string schema;
    Put(&schema, id, 2);
    PutStr(&schema, type);
    PutStr(&schema, "ros2msg");
    PutStr(&schema, "");
    defs += Record(0x03, schema);
    std::string channel;
    Put(&channel, id, 2);
    Put(&channel, id, 2);
    PutStr(&channel, topic);
    PutStr(&channel, "cdr");
    Put(&channel, 0, 4);
    defs += Record(0x04, channel);
  }
  std::string msgs;
  std::map<uint16_t, uint64_t> counts;
  uint32_t sequence = 0;
  for (const auto& m : messages) {
    std::string r;
    Put(&r, ids.at(m.topic), 2);
    Put(&r, sequence++, 4);
    Put(&r, static_cast<uint64_t>(m.log_time), 8);
    Put(&r, static_cast<uint64_t>(m.log_time), 8);
    r += m.data;
    msgs += Record(0x05, r);
    ++counts[ids.at(m.topic)];
  }
  std::string chunk_index;
  if (o.chunked) {
    const std::string records = defs + msgs;
    std::string compressed = records;
    if (o.compression == "zstd") {
      compressed.resize(ZSTD_compressBound(records.size()));
      compressed.resize(
          ZSTD_compress(compressed.data(), compressed.size(), records.data(), records.size(), 3));
    } else if (o.compression == "lz4") {
      compressed.resize(LZ4F_compressFrameBound(records.size(), nullptr));
      compressed.resize(LZ4F_compressFrame(compressed.data(), compressed.size(), records.data(),
                                           records.size(), nullptr));
    }
    std::string chunk;
    Put(&chunk, messages.empty() ? 0 : static_cast<uint64_t>(messages.front().log_time), 8);
    Put(&chunk, messages.empty() ? 0 : static_cast<uint64_t>(messages.back().log_time), 8);
    Put(&chunk, records.size(), 8);
    Put(&chunk, o.crcs ? detail::Crc(records) : 0, 4);
    PutStr(&chunk, o.compression);
    Put(&chunk, compressed.size(), 8);
    chunk += compressed;
    const uint64_t chunk_offset = file.size();
    file += Record(0x06, chunk);
    std::string index;
    Put(&index, 0, 8);
    Put(&index, 0, 8);
    Put(&index, chunk_offset, 8);
    Put(&index, file.size() - chunk_offset, 8);
    std::string offsets;
    for (const auto& [topic, id] : ids) {
      Put(&offsets, id, 2);
      Put(&offsets, 0, 8);
    }
    Put(&index, offsets.size(), 4);
    index += offsets;
    Put(&index, 0, 8);
    PutStr(&index, o.compression);
    Put(&index, compressed.size(), 8);
    Put(&index, records.size(), 8);
    chunk_index = Record(0x08, index);
  } else {
    file += defs + msgs;
  }
  std::string data_end;
  Put(&data_end, o.crcs ? detail::Crc(file) : 0, 4);
  file += Record(0x0F, data_end);
  uint64_t summary_start = 0;
  std::string summary;
  if (o.summary) {
    summary_start = file.size();
    std::string stats;
    Put(&stats, messages.size(), 8);
    Put(&stats, ids.size(), 2);
    Put(&stats, ids.size(), 4);
    Put(&stats, 0, 4);
    Put(&stats, 0, 4);
    Put(&stats, o.chunked ? 1 : 0, 4);
    Put(&stats, 0, 8);
    Put(&stats, 0, 8);
    std::string map;
    for (const auto& [id, n] : counts) {
      Put(&map, id, 2);
      Put(&map, n, 8);
    }
    Put(&stats, map.size(), 4);
    stats += map;
    summary = defs + chunk_index + Record(0x0B, stats);
    file += summary;
  }
  std::string footer(1, '\x02');
  Put(&footer, 20, 8);
  Put(&footer, summary_start, 8);
  Put(&footer, 0, 8);
  const uint32_t summary_crc = o.summary && o.crcs ? detail::Crc(summary + footer) : 0;
  Put(&footer, summary_crc, 4);
  file += footer + "\x89MCAP0\r\n";
  return file;
}

// --- SQLite ----------------------------------------------------------------------------------

/// A rosbag2 SQLite bag file (schema of rosbag2_storage_sqlite3, version 3 tables).
inline void WriteSqliteBag(const std::string& path, const std::map<std::string, std::string>& types,
                           const std::vector<BagMsg>& messages) {
  std::remove(path.c_str());
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) throw std::runtime_error("sqlite open");
  auto exec = [&](const std::string& sql) {
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) {
      throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(db));
    }
  };
  exec(
      "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
      "INSERT INTO schema VALUES(3, 'humble');"
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
      "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
      "timestamp INTEGER NOT NULL, data BLOB NOT NULL);");
  std::map<std::string, int> ids;
  for (const auto& [topic, type] : types) {
    ids[topic] = static_cast<int>(ids.size()) + 1;
    exec("INSERT INTO topics VALUES(" + std::to_string(ids[topic]) + ", '" + topic + "', '" + type +
         "', 'cdr', '')");
  }
  sqlite3_stmt* insert = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?, ?, ?)", -1,
                     &insert, nullptr);
  for (const auto& m : messages) {
    sqlite3_bind_int(insert, 1, ids.at(m.topic));
    sqlite3_bind_int64(insert, 2, m.log_time);
    sqlite3_bind_blob(insert, 3, m.data.data(), static_cast<int>(m.data.size()), SQLITE_TRANSIENT);
    if (sqlite3_step(insert) != SQLITE_DONE) throw std::runtime_error("sqlite insert");
    sqlite3_reset(insert);
  }
  sqlite3_finalize(insert);
  sqlite3_close(db);
}

}  // namespace phri::test
