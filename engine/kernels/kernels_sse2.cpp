// The kernels of kernel_bodies.hpp on xsimd::sse2. Compiled with (baseline flags)
// (top-level CMakeLists.txt, by file name); selected at run time only when the CPU has it.
// Per-ISA TU: everything instantiated here is a template on the arch (docs/isa-dispatch.md).
#include "kernels/kernel_bodies.hpp"
#include "kernels/kernels_isa.hpp"
#include "kernels/simd_lanes.hpp"

#if !XSIMD_WITH_SSE2 && !defined(__CPPCHECK__)
#error "kernels_sse2.cpp must be compiled with the sse2 flags"
#endif

namespace niff2::kernels {

extern constinit const KernelTable kSse2Kernels =
    bodies::make_table<SimdLanes<xsimd::sse2>>(Isa::kSse2);

}  // namespace niff2::kernels
