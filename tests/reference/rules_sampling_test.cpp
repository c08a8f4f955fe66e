// engine/reference/rules_sampling.cpp: sampling a channel (SEMANTICS.md §1), the segment search,
// presence of increasing keys. Every expected number is worked out by hand in the comments
// (closed forms), never taken from the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "reference/rules.hpp"
#include "reference_test_util.hpp"

namespace niff2::reference {
namespace {

using testutil::kTol;
using testutil::Near;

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

}  // namespace
}  // namespace niff2::reference
