// The kernels of kernel_bodies.hpp on xsimd::avx2. Compiled with -mavx2 -mfma
// (top-level CMakeLists.txt, by file name); selected at run time only when the CPU has it.
// Per-ISA TU: everything instantiated here is a template on the arch (docs/isa-dispatch.md).
#include "kernels/kernel_bodies.hpp"
#include "kernels/kernels_isa.hpp"
#include "kernels/simd_lanes.hpp"

#if !XSIMD_WITH_AVX2 && !defined(__CPPCHECK__)
#error "kernels_avx2.cpp must be compiled with the avx2 flags"
#endif

namespace niff2::kernels {

extern constinit const KernelTable kAvx2Kernels =
    bodies::make_table<SimdLanes<xsimd::avx2>>(Isa::kAvx2);

}  // namespace niff2::kernels
