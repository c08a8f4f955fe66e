// The reference's number policy for the rule bodies (vector_bodies.hpp, rule_bodies.hpp): plain
// doubles with the standard library's functions, the §6 angles taken by acos, cos and sin; and
// the conversions between rules.hpp's Vec3 and Mat3 and the bodies' Vec and Mat. Included only
// by the reference's baseline TUs (rules_aim.cpp, rules_ik.cpp, evaluate.cpp).
#pragma once

#include <algorithm>
#include <cmath>

#include "reference/rule_bodies.hpp"
#include "reference/rules.hpp"

namespace niff2::reference {

struct ReferenceDoubles {
  using D = double;
  using M = bool;
  static constexpr detail::Angles kAngles = detail::Angles::kTrigonometric;
  static double sqrt(double v) { return std::sqrt(v); }
  static double abs(double v) { return std::abs(v); }
  static double select(bool m, double a, double b) { return m ? a : b; }
  static bool mask_or(bool a, bool b) { return a || b; }
  static bool mask_andnot(bool a, bool b) { return a && !b; }
  static bool mask_not(bool a) { return !a; }
  static double max(double lo, double v) { return std::max(lo, v); }
  static double clamp1(double v) { return std::clamp(v, -1.0, 1.0); }
  static double kept(double v) { return v; }  // the state is double
};

using ReferenceVec = detail::Vec<ReferenceDoubles>;
using ReferenceMat = detail::Mat<ReferenceDoubles>;

inline ReferenceVec to_bodies(const Vec3& a) {
  return {{a[0], a[1], a[2]}};
}
inline ReferenceMat to_bodies(const Mat3& a) {
  ReferenceMat r;
  for (std::size_t k = 0; k < 9; ++k) r.m[k] = a.m[k];
  return r;
}
inline Vec3 from_bodies(const ReferenceVec& a) {
  return {a.v[0], a.v[1], a.v[2]};
}
inline Mat3 from_bodies(const ReferenceMat& a) {
  Mat3 r;
  for (std::size_t k = 0; k < 9; ++k) r.m[k] = a.m[k];
  return r;
}

}  // namespace niff2::reference
