// Assertions shared by the reference-rule tests (rules_sampling_test.cpp, rules_rotation_test.cpp,
// rules_aim_test.cpp, rules_ik_test.cpp): vectors and matrix columns compared with a
// tolerance, with a readable failure message, and the aim and IK tests' frames.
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

// The frames the aim and IK tests build from: the axes, a node away from the origin (so every
// target is taken relative to it) and two reference rotations written by their columns.
inline const Vec3 X{1, 0, 0}, Y{0, 1, 0}, Z{0, 0, 1};
inline const Vec3 P{1, 2, 3};
inline const Mat3 kRz90 = Mat3::from_columns({0, 1, 0}, {-1, 0, 0}, {0, 0, 1});  // x̂→ŷ, ŷ→−x̂
inline const Mat3 kRx90 = Mat3::from_columns({1, 0, 0}, {0, 0, 1}, {0, -1, 0});  // ŷ→ẑ, ẑ→−ŷ
inline Vec3 neg(const Vec3& v) {
  return {-v[0], -v[1], -v[2]};
}
inline Vec3 add(const Vec3& a, const Vec3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}

}  // namespace niff2::reference::testutil
