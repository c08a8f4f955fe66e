// Determinism: every ISA this CPU can run returns bitwise the same outputs as the scalar path
// (memcmp), for every rotation kernel, on random data with tails, degenerate OrientationXY inputs
// and large angles (the crowd kernels: engine_isa_test.cpp). Run under qemu -cpu Nehalem / Haswell
// to cover the SSE2 and AVX2 paths on an AVX-512 host (the top-level test CMake does).
#include <gtest/gtest.h>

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
