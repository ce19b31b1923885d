#pragma once
// Counts heap allocations for the no-allocation tests: malloc and friends are interposed for the
// whole test program (operator new, std::string and Eigen all end in malloc) and count only while
// g_counting is on. These are definitions, not declarations: include this header in exactly one
// source file of a test program (test_controller: control_loop_test.cc; test_magnetics:
// wrench_no_alloc_test.cc), or the program gets two malloc's.
#include <malloc.h>

#include <atomic>
#include <cstddef>

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);
extern "C" void __libc_free(void*);
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void Count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace
extern "C" void* malloc(size_t n) {
  Count();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t m) {
  Count();
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, size_t n) {
  Count();
  return __libc_realloc(p, n);
}
extern "C" void* memalign(size_t a, size_t n) {
  Count();
  return __libc_memalign(a, n);
}
extern "C" int posix_memalign(void** out, size_t a, size_t n) {
  Count();
  *out = __libc_memalign(a, n);
  return *out ? 0 : 12;  // ENOMEM
}
extern "C" void* aligned_alloc(size_t a, size_t n) {
  Count();
  return __libc_memalign(a, n);
}
extern "C" void free(void* p) { __libc_free(p); }
