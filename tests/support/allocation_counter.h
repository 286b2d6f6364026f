// Counts global operator new calls (allocation_counter.cpp replaces them for the test binary),
// so a test can assert that a per-frame path allocates nothing, and the heap bytes a thread holds,
// so a benchmark can report memory that other threads' frees cannot blur.
#pragma once

#include <cstdint>

namespace spherig::test {

// Allocations made by this process so far.
uint64_t allocation_count();

// Usable heap bytes allocated by this thread through operator new minus those it freed (glibc;
// 0 elsewhere).
int64_t thread_heap_bytes();

}  // namespace spherig::test
