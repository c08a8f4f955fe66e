// The crowd kernels of crowd_bodies.hpp on xsimd::avx512f. Compiled with -mavx512f -mavx512dq
// -mavx2 -mfma (top-level CMakeLists.txt, by file name); selected at run time only when the CPU has
// it. Per-ISA TU: everything instantiated here is a template on the arch (docs/isa-dispatch.md).
// GCC 12 warns about the self-initialisation in _mm512_undefined_ps() once inlined (GCC PR
// 105593); the warning points into the intrinsics header.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "crowd/crowd_bodies.hpp"
#include "crowd/crowd_kernels.hpp"
#include "crowd/crowd_lanes.hpp"

#if !XSIMD_WITH_AVX512DQ && !defined(__CPPCHECK__)
#error "crowd_avx512.cpp must be compiled with the avx512 flags"
#endif

namespace niff2::engine {

extern constinit const CrowdKernelTable kAvx512CrowdKernels =
    bodies::make_table<CrowdLanes<xsimd::avx512f>, DoubleLanes<xsimd::avx512f>>(
        kernels::Isa::kAvx512);

}  // namespace niff2::engine
