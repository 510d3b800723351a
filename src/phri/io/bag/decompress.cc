#include "phri/io/bag/decompress.h"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace phri {

bool LooksLikeZstd(std::string_view data) {
  return data.size() >= 4 && static_cast<unsigned char>(data[0]) == 0x28 &&
         static_cast<unsigned char>(data[1]) == 0xB5 &&
         static_cast<unsigned char>(data[2]) == 0x2F && static_cast<unsigned char>(data[3]) == 0xFD;
}

std::string ZstdDecompress(std::string_view data, std::optional<uint64_t> exact_size,
                           uint64_t max_size, const std::string& where) {
  const uint64_t limit = exact_size ? *exact_size : max_size;
  if (limit > max_size) {
    throw std::runtime_error(where + ": claims " + std::to_string(limit) +
                             " decompressed bytes, more than the limit of " +
                             std::to_string(max_size));
  }
  std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> context(ZSTD_createDCtx(), ZSTD_freeDCtx);
  if (!context) throw std::runtime_error(where + ": cannot create a zstd context");
  // Grow the output as the stream produces it (never beyond `limit`): a declared size is not
  // trusted for the allocation.
  std::string out(static_cast<size_t>(std::min<uint64_t>(
                      limit, std::max<uint64_t>(uint64_t{data.size()} * 4, uint64_t{1} << 16))),
                  '\0');
  ZSTD_inBuffer in{data.data(), data.size(), 0};
  size_t produced = 0;
  while (true) {
    if (produced == out.size() && out.size() < limit) {
      out.resize(static_cast<size_t>(std::min<uint64_t>(limit, uint64_t{out.size()} * 2)));
    }
    // At the limit, decode into a one-byte probe: any byte there means "longer than allowed".
    char probe;
    const bool at_limit = produced == out.size();
    ZSTD_outBuffer output =
        at_limit ? ZSTD_outBuffer{&probe, 1, 0} : ZSTD_outBuffer{out.data(), out.size(), produced};
    const size_t consumed_before = in.pos;
    const size_t result = ZSTD_decompressStream(context.get(), &output, &in);
    if (ZSTD_isError(result)) {
      throw std::runtime_error(where + ": corrupt zstd data (" + ZSTD_getErrorName(result) + ")");
    }
    if (at_limit && output.pos > 0) {
      throw std::runtime_error(where + ": zstd data decompress to more than " +
                               std::to_string(limit) + " bytes" +
                               (exact_size ? " (the size the record declares)" : " (the limit)"));
    }
    const bool progress = in.pos != consumed_before || (!at_limit && output.pos != produced);
    if (!at_limit) produced = output.pos;
    if (result == 0 && in.pos == in.size) break;
    if (!progress) throw std::runtime_error(where + ": zstd data end in the middle of a frame");
  }
  out.resize(produced);
  if (exact_size && produced != *exact_size) {
    throw std::runtime_error(where + ": zstd data decompress to " + std::to_string(produced) +
                             " bytes, the record declares " + std::to_string(*exact_size));
  }
  return out;
}

std::string Lz4FrameDecompress(std::string_view data, uint64_t exact_size,
                               const std::string& where) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) {
    throw std::runtime_error(where + ": cannot create an LZ4 context");
  }
  std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> context(
      raw, LZ4F_freeDecompressionContext);
  // LZ4's format cannot expand a byte into more than 255 (a match length is at most 255 bytes
  // per length byte): a larger claim is forged, refused before anything is allocated.
  if (exact_size > uint64_t{data.size()} * 255 + 4096) {
    throw std::runtime_error(where + ": claims " + std::to_string(exact_size) +
                             " decompressed bytes from " + std::to_string(data.size()) +
                             " LZ4 bytes, more than LZ4 can expand (255:1)");
  }
  std::string out(static_cast<size_t>(exact_size), '\0');
  size_t in_pos = 0;
  size_t out_pos = 0;
  size_t hint = 1;
  while (in_pos < data.size()) {
    char probe;
    const bool full = out_pos == out.size();
    size_t out_size = full ? 1 : out.size() - out_pos;
    size_t in_size = data.size() - in_pos;
    hint = LZ4F_decompress(context.get(), full ? &probe : out.data() + out_pos, &out_size,
                           data.data() + in_pos, &in_size, nullptr);
    if (LZ4F_isError(hint)) {
      throw std::runtime_error(where + ": corrupt LZ4 data (" + LZ4F_getErrorName(hint) + ")");
    }
    if (full && out_size > 0) {
      throw std::runtime_error(where + ": LZ4 data decompress to more than the " +
                               std::to_string(exact_size) + " bytes the record declares");
    }
    in_pos += in_size;
    out_pos += full ? 0 : out_size;
    if (hint == 0) break;  // frame complete
    if (in_size == 0 && out_size == 0) break;
  }
  if (hint != 0) throw std::runtime_error(where + ": LZ4 data end in the middle of a frame");
  if (in_pos != data.size()) {
    throw std::runtime_error(where + ": " + std::to_string(data.size() - in_pos) +
                             " bytes after the end of the LZ4 frame");
  }
  if (out_pos != exact_size) {
    throw std::runtime_error(where + ": LZ4 data decompress to " + std::to_string(out_pos) +
                             " bytes, the record declares " + std::to_string(exact_size));
  }
  return out;
}

}  // namespace phri
