// Every kernel body on xsimd::sse2. Compiled with baseline x86-64 flags (the flags of this folder,
// set in engine/simd/sources.cmake); chosen at run time only when the CPU has it. Per-ISA TU:
// everything instantiated here is a template on the arch (docs/isa-dispatch.md).
#include "simd/lanes.hpp"
#include "simd/make_implementation.hpp"

#if !XSIMD_WITH_SSE2 && !defined(__CPPCHECK__)
#error "engine/simd/sse2/implementation.cpp must be compiled with the sse2 flags"
#endif

namespace niff2::simd {

extern constinit const Implementation kSse2Implementation =
    make_implementation<SimdLanes<xsimd::sse2>, DoubleLanes<xsimd::sse2>>(Isa::kSse2);

}  // namespace niff2::simd
