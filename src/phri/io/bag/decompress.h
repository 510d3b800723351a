// Bounded zstd and LZ4-frame decompression for bags (MCAP chunks, rosbag2's per-message and
// per-file compression). Nothing is allocated beyond the limit the caller gives, and a frame
// that does not hold exactly what it claims is refused.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace phri {

/// True when `data` starts with a zstd frame's magic number.
bool LooksLikeZstd(std::string_view data);

/// Decompresses the zstd frame(s) in `data`. With `exact_size`, the output must be exactly
/// that long (an MCAP chunk's uncompressed_size); otherwise it may be at most `max_size`.
/// Throws std::runtime_error starting with `where` on corrupt input or a size over the bound.
std::string ZstdDecompress(std::string_view data, std::optional<uint64_t> exact_size,
                           uint64_t max_size, const std::string& where);

/// Decompresses an LZ4 frame (the format MCAP's "lz4" compression uses) to exactly
/// `exact_size` bytes. Throws as ZstdDecompress does.
std::string Lz4FrameDecompress(std::string_view data, uint64_t exact_size,
                               const std::string& where);

}  // namespace phri
