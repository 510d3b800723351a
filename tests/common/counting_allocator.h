// Counting global allocator for tests that assert "no allocation" (the runtime controller's
// Update, repeated RobotSimulator calls): every operator new of the test binary goes through it.
// Replacement allocation functions must be defined once per program, so include this header in
// exactly one source file of a test executable; the others read the count through
// allocation_count.h.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

#include "common/allocation_count.h"

void* operator new(std::size_t size) {
  phri::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
