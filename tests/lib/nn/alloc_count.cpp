// Replaces the C allocation functions of the test executable (glibc lets the
// executable's definitions take precedence) so that tests can count heap allocations
// made by Eigen (which calls malloc directly) and by operator new.
#include <atomic>
#include <cerrno>
#include <cstddef>

#include "tests/lib/nn/fd.hpp"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

// Records one allocation while counting is on.
inline void note() {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace

extern "C" {

void* malloc(std::size_t size) {
  note();
  return __libc_malloc(size);
}

void* calloc(std::size_t n, std::size_t size) {
  note();
  return __libc_calloc(n, size);
}

void* realloc(void* p, std::size_t size) {
  note();
  return __libc_realloc(p, size);
}

void* memalign(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  note();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}

}  // extern "C"

namespace mice::nn::test {

void AllocationCounter::start() {
  g_allocations.store(0);
  g_counting.store(true);
}

long AllocationCounter::stop() {
  g_counting.store(false);
  return g_allocations.load();
}

}  // namespace mice::nn::test
