// What a fuzz target does when an invariant breaks: print it and abort, so libFuzzer records
// the input as a crash (a plain assert would vanish in release builds).
#pragma once

#include <cstdio>
#include <cstdlib>

#define SPHERIG_FUZZ_CHECK(cond, ...)                                  \
  do {                                                                 \
    if (!(cond)) {                                                     \
      std::fprintf(stderr, "fuzz invariant failed: %s: ", #cond);      \
      std::fprintf(stderr, __VA_ARGS__);                               \
      std::fprintf(stderr, "\n");                                      \
      std::abort();                                                    \
    }                                                                  \
  } while (0)
