// Local TRS composition and parent·local affine composition (SEMANTICS §3 matrix stack) on every
// ISA against double-precision references.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <random>

#include "kernels/kernels.hpp"
#include "kernels_test_util.hpp"

namespace niff2::kernels::testing {
namespace {

using Affine = std::array<double, 12>;  // column-major 3x4: [col * 3 + row], col 3 = translation

// [R·diag(s) | t]: M·v = R·(s ⊙ v) + t.
Affine reference_trs(const double* t, const double* r, const double* s) {
  Affine m{};
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) m[col * 3 + row] = r[col * 3 + row] * s[col];
  }
  for (int row = 0; row < 3; ++row) m[9 + row] = t[row];
  return m;
}

// 4x4 product with the implied bottom row (0 0 0 1).
Affine reference_compose(const Affine& p, const Affine& l) {
  Affine m{};
  for (int col = 0; col < 4; ++col) {
    for (int row = 0; row < 3; ++row) {
      double sum = col == 3 ? p[9 + row] : 0.0;
      for (int i = 0; i < 3; ++i) sum += p[i * 3 + row] * l[col * 3 + i];
      m[col * 3 + row] = sum;
    }
  }
  return m;
}

class KernelAffineTest : public KernelIsaFixture {};

TEST_P(KernelAffineTest, ComposeTrsMatchesReference) {
  std::mt19937 rng(41);
  for (std::size_t n : kTailCounts) {
    Planes in(15, n);  // t (3), r (9), s (3)
    in.fill_uniform(rng, -4, 4);
    Planes out(12, n);
    ComposeTrsArgs a;
    a.n = n;
    for (int p = 0; p < 3; ++p) a.t[p] = in[p];
    for (int p = 0; p < 9; ++p) a.r[p] = in[3 + p];
    for (int p = 0; p < 3; ++p) a.s[p] = in[12 + p];
    for (int p = 0; p < 12; ++p) a.m[p] = out[p];
    k().compose_trs(a);
    for (std::size_t j = 0; j < n; ++j) {
      double t[3], r[9], s[3];
      for (int p = 0; p < 3; ++p) t[p] = in[p][j];
      for (int p = 0; p < 9; ++p) r[p] = in[3 + p][j];
      for (int p = 0; p < 3; ++p) s[p] = in[12 + p][j];
      const Affine want = reference_trs(t, r, s);
      for (int e = 0; e < 12; ++e) {
        ASSERT_TRUE(near_semantics(out[e][j], want[e])) << "n " << n << " j " << j << " e " << e;
      }
    }
    EXPECT_TRUE(out.canaries_intact()) << "wrote past n = " << n;
  }
}

TEST_P(KernelAffineTest, ComposeAffineMatchesReference) {
  std::mt19937 rng(42);
  for (std::size_t n : kTailCounts) {
    Planes parent(12, n);
    Planes local(12, n);
    parent.fill_uniform(rng, -3, 3);
    local.fill_uniform(rng, -3, 3);
    Planes out(12, n);
    ComposeAffineArgs a;
    a.n = n;
    for (int p = 0; p < 12; ++p) {
      a.parent[p] = parent[p];
      a.local[p] = local[p];
      a.out[p] = out[p];
    }
    k().compose_affine(a);
    for (std::size_t j = 0; j < n; ++j) {
      Affine p{}, l{};
      for (int e = 0; e < 12; ++e) {
        p[e] = parent[e][j];
        l[e] = local[e][j];
      }
      const Affine want = reference_compose(p, l);
      for (int e = 0; e < 12; ++e) {
        ASSERT_TRUE(near_semantics(out[e][j], want[e])) << "n " << n << " j " << j << " e " << e;
      }
    }
    EXPECT_TRUE(out.canaries_intact()) << "wrote past n = " << n;
  }
}

TEST_P(KernelAffineTest, ComposeAffineInPlace) {
  // world = parent · local written over local (exact aliasing is allowed).
  std::mt19937 rng(43);
  const std::size_t n = 45;
  Planes parent(12, n);
  Planes local(12, n);
  parent.fill_uniform(rng, -2, 2);
  local.fill_uniform(rng, -2, 2);
  Planes separate(12, n);
  ComposeAffineArgs a;
  a.n = n;
  for (int p = 0; p < 12; ++p) {
    a.parent[p] = parent[p];
    a.local[p] = local[p];
    a.out[p] = separate[p];
  }
  k().compose_affine(a);
  for (int p = 0; p < 12; ++p) a.out[p] = local[p];
  k().compose_affine(a);
  EXPECT_TRUE(separate.same_bits(local));
}

TEST_P(KernelAffineTest, TrsThenComposeIsTheMatrixStack) {
  // W = W_p · T · R · S applied to a point equals W_p (t + R (s ⊙ v)).
  const std::size_t n = 1;
  Planes in(15, n);
  const float t[3] = {1, 2, 3};
  const float r[9] = {0, 1, 0, -1, 0, 0, 0, 0, 1};  // 90° about z
  const float s[3] = {2, 3, 4};
  for (int p = 0; p < 3; ++p) in[p][0] = t[p];
  for (int p = 0; p < 9; ++p) in[3 + p][0] = r[p];
  for (int p = 0; p < 3; ++p) in[12 + p][0] = s[p];
  Planes local(12, n);
  ComposeTrsArgs ta;
  ta.n = n;
  for (int p = 0; p < 3; ++p) ta.t[p] = in[p];
  for (int p = 0; p < 9; ++p) ta.r[p] = in[3 + p];
  for (int p = 0; p < 3; ++p) ta.s[p] = in[12 + p];
  for (int p = 0; p < 12; ++p) ta.m[p] = local[p];
  k().compose_trs(ta);
  // Parent: translation (10, 0, 0), identity linear part.
  Planes parent(12, n);
  const float pm[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 10, 0, 0};
  for (int p = 0; p < 12; ++p) parent[p][0] = pm[p];
  Planes world(12, n);
  ComposeAffineArgs ca;
  ca.n = n;
  for (int p = 0; p < 12; ++p) {
    ca.parent[p] = parent[p];
    ca.local[p] = local[p];
    ca.out[p] = world[p];
  }
  k().compose_affine(ca);
  // v = (1, 1, 1): s ⊙ v = (2, 3, 4); R·that = (-3, 2, 4); + t = (-2, 4, 7); + parent = (8, 4, 7).
  double v_world[3];
  for (int row = 0; row < 3; ++row) {
    v_world[row] = world[row][0] + world[3 + row][0] + world[6 + row][0] + world[9 + row][0];
  }
  EXPECT_DOUBLE_EQ(v_world[0], 8);
  EXPECT_DOUBLE_EQ(v_world[1], 4);
  EXPECT_DOUBLE_EQ(v_world[2], 7);
}

INSTANTIATE_TEST_SUITE_P(Kernels, KernelAffineTest, ::testing::ValuesIn(kAllIsas), isa_param_name);

}  // namespace
}  // namespace niff2::kernels::testing
