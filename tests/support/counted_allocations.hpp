#pragma once
// Replaces global operator new to count every allocation, for the no-allocation tests. Include
// it in exactly one source file of a test binary (the replacement is the program's, so each
// such test is a binary of its own).

#include <atomic>
#include <cstdlib>
#include <new>

namespace omniloc::testing {
/// Allocations since the program started: compare before and after the code under test.
inline std::atomic<long> g_allocations{0};
}  // namespace omniloc::testing

void* operator new(std::size_t size) {
  ++omniloc::testing::g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
