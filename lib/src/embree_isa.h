// Internal: the Embree kernels the fit and its measurements use.
#pragma once

namespace spherig::detail {

// Embree picks its SSE, AVX2 or AVX-512 kernels at run time, and they round ray-triangle hits
// differently: on an AVX2 machine the humanoid's fit moved 60 of its 89 centres by an ulp. The
// SSE4.2 kernels exist on every x86-64 machine spherig runs on, so pinning them makes the fit
// (and the offsets and metrics measured with Embree) the same bits on every machine. The exact
// contact baseline (exact_contact.cpp) keeps the fastest kernels: its answers are decided by
// exact triangle tests, not by Embree's arithmetic.
inline constexpr const char* kPortableIsa = "isa=sse4.2";

}  // namespace spherig::detail
