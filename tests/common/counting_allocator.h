// Counting global allocator for tests that assert "no allocation" (the runtime controller's
// Update, repeated RobotSimulator calls): every operator new of the test binary goes through it.
// Replacement allocation functions must be defined once per program, so include this header in
// exactly one source file of a test executable.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace phri::testing {
inline std::atomic<long> g_allocations{0};
/// Number of operator new calls so far in this process.
inline long AllocationCount() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace phri::testing

void* operator new(std::size_t size) {
  phri::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
