// SEMANTICS.md §7: how far a fast-engine float is from the reference, in units of the tolerance
// 1e-4·max(1, |ref|) (<= 1 passes; a non-finite fast value never does). Shared by the
// differential tests and fuzz_fast_vs_reference.
#pragma once

#include <algorithm>
#include <cmath>

namespace niff2::testlib {

inline double tolerance_excess(double fast, double ref) {
  const double tol = 1e-4 * std::max(1.0, std::abs(ref));
  return std::isfinite(fast) ? std::abs(fast - ref) / tol : 1e30;
}

}  // namespace niff2::testlib
