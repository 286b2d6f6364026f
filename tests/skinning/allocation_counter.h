// Counts global operator new calls in the test binary (replacements in allocation_counter.cpp).
#pragma once

namespace spherig::test {

// Number of operator new / new[] calls so far.
long allocation_count();

}  // namespace spherig::test
