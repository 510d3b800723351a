// Content hashes for manifests and checkpoint fingerprints.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace phri::tuning {

/// SHA-256 (FIPS 180-4) of `data` as 64 lowercase hex digits.
std::string Sha256Hex(std::string_view data);

/// SHA-256 of a file's bytes; throws std::runtime_error naming the path if it cannot be read.
std::string Sha256File(const std::string& path);

/// The exact bits of a double as 16 hex digits (for fingerprints that must not depend on
/// formatting).
std::string DoubleBitsHex(double value);

}  // namespace phri::tuning
