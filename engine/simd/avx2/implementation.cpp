// The crowd kernels of crowd_bodies.hpp on xsimd::avx2. Compiled with -mavx2 -mfma
// (top-level CMakeLists.txt, by file name); selected at run time only when the CPU has it.
// Per-ISA TU: everything instantiated here is a template on the arch (docs/isa-dispatch.md).

#include "crowd/crowd_bodies.hpp"
#include "crowd/crowd_kernels.hpp"
#include "crowd/crowd_lanes.hpp"

#if !XSIMD_WITH_AVX2 && !defined(__CPPCHECK__)
#error "crowd_avx2.cpp must be compiled with the avx2 flags"
#endif

namespace niff2::engine {

extern constinit const CrowdKernelTable kAvx2CrowdKernels =
    bodies::make_table<CrowdLanes<xsimd::avx2>, DoubleLanes<xsimd::avx2>>(kernels::Isa::kAvx2);

}  // namespace niff2::engine
