// The count of the counting global allocator (counting_allocator.h, included in exactly one
// source file of a test executable): the other files of that executable include this header.
#pragma once

#include <atomic>

namespace phri::test {
inline std::atomic<long> g_allocations{0};
/// Number of operator new calls so far in this process.
inline long AllocationCount() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace phri::test
