// Every kernel body on xsimd::avx512f. Compiled with -mavx512f -mavx512dq -mavx2 -mfma (the flags
// of this folder, set in engine/simd/sources.cmake); chosen at run time only when the CPU has it.
// Per-ISA TU: everything instantiated here is a template on the arch (docs/isa-dispatch.md).
// GCC 12 warns about the deliberate self-initialisation in _mm512_undefined_ps() once it is
// inlined into our code (GCC PR 105593, fixed in GCC 13); the warning points into the
// intrinsics header, not at anything in this project.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "simd/lanes.hpp"
#include "simd/make_implementation.hpp"

#if !XSIMD_WITH_AVX512DQ && !defined(__CPPCHECK__)
#error "engine/simd/avx512/implementation.cpp must be compiled with the avx512 flags"
#endif

namespace niff2::simd {

extern constinit const Implementation kAvx512Implementation =
    make_implementation<SimdLanes<xsimd::avx512f>, DoubleLanes<xsimd::avx512f>>(Isa::kAvx512);

}  // namespace niff2::simd
