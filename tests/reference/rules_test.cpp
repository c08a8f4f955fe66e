// engine/reference/rules.cpp: sample_local and local_sources (SEMANTICS.md §2, §2.1, §8.1, §8.2,
// §8.6–§8.8), and the vector helpers the rules share. Models are built in code; expected values
// are worked out by hand in the comments.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <numbers>
#include <vector>

#include "reference/rules.hpp"

namespace niff2::reference {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-12;
const float kQuarter = static_cast<float>(kPi / 2);  // π/2 to within 1e-7

::testing::AssertionResult Near(const Vec3& got, const Vec3& want, double tol = kTol) {
  for (std::size_t i = 0; i < 3; ++i)
    if (!(std::abs(got[i] - want[i]) <= tol))
      return ::testing::AssertionFailure()
             << "got (" << got[0] << ", " << got[1] << ", " << got[2] << "), want (" << want[0]
             << ", " << want[1] << ", " << want[2] << ")";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult Columns(const Mat3& m, const Vec3& x, const Vec3& y, const Vec3& z,
                                   double tol = 1e-6) {
  const Vec3 want[3] = {x, y, z};
  for (int c = 0; c < 3; ++c) {
    auto r = Near(m.column(c), want[c], tol);
    if (!r) return r << " in column " << c;
  }
  return ::testing::AssertionSuccess();
}

const Vec3 X{1, 0, 0}, Y{0, 1, 0}, Z{0, 0, 1};
Vec3 neg(const Vec3& v) {
  return {-v[0], -v[1], -v[2]};
}

// Which channels contributed, as a bit set in Channel order.
u32 used_bits(const LocalTransform& lt) {
  u32 bits = 0;
  for (int c = 0; c < kChannelCount; ++c)
    if (lt.channel_used[static_cast<std::size_t>(c)]) bits |= 1u << c;
  return bits;
}

u32 bits(std::initializer_list<Channel> cs) {
  u32 b = 0;
  for (Channel c : cs) b |= channel_bit(c);
  return b;
}

AngleKey k1(u32 type, u32 key, float v) {
  AngleKey k;
  k.interpolation = type;
  k.key = key;
  k.value = {Float32(v)};
  return k;
}

Vec3Key k3(u32 type, u32 key, std::array<float, 3> v) {
  Vec3Key k;
  k.interpolation = type;
  k.key = key;
  for (std::size_t i = 0; i < 3; ++i) k.value[i] = v[i];
  return k;
}

RotateAxisKey k_axis(u32 key, std::array<float, 3> axis, float angle) {
  RotateAxisKey k;
  k.interpolation = interp::kConst;
  k.key = key;
  k.value = {Float32(axis[0]), Float32(axis[1]), Float32(axis[2]), Float32(angle)};
  return k;
}

OrientationXYKey k_xy(u32 key, std::array<float, 3> x, std::array<float, 3> y) {
  OrientationXYKey k;
  k.interpolation = interp::kConst;
  k.key = key;
  k.value = {Float32(x[0]), Float32(x[1]), Float32(x[2]),
             Float32(y[0]), Float32(y[1]), Float32(y[2])};
  return k;
}

AnimGroup channel_group(u32 use) {
  AnimGroup g;
  g.channels = ChannelBlock{};
  g.channels->use_animation_channel = use;
  return g;
}

AnimTransform transform(std::array<float, 3> t, std::array<float, 3> r, std::array<float, 3> s) {
  AnimTransform tr;
  for (std::size_t i = 0; i < 3; ++i) {
    tr.translate[i] = t[i];
    tr.rotate[i] = r[i];
    tr.scale[i] = s[i];
  }
  return tr;
}

AnimRecord static_record(u32 index, const AnimTransform& tr, u32 tag = tag::kAnimStatic) {
  AnimRecord r;
  r.tag = tag;
  r.index = index;
  r.body = tr;
  return r;
}

AnimRecord key_record(u32 index, u32 key, u32 type, const AnimTransform& tr) {
  AnimRecord r;
  r.tag = tag::kAnimKey;
  r.index = index;
  AnimKeyBody b;
  b.key = key;
  b.interpolation = type;
  b.transform = tr;
  r.body = b;
  return r;
}

// A KEY group translating x from 0 (key k0) to 8 (key k1), scale x 1 → 3, rotate z 0 → π/2.
AnimGroup key_group(u32 type, u32 k0 = 0, u32 k1 = 10) {
  AnimGroup g;
  g.anim_type = static_cast<u32>(AnimType::kKey);
  g.records = {
      key_record(0, k0, type, transform({0, 0, 0}, {0, 0, 0}, {1, 1, 1})),
      key_record(1, k1, interp1::kLinear, transform({8, 0, 0}, {0, 0, kQuarter}, {3, 1, 1}))};
  return g;
}

void expect_identity(const LocalTransform& lt) {
  EXPECT_TRUE(Near(lt.t, {0, 0, 0}));
  EXPECT_TRUE(Columns(lt.R, X, Y, Z, 0.0));
  EXPECT_TRUE(Near(lt.u, {1, 1, 1}));
  EXPECT_TRUE(Near(lt.c, {1, 1, 1}));
  EXPECT_EQ(used_bits(lt), 0u);
}

// ---- §2 channel path ---------------------------------------------------------------------------

TEST(ReferenceLocal, NoGroupIsIdentity) {
  const LocalTransform lt = sample_local(nullptr, 3.0);
  EXPECT_EQ(lt.path, LocalPath::kIdentity);
  expect_identity(lt);
}

TEST(ReferenceLocal, TranslationAndScaleChannels) {
  AnimGroup g = channel_group(bits({Channel::kTranslation, Channel::kClassicalScale}));
  g.channels->translation = {k3(interp::kLinear, 0, {0, 0, 0}), k3(interp::kLinear, 4, {4, 8, -4})};
  g.channels->classical_scale = {k3(interp::kConst, 0, {2, 3, 4})};
  // t = 1: τ = 1/4 → (1, 2, −1).
  const LocalTransform lt = sample_local(&g, 1.0);
  EXPECT_EQ(lt.path, LocalPath::kChannels);
  EXPECT_TRUE(Near(lt.t, {1, 2, -1}));
  EXPECT_TRUE(Near(lt.c, {2, 3, 4}));
  EXPECT_TRUE(Near(lt.u, {1, 1, 1}));
  EXPECT_TRUE(Columns(lt.R, X, Y, Z, 0.0));
  EXPECT_EQ(used_bits(lt), bits({Channel::kTranslation, Channel::kClassicalScale}));
}

// Three rotation representations at once: RotateAxis = Rz(π/2), OrientationXY = Rx(π/2)
// (x = x̂, y = ẑ), RotateY = π/2.
AnimGroup all_rotations(u32 use) {
  AnimGroup g = channel_group(use);
  g.channels->rotate_axis = {k_axis(0, {0, 0, 1}, kQuarter)};
  g.channels->orientation_xy = {k_xy(0, {1, 0, 0}, {0, 0, 1})};
  g.channels->rotate_y = {k1(interp::kConst, 0, kQuarter)};
  return g;
}

TEST(ReferenceLocal, RotationPrecedence) {
  const u32 ra = channel_bit(Channel::kRotateAxis), oxy = channel_bit(Channel::kOrientationXY),
            ry = channel_bit(Channel::kRotateY);
  {  // RotateAxis wins: Rz(π/2): x̂→ŷ, ŷ→−x̂.
    const AnimGroup g = all_rotations(ra | oxy | ry);
    const LocalTransform lt = sample_local(&g, 0.0);
    EXPECT_TRUE(Columns(lt.R, Y, neg(X), Z));
    EXPECT_EQ(used_bits(lt), ra);
  }
  {  // OrientationXY over RotateY: Rx(π/2): ŷ→ẑ, ẑ→−ŷ.
    const AnimGroup g = all_rotations(oxy | ry);
    const LocalTransform lt = sample_local(&g, 0.0);
    EXPECT_TRUE(Columns(lt.R, X, Z, neg(Y)));
    EXPECT_EQ(used_bits(lt), oxy);
  }
  {  // RotateY alone: Ry(π/2): x̂→−ẑ, ẑ→x̂.
    const AnimGroup g = all_rotations(ry);
    const LocalTransform lt = sample_local(&g, 0.0);
    EXPECT_TRUE(Columns(lt.R, neg(Z), Y, X));
    EXPECT_EQ(used_bits(lt), ry);
  }
}

TEST(ReferenceLocal, AbsentHigherRotationLetsTheNextOneWin) {
  const u32 ra = channel_bit(Channel::kRotateAxis), oxy = channel_bit(Channel::kOrientationXY);
  {  // RotateAxis bit set with 0 keys (count mismatch): absent, OrientationXY wins.
    AnimGroup g = all_rotations(ra | oxy);
    g.channels->rotate_axis.clear();
    const LocalTransform lt = sample_local(&g, 0.0);
    EXPECT_TRUE(Columns(lt.R, X, Z, neg(Y)));
    EXPECT_EQ(used_bits(lt), oxy);
  }
  {  // RotateAxis keys not increasing (§8.1): absent, OrientationXY wins.
    AnimGroup g = all_rotations(ra | oxy);
    g.channels->rotate_axis = {k_axis(5, {0, 0, 1}, kQuarter), k_axis(5, {0, 0, 1}, 0)};
    const LocalTransform lt = sample_local(&g, 0.0);
    EXPECT_TRUE(Columns(lt.R, X, Z, neg(Y)));
    EXPECT_EQ(used_bits(lt), oxy);
  }
  {  // RotateAxis keys present but bit clear: ignored.
    const AnimGroup g = all_rotations(oxy);
    EXPECT_TRUE(Columns(sample_local(&g, 0.0).R, X, Z, neg(Y)));
  }
}

TEST(ReferenceLocal, EulerChannelsUseTheOrderWord) {
  // RotateX = RotateZ = π/2, RotateY absent (angle 0).
  AnimGroup g = channel_group(bits({Channel::kRotateX, Channel::kRotateZ}));
  g.channels->rotate_x = {k1(interp::kConst, 0, kQuarter)};
  g.channels->rotate_z = {k1(interp::kConst, 0, kQuarter)};
  // XYZ: R = Rz·Rx: x̂ → x̂ → ŷ; ŷ → ẑ → ẑ; ẑ → −ŷ → x̂.
  g.rot_order = rot_order::kXYZ;
  LocalTransform lt = sample_local(&g, 0.0);
  EXPECT_TRUE(Columns(lt.R, Y, Z, X));
  EXPECT_EQ(used_bits(lt), bits({Channel::kRotateX, Channel::kRotateZ}));
  // ZXY: R = Ry·Rx·Rz = Rx·Rz: x̂ → ŷ → ẑ; ŷ → −x̂ → −x̂; ẑ → ẑ → −ŷ.
  g.rot_order = rot_order::kZXY;
  lt = sample_local(&g, 0.0);
  EXPECT_TRUE(Columns(lt.R, Z, neg(X), neg(Y)));
  // An invalid order evaluates as XYZ.
  g.rot_order = 0x12345678;
  EXPECT_TRUE(Columns(sample_local(&g, 0.0).R, Y, Z, X));
}

TEST(ReferenceLocal, UniqueScaleWinsOverClassical) {
  AnimGroup g = channel_group(bits({Channel::kUniqueScale, Channel::kClassicalScale}));
  g.channels->unique_scale = {k3(interp::kConst, 0, {2, 3, 4})};
  g.channels->classical_scale = {k3(interp::kConst, 0, {5, 6, 7})};
  LocalTransform lt = sample_local(&g, 0.0);
  EXPECT_TRUE(Near(lt.u, {2, 3, 4}));
  EXPECT_TRUE(Near(lt.c, {1, 1, 1}));
  EXPECT_EQ(used_bits(lt), channel_bit(Channel::kUniqueScale));
  // UniqueScale bit set with no keys: absent, ClassicalScale applies.
  g.channels->unique_scale.clear();
  lt = sample_local(&g, 0.0);
  EXPECT_TRUE(Near(lt.u, {1, 1, 1}));
  EXPECT_TRUE(Near(lt.c, {5, 6, 7}));
  EXPECT_EQ(used_bits(lt), channel_bit(Channel::kClassicalScale));
}

TEST(ReferenceLocal, CountMismatchIsAbsent) {
  // Translation keys with the bit clear; RotateZ bit with no keys; UniqueScale used.
  AnimGroup g = channel_group(bits({Channel::kRotateZ, Channel::kUniqueScale}));
  g.channels->translation = {k3(interp::kConst, 0, {1, 2, 3})};
  g.channels->unique_scale = {k3(interp::kConst, 0, {2, 2, 2})};
  const LocalTransform lt = sample_local(&g, 0.0);
  EXPECT_EQ(lt.path, LocalPath::kChannels);
  EXPECT_TRUE(Near(lt.t, {0, 0, 0}));
  EXPECT_TRUE(Columns(lt.R, X, Y, Z, 0.0));
  EXPECT_TRUE(Near(lt.u, {2, 2, 2}));
  EXPECT_EQ(used_bits(lt), channel_bit(Channel::kUniqueScale));
}

TEST(ReferenceLocal, EveryBitSetButNoKeysIsChannelPathIdentity) {
  AnimGroup g = channel_group(0xffu);
  g.records = {static_record(0, transform({1, 2, 3}, {0, 0, 0}, {2, 2, 2}))};
  const LocalTransform lt = sample_local(&g, 0.0);
  EXPECT_EQ(lt.path, LocalPath::kChannels);  // the records are not used
  expect_identity(lt);
}

TEST(ReferenceLocal, NonIncreasingChannelIsAbsent) {
  AnimGroup g = channel_group(bits({Channel::kTranslation}));
  g.channels->translation = {k3(interp::kLinear, 3, {1, 1, 1}), k3(interp::kLinear, 2, {5, 5, 5})};
  const LocalTransform lt = sample_local(&g, 2.5);
  EXPECT_EQ(lt.path, LocalPath::kChannels);
  expect_identity(lt);
}

TEST(ReferenceLocal, ChannelsAreSampledAtT) {
  // RotateZ LINEAR 0 → π (as floats) over keys 0..8: t = 4 gives π/2 (to 1e-7): x̂ → ŷ.
  AnimGroup g = channel_group(bits({Channel::kRotateZ}));
  g.channels->rotate_z = {k1(interp::kLinear, 0, 0.f), k1(interp::kLinear, 8, 2 * kQuarter)};
  EXPECT_TRUE(Columns(sample_local(&g, 4.0).R, Y, neg(X), Z));
  EXPECT_TRUE(Columns(sample_local(&g, -4.0).R, X, Y, Z));
}

// ---- §2.1 NIFF 1.0 path ------------------------------------------------------------------------

TEST(ReferenceLocal, BitsZeroToSevenClearSelectsNiff1) {
  // Only a constraint bit (PositionConstraint, bit 12) and Translation keys with the bit clear:
  // the NIFF 1.0 record is used.
  AnimGroup g = channel_group(constraint_bit(Constraint::kPosition));
  g.channels->translation = {k3(interp::kConst, 0, {9, 9, 9})};
  g.records = {static_record(0, transform({1, 2, 3}, {0, 0, 0}, {1, 1, 1}))};
  const LocalTransform lt = sample_local(&g, 0.0);
  EXPECT_EQ(lt.path, LocalPath::kNiff1);
  EXPECT_TRUE(Near(lt.t, {1, 2, 3}));
  EXPECT_EQ(used_bits(lt), 0u);
}

TEST(ReferenceLocal, Niff1NoRecordsIsIdentity) {
  AnimGroup g;  // no NIFF2 block, anim_num = 0
  const LocalTransform lt = sample_local(&g, 5.0);
  EXPECT_EQ(lt.path, LocalPath::kNiff1);
  expect_identity(lt);
}

TEST(ReferenceLocal, Niff1StaticUsesRecord0) {
  AnimGroup g;
  g.anim_type = static_cast<u32>(AnimType::kStatic);
  g.records = {static_record(0, transform({1, 2, 3}, {kQuarter, 0, kQuarter}, {2, 3, 4})),
               static_record(1, transform({7, 7, 7}, {0, 0, 0}, {9, 9, 9}))};
  g.rot_order = rot_order::kXYZ;
  LocalTransform lt = sample_local(&g, 40.0);
  EXPECT_EQ(lt.path, LocalPath::kNiff1);
  EXPECT_TRUE(Near(lt.t, {1, 2, 3}));
  EXPECT_TRUE(Near(lt.c, {2, 3, 4}));  // the NIFF 1.0 scale is classical
  EXPECT_TRUE(Near(lt.u, {1, 1, 1}));
  // XYZ: R = Rz·Rx: x̂→ŷ, ŷ→ẑ, ẑ→x̂ (as in EulerChannelsUseTheOrderWord).
  EXPECT_TRUE(Columns(lt.R, Y, Z, X));
  // ZXY: R = Rx·Rz: x̂→ẑ, ŷ→−x̂, ẑ→−ŷ.
  g.rot_order = rot_order::kZXY;
  EXPECT_TRUE(Columns(sample_local(&g, 0.0).R, Z, neg(X), neg(Y)));
}

TEST(ReferenceLocal, Niff1FullClampsFloorT) {
  AnimGroup g;
  g.anim_type = static_cast<u32>(AnimType::kFull);
  for (u32 i = 0; i < 3; ++i)
    g.records.push_back(
        static_record(i, transform({10.f * static_cast<float>(i + 1), 0, 0}, {0, 0, 0}, {1, 1, 1}),
                      tag::kAnimFull));
  EXPECT_EQ(sample_local(&g, -1.0).t[0], 10.0);
  EXPECT_EQ(sample_local(&g, 0.0).t[0], 10.0);
  EXPECT_EQ(sample_local(&g, 0.99).t[0], 10.0);
  EXPECT_EQ(sample_local(&g, 1.0).t[0], 20.0);
  EXPECT_EQ(sample_local(&g, 1.7).t[0], 20.0);
  EXPECT_EQ(sample_local(&g, 2.0).t[0], 30.0);
  EXPECT_EQ(sample_local(&g, 5.5).t[0], 30.0);
}

TEST(ReferenceLocal, Niff1KeyLinearAndStatic) {
  // LINEAR at t = 5 (τ = 0.5): x = 4, scale x = 2, rotate z = π/4 (x̂ → (1,1,0)/√2).
  AnimGroup g = key_group(interp1::kLinear);
  LocalTransform lt = sample_local(&g, 5.0);
  EXPECT_EQ(lt.path, LocalPath::kNiff1);
  EXPECT_TRUE(Near(lt.t, {4, 0, 0}));
  EXPECT_TRUE(Near(lt.c, {2, 1, 1}));
  const double s = 1 / std::sqrt(2.0);
  EXPECT_TRUE(Near(lt.R * X, {s, s, 0}, 1e-6));
  // Clamping.
  EXPECT_TRUE(Near(sample_local(&g, -2.0).t, {0, 0, 0}));
  EXPECT_TRUE(Near(sample_local(&g, 10.0).t, {8, 0, 0}));
  EXPECT_TRUE(Near(sample_local(&g, 25.0).c, {3, 1, 1}));
  // STATIC holds key 0 inside the segment.
  g = key_group(interp1::kStatic);
  EXPECT_TRUE(Near(sample_local(&g, 9.0).t, {0, 0, 0}));
}

TEST(ReferenceLocal, Niff1KeyEasingAtHalf) {
  // Δ = 8, d = 10, m = 0.8; τ = 0.5: h00 = h01 = 0.5, h10 = 0.125, h11 = −0.125.
  // SLOWIN (v_i = m, v_{i+1} = 0): 4 + 10·0.125·0.8 = 5.
  // SLOWOUT (v_i = 0, v_{i+1} = m): 4 − 10·0.125·0.8 = 3.
  // SLOW (both 0): 4.
  AnimGroup in = key_group(interp1::kSlowIn), out = key_group(interp1::kSlowOut),
            both = key_group(interp1::kSlow);
  EXPECT_NEAR(sample_local(&in, 5.0).t[0], 5.0, kTol);
  EXPECT_NEAR(sample_local(&out, 5.0).t[0], 3.0, kTol);
  EXPECT_NEAR(sample_local(&both, 5.0).t[0], 4.0, kTol);
  // Scale x 1 → 3 (Δ = 2): SLOWIN 2 + 10·0.125·0.2 = 2.25; SLOWOUT 1.75.
  EXPECT_NEAR(sample_local(&in, 5.0).c[0], 2.25, kTol);
  EXPECT_NEAR(sample_local(&out, 5.0).c[0], 1.75, kTol);
}

TEST(ReferenceLocal, Niff1KeyEasingUnevenSpacing) {
  // Keys 2 and 6 (d = 4), x 0 → 8 (m = 2), t = 3: τ = 0.25,
  // h01 = 0.15625, h10 = 0.140625, h11 = −0.046875.
  // SLOWIN: 8·h01 + 4·2·h10 = 1.25 + 1.125 = 2.375. SLOWOUT: 1.25 + 4·2·h11 = 1.25 − 0.375 = 0.875.
  // SLOW: 1.25.
  AnimGroup in = key_group(interp1::kSlowIn, 2, 6), out = key_group(interp1::kSlowOut, 2, 6),
            both = key_group(interp1::kSlow, 2, 6);
  EXPECT_NEAR(sample_local(&in, 3.0).t[0], 2.375, kTol);
  EXPECT_NEAR(sample_local(&out, 3.0).t[0], 0.875, kTol);
  EXPECT_NEAR(sample_local(&both, 3.0).t[0], 1.25, kTol);
}

TEST(ReferenceLocal, Niff1KeyUnknownInterpolationHolds) {
  AnimGroup g = key_group(3);  // 3 is not a NIFF 1.0 type (it is NIFF2 HERMITE)
  EXPECT_TRUE(Near(sample_local(&g, 5.0).t, {0, 0, 0}));
}

TEST(ReferenceLocal, Niff1KeyThreeRecordsSegmentSearch) {
  AnimGroup g = key_group(interp1::kLinear);
  g.records.push_back(
      key_record(2, 20, interp1::kLinear, transform({0, 0, 0}, {0, 0, 0}, {1, 1, 1})));
  // Segment 1: x 8 → 0 over 10..20; t = 15 → 4. Record 1's type (LINEAR) is used.
  EXPECT_NEAR(sample_local(&g, 15.0).t[0], 4.0, kTol);
  std::get<AnimKeyBody>(g.records[1].body).interpolation = interp1::kStatic;
  EXPECT_NEAR(sample_local(&g, 15.0).t[0], 8.0, kTol);
}

TEST(ReferenceLocal, Niff1KeyNonIncreasingIsIdentity) {
  // Records that are not identity themselves, with keys 0, 10, 10: the group is identity (§8.1).
  const AnimTransform tr = transform({1, 2, 3}, {kQuarter, 0, 0}, {2, 2, 2});
  AnimGroup g;
  g.anim_type = static_cast<u32>(AnimType::kKey);
  g.records = {key_record(0, 0, interp1::kLinear, tr), key_record(1, 10, interp1::kLinear, tr),
               key_record(2, 10, interp1::kLinear, tr)};
  for (double t : {-1.0, 0.0, 5.0, 10.0, 20.0}) {
    const LocalTransform lt = sample_local(&g, t);
    EXPECT_EQ(lt.path, LocalPath::kNiff1);
    expect_identity(lt);
  }
  // Decreasing keys (10, 0) likewise.
  g.records = {key_record(0, 10, interp1::kLinear, tr), key_record(1, 0, interp1::kLinear, tr)};
  expect_identity(sample_local(&g, 5.0));
}

TEST(ReferenceLocal, Niff1KeyUsesTheOrderWord) {
  // Both records rotate (π/2, 0, π/2). ZXY: R = Ry·Rx·Rz = Rx·Rz: x̂→ẑ, ŷ→−x̂, ẑ→−ŷ.
  const AnimTransform tr = transform({0, 0, 0}, {kQuarter, 0, kQuarter}, {1, 1, 1});
  AnimGroup g;
  g.anim_type = static_cast<u32>(AnimType::kKey);
  g.rot_order = rot_order::kZXY;
  g.records = {key_record(0, 0, interp1::kLinear, tr), key_record(1, 10, interp1::kLinear, tr)};
  EXPECT_TRUE(Columns(sample_local(&g, 5.0).R, Z, neg(X), neg(Y)));
  // XYZ: R = Rz·Rx: x̂→ŷ, ŷ→ẑ, ẑ→x̂.
  g.rot_order = rot_order::kXYZ;
  EXPECT_TRUE(Columns(sample_local(&g, 5.0).R, Y, Z, X));
}

TEST(ReferenceLocal, Niff1RecordTagMismatchIsIdentity) {
  const AnimTransform tr = transform({1, 2, 3}, {0, 0, 0}, {2, 2, 2});
  {  // STATIC group holding a FULL record.
    AnimGroup g;
    g.anim_type = static_cast<u32>(AnimType::kStatic);
    g.records = {static_record(0, tr, tag::kAnimFull)};
    expect_identity(sample_local(&g, 0.0));
  }
  {  // A mismatching record after a good record 0 still poisons the group.
    AnimGroup g;
    g.anim_type = static_cast<u32>(AnimType::kStatic);
    g.records = {static_record(0, tr), static_record(1, tr, tag::kAnimFull)};
    expect_identity(sample_local(&g, 0.0));
  }
  {  // anim_type 1 (undefined): every record is a mismatch (§8.7).
    AnimGroup g;
    g.anim_type = 1;
    g.records = {static_record(0, tr)};
    expect_identity(sample_local(&g, 0.0));
  }
  {  // KEY group with a STATIC record among its KEY records.
    AnimGroup g = key_group(interp1::kLinear);
    g.records.push_back(static_record(2, tr));
    expect_identity(sample_local(&g, 5.0));
  }
  {  // The unknown tag 0x000c0102 with a raw body.
    AnimGroup g;
    g.anim_type = static_cast<u32>(AnimType::kStatic);
    AnimRecord r;
    r.tag = tag::kAnimFrame;
    r.body = AnimRawBody{};
    g.records = {r};
    const LocalTransform lt = sample_local(&g, 0.0);
    EXPECT_EQ(lt.path, LocalPath::kNiff1);
    expect_identity(lt);
  }
}

TEST(ReferenceLocal, Niff1Billboard) {
  AnimGroup g;
  g.anim_type = static_cast<u32>(AnimType::kBillboardObj);
  AnimRecord r;
  r.tag = tag::kAnimBillboardObj;
  r.body = AnimBillboardBody{3, 5};
  g.records = {r};
  const LocalTransform lt = sample_local(&g, 7.0);
  EXPECT_EQ(lt.path, LocalPath::kBillboard);
  EXPECT_EQ(lt.lookat_obj, 3u);
  EXPECT_EQ(lt.upper_obj, 5u);
  expect_identity(lt);  // t = 0, scale 1; the caller builds the rotation
  // A billboard group with a STATIC record is a mismatch: identity, not a billboard.
  g.records.push_back(static_record(1, transform({1, 1, 1}, {0, 0, 0}, {1, 1, 1})));
  const LocalTransform bad = sample_local(&g, 0.0);
  EXPECT_EQ(bad.path, LocalPath::kNiff1);
  EXPECT_EQ(bad.lookat_obj, kNone);
  expect_identity(bad);
}

// ---- local_sources: the choice sample_local samples ------------------------------------------

TEST(ReferenceLocalSources, PrecedenceAndPresence) {
  // Every channel keyed; RotateY's keys do not increase, so RotateX/Y/Z would be X and Z.
  AnimGroup g = channel_group(0xffu);
  ChannelBlock& cb = *g.channels;
  cb.translation = {k3(interp::kConst, 0, {1, 2, 3})};
  cb.rotate_x = {k1(interp::kConst, 0, 1.f)};
  cb.rotate_y = {k1(interp::kConst, 2, 1.f), k1(interp::kConst, 1, 1.f)};
  cb.rotate_z = {k1(interp::kConst, 0, 1.f)};
  cb.unique_scale = {k3(interp::kConst, 0, {2, 2, 2})};
  cb.classical_scale = {k3(interp::kConst, 0, {3, 3, 3})};
  LocalSources s = local_sources(&g);
  EXPECT_EQ(s.path, LocalPath::kChannels);
  EXPECT_TRUE(s.translation);
  EXPECT_EQ(s.rotation, RotationSource::kEuler);  // RotateAxis and OrientationXY have no keys
  EXPECT_EQ(s.euler_axes, (std::array<bool, 3>{true, false, true}));
  EXPECT_EQ(s.scale, ScaleSource::kUnique);
  cb.orientation_xy.resize(1);
  EXPECT_EQ(local_sources(&g).rotation, RotationSource::kOrientationXY);
  cb.rotate_axis.resize(1);
  s = local_sources(&g);
  EXPECT_EQ(s.rotation, RotationSource::kRotateAxis);
  EXPECT_FALSE(s.uses(Channel::kRotateX));
  cb.unique_scale.clear();  // bit set, no keys: absent
  EXPECT_EQ(local_sources(&g).scale, ScaleSource::kClassical);
}

TEST(ReferenceLocalSources, UsesIsWhatSampleLocalSamples) {
  AnimGroup g = channel_group(bits({Channel::kTranslation, Channel::kRotateZ,
                                    Channel::kOrientationXY, Channel::kClassicalScale}));
  g.channels->translation = {k3(interp::kConst, 0, {1, 2, 3})};
  g.channels->rotate_z = {k1(interp::kConst, 0, 1.f)};
  g.channels->classical_scale = {k3(interp::kConst, 0, {3, 3, 3})};
  const LocalSources s = local_sources(&g);
  u32 used = 0;
  for (int c = 0; c < kChannelCount; ++c)
    if (s.uses(static_cast<Channel>(c))) used |= 1u << c;
  EXPECT_EQ(used, used_bits(sample_local(&g, 0.0)));
  EXPECT_EQ(used, bits({Channel::kTranslation, Channel::kRotateZ, Channel::kClassicalScale}));
}

TEST(ReferenceLocalSources, Niff1Choices) {
  EXPECT_EQ(local_sources(nullptr).path, LocalPath::kIdentity);
  AnimGroup g;  // no NIFF2 block: the NIFF 1.0 path
  g.anim_type = static_cast<u32>(AnimType::kStatic);
  EXPECT_EQ(local_sources(&g).path, LocalPath::kNiff1);
  EXPECT_EQ(local_sources(&g).niff1, Niff1Source::kNone);  // anim_num = 0
  g.records = {static_record(0, transform({1, 1, 1}, {0, 0, 0}, {1, 1, 1}))};
  EXPECT_EQ(local_sources(&g).niff1, Niff1Source::kStatic);
  EXPECT_FALSE(local_sources(&g).uses(Channel::kTranslation));
  g.anim_type = static_cast<u32>(AnimType::kFull);  // a STATIC record under FULL: bad-anim-record
  EXPECT_EQ(local_sources(&g).niff1, Niff1Source::kNone);
  g.anim_type = static_cast<u32>(AnimType::kKey);
  g.records = {key_record(0, 5, interp1::kLinear, transform({0, 0, 0}, {0, 0, 0}, {1, 1, 1})),
               key_record(1, 5, interp1::kLinear, transform({1, 0, 0}, {0, 0, 0}, {1, 1, 1}))};
  EXPECT_EQ(local_sources(&g).niff1, Niff1Source::kNone);  // keys 5, 5 do not increase
  std::get<AnimKeyBody>(g.records[1].body).key = 6;
  EXPECT_EQ(local_sources(&g).niff1, Niff1Source::kKey);
}

// ---- vector algebra
// ------------------------------------------------------------------------------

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
