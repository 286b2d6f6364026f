// Counts global operator new calls (allocation_counter.cpp replaces them for the test binary),
// so a test can assert that a per-frame path allocates nothing.
#pragma once

#include <cstdint>

namespace spherig::test {

// Allocations made by this process so far.
uint64_t allocation_count();

}  // namespace spherig::test
