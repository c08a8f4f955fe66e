// Every kernel body on xsimd::avx2. Compiled with -mavx2 -mfma (the flags of this folder, set in
// engine/simd/sources.cmake); chosen at run time only when the CPU has it.
// Per-ISA TU: everything instantiated here is a template on the arch (docs/isa-dispatch.md).
#include "simd/lanes.hpp"
#include "simd/make_implementation.hpp"

#if !XSIMD_WITH_AVX2 && !defined(__CPPCHECK__)
#error "engine/simd/avx2/implementation.cpp must be compiled with the avx2 flags"
#endif

namespace niff2::simd {

extern constinit const Implementation kAvx2Implementation =
    make_implementation<SimdLanes<xsimd::avx2>, DoubleLanes<xsimd::avx2>>(Isa::kAvx2);

}  // namespace niff2::simd
