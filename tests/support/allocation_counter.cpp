// Counting replacements of the global allocation functions, in their own translation unit so
// that no caller sees malloc/free through inlining.
#include "support/allocation_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace {
std::atomic<uint64_t> g_allocations{0};
thread_local int64_t t_heap_bytes = 0;

// Usable size of a live block (what the heap really holds for it).
int64_t usable(void* p) {
#if defined(__GLIBC__)
  return p ? int64_t(malloc_usable_size(p)) : 0;
#else
  (void)p;
  return 0;
#endif
}

void* held(void* p) {
  t_heap_bytes += usable(p);
  return p;
}
void* counted(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return held(p);
  throw std::bad_alloc();
}
void* counted_nothrow(std::size_t n) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return held(std::malloc(n ? n : 1));
}
void* counted_aligned(std::size_t n, std::align_val_t a) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t al = std::size_t(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return held(p);
  throw std::bad_alloc();
}
void release(void* p) noexcept {
  t_heap_bytes -= usable(p);
  std::free(p);
}
}  // namespace

void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_nothrow(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_nothrow(n); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_aligned(n, a); }
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete(void* p, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { release(p); }

namespace spherig::test {
uint64_t allocation_count() { return g_allocations.load(std::memory_order_relaxed); }
int64_t thread_heap_bytes() { return t_heap_bytes; }
}  // namespace spherig::test
