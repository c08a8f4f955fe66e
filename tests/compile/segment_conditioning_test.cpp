// Step 2 of compile (compile/segment_conditioning.hpp): shifted re-expands a cubic exactly, and a
// piece well_conditioned accepts holds, as one float Horner cubic, within SEMANTICS §7's tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "compile/segment_conditioning.hpp"
#include "kernels/kernels.hpp"
#include "niff2/file.hpp"

namespace niff2::compiler {
namespace {

const Measure kValues[] = {Measure::kValue};
const Measure kAngles[] = {Measure::kAngle};

TEST(CompileSegmentConditioning, ShiftedByHand) {
  // p(u) = 1 + 2u + 3u² + 4u³ about u = 1: p(1) = 10, p'(1) = 2 + 6 + 12 = 20,
  // p''(1)/2 = 3 + 12 = 15, p'''/6 = 4.
  const Polynomial q = shifted({1, 2, 3, 4}, 1);
  EXPECT_EQ(q, (Polynomial{10, 20, 15, 4}));
}

TEST(CompileSegmentConditioning, ShiftedIsTheSameCubic) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> coef(-3, 3), at(-50, 50), w(-20, 20);
  for (int i = 0; i < 200; ++i) {
    const Polynomial p = {coef(rng), coef(rng), coef(rng), coef(rng)};
    const double a = at(rng), x = w(rng);
    const Polynomial q = shifted(p, a);
    const double u = a + x;
    const double want = p[0] + p[1] * u + p[2] * u * u + p[3] * u * u * u;
    const double got = q[0] + q[1] * x + q[2] * x * x + q[3] * x * x * x;
    // Double rounding only: a few ulps of the terms about 0 at |a| + |x|.
    const double r = std::abs(a) + std::abs(x);
    const double terms =
        std::abs(p[0]) + r * (std::abs(p[1]) + r * (std::abs(p[2]) + r * std::abs(p[3])));
    EXPECT_NEAR(got, want, 1e-13 * terms) << "case " << i;
  }
}

// The term limit is 1e-4 / (7·2^-24) ≈ 239.7 times the component's scale.
TEST(CompileSegmentConditioning, ValueLimitByHand) {
  // p(u) = u: terms |c0| + d·|c1| = d, scale max(1, min |p|) = 1 (p passes 0 at u = 0).
  const std::vector<Polynomial> ramp = {{0, 1, 0, 0}};
  EXPECT_TRUE(well_conditioned(ramp, kValues, 0, 200));      // 200 <= 239.7
  EXPECT_FALSE(well_conditioned(ramp, kValues, 0, 300));     // 300 > 239.7
  EXPECT_TRUE(well_conditioned(ramp, kValues, 1000, 1200));  // about 1000: terms 1200, scale 1000
  // A constant is one term: always whole, however large or long.
  EXPECT_TRUE(well_conditioned({{1e6, 0, 0, 0}}, kValues, 0, 1e6));
}

TEST(CompileSegmentConditioning, AngleLimitByHand) {
  // p(u) = 1000 + u on [0, 10000]: terms 1000 + 10000 = 11000. As a value the scale is
  // min |p| = 1000 (limit 239,700): whole. As an angle it is 1000/60 ≈ 16.7 (limit ≈ 3995): split.
  const std::vector<Polynomial> p = {{1000, 1, 0, 0}};
  EXPECT_TRUE(well_conditioned(p, kValues, 0, 10000));
  EXPECT_FALSE(well_conditioned(p, kAngles, 0, 10000));
  // A small angle is judged against 1, like a value: p(u) = 0.5 + u/1000 on [0, 100].
  EXPECT_TRUE(well_conditioned({{0.5, 1e-3, 0, 0}}, kAngles, 0, 100));
}

TEST(CompileSegmentConditioning, DirectionLimitByHand) {
  // A vector (1 − u/1000, 0, 0) that §2 normalises: on [0, 1000] its length reaches 0, so no
  // rounding is small enough; on [0, 500] it stays >= 0.5 and terms 1.5 <= 239.7·0.5.
  const std::vector<Polynomial> v = {{1, -1e-3, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}};
  const Measure direction[] = {Measure::kDirection, Measure::kDirection, Measure::kDirection};
  EXPECT_FALSE(well_conditioned(v, direction, 0, 1000));
  EXPECT_TRUE(well_conditioned(v, direction, 0, 500));
  // The same cubics judged as values: terms 2 <= 239.7.
  EXPECT_TRUE(well_conditioned(v, kValues, 0, 1000));
}

// keys_conditioned: K = |p_i| + |p_{i+1}| + d(|v_i| + |v_{i+1}|) <= 1e-4 / (100·2^-24) ≈ 16.777
// times the component's scale. Each segment's cubic is written out by hand from its keys:
// c0 = p_0, c1 = v_0, c2 = (3s − 2v_0 − v_1)/d, c3 = (v_0 + v_1 − 2s)/d², s = (p_1 − p_0)/d.
Polynomial hermite_cubic(double p0, double p1, double v0, double v1, double d) {
  const double s = (p1 - p0) / d;
  return {p0, v0, (3 * s - 2 * v0 - v1) / d, (v0 + v1 - 2 * s) / (d * d)};
}
// K of one component's keys over d frames.
double key_terms(double p0, double p1, double v0, double v1, double d) {
  return std::abs(p0) + std::abs(p1) + d * (std::abs(v0) + std::abs(v1));
}
bool keys_ok(double p0, double p1, double v0, double v1, double d,
             std::span<const Measure> measures) {
  const double k[] = {key_terms(p0, p1, v0, v1, d)};
  return keys_conditioned({hermite_cubic(p0, p1, v0, v1, d)}, k, measures, d);
}

TEST(CompileSegmentConditioning, KeysValueLimitByHand) {
  // From 10 back to 10 over 100 frames, tangents v and −v: p(u) = 10 + v·u·(1 − u/100) >= 10, so
  // the scale is 10 and the limit 167.77: K = 20 + 200v.
  EXPECT_TRUE(keys_ok(10, 10, 0.738, -0.738, 100, kValues));   // K = 167.6
  EXPECT_FALSE(keys_ok(10, 10, 0.739, -0.739, 100, kValues));  // K = 167.8
  // About 0.5 the scale is max(1, 0.5) = 1: K = 1 + 200v against 16.777.
  EXPECT_TRUE(keys_ok(0.5, 0.5, 0.078, -0.078, 100, kValues));   // K = 16.6
  EXPECT_FALSE(keys_ok(0.5, 0.5, 0.079, -0.079, 100, kValues));  // K = 16.8
  // From −p to p (no tangents) crosses 0: scale 1 however large the ends, K = 2p.
  EXPECT_TRUE(keys_ok(-8, 8, 0, 0, 100, kValues));   // K = 16
  EXPECT_FALSE(keys_ok(-9, 9, 0, 0, 100, kValues));  // K = 18
  // A NaN K fails (well_conditioned lets NaN pass: it has nothing to split).
  const double nan[] = {std::numeric_limits<double>::quiet_NaN()};
  EXPECT_FALSE(keys_conditioned({hermite_cubic(1, 1, 0, 0, 10)}, nan, kValues, 10));
  // Every component on its own scale, and one over its limit is enough: (10, 0.5) with
  // K = (167.6, 16.6) passes, with K = (167.6, 16.8) fails (on the first's scale, 10, both would
  // pass; on the second's, 1, neither).
  auto pair_ok = [](double v) {
    const std::vector<Polynomial> polys = {hermite_cubic(10, 10, 0.738, -0.738, 100),
                                           hermite_cubic(0.5, 0.5, v, -v, 100)};
    const double k[] = {key_terms(10, 10, 0.738, -0.738, 100), key_terms(0.5, 0.5, v, -v, 100)};
    return keys_conditioned(polys, k, {}, 100);
  };
  EXPECT_TRUE(pair_ok(0.078));
  EXPECT_FALSE(pair_ok(0.079));
}

TEST(CompileSegmentConditioning, KeysAngleLimitByHand) {
  // Angles: scale max(1/2, min |θ|/60). About 2 rad (tangents v, −v over 10 frames) the scale is
  // 1/2, so K = 4 + 20v against 8.389; as a value the scale would be 2 (limit 33.6).
  EXPECT_TRUE(keys_ok(2, 2, 0.219, -0.219, 10, kAngles));  // K = 8.38
  EXPECT_FALSE(keys_ok(2, 2, 0.22, -0.22, 10, kAngles));   // K = 8.4
  EXPECT_TRUE(keys_ok(2, 2, 0.22, -0.22, 10, kValues));
  // Above 60 rad the scale is min |θ|/60: a constant 600 has scale 10, limit 167.77 (a real
  // track's K is at least 2·600 there, so such angles are never key records; the limit itself
  // by K given directly). As a value its scale is 600.
  const std::vector<Polynomial> still = {{600, 0, 0, 0}};
  const double below[] = {167.7}, above[] = {167.8}, real[] = {key_terms(600, 600, 0, 0, 10)};
  EXPECT_TRUE(keys_conditioned(still, below, kAngles, 10));
  EXPECT_FALSE(keys_conditioned(still, above, kAngles, 10));
  EXPECT_FALSE(keys_conditioned(still, real, kAngles, 10));
  EXPECT_TRUE(keys_conditioned(still, real, kValues, 10));
}

TEST(CompileSegmentConditioning, KeysDirectionLimitByHand) {
  // A vector §2 normalises, over 10 frames: x = 0.5 throughout, y HERMITE from −0.5 to 0.5 with
  // both tangents v, z = 0. y crosses 0, where |V| = 0.5, and |V| >= |x| = 0.5 everywhere: the
  // scale is 0.5 (no max(1, ·) for a direction), the limit 8.39. K_x = 1, K_y = 1 + 20v.
  const Measure direction[] = {Measure::kDirection, Measure::kDirection, Measure::kDirection};
  auto vector_ok = [&](double v, std::span<const Measure> measures) {
    const std::vector<Polynomial> polys = {hermite_cubic(0.5, 0.5, 0, 0, 10),
                                           hermite_cubic(-0.5, 0.5, v, v, 10),
                                           hermite_cubic(0, 0, 0, 0, 10)};
    const double k[] = {key_terms(0.5, 0.5, 0, 0, 10), key_terms(-0.5, 0.5, v, v, 10),
                        key_terms(0, 0, 0, 0, 10)};
    return keys_conditioned(polys, k, measures, 10);
  };
  EXPECT_TRUE(vector_ok(0.369, direction));  // K_y = 8.38
  EXPECT_FALSE(vector_ok(0.37, direction));  // K_y = 8.4
  // As values every component's scale is 1: K_y = 8.4 passes.
  EXPECT_TRUE(vector_ok(0.37, {}));
}

// SEMANTICS §1's HERMITE value at u frames into a segment of d frames, in double.
double hermite(double p0, double p1, double v0, double v1, double d, double u) {
  const double s = u / d, s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (-2 * s3 + 3 * s2) * p1 +
         d * ((s3 - 2 * s2 + s) * v0 + (s3 - s2) * v1);
}

// The invariant itself: wherever a piece is accepted, its cubic about the piece's start, each
// coefficient rounded to float and evaluated by float Horner, is within 1e-4·max(1, |p|) of the
// exact HERMITE value at every probed frame of the piece.
TEST(CompileSegmentConditioning, AcceptedPiecesMeetTheTolerance) {
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<double> value(-10, 10), tangent(-2, 2), fraction(0, 1);
  std::uniform_int_distribution<int> length(2, 1 << 18);
  int accepted = 0, rejected = 0;
  for (int i = 0; i < 400; ++i) {
    const double d = length(rng);
    const double p0 = static_cast<float>(value(rng)), p1 = static_cast<float>(value(rng));
    const double v0 = static_cast<float>(tangent(rng)), v1 = static_cast<float>(tangent(rng));
    const std::vector<Polynomial> poly = {
        kernels::segment_polynomial(interp::kHermite, 0, d, p0, p1, v0, v1)};
    const double a = std::floor(fraction(rng) * (d - 1));
    const double b = a + std::max(1.0, std::floor(fraction(rng) * (d - a)));
    if (!well_conditioned(poly, kValues, a, b)) {
      ++rejected;
      continue;
    }
    ++accepted;
    const Polynomial piece = shifted(poly[0], a);
    const float c[4] = {static_cast<float>(piece[0]), static_cast<float>(piece[1]),
                        static_cast<float>(piece[2]), static_cast<float>(piece[3])};
    for (int probe = 0; probe <= 32; ++probe) {
      const float w = static_cast<float>(std::floor((b - a) * probe / 32) + (probe % 4) * 0.25);
      if (w > b - a) continue;
      const float got = c[0] + w * (c[1] + w * (c[2] + w * c[3]));
      const double want = hermite(p0, p1, v0, v1, d, a + w);
      EXPECT_LE(std::abs(got - want), 1e-4 * std::max(1.0, std::abs(want)))
          << "segment of " << d << " frames, piece [" << a << ", " << b << "], at " << w;
    }
  }
  EXPECT_GT(accepted, 100);  // both answers occur: the test is not vacuous
  EXPECT_GT(rejected, 30);
}

}  // namespace
}  // namespace niff2::compiler
