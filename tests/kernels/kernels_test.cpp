// The scalar helpers of engine/kernels/kernels.cpp: segment cubics (SEMANTICS §1),
// make_segment_cubic against a double-precision evaluation of the §1 table (the engine evaluates
// them in its track sections: tests/crowd/), and the Euler order words of §2.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels_test_util.hpp"

namespace niff2::kernels::testing {
namespace {

// SEMANTICS §1, read literally: one component of segment [k0, k1) at frame t.
double reference_sample(std::uint32_t type, double k0, double k1, double p0, double p1, double v0,
                        double v1, double t) {
  const double d = k1 - k0;
  const double tau = (t - k0) / d;
  switch (type) {
    case 2:
      return p0 + tau * (p1 - p0);
    case 3: {
      const double h00 = 2 * tau * tau * tau - 3 * tau * tau + 1;
      const double h01 = -2 * tau * tau * tau + 3 * tau * tau;
      const double h10 = tau * tau * tau - 2 * tau * tau + tau;
      const double h11 = tau * tau * tau - tau * tau;
      return h00 * p0 + h01 * p1 + d * (h10 * v0 + h11 * v1);
    }
    default:
      return p0;  // CONST, FULL, and unknown types (§8.2)
  }
}

// A random key segment with float-representable data (so the reference sees exactly what the
// cubic is made from) and a sample time inside it.
struct Segment {
  std::uint32_t type;
  float k0, k1, p0, p1, v0, v1, t;
};

Segment random_segment(std::mt19937& rng) {
  std::uniform_int_distribution<int> type(0, 4);  // 4: an unknown type, holds like CONST
  std::uniform_int_distribution<int> key(0, 200);
  std::uniform_int_distribution<int> len(1, 30);
  std::uniform_real_distribution<float> value(-10, 10);
  std::uniform_real_distribution<float> slope(-2, 2);
  std::uniform_real_distribution<float> frac(0, 1);
  Segment s{};
  s.type = static_cast<std::uint32_t>(type(rng));
  s.k0 = static_cast<float>(key(rng));
  s.k1 = s.k0 + static_cast<float>(len(rng));
  s.p0 = value(rng);
  s.p1 = value(rng);
  s.v0 = slope(rng);
  s.v1 = slope(rng);
  s.t = std::min(s.k0 + frac(rng) * (s.k1 - s.k0), std::nextafter(s.k1, s.k0));
  return s;
}

SegmentCubic cubic_of(const Segment& s) {
  return make_segment_cubic(s.type, s.k0, s.k1, s.p0, s.p1, s.v0, s.v1);
}

TEST(KernelSegmentCubic, MatchesSemanticsTableForEveryType) {
  std::mt19937 rng(11);
  for (std::uint32_t type : {0u, 1u, 2u, 3u, 9u}) {
    for (int trial = 0; trial < 200; ++trial) {
      Segment s = random_segment(rng);
      s.type = type;
      const SegmentCubic c = cubic_of(s);
      EXPECT_EQ(c.k0, s.k0);
      for (int step = 0; step <= 16; ++step) {
        const double t = s.k0 + (static_cast<double>(s.k1) - s.k0) * step / 16.0;
        const double u = t - c.k0;
        const double got = c.c[0] + u * (c.c[1] + u * (c.c[2] + u * c.c[3]));
        const double want = reference_sample(type, s.k0, s.k1, s.p0, s.p1, s.v0, s.v1, t);
        EXPECT_TRUE(near_semantics(got, want)) << "type " << type << " u " << u;
      }
    }
  }
}

TEST(KernelSegmentCubic, HoldsAndDegenerateSegments) {
  // CONST and FULL hold p_i even when the next key differs; a non-increasing segment holds too.
  for (std::uint32_t type : {0u, 1u, 5u}) {
    const SegmentCubic c = make_segment_cubic(type, 10, 20, 3.5, -7, 1, 2);
    EXPECT_EQ(c.c[0], 3.5f);
    EXPECT_EQ(c.c[1], 0.0f);
    EXPECT_EQ(c.c[2], 0.0f);
    EXPECT_EQ(c.c[3], 0.0f);
  }
  const SegmentCubic backwards = make_segment_cubic(3, 20, 20, 1, 2, 3, 4);
  EXPECT_EQ(backwards.c[0], 1.0f);
  EXPECT_EQ(backwards.c[1], 0.0f);
  // Hermite end points: value p1 and slope v1 at u = d.
  const SegmentCubic h = make_segment_cubic(3, 0, 4, 1, 5, 0.5, -1);
  const double d = 4;
  EXPECT_NEAR(h.c[0] + d * (h.c[1] + d * (h.c[2] + d * h.c[3])), 5.0, 1e-5);
  EXPECT_NEAR(h.c[1] + 2 * d * h.c[2] + 3 * d * d * h.c[3], -1.0, 1e-5);
  EXPECT_EQ(h.c[1], 0.5f);
}

TEST(KernelEulerOrder, WordsOfSemantics) {
  bool valid = false;
  EXPECT_EQ(euler_order_from_word(0x00010203, &valid), EulerOrder::kXYZ);
  EXPECT_TRUE(valid);
  EXPECT_EQ(euler_order_from_word(0x00020301, &valid), EulerOrder::kZXY);
  EXPECT_TRUE(valid);
  EXPECT_EQ(euler_axes(EulerOrder::kZXY), (std::array<int, 3>{2, 0, 1}));
  for (std::uint32_t bad : {0u, 0x00010201u, 0x01010203u, 0x00030303u, 0xffffffffu}) {
    EXPECT_EQ(euler_order_from_word(bad, &valid), EulerOrder::kXYZ) << std::hex << bad;
    EXPECT_FALSE(valid) << std::hex << bad;
  }
  for (int i = 0; i < kEulerOrderCount; ++i) {
    const auto order = static_cast<EulerOrder>(i);
    EXPECT_EQ(euler_order_from_word(euler_order_word(order), &valid), order);
    EXPECT_TRUE(valid);
  }
  EXPECT_EQ(all_order_words().size(), 6u);
}

}  // namespace
}  // namespace niff2::kernels::testing
