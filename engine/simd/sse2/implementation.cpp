// The crowd kernels of crowd_bodies.hpp on xsimd::sse2. Compiled with baseline x86-64 flags
// (top-level CMakeLists.txt, by file name); selected at run time only when the CPU has it.
// Per-ISA TU: everything instantiated here is a template on the arch (docs/isa-dispatch.md).

#include "crowd/crowd_bodies.hpp"
#include "crowd/crowd_kernels.hpp"
#include "crowd/crowd_lanes.hpp"

#if !XSIMD_WITH_SSE2 && !defined(__CPPCHECK__)
#error "crowd_sse2.cpp must be compiled with the sse2 flags"
#endif

namespace niff2::engine {

extern constinit const CrowdKernelTable kSse2CrowdKernels =
    bodies::make_table<CrowdLanes<xsimd::sse2>, DoubleLanes<xsimd::sse2>>(kernels::Isa::kSse2);

}  // namespace niff2::engine
