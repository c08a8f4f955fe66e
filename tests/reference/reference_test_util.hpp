// Assertions shared by the reference-rule tests (rules_sampling_test.cpp, rules_rotation_test.cpp,
// rules_aim_test.cpp, rules_ik_test.cpp): vectors and matrix columns compared with a
// tolerance, with a readable failure message.
#pragma once

#include <gtest/gtest.h>

#include <cmath>

#include "reference/rules.hpp"

namespace niff2::reference::testutil {

inline constexpr double kTol = 1e-12;

inline ::testing::AssertionResult Near(const Vec3& got, const Vec3& want, double tol = kTol) {
  for (std::size_t i = 0; i < 3; ++i)
    if (!(std::abs(got[i] - want[i]) <= tol))
      return ::testing::AssertionFailure()
             << "got (" << got[0] << ", " << got[1] << ", " << got[2] << "), want (" << want[0]
             << ", " << want[1] << ", " << want[2] << ")";
  return ::testing::AssertionSuccess();
}

// A matrix given by where it sends x̂, ŷ, ẑ (its columns).
inline ::testing::AssertionResult Columns(const Mat3& m, const Vec3& x, const Vec3& y,
                                          const Vec3& z, double tol = kTol) {
  const Vec3 want[3] = {x, y, z};
  for (int c = 0; c < 3; ++c) {
    auto r = Near(m.column(c), want[c], tol);
    if (!r) return r << " in column " << c;
  }
  return ::testing::AssertionSuccess();
}

}  // namespace niff2::reference::testutil
