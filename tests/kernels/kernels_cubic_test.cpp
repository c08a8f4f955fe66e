// Segment cubics (SEMANTICS §1): make_segment_cubic and the cubic, cubic_indexed and cubic3
// kernels on every ISA, against a double-precision evaluation of the §1 table.
#include <gtest/gtest.h>

#include <algorithm>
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
// kernel sees) and a sample time inside it.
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

double reference_sample(const Segment& s) {
  return reference_sample(s.type, s.k0, s.k1, s.p0, s.p1, s.v0, s.v1, s.t);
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

class KernelCubicTest : public KernelIsaFixture {};

TEST_P(KernelCubicTest, CubicMatchesReference) {
  std::mt19937 rng(21);
  for (std::size_t n : kTailCounts) {
    Planes in(6, n);  // t, k, c0..c3
    Planes out(1, n);
    std::vector<double> want(n);
    for (std::size_t j = 0; j < n; ++j) {
      const Segment s = random_segment(rng);
      const SegmentCubic c = cubic_of(s);
      in[0][j] = s.t;
      in[1][j] = c.k0;
      for (int p = 0; p < 4; ++p) in[2 + p][j] = c.c[p];
      want[j] = reference_sample(s);
    }
    k().cubic({n, in[0], in[1], {in[2], in[3], in[4], in[5]}, out[0]});
    for (std::size_t j = 0; j < n; ++j) {
      ASSERT_TRUE(near_semantics(out[0][j], want[j])) << "n " << n << " j " << j;
    }
    EXPECT_TRUE(out.canaries_intact()) << "wrote past n = " << n;
    EXPECT_TRUE(in.canaries_intact());
  }
}

TEST_P(KernelCubicTest, Cubic3MatchesReference) {
  std::mt19937 rng(22);
  for (std::size_t n : kTailCounts) {
    Planes in(14, n);  // t, k, then per component c0..c3
    Planes out(3, n);
    std::vector<double> want(3 * n);
    for (std::size_t j = 0; j < n; ++j) {
      // One segment [k0, k1) and time shared by the three components, own values each.
      const Segment base = random_segment(rng);
      in[0][j] = base.t;
      in[1][j] = base.k0;
      for (int comp = 0; comp < 3; ++comp) {
        Segment s = random_segment(rng);
        s.type = base.type;
        s.k0 = base.k0;
        s.k1 = base.k1;
        s.t = base.t;
        const SegmentCubic c = cubic_of(s);
        for (int p = 0; p < 4; ++p) in[2 + 4 * comp + p][j] = c.c[p];
        want[comp * n + j] = reference_sample(s);
      }
    }
    Cubic3Args a;
    a.n = n;
    a.t = in[0];
    a.k = in[1];
    for (int comp = 0; comp < 3; ++comp) {
      for (int p = 0; p < 4; ++p) a.c[p][comp] = in[2 + 4 * comp + p];
      a.out[comp] = out[comp];
    }
    k().cubic3(a);
    for (int comp = 0; comp < 3; ++comp) {
      for (std::size_t j = 0; j < n; ++j) {
        ASSERT_TRUE(near_semantics(out[comp][j], want[comp * n + j]))
            << "n " << n << " comp " << comp << " j " << j;
      }
    }
    EXPECT_TRUE(out.canaries_intact()) << "wrote past n = " << n;
  }
}

TEST_P(KernelCubicTest, CubicIndexedMatchesReference) {
  // One channel of 40 keys; every stream samples it at its own time.
  std::mt19937 rng(23);
  constexpr std::size_t kKeys = 40;
  std::vector<float> keys(kKeys), values(kKeys), slopes(kKeys);
  std::vector<std::uint32_t> types(kKeys);
  std::uniform_int_distribution<int> gap(1, 12);
  std::uniform_int_distribution<int> type(0, 3);
  std::uniform_real_distribution<float> value(-5, 5);
  float key = 3;
  for (std::size_t i = 0; i < kKeys; ++i) {
    keys[i] = key;
    key += static_cast<float>(gap(rng));
    values[i] = value(rng);
    slopes[i] = value(rng) * 0.25f;
    types[i] = static_cast<std::uint32_t>(type(rng));
  }
  const std::size_t segments = kKeys - 1;
  Planes table(5, segments);  // k, c0..c3
  for (std::size_t i = 0; i < segments; ++i) {
    const SegmentCubic c = make_segment_cubic(types[i], keys[i], keys[i + 1], values[i],
                                              values[i + 1], slopes[i], slopes[i + 1]);
    table[0][i] = c.k0;
    for (int p = 0; p < 4; ++p) table[1 + p][i] = c.c[p];
  }
  std::uniform_real_distribution<float> time(keys.front(), keys.back());
  for (std::size_t n : kTailCounts) {
    Planes t(1, n);
    Planes out(1, n);
    IndexBuffer segment(n);
    std::vector<double> want(n);
    for (std::size_t j = 0; j < n; ++j) {
      float tj = time(rng);
      if (tj >= keys.back()) tj = std::nextafter(keys.back(), 0.0f);
      t[0][j] = tj;
      const auto it = std::upper_bound(keys.begin(), keys.end(), tj);  // k_i <= t < k_{i+1}
      const std::size_t i = static_cast<std::size_t>(it - keys.begin()) - 1;
      segment[j] = static_cast<std::int32_t>(i);
      want[j] = reference_sample(types[i], keys[i], keys[i + 1], values[i], values[i + 1],
                                 slopes[i], slopes[i + 1], tj);
    }
    k().cubic_indexed(
        {n, t[0], segment.data(), table[0], {table[1], table[2], table[3], table[4]}, out[0]});
    for (std::size_t j = 0; j < n; ++j) {
      ASSERT_TRUE(near_semantics(out[0][j], want[j])) << "n " << n << " j " << j;
    }
    EXPECT_TRUE(out.canaries_intact()) << "wrote past n = " << n;
  }
}

TEST_P(KernelCubicTest, InPlaceOutputEqualsSeparateOutput) {
  std::mt19937 rng(24);
  const std::size_t n = 37;
  Planes in(6, n);
  in.fill_uniform(rng, -3, 3);
  Planes separate(1, n);
  k().cubic({n, in[0], in[1], {in[2], in[3], in[4], in[5]}, separate[0]});
  k().cubic({n, in[0], in[1], {in[2], in[3], in[4], in[5]}, in[2]});  // out aliases c0
  EXPECT_EQ(std::memcmp(separate[0], in[2], n * sizeof(float)), 0);
}

INSTANTIATE_TEST_SUITE_P(Kernels, KernelCubicTest, ::testing::ValuesIn(kAllIsas), isa_param_name);

}  // namespace
}  // namespace niff2::kernels::testing
