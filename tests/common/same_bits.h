// Bit-for-bit equality of doubles: what "the same result at any thread or rank count" means in
// the determinism tests (NaN equals the same NaN, 0.0 differs from -0.0).
#pragma once

#include <bit>
#include <cstdint>

namespace phri::test {

inline bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace phri::test
