// The plain C++ implementation: the kernels of kernel_bodies.hpp on one float at a time.
// Baseline TU. Bitwise identical to the SIMD implementations because both perform the same
// IEEE single-precision operations in the same order (and the engine builds with
// -ffp-contract=off, so the compiler fuses nothing).
#include <cstddef>
#include <cstdint>

#include "kernels/kernel_bodies.hpp"
#include "kernels/kernels_isa.hpp"

namespace niff2::kernels {

namespace {

// Compiler builtins rather than std::sqrt / std::fabs / std::bit_cast: those are inline function
// templates or overloads that a Debug build emits as weak symbols, and a copy emitted by some
// other TU compiled with -mavx512f could be the one the linker keeps for this baseline path.
struct ScalarLanes {
  using V = float;
  using M = bool;
  static constexpr std::size_t width = 1;

  static float load(const float* p) { return *p; }
  static void store(float* p, float v) { *p = v; }
  static float gather(const float* base, const std::int32_t* index) { return base[*index]; }

  static float sqrt(float v) { return __builtin_sqrtf(v); }
  static float abs(float v) { return __builtin_fabsf(v); }
  static float neg(float v) { return -v; }
  // A plain conditional: the compiler may branch, which measured faster here than a bit-mask
  // blend (the branches predict well and cut the dependency chains). Same bits either way.
  static float select(bool m, float a, float b) { return m ? a : b; }
  static bool mask_and(bool a, bool b) { return a && b; }
  static bool mask_or(bool a, bool b) { return a || b; }
  static bool mask_andnot(bool a, bool b) { return a && !b; }

  static void quadrant(float y, float sin_r, float cos_r, float& s, float& c) {
    const std::uint32_t q = __builtin_bit_cast(std::uint32_t, y);
    const bool swap = (q & 1u) != 0;
    const std::uint32_t sin_sign = (q & 2u) << 30;
    const std::uint32_t cos_sign = ((q + 1u) & 2u) << 30;
    s = __builtin_bit_cast(float,
                           __builtin_bit_cast(std::uint32_t, swap ? cos_r : sin_r) ^ sin_sign);
    c = __builtin_bit_cast(float,
                           __builtin_bit_cast(std::uint32_t, swap ? sin_r : cos_r) ^ cos_sign);
  }
};

}  // namespace

extern constinit const KernelTable kScalarKernels = bodies::make_table<ScalarLanes>(Isa::kScalar);

}  // namespace niff2::kernels
