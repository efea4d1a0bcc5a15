#pragma once
/// \file
/// Counts heap allocations by replacing the global operator new/delete. Include it in exactly
/// one source file of a test executable (each tests/<module>/test_*.cpp is its own executable);
/// `allocation_count()` then reads the number of operator-new calls so far.

#include <atomic>
#include <cstdlib>
#include <new>

namespace earol::test {
inline std::atomic<long>& allocation_counter() {
  static std::atomic<long> count{0};
  return count;
}
inline long allocation_count() { return allocation_counter().load(); }
}  // namespace earol::test

void* operator new(std::size_t size) {
  ++earol::test::allocation_counter();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
