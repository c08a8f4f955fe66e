// The rotation kernels of engine/kernels/kernel_bodies.hpp (SEMANTICS §2), one instantiation
// per ISA (engine/simd/):
//  * on every ISA against double-precision references written from the spec: OrientationXY,
//    Euler angles for the six orders, RotateAxis, and the accuracy of the sin and cos inside them;
//  * determinism: every ISA this CPU can run returns bitwise the same outputs as the scalar path
//    (memcmp), for every rotation kernel, on random data with tails, degenerate OrientationXY
//    inputs and large angles (the crowd kernels: tests/crowd/isa_equality_test.cpp). Run under
//    qemu -cpu Nehalem / Haswell to cover the SSE2 and AVX2 paths on an AVX-512 host (the
//    top-level test CMake does).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels_test_util.hpp"

namespace niff2::kernels::testing {
namespace {

using Vec = std::array<double, 3>;
using Mat = std::array<double, 9>;  // column-major, m[col * 3 + row]

constexpr double kEps = 1e-6;

double dot(const Vec& a, const Vec& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double norm(const Vec& a) {
  return std::sqrt(dot(a, a));
}
Vec scale(double s, const Vec& a) {
  return {s * a[0], s * a[1], s * a[2]};
}
Vec sub(const Vec& a, const Vec& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec axis(int i) {
  Vec e{0, 0, 0};
  e[i] = 1;
  return e;
}
Mat from_columns(const Vec& x, const Vec& y, const Vec& z) {
  return {x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]};
}
Mat multiply(const Mat& a, const Mat& b) {
  Mat m{};
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) {
      double s = 0;
      for (int i = 0; i < 3; ++i) s += a[i * 3 + row] * b[col * 3 + i];
      m[col * 3 + row] = s;
    }
  }
  return m;
}

// SEMANTICS §2 OrientationXY, literally.
Mat reference_orientation(const Vec& X, const Vec& Y) {
  const Vec x = norm(X) < kEps ? axis(0) : scale(1 / norm(X), X);
  Vec residual = sub(Y, scale(dot(Y, x), x));
  if (norm(residual) < kEps) {
    int best = 0;  // the axis with the smallest |e·x|, first on ties
    for (int i = 1; i < 3; ++i) {
      if (std::fabs(x[i]) < std::fabs(x[best])) best = i;
    }
    const Vec e = axis(best);
    residual = sub(e, scale(dot(e, x), x));
  }
  const Vec y = scale(1 / norm(residual), residual);
  return from_columns(x, y, cross(x, y));
}

// Right-handed rotation about axis i by angle a (column vectors).
Mat reference_axis_rotation(int i, double a) {
  const double c = std::cos(a);
  const double s = std::sin(a);
  switch (i) {
    case 0:
      return from_columns({1, 0, 0}, {0, c, s}, {0, -s, c});
    case 1:
      return from_columns({c, 0, -s}, {0, 1, 0}, {s, 0, c});
    default:
      return from_columns({c, s, 0}, {-s, c, 0}, {0, 0, 1});
  }
}

// SEMANTICS §2: byte 2 = rank of X, byte 1 = rank of Y, byte 0 = rank of Z;
// R = R_rank3 · R_rank2 · R_rank1.
Mat reference_euler(std::uint32_t word, const Vec& angles) {
  const int rank[3] = {static_cast<int>(word >> 16 & 0xff), static_cast<int>(word >> 8 & 0xff),
                       static_cast<int>(word & 0xff)};
  int axis_of_rank[4] = {-1, -1, -1, -1};
  for (int i = 0; i < 3; ++i) axis_of_rank[rank[i]] = i;
  Mat r = reference_axis_rotation(axis_of_rank[1], angles[axis_of_rank[1]]);
  r = multiply(reference_axis_rotation(axis_of_rank[2], angles[axis_of_rank[2]]), r);
  return multiply(reference_axis_rotation(axis_of_rank[3], angles[axis_of_rank[3]]), r);
}

// SEMANTICS §2 RotateAxis: R = cos θ I + sin θ [a]x + (1 − cos θ) a aᵀ, identity if |axis| < ε.
Mat reference_rotate_axis(const Vec& axis_in, double angle) {
  if (norm(axis_in) < kEps) return {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const Vec a = scale(1 / norm(axis_in), axis_in);
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  // [a]x, column-major.
  const Mat k = {0, a[2], -a[1], -a[2], 0, a[0], a[1], -a[0], 0};
  Mat r{};
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) {
      r[col * 3 + row] = (row == col ? c : 0) + s * k[col * 3 + row] + (1 - c) * a[row] * a[col];
    }
  }
  return r;
}

void expect_matrix_near(const Planes& out, std::size_t j, const Mat& want, const char* what) {
  for (int e = 0; e < 9; ++e) {
    EXPECT_TRUE(near_semantics(out[e][j], want[e])) << what << " j " << j << " entry " << e;
  }
}

class KernelRotationTest : public KernelIsaFixture {};

TEST_P(KernelRotationTest, OrthonormalizeRandomMatchesReference) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> d(-2, 2);
  for (std::size_t n : kTailCounts) {
    Planes in(6, n);
    for (std::size_t j = 0; j < n; ++j) {
      // Well conditioned: |X| and the residual of Y well above ε.
      for (;;) {
        for (int p = 0; p < 6; ++p) in[p][j] = d(rng);
        const Vec X{in[0][j], in[1][j], in[2][j]};
        const Vec Y{in[3][j], in[4][j], in[5][j]};
        if (norm(X) > 0.1 && norm(cross(X, Y)) / norm(X) > 0.1) break;
      }
    }
    Planes out(9, n);
    k().orthonormalize_xy(
        {n,
         {in[0], in[1], in[2]},
         {in[3], in[4], in[5]},
         {out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8]}});
    for (std::size_t j = 0; j < n; ++j) {
      const Mat want =
          reference_orientation({in[0][j], in[1][j], in[2][j]}, {in[3][j], in[4][j], in[5][j]});
      expect_matrix_near(out, j, want, "orthonormalize");
    }
    EXPECT_TRUE(out.canaries_intact()) << "wrote past n = " << n;
  }
}

// Degenerate inputs of §2: zero X, Y parallel to X, zero Y, and ties for the fallback axis.
struct XY {
  Vec x, y;
};
const XY kDegenerate[] = {
    {{0, 0, 0}, {0, 1, 0}},      // X = 0 -> x̂; Y fine
    {{0, 0, 0}, {0, 0, 0}},      // both zero -> identity
    {{0, 0, 0}, {3, 0, 0}},      // X = 0 -> x̂, Y parallel -> ŷ (tie ŷ/ẑ, first wins)
    {{1, 0, 0}, {2, 0, 0}},      // parallel, tie ŷ/ẑ -> ŷ
    {{0, 1, 0}, {0, -4, 0}},     // antiparallel, tie x̂/ẑ -> x̂
    {{0, 0, 2}, {0, 0, 1}},      // tie x̂/ŷ -> x̂
    {{1, 1, 1}, {2, 2, 2}},      // three-way tie -> x̂
    {{1, 1, 0}, {-1, -1, 0}},    // smallest |x_i| is z -> ẑ
    {{0, 1, 1}, {0, 0.5, 0.5}},  // smallest is x -> x̂
    {{1, 0, 1}, {3, 0, 3}},      // smallest is y -> ŷ
    {{1, 2, 3}, {0, 0, 0}},      // Y = 0 -> fallback
    {{-0.3f, 0.1f, 0.2f}, {-0.6f, 0.2f, 0.4f}},  // general parallel
    {{1e-7f, 0, 0}, {0, 1, 0}},                  // |X| < ε -> x̂
    {{0.6f, 0.8f, 0}, {1.2f, 1.6f, 0}},          // parallel, exact in float
};

TEST_P(KernelRotationTest, OrthonormalizeDegenerateMatchesReference) {
  const std::size_t n = std::size(kDegenerate);
  Planes in(6, n);
  for (std::size_t j = 0; j < n; ++j) {
    for (int p = 0; p < 3; ++p) {
      in[p][j] = static_cast<float>(kDegenerate[j].x[p]);
      in[3 + p][j] = static_cast<float>(kDegenerate[j].y[p]);
    }
  }
  Planes out(9, n);
  k().orthonormalize_xy({n,
                         {in[0], in[1], in[2]},
                         {in[3], in[4], in[5]},
                         {out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8]}});
  for (std::size_t j = 0; j < n; ++j) {
    const Mat want =
        reference_orientation({in[0][j], in[1][j], in[2][j]}, {in[3][j], in[4][j], in[5][j]});
    expect_matrix_near(out, j, want, "degenerate orthonormalize");
  }
  // Spot checks independent of the reference: both zero gives I; X = x̂ parallel gives y = ŷ.
  const Mat identity = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  expect_matrix_near(out, 1, identity, "zero X and Y");
  expect_matrix_near(out, 3, identity, "parallel to x̂");
  // (1,1,0) parallel: fallback ẑ, so y = ẑ and z = x × ẑ.
  EXPECT_EQ(out[5][7], 1.0f);
  EXPECT_EQ(out[3][7], 0.0f);
}

TEST_P(KernelRotationTest, EulerAllOrdersMatchReference) {
  std::mt19937 rng(32);
  for (std::uint32_t word : all_order_words()) {
    bool valid = false;
    const EulerOrder order = euler_order_from_word(word, &valid);
    ASSERT_TRUE(valid) << std::hex << word;
    for (std::size_t n : kTailCounts) {
      Planes in(3, n);
      in.fill_uniform(rng, -20, 20);
      Planes out(9, n);
      k().euler({n,
                 order,
                 {in[0], in[1], in[2]},
                 {out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8]}});
      for (std::size_t j = 0; j < n; ++j) {
        expect_matrix_near(out, j, reference_euler(word, {in[0][j], in[1][j], in[2][j]}), "euler");
      }
      EXPECT_TRUE(out.canaries_intact()) << "wrote past n = " << n;
    }
  }
}

TEST_P(KernelRotationTest, RotateAxisMatchesReference) {
  std::mt19937 rng(33);
  for (std::size_t n : kTailCounts) {
    Planes in(4, n);
    in.fill_uniform(rng, -3, 3);
    for (std::size_t j = 0; j < n; j += 5) {  // some degenerate axes
      in[0][j] = 0;
      in[1][j] = j % 10 == 0 ? 0 : 1e-7f;
      in[2][j] = 0;
    }
    Planes out(9, n);
    k().rotate_axis({n,
                     {in[0], in[1], in[2]},
                     in[3],
                     {nullptr, nullptr, nullptr},
                     {out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8]}});
    for (std::size_t j = 0; j < n; ++j) {
      expect_matrix_near(out, j, reference_rotate_axis({in[0][j], in[1][j], in[2][j]}, in[3][j]),
                         "rotate_axis");
    }
    EXPECT_TRUE(out.canaries_intact()) << "wrote past n = " << n;
  }
}

TEST_P(KernelRotationTest, RotateAxisFallbackAxis) {
  // §2 / §8.4: a degenerate interpolated axis uses key i's axis; both degenerate -> I.
  const std::size_t n = 4;
  Planes in(7, n);
  const float axes[4][3] = {{0, 0, 2}, {0, 0, 0}, {0, 0, 0}, {1e-8f, 0, 0}};
  const float fallback[4][3] = {{1, 0, 0}, {0, 3, 0}, {0, 0, 0}, {0, 0, 0}};
  for (std::size_t j = 0; j < n; ++j) {
    for (int p = 0; p < 3; ++p) {
      in[p][j] = axes[j][p];
      in[4 + p][j] = fallback[j][p];
    }
    in[3][j] = 0.75f;
  }
  Planes out(9, n);
  k().rotate_axis({n,
                   {in[0], in[1], in[2]},
                   in[3],
                   {in[4], in[5], in[6]},
                   {out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8]}});
  expect_matrix_near(out, 0, reference_rotate_axis({0, 0, 2}, 0.75f), "own axis");
  expect_matrix_near(out, 1, reference_rotate_axis({0, 3, 0}, 0.75f), "fallback axis");
  expect_matrix_near(out, 2, {1, 0, 0, 0, 1, 0, 0, 0, 1}, "both degenerate");
  expect_matrix_near(out, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1}, "both degenerate (tiny)");
}

// sin and cos of x[0..n) as the Euler kernel computes them: a rotation about X alone (the other
// angles 0, whose sin 0 and cos 1 leave the products exact) holds cos x at R[4] (row 1, column
// 1) and sin x at R[5] (row 2, column 1).
void euler_sincos(const Implementation& k, std::size_t n, const float* x, float* sin, float* cos) {
  Planes zero(1, n);
  for (std::size_t j = 0; j < n; ++j) zero[0][j] = 0;
  Planes r(9, n);
  k.euler({n,
           EulerOrder::kXYZ,
           {x, zero[0], zero[0]},
           {r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]}});
  for (std::size_t j = 0; j < n; ++j) {
    sin[j] = r[5][j];
    cos[j] = r[4][j];
  }
}

// ulp of the float nearest to `want`.
double float_ulp(double want) {
  const float f = static_cast<float>(std::fabs(want));
  return f == 0 ? std::ldexp(1.0, -149)
                : static_cast<double>(std::nextafter(f, INFINITY)) - static_cast<double>(f);
}

TEST_P(KernelRotationTest, EulerSincosAccuracyUpTo1e5) {
  // The documented accuracy (kernel_bodies.hpp): absolute error <= 1.2e-7 on |x| < 1e5, and
  // <= 2 ulp where the result is at least 0.25 in magnitude.
  std::mt19937 rng(34);
  const double ranges[] = {0.8, 8, 100, 1e3, 1e4, 1e5};
  for (double range : ranges) {
    const std::size_t n = 20000;
    Planes x(1, n);
    std::uniform_real_distribution<float> d(static_cast<float>(-range), static_cast<float>(range));
    for (std::size_t j = 0; j < n; ++j) x[0][j] = d(rng);
    // Multiples of π/2 and π/4 (the reduction's hard and boundary points).
    for (std::size_t j = 0; j < 200 && j < n; ++j) {
      const double m = std::floor(range / (M_PI / 4)) * static_cast<double>(j) / 200.0;
      x[0][j] = static_cast<float>((j % 2 ? -1 : 1) * std::round(m) * M_PI / 4);
    }
    Planes out(2, n);
    euler_sincos(k(), n, x[0], out[0], out[1]);
    double max_abs = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const double xs = x[0][j];
      const double want[2] = {std::sin(xs), std::cos(xs)};
      for (int f = 0; f < 2; ++f) {
        const double err = std::fabs(out[f][j] - want[f]);
        max_abs = std::max(max_abs, err);
        ASSERT_LE(err, 1.2e-7) << (f ? "cos(" : "sin(") << xs << ")";
        if (std::fabs(want[f]) >= 0.25) {
          ASSERT_LE(err, 2 * float_ulp(want[f])) << (f ? "cos(" : "sin(") << xs << ")";
        }
        ASSERT_LE(std::fabs(out[f][j]), 1.0f);
      }
    }
    RecordProperty("max_abs_error_" + std::to_string(static_cast<long>(range)),
                   std::to_string(max_abs));
  }
}

TEST_P(KernelRotationTest, EulerSincosExactPoints) {
  const float xs[] = {0.0f, -0.0f, 1e-30f, -1e-20f};
  Planes x(1, 4);
  for (std::size_t j = 0; j < 4; ++j) x[0][j] = xs[j];
  Planes out(2, 4);
  euler_sincos(k(), 4, x[0], out[0], out[1]);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_EQ(out[0][j], xs[j]) << j;  // sin x = x for tiny x
    EXPECT_EQ(out[1][j], 1.0f) << j;
  }
}

TEST_P(KernelRotationTest, EulerSincosOutOfRangeStaysBounded) {
  // Outside the documented |x| < 1e5 the values are not accurate, but they stay in [-1, 1]
  // (no inf or NaN leaking into rotation matrices) for every finite x.
  const float xs[] = {2e5f, -1e6f, 4.2e6f, -1e7f, 3e9f, 1e20f, -3e38f, 3.4e38f};
  const std::size_t n = std::size(xs);
  Planes x(1, n);
  for (std::size_t j = 0; j < n; ++j) x[0][j] = xs[j];
  Planes out(2, n);
  euler_sincos(k(), n, x[0], out[0], out[1]);
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_LE(std::fabs(out[0][j]), 1.0f) << xs[j];
    EXPECT_LE(std::fabs(out[1][j]), 1.0f) << xs[j];
  }
  // Up to 2e5 it is still close to the true value.
  EXPECT_NEAR(out[0][0], std::sin(2e5), 1e-6);
  EXPECT_NEAR(out[1][0], std::cos(2e5), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Kernels, KernelRotationTest, ::testing::ValuesIn(kAllIsas),
                         isa_param_name);

// ---- bitwise across ISAs ------------------------------------------------------------------------

// Runs `run(table, in, out)` for every supported ISA on copies of the same inputs and compares
// every output bit with the scalar path's. Returns the number of ISAs compared.
// With `nan_as_one_value`, NaN outputs compare equal whatever their sign and payload
// (Planes::same_values); everything else still bit for bit.
int expect_same_bits_everywhere(
    const Planes& in, std::size_t out_planes,
    const std::function<void(const Implementation&, Planes&, Planes&)>& run,
    const std::string& what, bool nan_as_one_value = false) {
  const std::size_t n = in.n();
  Planes scalar_in = in;
  Planes scalar_out(out_planes, n);
  run(*simd::implementation_for(Isa::kScalar), scalar_in, scalar_out);
  int compared = 0;
  for (const Implementation* t : supported_implementations()) {
    Planes isa_in = in;
    Planes isa_out(out_planes, n);
    run(*t, isa_in, isa_out);
    EXPECT_TRUE(nan_as_one_value ? isa_out.same_values(scalar_out) : isa_out.same_bits(scalar_out))
        << what << ": " << isa_name(t->isa) << " differs from scalar, n = " << n;
    EXPECT_TRUE(isa_out.canaries_intact()) << what << ": " << isa_name(t->isa) << " n " << n;
    EXPECT_TRUE(isa_in.same_bits(in)) << what << ": " << isa_name(t->isa) << " wrote its input";
    ++compared;
  }
  return compared;
}

std::size_t bitwise_counts[] = {1, 5, 15, 16, 17, 47, 64, 333, 4099};

TEST(KernelBitwise, SupportedIsasIncludeScalar) {
  // Guards against a vacuous comparison: the list always has scalar, and on x86-64 sse2.
  const auto implementations = supported_implementations();
  ASSERT_GE(implementations.size(), 1u);
  EXPECT_EQ(implementations.front()->isa, Isa::kScalar);
#if defined(__x86_64__)
  EXPECT_GE(implementations.size(), 2u);
#endif
}

void run_orthonormalize(const Implementation& k, Planes& i, Planes& o) {
  k.orthonormalize_xy({i.n(),
                       {i[0], i[1], i[2]},
                       {i[3], i[4], i[5]},
                       {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}});
}

TEST(KernelBitwise, OrthonormalizeRandom) {
  std::mt19937 rng(54);
  for (std::size_t n : bitwise_counts) {
    Planes in(6, n);
    in.fill_uniform(rng, -3, 3);
    expect_same_bits_everywhere(in, 9, run_orthonormalize, "orthonormalize");
  }
}

TEST(KernelBitwise, OrthonormalizeDegenerate) {
  // Zero and tiny X, Y parallel / antiparallel / zero, axis ties, and near-threshold residuals,
  // mixed with ordinary lanes so every vector has both kinds.
  std::mt19937 rng(55);
  const float special[][6] = {
      {0, 0, 0, 0, 1, 0},         {0, 0, 0, 0, 0, 0},         {0, 0, 0, 3, 0, 0},
      {1, 0, 0, 2, 0, 0},         {0, 1, 0, 0, -4, 0},        {0, 0, 2, 0, 0, 1},
      {1, 1, 1, 2, 2, 2},         {1, 1, 0, -1, -1, 0},       {0, 1, 1, 0, 0.5f, 0.5f},
      {1, 0, 1, 3, 0, 3},         {1, 2, 3, 0, 0, 0},         {1e-7f, 0, 0, 0, 1, 0},
      {5e-7f, 5e-7f, 0, 1, 1, 0}, {1, 0, 0, 1, 9e-7f, 0},     {1, 0, 0, 1, 1.1e-6f, 0},
      {-1, -1, -1, 1, 1, 1},      {1e-6f, 0, 0, 0, 0, 1e-6f}, {0.6f, 0.8f, 0, 1.2f, 1.6f, 0},
  };
  const std::size_t kinds = std::size(special);
  for (std::size_t n : {kinds, std::size_t{64}, std::size_t{129}}) {
    Planes in(6, n);
    in.fill_uniform(rng, -1, 1);
    for (std::size_t j = 0; j < n; ++j) {
      if (j % 3 == 2 && n != kinds) continue;  // keep some random lanes
      for (int p = 0; p < 6; ++p) in[p][j] = special[j % kinds][p];
    }
    expect_same_bits_everywhere(in, 9, run_orthonormalize, "orthonormalize degenerate");
  }
}

TEST(KernelBitwise, EulerSingleAxisHugeAngles) {
  // One angle, the others 0: the matrix holds that angle's sin and cos as they come out of the
  // shared sincos body, so this compares them bit for bit over its whole input range.
  std::mt19937 rng(56);
  // 1e7 and 1e30: outside the accurate range, still deterministic.
  for (float range : {3.2f, 100.0f, 1e4f, 1e5f, 1e7f, 1e30f}) {
    for (std::size_t n : bitwise_counts) {
      Planes in(3, n);
      in.fill_uniform(rng, -range, range);
      for (std::size_t j = 0; j < n; ++j) {
        if (j % 7 == 0)  // multiples of π/4 and exact ties of the rounding
          in[0][j] = static_cast<float>(static_cast<double>(j) * M_PI / 4);
        if (j % 2 == 0) in[1][j] = in[2][j] = 0;
      }
      expect_same_bits_everywhere(
          in, 9,
          [n](const Implementation& k, Planes& i, Planes& o) {
            k.euler({n,
                     EulerOrder::kXYZ,
                     {i[0], i[1], i[2]},
                     {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}});
          },
          "euler range " + std::to_string(range));
    }
  }
}

TEST(KernelBitwise, EulerAllOrdersLargeAngles) {
  std::mt19937 rng(57);
  for (int order = 0; order < kEulerOrderCount; ++order) {
    for (std::size_t n : bitwise_counts) {
      Planes in(3, n);
      in.fill_uniform(rng, -1e4f, 1e4f);
      expect_same_bits_everywhere(
          in, 9,
          [n, order](const Implementation& k, Planes& i, Planes& o) {
            k.euler({n,
                     static_cast<EulerOrder>(order),
                     {i[0], i[1], i[2]},
                     {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}});
          },
          "euler order " + std::to_string(order));
    }
  }
}

// Non-finite inputs (a validation error, SEMANTICS §8.26, which the engine still evaluates): every
// ISA gives NaN and ±inf exactly where scalar does and the same bits everywhere else; a NaN's sign
// and payload are not compared (testlib/float_bits.hpp: they follow the compiler's operand order).
// fuzz/corpus/fast_vs_reference/regress_nan_sign_{avx2,sse2}.niff are two files where they differ.
TEST(KernelBitwise, NonFiniteInputsGiveNanWhereScalarDoes) {
  std::mt19937 rng(60);
  const float specials[] = {std::bit_cast<float>(0x7fffffffu),
                            std::bit_cast<float>(0xffffffffu),
                            std::bit_cast<float>(0x7fc00000u),
                            std::bit_cast<float>(0xffc00000u),
                            INFINITY,
                            -INFINITY};
  for (std::size_t n : bitwise_counts) {
    Planes in(24, n);
    in.fill_uniform(rng, -3, 3);
    for (std::size_t p = 0; p < in.count(); ++p)
      for (std::size_t j = p % 3; j < n; j += 3) in[p][j] = specials[(p + j) % std::size(specials)];
    for (int order = 0; order < kEulerOrderCount; ++order)
      expect_same_bits_everywhere(
          in, 9,
          [n, order](const Implementation& k, Planes& i, Planes& o) {
            k.euler({n,
                     static_cast<EulerOrder>(order),
                     {i[0], i[1], i[2]},
                     {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}});
          },
          "euler, non-finite, order " + std::to_string(order), true);
    expect_same_bits_everywhere(
        in, 9,
        [n](const Implementation& k, Planes& i, Planes& o) {
          k.rotate_axis({n,
                         {i[0], i[1], i[2]},
                         i[3],
                         {i[4], i[5], i[6]},
                         {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}});
        },
        "rotate_axis, non-finite", true);
    expect_same_bits_everywhere(
        in, 9,
        [n](const Implementation& k, Planes& i, Planes& o) {
          k.orthonormalize_xy({n,
                               {i[0], i[1], i[2]},
                               {i[3], i[4], i[5]},
                               {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}});
        },
        "orthonormalize_xy, non-finite", true);
  }
}

TEST(KernelBitwise, RotateAxis) {
  std::mt19937 rng(58);
  for (std::size_t n : bitwise_counts) {
    Planes in(7, n);
    in.fill_uniform(rng, -2, 2);
    for (std::size_t j = 0; j < n; j += 4) {  // degenerate axes, some with a degenerate fallback
      in[0][j] = in[1][j] = in[2][j] = 0;
      if (j % 8 == 0) in[4][j] = in[5][j] = in[6][j] = 1e-9f;
    }
    for (bool fallback : {false, true}) {
      expect_same_bits_everywhere(
          in, 9,
          [n, fallback](const Implementation& k, Planes& i, Planes& o) {
            RotateAxisArgs a{n,
                             {i[0], i[1], i[2]},
                             i[3],
                             {nullptr, nullptr, nullptr},
                             {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8]}};
            if (fallback) {
              for (int p = 0; p < 3; ++p) a.fallback_axis[p] = i[4 + p];
            }
            k.rotate_axis(a);
          },
          fallback ? "rotate_axis with fallback" : "rotate_axis");
    }
  }
}

}  // namespace
}  // namespace niff2::kernels::testing
