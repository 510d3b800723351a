#include "phri/io/bag/byte_source.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace phri {
namespace {

class FileSource : public ByteSource {
 public:
  explicit FileSource(std::string path) : path_(std::move(path)) {
    std::error_code ec;
    if (std::filesystem::is_directory(path_, ec)) {
      throw std::runtime_error("cannot read " + path_ + ": is a directory");
    }
    file_ = std::fopen(path_.c_str(), "rb");
    if (file_ == nullptr) {
      throw std::runtime_error("cannot open " + path_ + ": " + std::strerror(errno));
    }
    if (std::fseek(file_, 0, SEEK_END) != 0) Close("cannot seek");
    const long end = std::ftell(file_);
    if (end < 0) Close("cannot tell its size");
    size_ = static_cast<uint64_t>(end);
  }
  ~FileSource() override {
    if (file_ != nullptr) std::fclose(file_);
  }
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;

  const std::string& name() const override { return path_; }
  uint64_t size() const override { return size_; }
  void Read(uint64_t offset, uint64_t n, std::string* out, const char* what) const override {
    if (offset > size_ || n > size_ - offset) {
      throw std::runtime_error(path_ + ": " + what + " at offset " + std::to_string(offset) +
                               " needs " + std::to_string(n) + " bytes, the file has " +
                               std::to_string(size_) + " (truncated?)");
    }
    out->resize(n);
    if (n == 0) return;
    if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0 ||
        std::fread(out->data(), 1, n, file_) != n) {
      throw std::runtime_error(path_ + ": cannot read " + what + " at offset " +
                               std::to_string(offset) + ": I/O error");
    }
  }

 private:
  [[noreturn]] void Close(const char* what) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error("cannot read " + path_ + ": " + what);
  }
  std::string path_;
  std::FILE* file_ = nullptr;
  uint64_t size_ = 0;
};

class BufferSource : public ByteSource {
 public:
  BufferSource(std::string name, std::string bytes)
      : name_(std::move(name)), bytes_(std::move(bytes)) {}
  const std::string& name() const override { return name_; }
  uint64_t size() const override { return bytes_.size(); }
  void Read(uint64_t offset, uint64_t n, std::string* out, const char* what) const override {
    if (offset > bytes_.size() || n > bytes_.size() - offset) {
      throw std::runtime_error(name_ + ": " + what + " at offset " + std::to_string(offset) +
                               " needs " + std::to_string(n) + " bytes, the file has " +
                               std::to_string(bytes_.size()) + " (truncated?)");
    }
    out->assign(bytes_, offset, n);
  }

 private:
  std::string name_;
  std::string bytes_;
};

}  // namespace

std::unique_ptr<ByteSource> OpenFileSource(const std::string& path) {
  return std::make_unique<FileSource>(path);
}

std::unique_ptr<ByteSource> MemorySource(std::string name, std::string bytes) {
  return std::make_unique<BufferSource>(std::move(name), std::move(bytes));
}

void Cursor::Fail(const std::string& what) const { throw std::runtime_error(where_ + ": " + what); }

std::string_view Cursor::Take(uint64_t n, const char* field) {
  if (n > data_.size() - pos_) {
    Fail(std::string(field) + " at offset " + std::to_string(offset()) + " needs " +
         std::to_string(n) + " bytes, only " + std::to_string(data_.size() - pos_) +
         " remain in the record");
  }
  std::string_view out = data_.substr(pos_, n);
  pos_ += n;
  return out;
}

namespace {
template <typename T>
T LittleEndian(std::string_view bytes) {
  T value = 0;
  for (size_t i = 0; i < sizeof(T); ++i) {
    value |= static_cast<T>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  }
  return value;
}
}  // namespace

uint8_t Cursor::U8(const char* field) { return LittleEndian<uint8_t>(Take(1, field)); }
uint16_t Cursor::U16(const char* field) { return LittleEndian<uint16_t>(Take(2, field)); }
uint32_t Cursor::U32(const char* field) { return LittleEndian<uint32_t>(Take(4, field)); }
uint64_t Cursor::U64(const char* field) { return LittleEndian<uint64_t>(Take(8, field)); }

std::string_view Cursor::String(const char* field) {
  const uint32_t n = U32(field);
  return Take(n, field);
}

Cursor Cursor::Sub32(const char* field) {
  const uint32_t n = U32(field);
  const uint64_t start = offset();
  return Cursor(Take(n, field), start, where_);
}

std::string_view Cursor::Bytes64(const char* field) {
  const uint64_t n = U64(field);
  return Take(n, field);
}

}  // namespace phri
