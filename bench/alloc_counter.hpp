#pragma once
// Heap allocations counted: malloc and its kin interposed onto glibc's __libc_* entry points
// (Eigen and the default operator new both allocate through them). The definitions are
// not inline: include this header in exactly one translation unit of a benchmark (each
// bench_*.cpp is its program's only one). Single-threaded counting: a relaxed load and
// store (no locked read-modify-write), so it costs the code measured next to nothing and
// is still free of data races.

#include <atomic>
#include <cerrno>
#include <cstddef>

namespace bench {
inline std::atomic<unsigned long long> g_malloc_calls{0};
inline void bump(std::atomic<unsigned long long>& counter) {
  counter.store(counter.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}
/// malloc-family calls so far.
inline unsigned long long malloc_calls() { return g_malloc_calls.load(std::memory_order_relaxed); }

/// Heap allocations per call of the code measured: `body(iters)` calls it `iters` times, and
/// `count()` reads a running count of allocations (a benchmark that counts operator new
/// apart passes the sum of both counters).
template <class Body, class Count>
double allocs_per_call(Body& body, long iters, Count count) {
  const unsigned long long before = count();
  body(iters);
  return static_cast<double>(count() - before) / static_cast<double>(iters);
}
/// The same, counting malloc-family calls (the default operator new calls malloc).
template <class Body>
double allocs_per_call(Body& body, long iters) {
  return allocs_per_call(body, iters, malloc_calls);
}
}  // namespace bench

extern "C" {
void* __libc_malloc(std::size_t);
void __libc_free(void*);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) noexcept {
  bench::bump(bench::g_malloc_calls);
  return __libc_malloc(n);
}
void free(void* p) noexcept { __libc_free(p); }
void* calloc(std::size_t count, std::size_t size) noexcept {
  bench::bump(bench::g_malloc_calls);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  bench::bump(bench::g_malloc_calls);
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  bench::bump(bench::g_malloc_calls);
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  bench::bump(bench::g_malloc_calls);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  bench::bump(bench::g_malloc_calls);
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
