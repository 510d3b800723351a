// Bounded random access to the bytes of a bag's storage file (or of a buffer holding one): every
// read is checked against the size first, so a length field read from the file can never make
// a reader allocate or read beyond what the file holds.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>

namespace phri {

/// Limits on what a bag may claim, one place (docs/datasets.md, "Bags: limits").
struct BagLimits {
  /// A decompressed MCAP chunk, a rosbag2 per-message zstd frame, a CDR message.
  static constexpr uint64_t kMaxChunkBytes = uint64_t{256} << 20;
  static constexpr uint64_t kMaxMessageBytes = uint64_t{64} << 20;
  /// A whole storage file compressed by rosbag2's file compression, inflated in memory.
  static constexpr uint64_t kMaxInflatedFileBytes = uint64_t{1} << 30;
};

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  /// What to call the bytes in messages (a path).
  virtual const std::string& name() const = 0;
  virtual uint64_t size() const = 0;
  /// Reads [offset, offset + n) into *out. Throws std::runtime_error naming `what` and the
  /// offset when the range is not inside the source.
  virtual void Read(uint64_t offset, uint64_t n, std::string* out, const char* what) const = 0;
};

/// A file opened for reading; its size is taken once at open.
std::unique_ptr<ByteSource> OpenFileSource(const std::string& path);
/// Bytes held in memory (a fuzz input, an inflated file); `name` is used in messages.
std::unique_ptr<ByteSource> MemorySource(std::string name, std::string bytes);

/// Little-endian reads from a buffer that throw, naming the buffer, the field and the absolute
/// offset, when fewer bytes remain than the field needs.
class Cursor {
 public:
  /// `base` is the offset of data[0] in the file, for messages; `where` names the record.
  Cursor(std::string_view data, uint64_t base, std::string where)
      : data_(data), base_(base), where_(std::move(where)) {}
  uint8_t U8(const char* field);
  uint16_t U16(const char* field);
  uint32_t U32(const char* field);
  uint64_t U64(const char* field);
  /// uint32 length + bytes.
  std::string_view String(const char* field);
  /// uint32 byte length + that many bytes (MCAP's map and array fields), as a sub-cursor.
  Cursor Sub32(const char* field);
  /// uint64 byte length + bytes.
  std::string_view Bytes64(const char* field);
  std::string_view Rest() {
    std::string_view rest = data_.substr(pos_);
    pos_ = data_.size();
    return rest;
  }
  bool AtEnd() const { return pos_ == data_.size(); }
  uint64_t remaining() const { return data_.size() - pos_; }
  uint64_t offset() const { return base_ + pos_; }
  [[noreturn]] void Fail(const std::string& what) const;

 private:
  std::string_view Take(uint64_t n, const char* field);
  std::string_view data_;
  uint64_t base_;
  std::string where_;
  uint64_t pos_ = 0;
};

}  // namespace phri
