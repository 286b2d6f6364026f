// Random numbers that are the same bit for bit on every platform and standard library
// (METRICS.md forbids std::*_distribution). Generator: SplitMix64 (Steele, Lea, Flood,
// "Fast splittable pseudorandom number generators", OOPSLA 2014), seeded with the given value.
#pragma once

#include <cstdint>

namespace spherig {

class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}

  // Next 64 random bits.
  uint64_t next_u64() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform double in [0, 1) with 53 random bits.
  double uniform() { return double(next_u64() >> 11) * 0x1.0p-53; }
  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias below 2^-32 for n < 2^32).
  uint32_t below(uint32_t n) { return uint32_t((uint64_t(uint32_t(next_u64() >> 32)) * n) >> 32); }

 private:
  uint64_t state_;
};

}  // namespace spherig
