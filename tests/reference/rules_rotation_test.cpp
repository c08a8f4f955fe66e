// engine/reference/rules_rotation.cpp: the rotations of SEMANTICS.md §2 (axis rotations, Euler
// orders, RotateAxis, OrientationXY). Every expected number is worked out by hand in the
// comments (closed forms), never taken from the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "reference/rules.hpp"
#include "reference_test_util.hpp"

namespace niff2::reference {
namespace {

constexpr double kPi = std::numbers::pi;
using testutil::Columns;
using testutil::Near;

const Vec3 X{1, 0, 0}, Y{0, 1, 0}, Z{0, 0, 1};
Vec3 neg(const Vec3& v) {
  return {-v[0], -v[1], -v[2]};
}

RotateAxisKey k_axis(u32 type, u32 key, std::array<float, 3> axis, float angle) {
  RotateAxisKey k;
  k.interpolation = type;
  k.key = key;
  k.value = {Float32(axis[0]), Float32(axis[1]), Float32(axis[2]), Float32(angle)};
  return k;
}

OrientationXYKey k_xy(u32 type, u32 key, std::array<float, 3> x, std::array<float, 3> y) {
  OrientationXYKey k;
  k.interpolation = type;
  k.key = key;
  k.value = {Float32(x[0]), Float32(x[1]), Float32(x[2]),
             Float32(y[0]), Float32(y[1]), Float32(y[2])};
  return k;
}

// ---- §2 rotations ------------------------------------------------------------------------------

TEST(ReferenceRotation, AxisRotationsAreRightHanded) {
  // Quarter turns: Rx: ŷ→ẑ, ẑ→−ŷ. Ry: ẑ→x̂, x̂→−ẑ. Rz: x̂→ŷ, ŷ→−x̂.
  EXPECT_TRUE(Columns(rotation_x(kPi / 2), X, Z, neg(Y)));
  EXPECT_TRUE(Columns(rotation_y(kPi / 2), neg(Z), Y, X));
  EXPECT_TRUE(Columns(rotation_z(kPi / 2), Y, neg(X), Z));
  // 30° about z: x̂ → (cos 30°, sin 30°, 0) = (√3/2, 1/2, 0).
  EXPECT_TRUE(Near(rotation_z(kPi / 6) * X, {std::sqrt(3.0) / 2, 0.5, 0}));
}

TEST(ReferenceRotation, ValidOrders) {
  for (u32 o : {rot_order::kXYZ, rot_order::kXZY, rot_order::kYXZ, rot_order::kYZX, rot_order::kZXY,
                rot_order::kZYX})
    EXPECT_TRUE(is_rotation_order(o));
  for (u32 o : {0u, 0x00010201u, 0x00030303u, 0x01010203u, 0x00000102u})
    EXPECT_FALSE(is_rotation_order(o));
}

// All three angles 90°. With Rx: x→x, y→z, z→−y; Ry: x→−z, y→y, z→x; Rz: x→y, y→−x, z→z, apply
// rank 1 first, then rank 2, then rank 3.
TEST(ReferenceRotation, SixOrdersWithQuarterTurns) {
  const Vec3 q{kPi / 2, kPi / 2, kPi / 2};
  // XYZ: R = Rz·Ry·Rx. x̂→x→−z→−z; ŷ→z→x→y; ẑ→−y→−y→x.
  EXPECT_TRUE(Columns(euler_rotation(q, rot_order::kXYZ), neg(Z), Y, X));
  // XZY: R = Ry·Rz·Rx. x̂→x→y→y; ŷ→z→z→x; ẑ→−y→x→−z.
  EXPECT_TRUE(Columns(euler_rotation(q, rot_order::kXZY), Y, X, neg(Z)));
  // YXZ: R = Rz·Rx·Ry. x̂→−z→y→−x; ŷ→y→z→z; ẑ→x→x→y.
  EXPECT_TRUE(Columns(euler_rotation(q, rot_order::kYXZ), neg(X), Z, Y));
  // YZX: R = Rx·Rz·Ry. x̂→−z→−z→y; ŷ→y→−x→−x; ẑ→x→y→z.
  EXPECT_TRUE(Columns(euler_rotation(q, rot_order::kYZX), Y, neg(X), Z));
  // ZXY: R = Ry·Rx·Rz. x̂→y→z→x; ŷ→−x→−x→z; ẑ→z→−y→−y.
  EXPECT_TRUE(Columns(euler_rotation(q, rot_order::kZXY), X, Z, neg(Y)));
  // ZYX: R = Rx·Ry·Rz. x̂→y→y→z; ŷ→−x→z→−y; ẑ→z→x→x.
  EXPECT_TRUE(Columns(euler_rotation(q, rot_order::kZYX), Z, neg(Y), X));
}

TEST(ReferenceRotation, EachAngleBelongsToItsAxisInEveryOrder) {
  for (u32 o : {rot_order::kXYZ, rot_order::kXZY, rot_order::kYXZ, rot_order::kYZX, rot_order::kZXY,
                rot_order::kZYX}) {
    SCOPED_TRACE(o);
    EXPECT_TRUE(Columns(euler_rotation({kPi / 2, 0, 0}, o), X, Z, neg(Y)));
    EXPECT_TRUE(Columns(euler_rotation({0, kPi / 2, 0}, o), neg(Z), Y, X));
    EXPECT_TRUE(Columns(euler_rotation({0, 0, kPi / 2}, o), Y, neg(X), Z));
  }
}

TEST(ReferenceRotation, InvalidOrderMeansXYZ) {
  // Same as the XYZ row above: x̂→−ẑ, ŷ→ŷ, ẑ→x̂.
  const Vec3 q{kPi / 2, kPi / 2, kPi / 2};
  EXPECT_TRUE(Columns(euler_rotation(q, 0u), neg(Z), Y, X));
  EXPECT_TRUE(Columns(euler_rotation(q, 0x00010201u), neg(Z), Y, X));
}

TEST(ReferenceRotation, RotateAxisDiagonal120PermutesAxes) {
  // About (1,1,1)/√3 by 120°: x̂→ŷ→ẑ→x̂. The stored axis is not unit length: it is normalised.
  // The float angle differs from 2π/3 by < 1e-7.
  const std::vector<RotateAxisKey> keys{
      k_axis(interp::kConst, 0, {1.f, 1.f, 1.f}, static_cast<float>(2 * kPi / 3))};
  EXPECT_TRUE(Columns(rotate_axis_rotation(keys, 0.0), Y, Z, X, 1e-6));
  EXPECT_TRUE(Columns(rotate_axis_rotation(keys, 50.0), Y, Z, X, 1e-6));
}

TEST(ReferenceRotation, RotateAxisInterpolatesThenNormalises) {
  // t = 5: axis (0.5, 0.5, 0) → a = (1,1,0)/√2; θ = π/2 at both keys (as a float, within 1e-7).
  // R x̂ = cos θ x̂ + sin θ (a × x̂) + (1 − cos θ)(a·x̂) a = (0,0,−1/√2) + (1/2, 1/2, 0).
  const float quarter = static_cast<float>(kPi / 2);
  const std::vector<RotateAxisKey> keys{k_axis(interp::kLinear, 0, {1.f, 0.f, 0.f}, quarter),
                                        k_axis(interp::kLinear, 10, {0.f, 1.f, 0.f}, quarter)};
  const Mat3 r = rotate_axis_rotation(keys, 5.0);
  EXPECT_TRUE(Near(r * X, {0.5, 0.5, -1 / std::sqrt(2.0)}, 1e-6));
  // The axis itself is fixed.
  EXPECT_TRUE(Near(r * Vec3{1, 1, 0}, {1, 1, 0}, 1e-6));
}

TEST(ReferenceRotation, RotateAxisZeroInterpolatedAxisUsesKeyI) {
  // Axis x̂ → −x̂: at t = 5 it interpolates to 0, so key 0's axis x̂ is used: Rx(π/2).
  const float quarter = static_cast<float>(kPi / 2);
  const std::vector<RotateAxisKey> keys{k_axis(interp::kLinear, 0, {2.f, 0.f, 0.f}, quarter),
                                        k_axis(interp::kLinear, 10, {-2.f, 0.f, 0.f}, quarter)};
  EXPECT_TRUE(Columns(rotate_axis_rotation(keys, 5.0), X, Z, neg(Y), 1e-6));
}

TEST(ReferenceRotation, RotateAxisBothAxesZeroIsIdentity) {
  const float quarter = static_cast<float>(kPi / 2);
  // Interpolated axis 0 at t = 5 and key 0's axis also 0 → I, although key 1 has an axis.
  const std::vector<RotateAxisKey> a{k_axis(interp::kLinear, 0, {0.f, 0.f, 0.f}, quarter),
                                     k_axis(interp::kLinear, 10, {0.f, 0.f, 0.f}, quarter)};
  EXPECT_TRUE(Columns(rotate_axis_rotation(a, 5.0), X, Y, Z));
  // Axis shorter than ε at key 0 (5e-7): clamped before key 0 → key 0's axis → I (§8.4).
  const std::vector<RotateAxisKey> b{k_axis(interp::kLinear, 0, {5e-7f, 0.f, 0.f}, quarter),
                                     k_axis(interp::kLinear, 10, {0.f, 0.f, 2.f}, quarter)};
  EXPECT_TRUE(Columns(rotate_axis_rotation(b, -1.0), X, Y, Z));
  // Between the keys the interpolated axis (≈0, 0, 1) is long enough: Rz(π/2).
  EXPECT_TRUE(Columns(rotate_axis_rotation(b, 5.0), Y, neg(X), Z, 1e-6));
  // Clamped after the last key, whose axis is 0 → I, even though key 0's axis is fine.
  const std::vector<RotateAxisKey> c{k_axis(interp::kLinear, 0, {0.f, 0.f, 1.f}, quarter),
                                     k_axis(interp::kLinear, 10, {0.f, 0.f, 0.f}, quarter)};
  EXPECT_TRUE(Columns(rotate_axis_rotation(c, 20.0), X, Y, Z));
}

TEST(ReferenceRotation, OrientationXYNonOrthogonal) {
  // X = (0,0,3) → x = ẑ. Y = (1,0,1): Y − (Y·x)x = (1,0,0) → y = x̂. z = ẑ × x̂ = ŷ.
  const std::vector<OrientationXYKey> keys{
      k_xy(interp::kConst, 0, {0.f, 0.f, 3.f}, {1.f, 0.f, 1.f})};
  EXPECT_TRUE(Columns(orientation_xy_rotation(keys, 0.0), Z, X, Y));
}

TEST(ReferenceRotation, OrientationXYInterpolated) {
  // t = 5: X = (0.5, 0.5, 0), Y = (−0.5, 0.5, 0) → x = (1,1,0)/√2, y = (−1,1,0)/√2, z = ẑ.
  const std::vector<OrientationXYKey> keys{
      k_xy(interp::kLinear, 0, {1.f, 0.f, 0.f}, {0.f, 1.f, 0.f}),
      k_xy(interp::kLinear, 10, {0.f, 1.f, 0.f}, {-1.f, 0.f, 0.f})};
  const double s = 1 / std::sqrt(2.0);
  EXPECT_TRUE(Columns(orientation_xy_rotation(keys, 5.0), {s, s, 0}, {-s, s, 0}, Z));
}

TEST(ReferenceRotation, OrientationXYParallelInputs) {
  // X = ŷ, Y = 2ŷ: residual 0. |x̂·ŷ| = |ẑ·ŷ| = 0 tie → e = x̂: y = x̂, z = ŷ × x̂ = −ẑ.
  const std::vector<OrientationXYKey> a{k_xy(interp::kConst, 0, {0.f, 1.f, 0.f}, {0.f, 2.f, 0.f})};
  EXPECT_TRUE(Columns(orientation_xy_rotation(a, 0.0), Y, X, neg(Z)));
  // X = (1,1,0), Y = (−3,−3,0): x = (1,1,0)/√2, |e·x| is 1/√2, 1/√2, 0 → e = ẑ: y = ẑ,
  // z = x × ẑ = (1,−1,0)/√2.
  const std::vector<OrientationXYKey> b{
      k_xy(interp::kConst, 0, {1.f, 1.f, 0.f}, {-3.f, -3.f, 0.f})};
  const double s = 1 / std::sqrt(2.0);
  EXPECT_TRUE(Columns(orientation_xy_rotation(b, 0.0), {s, s, 0}, Z, {s, -s, 0}));
}

TEST(ReferenceRotation, OrientationXYShortX) {
  // |X| = 5e-7 < ε → x = x̂. Y = ẑ → y = ẑ, z = x̂ × ẑ = −ŷ.
  const std::vector<OrientationXYKey> keys{
      k_xy(interp::kConst, 0, {5e-7f, 0.f, 0.f}, {0.f, 0.f, 1.f})};
  EXPECT_TRUE(Columns(orientation_xy_rotation(keys, 0.0), X, Z, neg(Y)));
  // |X| = 0 and Y = 0 too: x = x̂, residual 0, e = ŷ (first of the ties ŷ, ẑ): y = ŷ, z = ẑ.
  const std::vector<OrientationXYKey> zero{
      k_xy(interp::kConst, 0, {0.f, 0.f, 0.f}, {0.f, 0.f, 0.f})};
  EXPECT_TRUE(Columns(orientation_xy_rotation(zero, 0.0), X, Y, Z));
}

}  // namespace
}  // namespace niff2::reference
