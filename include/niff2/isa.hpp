// Which SIMD instruction set the fast engine runs on.
//
//   std::printf("niff2 kernels: %.*s\n", int(niff2::active_isa_name().size()),
//               niff2::active_isa_name().data());
//
// The engine picks the best implementation this CPU (and its OS) can run, once, at the first
// call into the kernels: "avx512" (AVX-512F + DQ), "avx2" (AVX2 + FMA units present; the
// kernels do not fuse), "sse2" (every x86-64) or "scalar" (plain C++). Setting the environment
// variable NIFF2_FORCE_ISA to one of these names before that first call forces it; a forced ISA
// the CPU lacks is refused with a message on stderr and the best supported one is used.
// Every implementation returns bitwise identical results. See docs/isa-dispatch.md.
#pragma once

#include <string_view>
#include <vector>

#include "niff2/export.hpp"  // NIFF2_API: exported from a shared niff2 (docs/packaging.md)

namespace niff2 {

// Name of the implementation the kernels use in this process ("avx512", "avx2", "sse2" or
// "scalar"). The first call fixes the choice.
NIFF2_API std::string_view active_isa_name();

// Names of every implementation this CPU can run, from the plainest ("scalar") to the widest.
NIFF2_API std::vector<std::string_view> supported_isa_names();

}  // namespace niff2
