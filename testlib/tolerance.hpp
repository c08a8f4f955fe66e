// SEMANTICS §7: how far a fast-engine float is from the reference, in units of the tolerance
// 1e-4·max(1, |ref|) (<= 1 passes). Shared by the differential tests and
// fuzz_fast_vs_reference.
#pragma once

#include <algorithm>
#include <cmath>

namespace niff2::testlib {

// A non-finite value on either side fails unless both sides are the same non-finite value (two
// NaNs, or infinities of one sign): the arithmetic below would give NaN for those, and NaN
// compares false with any bound, so a NaN or infinite reference would pass everything.
inline double tolerance_excess(double fast, double ref) {
  constexpr double kFails = 1e30;
  if (!std::isfinite(fast) || !std::isfinite(ref)) {
    const bool same = std::isnan(fast) ? std::isnan(ref) : fast == ref;
    return same ? 0 : kFails;
  }
  const double tol = 1e-4 * std::max(1.0, std::abs(ref));
  return std::abs(fast - ref) / tol;
}

}  // namespace niff2::testlib
