#include "phri/io/mat_layout.h"

#include <array>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <system_error>
#include <vector>

namespace phri {
namespace {

constexpr std::uint32_t kMiInt32 = 5, kMiUint32 = 6, kMiInt8 = 1, kMiMatrix = 14,
                        kMiCompressed = 15;
constexpr int kMaxV4NameLength = 4096;

// Positioned reads of a file, with its size.
class File {
 public:
  explicit File(const std::string& path) : in_(path, std::ios::binary) {
    std::error_code ec;
    size_ = std::filesystem::file_size(path, ec);
    if (ec) in_.close();
  }
  bool ok() const { return in_.is_open(); }
  std::uint64_t size() const { return size_; }
  // `n` bytes at `offset`, or nullopt when the file has fewer.
  std::optional<std::string> Read(std::uint64_t offset, std::size_t n) {
    if (offset > size_ || n > size_ - offset) return std::nullopt;
    std::string bytes(n, '\0');
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(offset));
    if (!in_.read(bytes.data(), static_cast<std::streamsize>(n))) return std::nullopt;
    return bytes;
  }

 private:
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

std::uint32_t Word(const std::string& bytes, std::size_t at, bool big_endian) {
  std::uint32_t w = 0;
  for (int b = 0; b < 4; ++b) {
    const auto byte = static_cast<unsigned char>(bytes[at + (big_endian ? b : 3 - b)]);
    w = (w << 8) | byte;
  }
  return w;
}

std::string CString(const std::string& bytes) { return bytes.substr(0, bytes.find('\0')); }

std::string Where(int index, const std::string& name, std::uint64_t offset) {
  return "variable " + (name.empty() ? "#" + std::to_string(index) : "'" + name + "'") +
         " (header at byte " + std::to_string(offset) + ")";
}

// --- v4: a sequence of [type, mrows, ncols, imagf, namlen] int32 headers, name, data.

std::string CheckV4(File& file) {
  static constexpr std::uint64_t kBytesPerElement[] = {8, 4, 4, 2, 2, 1};  // P = 0 … 5
  std::uint64_t offset = 0;
  std::string previous;
  for (int index = 1; file.size() - offset >= 20; ++index) {
    const std::optional<std::string> header = file.Read(offset, 20);
    if (!header) return "";
    // The byte order that makes the header plausible (a v4 file may be of either).
    std::string problem;
    bool plausible = false;
    std::uint64_t next = 0;
    std::string name;
    // Only the byte order matio will read the header in counts (a header plausible the other
    // way round is what it would allocate by: fuzz/dataset_mat_fuzzer, 1.8 GB for 137 bytes).
    const std::optional<bool> order = Mat4BigEndian(*header);
    if (!order) {
      return "v4 variable #" + std::to_string(index) + " at byte " + std::to_string(offset) +
             (previous.empty() ? "" : " (after '" + previous + "')") +
             ": no MAT v4 type code in its first 4 bytes";
    }
    for (const bool big_endian : {*order}) {
      auto word = [&](int i) {
        return static_cast<std::int32_t>(Word(*header, 4 * i, big_endian));
      };
      const std::int32_t type = word(0), mrows = word(1), ncols = word(2), imagf = word(3),
                         namlen = word(4);
      const int o = (type / 100) % 10, p = (type / 10) % 10, t = type % 10;
      const std::string after = previous.empty() ? "" : " (after '" + previous + "')";
      const std::string here =
          "v4 variable #" + std::to_string(index) + " at byte " + std::to_string(offset) + after;
      std::string why;
      if (type < 0 || type >= 5000 || o != 0 || p > 5 || t > 2) {
        why = here + ": type code " + std::to_string(type) + " is not a MAT v4 type";
      } else if (mrows < 0 || ncols < 0) {
        why = here + ": negative size " + std::to_string(mrows) + "x" + std::to_string(ncols);
      } else if (imagf != 0 && imagf != 1) {
        why = here + ": imagf is " + std::to_string(imagf) + ", expected 0 or 1";
      } else if (namlen < 1 || namlen > kMaxV4NameLength) {
        why = here + ": claims a " + std::to_string(namlen) + "-byte name (1 to " +
              std::to_string(kMaxV4NameLength) + " expected)";
      } else {
        const std::uint64_t data = static_cast<std::uint64_t>(mrows) *
                                   static_cast<std::uint64_t>(ncols) * kBytesPerElement[p] *
                                   static_cast<std::uint64_t>(1 + imagf);
        const std::uint64_t left = file.size() - offset - 20;
        const std::optional<std::string> name_bytes =
            file.Read(offset + 20, static_cast<std::size_t>(namlen));
        const std::string var = name_bytes ? CString(*name_bytes) : "";
        if (static_cast<std::uint64_t>(namlen) + data > left) {
          why = (var.empty() ? here
                             : "variable '" + var + "' (v4 header at byte " +
                                   std::to_string(offset) + ")") +
                ": claims " + std::to_string(mrows) + "x" + std::to_string(ncols) + " elements (" +
                std::to_string(data) + " bytes of data) but only " + std::to_string(left) +
                " bytes are left in the file";
        } else {
          plausible = true;
          name = var;
          next = offset + 20 + static_cast<std::uint64_t>(namlen) + data;
        }
      }
      if (plausible) break;
      problem = why;
    }
    if (!plausible) return problem;
    previous = name;
    offset = next;
  }
  return "";
}

// --- v5: a 128-byte header, then tagged elements.

struct Tag {
  std::uint32_t type = 0;
  std::uint64_t bytes = 0;  // of data
  std::uint64_t data = 0;   // offset of the data
  std::uint64_t total = 0;  // tag + data + padding
};

// The subelement tag at `offset` (small-element form included); nullopt past `end`.
std::optional<Tag> ReadTag(File& file, std::uint64_t offset, std::uint64_t end, bool big) {
  if (end < offset || end - offset < 8) return std::nullopt;
  const std::optional<std::string> raw = file.Read(offset, 8);
  if (!raw) return std::nullopt;
  const std::uint32_t first = Word(*raw, 0, big);
  Tag tag;
  if ((first >> 16) != 0) {  // small data element: type and size in one word, data in the next
    tag.type = first & 0xffff;
    tag.bytes = first >> 16;
    tag.data = offset + 4;
    tag.total = 8;
    if (tag.bytes > 4) return std::nullopt;
    return tag;
  }
  tag.type = first;
  tag.bytes = Word(*raw, 4, big);
  tag.data = offset + 8;
  tag.total = 8 + ((tag.bytes + 7) / 8) * 8;
  return tag;
}

std::string CheckV5Matrix(File& file, const Tag& element, std::uint64_t offset, bool big,
                          int index) {
  const std::uint64_t end = element.data + element.bytes;
  if (element.bytes == 0) return "";  // an empty placeholder
  auto where = [&](const std::string& name) { return Where(index, name, offset); };
  std::uint64_t at = element.data;
  const std::optional<Tag> flags = ReadTag(file, at, end, big);
  if (!flags || flags->type != kMiUint32 || flags->bytes != 8 || flags->total > end - at) {
    return where("") + ": no array-flags subelement where the matrix starts";
  }
  const std::optional<std::string> flag_bytes = file.Read(flags->data, 8);
  if (!flag_bytes) return where("") + ": truncated array flags";
  const std::uint32_t class_type = Word(*flag_bytes, 0, big) & 0xff;
  at += flags->total;

  const std::optional<Tag> dims = ReadTag(file, at, end, big);
  if (dims && dims->type == kMiInt32 && dims->bytes / 4 > kMaxMatRank) {
    return where("") + ": claims " + std::to_string(dims->bytes / 4) + " dimensions (at most " +
           std::to_string(kMaxMatRank) + ")";
  }
  if (!dims || dims->type != kMiInt32 || dims->bytes % 4 != 0 || dims->total > end - at) {
    return where("") + ": its dimensions subelement does not fit in the variable (" +
           std::to_string(end - at) + " bytes left)";
  }
  const std::uint64_t rank = dims->bytes / 4;
  const std::optional<std::string> dim_bytes =
      file.Read(dims->data, static_cast<std::size_t>(dims->bytes));
  if (!dim_bytes) return where("") + ": truncated dimensions";
  std::vector<std::int32_t> shape;
  for (std::uint64_t i = 0; i < rank; ++i) {
    shape.push_back(static_cast<std::int32_t>(Word(*dim_bytes, 4 * i, big)));
  }
  at += dims->total;

  const std::optional<Tag> name_tag = ReadTag(file, at, end, big);
  if (!name_tag || name_tag->type != kMiInt8 || name_tag->total > end - at) {
    const std::uint64_t claimed = name_tag ? name_tag->bytes : 0;
    return where("") + ": its name subelement (" + std::to_string(claimed) +
           " bytes claimed) does not fit in the variable's " + std::to_string(end - at) +
           " remaining bytes";
  }
  const std::optional<std::string> name_bytes =
      file.Read(name_tag->data, static_cast<std::size_t>(name_tag->bytes));
  const std::string name = name_bytes ? CString(*name_bytes) : "";
  at += name_tag->total;

  std::string shape_text;
  std::uint64_t numel = 1;
  bool overflow = false;
  for (const std::int32_t d : shape) {
    shape_text += (shape_text.empty() ? "" : "x") + std::to_string(d);
    if (d < 0) return where(name) + ": negative dimension " + std::to_string(d);
    if (d != 0 && numel > std::numeric_limits<std::uint64_t>::max() / static_cast<unsigned>(d)) {
      overflow = true;
    }
    numel *= static_cast<std::uint64_t>(d);
  }
  const bool numeric = class_type >= 6 && class_type <= 15;  // mxDOUBLE_CLASS … mxUINT64_CLASS
  if (numeric && (overflow || numel > end - at)) {
    return where(name) + ": claims " + shape_text + " elements but holds only " +
           std::to_string(end - at) + " bytes of data";
  }
  return "";
}

std::string CheckV5(File& file, bool big) {
  std::uint64_t offset = 128;
  for (int index = 1; file.size() - offset >= 8; ++index) {
    const std::optional<std::string> raw = file.Read(offset, 8);
    if (!raw) return "";
    Tag tag;
    tag.type = Word(*raw, 0, big);
    tag.bytes = Word(*raw, 4, big);
    tag.data = offset + 8;
    const std::uint64_t left = file.size() - offset - 8;
    if (tag.bytes > left) {
      return Where(index, "", offset) + ": its element claims " + std::to_string(tag.bytes) +
             " bytes but only " + std::to_string(left) + " are left in the file";
    }
    if (tag.type == kMiMatrix) {
      if (std::string problem = CheckV5Matrix(file, tag, offset, big, index); !problem.empty()) {
        return problem;
      }
    }
    // Compressed elements are not padded; others are padded to 8 bytes.
    std::uint64_t next = tag.data + tag.bytes;
    if (tag.type != kMiCompressed) next = tag.data + ((tag.bytes + 7) / 8) * 8;
    if (next > file.size()) break;  // missing padding after the last element: matio stops too
    offset = next;
  }
  return "";
}

}  // namespace

std::optional<bool> Mat4BigEndian(const std::string& header) {
  if (header.size() < 4) return std::nullopt;
  // As Mat_VarReadNextInfo4: the type word read little-endian (x86), swapped when outside
  // 0..4052; its thousands digit M then says the order of the file (0 little, 1 big endian).
  auto in_range = [](std::uint32_t w) { return w <= 4052u; };
  std::uint32_t type = Word(header, 0, /*big_endian=*/false);
  if (!in_range(type)) {
    type = Word(header, 0, /*big_endian=*/true);
    if (!in_range(type)) return std::nullopt;
  }
  const std::uint32_t m = type / 1000;
  if (m > 1) return std::nullopt;  // VAX and Cray formats: matio refuses them
  return m == 1;
}

std::string FindMatLayoutProblem(const std::string& path) {
  File file(path);
  if (!file.ok()) return "";
  const std::optional<std::string> header = file.Read(0, std::min<std::uint64_t>(128, file.size()));
  if (!header) return "";
  // Decide as libmatio does: by the version and endian indicator at bytes 124..127 of the
  // 128-byte header, whatever the text before them says (fuzz/dataset_mat_fuzzer: a v5 body
  // behind an HDF5 signature went to matio's v5 reader and cost a 4.7 GB allocation).
  if (header->size() == 128) {
    const std::string endian = header->substr(126, 2);
    if (endian == "IM" || endian == "MI") {
      const bool big = endian == "MI";
      const auto b124 = static_cast<unsigned char>((*header)[124]);
      const auto b125 = static_cast<unsigned char>((*header)[125]);
      const unsigned version = big ? (b124 << 8) | b125 : (b125 << 8) | b124;
      if (version == 0x0200) return "";  // v7.3: HDF5 after a user block, read by libhdf5
      return CheckV5(file, big);
    }
  }
  // v7.3 without the user block, or a text header without a valid indicator (truncated): matio
  // opens the first with libhdf5 and refuses the second itself (as a v4 probe, "MATL" and
  // "\x89HDF" are no v4 type code).
  if (header->rfind("\x89HDF\r\n\x1a\n", 0) == 0 || header->rfind("MATLAB", 0) == 0) return "";
  return CheckV4(file);  // anything else matio probes as v4
}

bool MatElementsPlausible(const std::size_t* dims, int rank, std::uintmax_t file_size) {
  constexpr std::uint64_t kMaxInflateRatio = 1032;
  const std::uint64_t cap = static_cast<std::uint64_t>(file_size) * kMaxInflateRatio;
  for (int i = 0; i < rank; ++i) {
    if (dims[i] == 0) return true;  // empty, whatever the other dimensions claim
  }
  std::uint64_t numel = 1;
  for (int i = 0; i < rank; ++i) {
    if (numel > cap / dims[i]) return false;
    numel *= dims[i];
  }
  return numel <= cap;
}

}  // namespace phri
