// The bits by which the ISAs' results are compared (docs/fast-engine.md "Determinism"): a float's
// own bits, except that every NaN counts as one value. A NaN world entry only comes from a
// non-finite input, which SEMANTICS §8.26 makes a validation error, and `niff2 sample` prints it
// as null and exits 1, so its sign and payload carry nothing. Nor can they be made the same on
// every ISA: when both operands of an operation are NaN, x86 returns the first one, and the
// compiler orders the operands of a commutative operation (a multiply, an add) as its register
// allocation likes, differently in each per-ISA translation unit. Zeros keep their sign and
// infinities theirs.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace niff2::testlib {

inline constexpr std::uint32_t kCanonicalNan = 0x7fc00000u;

inline std::uint32_t canonical_bits(float x) {
  return std::isnan(x) ? kCanonicalNan : std::bit_cast<std::uint32_t>(x);
}

}  // namespace niff2::testlib
