#include "phri/io/mat_layout.h"

#include <zlib.h>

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

// "variable 'u' (header at byte 484)"; `place` says where the header is.
std::string Where(int index, const std::string& name, const std::string& place) {
  return "variable " + (name.empty() ? "#" + std::to_string(index) : "'" + name + "'") + " (" +
         place + ")";
}

std::string HeaderAt(std::uint64_t offset) { return "header at byte " + std::to_string(offset); }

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

// The inflated start of a compressed element, read like a file: its size is what inflated.
class Inflated {
 public:
  std::uint64_t size() const { return bytes_.size(); }
  std::optional<std::string> Read(std::uint64_t offset, std::size_t n) const {
    if (offset > bytes_.size() || n > bytes_.size() - offset) return std::nullopt;
    return bytes_.substr(static_cast<std::size_t>(offset), n);
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

struct Tag {
  std::uint32_t type = 0;
  std::uint64_t bytes = 0;  // of data
  std::uint64_t data = 0;   // offset of the data
  std::uint64_t total = 0;  // tag + data + padding
};

// The subelement tag at `offset` (small-element form included); nullopt past `end`.
template <class Source>
std::optional<Tag> ReadTag(Source& source, std::uint64_t offset, std::uint64_t end, bool big) {
  if (end < offset || end - offset < 8) return std::nullopt;
  const std::optional<std::string> raw = source.Read(offset, 8);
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

// The array classes whose elements hold further matrices (matio reads their headers while
// listing the variables, so every claim inside them must be checked too).
constexpr std::uint32_t kMxCellClass = 1, kMxStructClass = 2, kMxObjectClass = 3;
// Nesting deeper than this is refused (matio recurses once per level).
constexpr int kMaxMatNesting = 32;

// Checks the miMATRIX element `element` of `source` and, for cells, structs and objects, every
// matrix inside it. Messages name the top-level variable `index`, whose header is at `place`.
template <class Source>
std::string CheckV5Matrix(Source& source, const Tag& element, const std::string& place, bool big,
                          int index, int depth) {
  const std::uint64_t end = element.data + element.bytes;
  if (element.bytes == 0) return "";  // an empty placeholder
  auto where = [&](const std::string& name) {
    return Where(index, name, place) + (depth > 0 ? " (in a cell or struct)" : "");
  };
  if (depth > kMaxMatNesting) {
    return where("") + ": cells or structs nested more than " + std::to_string(kMaxMatNesting) +
           " deep";
  }
  std::uint64_t at = element.data;
  const std::optional<Tag> flags = ReadTag(source, at, end, big);
  if (!flags || flags->type != kMiUint32 || flags->bytes != 8 || flags->total > end - at) {
    return where("") + ": no array-flags subelement where the matrix starts";
  }
  const std::optional<std::string> flag_bytes = source.Read(flags->data, 8);
  if (!flag_bytes) return where("") + ": truncated array flags";
  const std::uint32_t class_type = Word(*flag_bytes, 0, big) & 0xff;
  at += flags->total;

  const std::optional<Tag> dims = ReadTag(source, at, end, big);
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
      source.Read(dims->data, static_cast<std::size_t>(dims->bytes));
  if (!dim_bytes) return where("") + ": truncated dimensions";
  std::vector<std::int32_t> shape;
  for (std::uint64_t i = 0; i < rank; ++i) {
    shape.push_back(static_cast<std::int32_t>(Word(*dim_bytes, 4 * i, big)));
  }
  at += dims->total;

  const std::optional<Tag> name_tag = ReadTag(source, at, end, big);
  if (!name_tag || name_tag->type != kMiInt8 || name_tag->total > end - at) {
    const std::uint64_t claimed = name_tag ? name_tag->bytes : 0;
    return where("") + ": its name subelement (" + std::to_string(claimed) +
           " bytes claimed) does not fit in the variable's " + std::to_string(end - at) +
           " remaining bytes";
  }
  const std::optional<std::string> name_bytes =
      source.Read(name_tag->data, static_cast<std::size_t>(name_tag->bytes));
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
  if (class_type != kMxCellClass && class_type != kMxStructClass && class_type != kMxObjectClass) {
    return "";
  }

  // Containers: [class name (objects)] [field name length, field names (structs, objects)],
  // then one miMATRIX per cell, or per element and field. Each takes at least an 8-byte tag.
  std::uint64_t fields = 1;
  if (class_type == kMxObjectClass) {
    const std::optional<Tag> class_name = ReadTag(source, at, end, big);
    if (!class_name || class_name->type != kMiInt8 || class_name->total > end - at) {
      return where(name) + ": its class name does not fit in the variable";
    }
    at += class_name->total;
  }
  if (class_type != kMxCellClass) {
    const std::optional<Tag> length_tag = ReadTag(source, at, end, big);
    const std::optional<std::string> length_bytes =
        length_tag ? source.Read(length_tag->data, 4) : std::nullopt;
    if (!length_tag || length_tag->type != kMiInt32 || length_tag->bytes != 4 ||
        length_tag->total > end - at || !length_bytes) {
      return where(name) + ": no field-name length where the struct's fields start";
    }
    const std::uint32_t name_length = Word(*length_bytes, 0, big);
    at += length_tag->total;
    const std::optional<Tag> names_tag = ReadTag(source, at, end, big);
    if (!names_tag || names_tag->type != kMiInt8 || names_tag->total > end - at ||
        name_length == 0 || names_tag->bytes % name_length != 0) {
      return where(name) + ": its field names do not fit in the variable (" +
             std::to_string(end - at) + " bytes left)";
    }
    fields = names_tag->bytes / name_length;
    at += names_tag->total;
  }
  const std::uint64_t left = end - at;
  if (overflow || (fields != 0 && numel > left / 8 / fields)) {
    return where(name) + ": claims " + shape_text + " elements" +
           (class_type == kMxCellClass ? "" : " of " + std::to_string(fields) + " fields") +
           " but holds only " + std::to_string(left) + " bytes for them";
  }
  for (std::uint64_t i = 0; i < numel * fields; ++i) {
    const std::optional<Tag> child = ReadTag(source, at, end, big);
    if (!child) {
      // A prefix of an inflated element ends here: what matio reads next is checked by inflate.
      if (at >= source.size()) return "";
      return where(name) + ": element " + std::to_string(i + 1) + " of " +
             std::to_string(numel * fields) + " is missing";
    }
    if (child->type != kMiMatrix || child->bytes > end - child->data) {
      return where(name) + ": element " + std::to_string(i + 1) + " claims " +
             std::to_string(child->bytes) + " bytes, more than the variable holds";
    }
    if (std::string problem = CheckV5Matrix(source, *child, place, big, index, depth + 1);
        !problem.empty()) {
      return problem;
    }
    at += child->total;
  }
  return "";
}

// zlib's largest inflate ratio (deflate's longest match per code): no stream of n bytes
// inflates to more than about 1032 n.
constexpr std::uint64_t kMaxInflateRatio = 1032;
// How much of a compressed element is inflated to check it: enough for any numeric header
// (tags, 64 dimensions, a long name); cells and structs are inflated up to the whole element.
constexpr std::uint64_t kInflatedHeaderBytes = 4096;

// Inflates the first bytes of the compressed element's `compressed_bytes` bytes at `data`,
// stopping at `limit` bytes of output. Returns false with zlib's reason when the stream is
// corrupt before `limit` bytes came out (a short valid stream returns true).
bool InflatePrefix(File& file, std::uint64_t data, std::uint64_t compressed_bytes,
                   std::uint64_t limit, Inflated* out, std::string* why) {
  z_stream zs{};
  if (inflateInit(&zs) != Z_OK) {
    *why = "zlib could not start";
    return false;
  }
  std::string& bytes = out->bytes();
  constexpr std::size_t kChunk = 16384;
  std::string output(kChunk, '\0');
  std::uint64_t read = 0;
  int rc = Z_OK;
  while (bytes.size() < limit && read < compressed_bytes && rc == Z_OK) {
    const std::size_t n =
        static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, compressed_bytes - read));
    const std::optional<std::string> input = file.Read(data + read, n);
    if (!input) break;
    read += n;
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(input->data()));
    zs.avail_in = static_cast<uInt>(n);
    while (zs.avail_in > 0 && bytes.size() < limit && rc == Z_OK) {
      zs.next_out = reinterpret_cast<Bytef*>(output.data());
      zs.avail_out =
          static_cast<uInt>(std::min<std::uint64_t>(output.size(), limit - bytes.size()));
      rc = inflate(&zs, Z_NO_FLUSH);
      bytes.append(output.data(), reinterpret_cast<char*>(zs.next_out) - output.data());
    }
  }
  inflateEnd(&zs);
  if (rc != Z_OK && rc != Z_STREAM_END && bytes.size() < limit) {
    *why = std::string("its compressed data does not inflate (zlib: ") +
           (zs.msg ? zs.msg : "error " + std::to_string(rc)) + ") after " +
           std::to_string(bytes.size()) + " bytes";
    return false;
  }
  return true;
}

// A compressed element (miCOMPRESSED) holds one deflated element; matio inflates its header
// and allocates by what it claims. What it may claim is bounded by what its compressed bytes
// can inflate to (a 52-byte element claiming a 3 GB name is refused here).
std::string CheckV5Compressed(File& file, const Tag& compressed, std::uint64_t offset, bool big,
                              int index) {
  const std::uint64_t most = compressed.bytes * kMaxInflateRatio;
  Inflated inflated;
  std::string why;
  if (!InflatePrefix(file, compressed.data, compressed.bytes, kInflatedHeaderBytes, &inflated,
                     &why) &&
      inflated.size() < 8) {
    return Where(index, "", HeaderAt(offset)) + " (compressed): " + why;
  }
  const std::optional<Tag> inner = ReadTag(inflated, 0, inflated.size(), big);
  if (!inner || inner->type != kMiMatrix) return "";  // matio skips what is not a matrix
  const std::string place = "compressed element at byte " + std::to_string(offset) + ", " +
                            std::to_string(compressed.bytes) + " bytes";
  auto where = [&] { return Where(index, "", place); };
  if (inner->bytes > most) {
    return where() + ": claims " + std::to_string(inner->bytes) +
           " bytes inflated, more than its compressed bytes can inflate to (" +
           std::to_string(most) + ")";
  }
  // Containers are checked whole: inflate the element (at most `most` bytes, as above).
  if (inner->bytes + 8 > inflated.size() && inflated.size() >= kInflatedHeaderBytes) {
    const std::optional<std::string> flags = inflated.Read(16, 4);
    const std::uint32_t class_type = flags ? Word(*flags, 0, big) & 0xff : 0;
    if (class_type == kMxCellClass || class_type == kMxStructClass ||
        class_type == kMxObjectClass) {
      inflated = Inflated();
      InflatePrefix(file, compressed.data, compressed.bytes, inner->bytes + 8, &inflated, &why);
    }
  }
  std::string problem = CheckV5Matrix(inflated, *inner, place, big, index, 0);
  // A stream that breaks off inside the header: say so, after any claim already seen false.
  if (!why.empty() && inflated.size() < std::min(inner->bytes + 8, kInflatedHeaderBytes)) {
    problem = problem.empty() ? where() + ": " + why : problem + "; " + why;
  }
  return problem;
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
      return Where(index, "", HeaderAt(offset)) + ": its element claims " +
             std::to_string(tag.bytes) + " bytes but only " + std::to_string(left) +
             " are left in the file";
    }
    std::string problem;
    if (tag.type == kMiMatrix) problem = CheckV5Matrix(file, tag, HeaderAt(offset), big, index, 0);
    if (tag.type == kMiCompressed) problem = CheckV5Compressed(file, tag, offset, big, index);
    if (!problem.empty()) return problem;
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
