// The KernelTable of each implementation TU (docs/isa-dispatch.md).
#pragma once

#include "kernels/kernels.hpp"

namespace niff2::kernels {

// Defined in kernels_scalar.cpp, kernels_sse2.cpp, kernels_avx2.cpp and kernels_avx512.cpp; the
// last three exist only on x86-64 builds (NIFF2_KERNELS_X86).
extern const KernelTable kScalarKernels;
extern const KernelTable kSse2Kernels;
extern const KernelTable kAvx2Kernels;
extern const KernelTable kAvx512Kernels;

}  // namespace niff2::kernels
