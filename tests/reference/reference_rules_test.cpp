// Unit tests for the reference rules: §1 sampling and §2 rotations of SEMANTICS.md.
// Every expected number is worked out by hand in the comments (closed forms), never taken from
// the code under test.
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
using testutil::kTol;
using testutil::Near;

const Vec3 X{1, 0, 0}, Y{0, 1, 0}, Z{0, 0, 1};
Vec3 neg(const Vec3& v) {
  return {-v[0], -v[1], -v[2]};
}

AngleKey k1(u32 type, u32 key, float v, float dv = 0) {
  AngleKey k;
  k.interpolation = type;
  k.key = key;
  k.value = {Float32(v)};
  k.differential = {Float32(dv)};
  return k;
}

Vec3Key k3(u32 type, u32 key, std::array<float, 3> v, std::array<float, 3> dv = {}) {
  Vec3Key k;
  k.interpolation = type;
  k.key = key;
  for (std::size_t i = 0; i < 3; ++i) {
    k.value[i] = v[i];
    k.differential[i] = dv[i];
  }
  return k;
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

double sample1(const std::vector<AngleKey>& keys, double t) {
  const auto v = sample_keys(keys, t);
  EXPECT_TRUE(v.has_value());
  return v ? (*v)[0] : std::nan("");
}

// ---- §1 sampling --------------------------------------------------------------------------------

TEST(ReferenceSampling, ConstHoldsKeyIValue) {
  const std::vector<AngleKey> keys{k1(interp::kConst, 0, 2.f), k1(interp::kLinear, 10, 6.f)};
  EXPECT_EQ(sample1(keys, 0.0), 2.0);
  EXPECT_EQ(sample1(keys, 5.0), 2.0);
  EXPECT_EQ(sample1(keys, 9.999), 2.0);
  EXPECT_EQ(sample1(keys, 10.0), 6.0);
}

TEST(ReferenceSampling, FullHoldsBetweenFrames) {
  const std::vector<AngleKey> keys{k1(interp::kFull, 0, 1.f), k1(interp::kFull, 1, 3.f),
                                   k1(interp::kFull, 2, 7.f)};
  EXPECT_EQ(sample1(keys, 0.5), 1.0);
  EXPECT_EQ(sample1(keys, 1.0), 3.0);
  EXPECT_EQ(sample1(keys, 1.7), 3.0);
  EXPECT_EQ(sample1(keys, 2.0), 7.0);
}

TEST(ReferenceSampling, LinearLerps) {
  // p = 2 + τ·(10 − 2) with τ = t/4.
  const std::vector<AngleKey> keys{k1(interp::kLinear, 0, 2.f), k1(interp::kConst, 4, 10.f)};
  EXPECT_DOUBLE_EQ(sample1(keys, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(sample1(keys, 3.0), 8.0);
  EXPECT_DOUBLE_EQ(sample1(keys, 2.5), 7.0);
}

TEST(ReferenceSampling, LinearPerComponent) {
  // Midpoint of (0, 10, −4) and (2, 20, 4): (1, 15, 0).
  const std::vector<Vec3Key> keys{k3(interp::kLinear, 10, {0.f, 10.f, -4.f}),
                                  k3(interp::kLinear, 20, {2.f, 20.f, 4.f})};
  const auto v = sample_keys(keys, 15.0);
  ASSERT_TRUE(v);
  EXPECT_TRUE(Near({(*v)[0], (*v)[1], (*v)[2]}, {1, 15, 0}));
}

TEST(ReferenceSampling, ClampsBeforeFirstAndAfterLastKey) {
  // The last key's type (HERMITE with a large tangent) is never used.
  const std::vector<AngleKey> keys{k1(interp::kLinear, 5, 2.f, 100.f),
                                   k1(interp::kHermite, 9, 6.f, 100.f)};
  EXPECT_EQ(sample1(keys, -3.0), 2.0);
  EXPECT_EQ(sample1(keys, 5.0), 2.0);
  EXPECT_EQ(sample1(keys, 9.0), 6.0);
  EXPECT_EQ(sample1(keys, 1e6), 6.0);
}

TEST(ReferenceSampling, SingleKeyIsConstantEverywhere) {
  const std::vector<AngleKey> keys{k1(interp::kHermite, 7, -1.5f, 3.f)};
  EXPECT_EQ(sample1(keys, 0.0), -1.5);
  EXPECT_EQ(sample1(keys, 7.0), -1.5);
  EXPECT_EQ(sample1(keys, 100.0), -1.5);
}

TEST(ReferenceSampling, HermiteAtHalfUnitSpacing) {
  // d = 1, τ = 0.5: h00 = h01 = 0.5, h10 = 0.125, h11 = −0.125.
  // p = 0.5·1 + 0.5·3 + 1·(0.125·2 + (−0.125)·(−4)) = 2 + 0.25 + 0.5 = 2.75.
  const std::vector<AngleKey> keys{k1(interp::kHermite, 0, 1.f, 2.f),
                                   k1(interp::kHermite, 1, 3.f, -4.f)};
  EXPECT_NEAR(sample1(keys, 0.5), 2.75, kTol);
}

TEST(ReferenceSampling, HermiteUnevenSpacingScalesTangentsByD) {
  // Keys at 2 and 6: d = 4. p0 = 1, v0 = 0.5, p1 = 5, v1 = −1.
  const std::vector<AngleKey> keys{k1(interp::kHermite, 2, 1.f, 0.5f),
                                   k1(interp::kLinear, 6, 5.f, -1.f)};
  // t = 3: τ = 0.25, h00 = 2/64 − 3/16 + 1 = 0.84375, h01 = 0.15625, h10 = 1/64 − 2/16 + 1/4 =
  // 0.140625, h11 = 1/64 − 1/16 = −0.046875.
  // p = 0.84375 + 0.15625·5 + 4·(0.140625·0.5 + 0.046875) = 1.625 + 0.46875 = 2.09375.
  EXPECT_NEAR(sample1(keys, 3.0), 2.09375, kTol);
  // t = 4: τ = 0.5: p = 0.5 + 2.5 + 4·(0.125·0.5 + 0.125) = 3 + 0.75 = 3.75.
  EXPECT_NEAR(sample1(keys, 4.0), 3.75, kTol);
  // Tangents are per frame: the slope at the keys is v0 = 0.5 and v1 = −1.
  const double h = 1e-6;
  EXPECT_NEAR((sample1(keys, 2.0 + h) - sample1(keys, 2.0)) / h, 0.5, 1e-5);
  EXPECT_NEAR((sample1(keys, 6.0 - h) - 5.0) / -h, -1.0, 1e-5);
}

TEST(ReferenceSampling, HermiteReadsNextDifferentialWhateverItsType) {
  // §8.3: key 1 is CONST but its differential 2 is the incoming tangent of segment 0.
  // d = 1, τ = 0.5: p = 0.5·0 + 0.5·1 + (0.125·0 + (−0.125)·2) = 0.5 − 0.25 = 0.25.
  const std::vector<AngleKey> keys{k1(interp::kHermite, 0, 0.f, 0.f),
                                   k1(interp::kConst, 1, 1.f, 2.f), k1(interp::kConst, 2, 1.f)};
  EXPECT_NEAR(sample1(keys, 0.5), 0.25, kTol);
  // The CONST segment after it holds p_1.
  EXPECT_EQ(sample1(keys, 1.5), 1.0);
}

TEST(ReferenceSampling, NonIncreasingKeysAreAbsent) {
  const std::vector<AngleKey> equal{k1(interp::kLinear, 0, 1.f), k1(interp::kLinear, 5, 2.f),
                                    k1(interp::kLinear, 5, 3.f)};
  const std::vector<AngleKey> decreasing{k1(interp::kLinear, 0, 1.f), k1(interp::kLinear, 5, 2.f),
                                         k1(interp::kLinear, 3, 3.f)};
  const std::vector<AngleKey> empty;
  EXPECT_FALSE(keys_increasing(equal));
  EXPECT_FALSE(keys_increasing(decreasing));
  EXPECT_TRUE(keys_increasing(empty));
  EXPECT_FALSE(sample_keys(equal, 1.0).has_value());
  EXPECT_FALSE(sample_keys(decreasing, 1.0).has_value());
  EXPECT_FALSE(sample_keys(empty, 1.0).has_value());
  const std::vector<AngleKey> ok{k1(interp::kLinear, 0, 1.f), k1(interp::kLinear, 1, 2.f)};
  EXPECT_TRUE(keys_increasing(ok));
}

TEST(ReferenceSampling, UnknownInterpolationHolds) {
  // §8.2: type 7 (and a NIFF 1.0 number like 6) hold p_i.
  const std::vector<AngleKey> keys{k1(7, 0, 2.f, 1.f), k1(6, 10, 6.f),
                                   k1(interp::kLinear, 20, 0.f)};
  EXPECT_EQ(sample1(keys, 5.0), 2.0);
  EXPECT_EQ(sample1(keys, 15.0), 6.0);
}

TEST(ReferenceSampling, SegmentIndex) {
  const std::vector<AngleKey> keys{k1(interp::kLinear, 0, 0.f), k1(interp::kLinear, 10, 0.f),
                                   k1(interp::kLinear, 20, 0.f), k1(interp::kLinear, 30, 0.f)};
  EXPECT_EQ(segment_index(keys, -1.0), 0u);
  EXPECT_EQ(segment_index(keys, 0.0), 0u);
  EXPECT_EQ(segment_index(keys, 5.0), 0u);
  EXPECT_EQ(segment_index(keys, 10.0), 1u);
  EXPECT_EQ(segment_index(keys, 19.9), 1u);
  EXPECT_EQ(segment_index(keys, 20.0), 2u);
  EXPECT_EQ(segment_index(keys, 29.0), 2u);
  EXPECT_EQ(segment_index(keys, 30.0), 3u);
  EXPECT_EQ(segment_index(keys, 99.0), 3u);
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

TEST(ReferenceHelpers, GramSchmidtAndLeastAlignedAxis) {
  const auto g = gram_schmidt({3, 4, 0}, X, kEpsilon);
  ASSERT_TRUE(g);
  EXPECT_TRUE(Near(*g, Y));
  EXPECT_FALSE(gram_schmidt({3, 5e-7, 0}, X, kEpsilon).has_value());
  EXPECT_FALSE(gram_schmidt({3, 0, 0}, X, 0.0).has_value());
  EXPECT_TRUE(Near(least_aligned_axis({0.6, 0, 0.8}), Y));
  EXPECT_TRUE(Near(least_aligned_axis({0, 0, 1}), X));
  EXPECT_TRUE(Near(least_aligned_axis({0.1, 0.9, -0.1}), X));
  EXPECT_TRUE(Near(least_aligned_axis({0.5, 0.6, -0.2}), Z));
}

}  // namespace
}  // namespace niff2::reference
